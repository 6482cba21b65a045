// The photon mapping integrator: map planning, the photon pass, kd-trees, and the render pass
// (specular chains, shadow-ray direct light, caustic map, global map or final gathering).
#include "engine/integrators/pm/pm_integrator.h"

#include "engine/photon_map/pixel_reuse.h"

#include <atomic>
#include <tbb/enumerable_thread_specific.h>

#include <cmath>
#include <string>

namespace gpm {

namespace {

bool isReceiver(const Material& m) {
    return m.isDiffuse() && maxComponent(m.color()) > 0;
}

struct QueryStats {
    uint64_t queries = 0, reused = 0;
    double found = 0;
    double radius = 0;
    void add(const RadianceEstimate& e) {
        ++queries;
        found += e.found;
        radius += std::sqrt(e.radius2);
    }
};

// RGB factor of a camera-path throughput for multiplying RGB photon estimates: exact when the
// throughput is grey over the live wavelengths (no colour noise from wavelength sampling),
// otherwise the spectral Monte Carlo estimate.
Vec3f throughputRgb(const SpectralContext& sc, const SampledSpectrum& t,
                    const SampledWavelengths& wl) {
    if (!wl.spectral) return {t.v[0], t.v[1], t.v[2]};
    float first = -1;
    bool grey = true;
    for (int i = 0; i < kSpectrumSamples; ++i) {
        if (wl.pdf[i] == 0) continue;
        if (first < 0)
            first = t.v[i];
        else if (t.v[i] != first)
            grey = false;
    }
    if (grey) return Vec3f(std::max(first, 0.0f));
    return sc.toRgb(t, wl);
}

inline Vec3f orientedNormal(const Hit& h, const Vec3f& wo) {
    return dot(wo, h.ng) >= 0 ? h.ng : -h.ng;
}

// One render thread's photon-query state, held by the render pass per thread: a query context
// per map, the pixel-reuse caches, the pixel after which the search hints were last carried on,
// and the thread's query statistics.
struct QueryThreadState {
    std::unique_ptr<QueryContext> caustic, global;
    PixelEstimateCache causticCache, globalCache;
    int lastX = -2, lastY = -2;
    QueryStats stats;
};

} // namespace

PhotonMapPlan planPhotonMaps(const Scene& scene, const SceneDesc& desc) {
    PhotonMapPlan plan;
    const PhotonSettings& ps = desc.render.photons;
    int receivers = 0;
    bool nonPlanarReceiver = false;
    for (size_t i = 0; i < scene.objects().size(); ++i) {
        if (!isReceiver(scene.materials()[scene.objects()[i].materialIndex])) continue;
        ++receivers;
        if (!scene.isPlanar(i)) nonPlanarReceiver = true;
    }
    bool lit = false;
    for (const Light& l : scene.lights())
        if (l.power() > 0) lit = true;
    bool specular = scene.hasSpecular();

    if (ps.caustic == 0)
        plan.causticReason = "photons.caustic: 0";
    else if (!lit)
        plan.causticReason = "no light emits photons";
    else if (!specular)
        plan.causticReason = "no mirror or dielectric surface: no L S+ D path";
    else if (receivers == 0)
        plan.causticReason = "no diffuse surface to receive caustics";
    else if (desc.render.maxDepth < 2)
        plan.causticReason = "max_depth < 2: no L S+ D path";
    else {
        plan.caustic = true;
        plan.causticReason = std::to_string(ps.caustic) + " photons on L S+ D paths";
    }

    // A diffuse-diffuse path needs light to leave a diffuse surface and come back to one:
    // two diffuse objects, one non-planar diffuse object, or a diffuse object and a specular
    // one (L D S D). A lone diffuse plane cannot light itself.
    bool ddPath = receivers >= 2 || nonPlanarReceiver || (receivers >= 1 && specular);
    if (ps.global == 0)
        plan.globalReason = "photons.global: 0";
    else if (!lit)
        plan.globalReason = "no light emits photons";
    else if (receivers == 0)
        plan.globalReason = "no diffuse surface";
    else if (!ddPath)
        plan.globalReason = "no diffuse-diffuse path (a single diffuse plane, nothing specular)";
    else if (desc.render.maxDepth < 2)
        plan.globalReason = "max_depth < 2: no indirect light";
    else {
        plan.global = true;
        plan.finalGather = ps.finalGather > 0;
        plan.globalReason =
            std::to_string(ps.global) + " photons, " +
            (plan.finalGather ? std::to_string(ps.finalGather) + " final-gather rays per query"
                              : std::string("read directly"));
    }
    return plan;
}

bool PhotonMapIntegrator::supportsAov(Aov a) const {
    switch (a) {
    case Aov::Direct:
    case Aov::Caustic:
    case Aov::Indirect:
    case Aov::Specular:
    case Aov::Albedo:
    case Aov::Normal:
        return true;
    default:
        return false;
    }
}

void PhotonMapIntegrator::buildKdTreeLookups(PhotonPassResult& pass, RenderStats& stats) {
    ScopedPhase phase(stats, "kdtree_build");
    m_causticLookup = m_globalLookup = nullptr;
    if (!pass.caustic.photons.empty()) {
        m_causticTree.build(std::move(pass.caustic.photons));
        m_causticKd = KdTreeLookup(&m_causticTree, pass.caustic.powerScale);
        m_causticLookup = &m_causticKd;
    }
    if (!pass.global.photons.empty()) {
        m_globalTree.build(std::move(pass.global.photons));
        m_globalKd = KdTreeLookup(&m_globalTree, pass.global.powerScale);
        m_globalLookup = &m_globalKd;
    }
}

void PhotonMapIntegrator::buildLookups(PhotonPassResult& pass, const Scene&, const SceneDesc&,
                                       const RenderControl&, RenderStats& stats) {
    buildKdTreeLookups(pass, stats);
}

RenderResult PhotonMapIntegrator::render(const Scene& scene, const SceneDesc& desc,
                                         const PassInfo& pass, const RenderControl& control) {
    RenderResult result;
    preparePass(scene, desc, control, result.stats, pass);
    result.image = renderPass(scene, desc, control, result.stats, 0, -1, pass);
    return result;
}

void PhotonMapIntegrator::preparePass(const Scene& scene, const SceneDesc& desc,
                                      const RenderControl& control, RenderStats& stats,
                                      const PassInfo& passInfo) {
    const PhotonSettings& ps = desc.render.photons;
    const RenderSettings& rs = desc.render;
    // ---- plan and photon pass ----
    m_plan = planPhotonMaps(scene, desc);
    m_pass = passInfo;
    stats.effect("caustic_map", m_plan.caustic, m_plan.causticReason);
    stats.effect("global_map", m_plan.global, m_plan.globalReason);
    stats.effect("direct_lighting", true, "shadow rays (next-event estimation) at diffuse hits");
    stats.effect("final_gather", m_plan.finalGather,
                 m_plan.finalGather    ? std::to_string(ps.finalGather) + " cosine-sampled rays"
                 : ps.finalGather == 0 ? "photons.final_gather: 0 (global map read directly)"
                                       : "no global map");

    PhotonTracerSettings pt;
    pt.causticTarget = m_plan.caustic ? ps.caustic : 0;
    pt.globalTarget = m_plan.global ? ps.global : 0;
    pt.globalContent = m_plan.finalGather ? GlobalMapContent::All : GlobalMapContent::IndirectOnly;
    pt.maxDepth = rs.maxDepth;
    pt.seed = passInfo.seed;
    pt.recordHistories = wantsHistories(desc);
    PhotonPassResult pass;
    {
        ScopedPhase phase(stats, "photon_pass");
        pass = tracePhotons(scene, pt, control, 0.0, 0.3);
    }
    reportPhotonPass(pass, stats);
    if (m_plan.caustic && !pass.caustic.complete)
        stats.warn(
            "caustic map short of its target: " + std::to_string(pass.caustic.photons.size()) +
            " of " + std::to_string(ps.caustic) + " photons after " +
            std::to_string(pass.caustic.emitted) + " emitted");
    if (m_plan.global && !pass.global.complete)
        stats.warn("global map short of its target: " + std::to_string(pass.global.photons.size()) +
                   " of " + std::to_string(ps.global) + " photons after " +
                   std::to_string(pass.global.emitted) +
                   " emitted (few diffuse-diffuse paths in this scene)");

    buildLookups(pass, scene, desc, control, stats);
}

Image PhotonMapIntegrator::renderPass(const Scene& scene, const SceneDesc& desc,
                                      const RenderControl& control, RenderStats& stats,
                                      int rowBegin, int rowEnd, const PassInfo& passInfo) {
    const SpectralContext& sc = scene.spectral();
    const RenderSettings& rs = desc.render;
    const PhotonSettings& ps = rs.photons;
    const uint32_t spp = std::max<uint32_t>(1, rs.spp);
    const int W = int(rs.width), H = int(rs.height);
    Image image;

    // ---- AOV layers ----
    PixelLoopOptions opt;
    opt.spp = spp;
    opt.samples = passInfo.samples;
    opt.progressBase = 0.3;
    opt.progressSpan = 0.7;
    opt.rowBegin = rowBegin, opt.rowEnd = rowEnd;
    int aov[8];
    for (int& a : aov) a = -1;
    for (Aov a : rs.aovs) {
        if (!supportsAov(a)) {
            stats.warn(std::string("aov \"") + toString(a) + "\" is not produced by " + name() +
                       " (no layer written)");
            continue;
        }
        aov[int(a)] = int(opt.aovNames.size());
        opt.aovNames.emplace_back(toString(a));
    }
    const bool wantFirstHit = aov[int(Aov::Albedo)] >= 0 || aov[int(Aov::Normal)] >= 0;
    bool extraAovs = false;
    for (Aov a : rs.aovs)
        if (a != Aov::Direct && a != Aov::Caustic && a != Aov::Indirect && a != Aov::Specular &&
            a != Aov::Albedo && a != Aov::Normal && aov[int(a)] >= 0)
            extraAovs = true;

    EstimateSettings es;
    es.nearest = ps.nearest;
    es.maxRadius = ps.maxRadius;
    es.kernel = ps.kernel;
    es.radiusScale2 = passInfo.radiusScale2;
    const uint32_t gatherRays = m_plan.finalGather ? ps.finalGather : 0;
    const PhotonLookup* caustic = m_causticLookup;
    const PhotonLookup* global = m_globalLookup;
    tbb::enumerable_thread_specific<QueryThreadState> threads;

    PhaseMemory memory(stats, "render");
    uint64_t rays0 = scene.rayCount();
    double t0 = nowSeconds();
    const float reuse = spp > 1 ? ps.pixelReuse : 0.0f;
    const int tileSize = std::max(1, opt.tileSize);
    std::atomic<uint64_t> spectralPaths{0};
    const uint32_t splits = dispersionSplitsOf(sc, rs);
    image = renderPixels(W, H, opt, control, stats, [&](int x, int y, PixelSink& sink) {
        QueryThreadState& th = threads.local();
        uint64_t committed = 0;
        const float wlOffset = pixelWavelengthOffset(passInfo.seed, W, x, y);
        if (caustic && !th.caustic) th.caustic = caustic->makeContext();
        if (global && !th.global) th.global = global->makeContext();
        QueryStats& q = th.stats;
        th.causticCache.reset(), th.globalCache.reset();
        // Search hints run along one tile row on one thread only (bit-identical images).
        if (x % tileSize == 0 || x != th.lastX + 1 || y != th.lastY) {
            if (th.caustic) th.caustic->resetSearchHint();
            if (th.global) th.global->resetSearchHint();
        }
        th.lastX = x, th.lastY = y;
        for (uint32_t s = 0; s < sink.samples(); ++s) {
            // Every trace of the sample (dispersion splits, integrator.h), averaged.
            Vec3f total(0, 0, 0), directSum(0, 0, 0), causticSum(0, 0, 0), indirectSum(0, 0, 0),
                specularSum(0, 0, 0);
            FirstHitCache firstHit;
            auto trace = [&](Rng& rng, SampledWavelengths& wl, uint32_t k) {
                Ray ray = generateCameraRay(scene, x, y, rng);
                if (wantFirstHit && k == 0) {
                    Hit h;
                    Vec3f albedo(0, 0, 0), normal(0, 0, 0);
                    if (intersectFirst(scene, ray, h, &firstHit)) {
                        albedo = h.material->color();
                        normal = orientedNormal(h, -ray.d);
                    }
                    if (aov[int(Aov::Albedo)] >= 0)
                        sink.addAov(size_t(aov[int(Aov::Albedo)]), albedo);
                    if (aov[int(Aov::Normal)] >= 0)
                        sink.addAov(size_t(aov[int(Aov::Normal)]), normal);
                }
                SpecularChain chain =
                    followSpecularChain(scene, ray, wl, rng, rs.maxDepth, &firstHit);
                SampledSpectrum L = chain.emitted;
                SampledSpectrum direct;
                Vec3f causticRgb(0, 0, 0), indirectRgb(0, 0, 0);
                if (chain.diffuseHit && chain.depth < rs.maxDepth) {
                    const Hit& hit = chain.hit;
                    Vec3f n = orientedNormal(hit, chain.wo);
                    Vec3f albedo = hit.material->color();
                    direct =
                        chain.throughput * estimateDirect(scene, hit, chain.wo, wl, rng, false);
                    Vec3f T = chain.viaSpecular ? throughputRgb(sc, chain.throughput, wl)
                                                : Vec3f(1, 1, 1);
                    auto estimate = [&](PixelEstimateCache& cache, const PhotonLookup& map,
                                        QueryContext& ctx) {
                        return cache.get(map, ctx, reuse, hit.p, n, hit.facet, q.reused, [&] {
                            RadianceEstimate r =
                                estimateRadianceDiffuse(map, ctx, hit.p, n, albedo, es);
                            q.add(r);
                            return r;
                        });
                    };
                    if (caustic)
                        causticRgb = T * estimate(th.causticCache, *caustic, *th.caustic).radiance;
                    if (global && gatherRays == 0) {
                        indirectRgb = T * estimate(th.globalCache, *global, *th.global).radiance;
                    } else if (global && chain.depth + 1 < rs.maxDepth) {
                        // Final gathering: cosine-sampled rays, each reading the global map (which
                        // then holds every diffuse deposit) at its first diffuse hit. Emission met
                        // by a gather ray is direct light or a caustic, counted elsewhere.
                        Frame frame(n);
                        Vec3f sum(0, 0, 0);
                        for (uint32_t g = 0; g < gatherRays; ++g) {
                            Vec3f d = frame.toWorld(sampleCosineHemisphere(rng.uniform2()));
                            SampledWavelengths wlg = wl;
                            SpecularChain gc = followSpecularChain(
                                scene, spawnRay(hit, d), wlg, rng, rs.maxDepth - chain.depth - 1);
                            if (!gc.diffuseHit) continue;
                            Vec3f ng = orientedNormal(gc.hit, gc.wo);
                            RadianceEstimate e = estimateRadianceDiffuse(
                                *global, *th.global, gc.hit.p, ng, gc.hit.material->color(), es);
                            q.add(e);
                            Vec3f Tg = gc.viaSpecular ? throughputRgb(sc, gc.throughput, wlg)
                                                      : Vec3f(1, 1, 1);
                            sum += Tg * e.radiance;
                        }
                        // ∫ (ρ/π) L cos dω with pdf cos/π: ρ · mean(L).
                        indirectRgb = T * albedo * sum / float(gatherRays);
                    }
                    if (extraAovs && k == 0)
                        for (Aov a : rs.aovs)
                            if (aov[int(a)] >= 0 && a != Aov::Direct && a != Aov::Caustic &&
                                a != Aov::Indirect && a != Aov::Specular && a != Aov::Albedo &&
                                a != Aov::Normal)
                                sink.addAov(size_t(aov[int(a)]),
                                            extraAov(a, hit, n, th.caustic.get()));
                }
                const Vec3f directRgb = sc.toRgb(direct, wl);
                const Vec3f one = sc.toRgb(L, wl) + directRgb + causticRgb + indirectRgb;
                total += one, directSum += directRgb, causticSum += causticRgb;
                indirectSum += indirectRgb;
                if (chain.viaSpecular) specularSum += one;
            };
            const uint32_t traced =
                traceDispersionSplits(sc, splits, goldenSequence(wlOffset, s),
                                      pixelRng(passInfo.seed, W, x, y, s), committed, trace);
            const float inv = 1.0f / float(traced);
            sink.addSample(total * inv);
            if (aov[int(Aov::Direct)] >= 0)
                sink.addAov(size_t(aov[int(Aov::Direct)]), directSum * inv);
            if (aov[int(Aov::Caustic)] >= 0)
                sink.addAov(size_t(aov[int(Aov::Caustic)]), causticSum * inv);
            if (aov[int(Aov::Indirect)] >= 0)
                sink.addAov(size_t(aov[int(Aov::Indirect)]), indirectSum * inv);
            if (aov[int(Aov::Specular)] >= 0)
                sink.addAov(size_t(aov[int(Aov::Specular)]), specularSum * inv);
        }
        spectralPaths.fetch_add(committed, std::memory_order_relaxed);
    });
    setSpectralPaths(stats, sc, spectralPaths.load());
    setDispersionSplits(stats, sc, splits, spectralPaths.load());
    double dt = nowSeconds() - t0;
    uint64_t rays = scene.rayCount() - rays0;
    stats.set("phases", "render_s", dt, "s");
    QueryStats all;
    for (const QueryThreadState& th : threads) {
        all.queries += th.stats.queries;
        all.reused += th.stats.reused;
        all.found += th.stats.found;
        all.radius += th.stats.radius;
    }
    stats.set("photons", "queries", int64_t(all.queries), "queries");
    stats.set("photons", "reused_estimates", int64_t(all.reused), "estimates");
    stats.set("photons", "pixel_reuse", double(reuse), "of the radius");
    stats.set("photons", "mean_photons_found", all.queries ? all.found / double(all.queries) : 0.0,
              "photons");
    stats.set("photons", "mean_radius", all.queries ? all.radius / double(all.queries) : 0.0, "");
    stats.set("photons", "nearest", int64_t(ps.nearest), "photons");
    stats.set("photons", "radius_scale", std::sqrt(double(passInfo.radiusScale2)),
              "of the k-nearest radius");
    stats.set("photons", "kernel", std::string(toString(ps.kernel)));
    setPassCounts(stats, opt, W, H, rays, dt, rs.maxDepth);
    return image;
}

std::unique_ptr<Integrator> makePhotonMapIntegrator() {
    return std::make_unique<PhotonMapIntegrator>();
}

} // namespace gpm
