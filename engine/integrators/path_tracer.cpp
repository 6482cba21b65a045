// The path tracer: one camera path per sample, next-event estimation with the power heuristic.
#include "engine/integrators/path_tracer.h"

#include <atomic>
#include <string>

namespace gpm {

PathSample tracePath(const Scene& scene, Ray ray, SampledWavelengths& wl, Rng& rng,
                     const PathTracerSettings& st, FirstHitCache* first) {
    PathSample out;
    const SpectralContext& sc = scene.spectral();
    SampledSpectrum beta(1.0f);
    if (!wl.spectral) beta.v[3] = 0; // RGB in v[0..2] until a dispersive interface
    bool specular = true;            // the previous bounce was delta (or this is the camera ray)
    bool firstVertex = true;         // directly visible from the camera, no bounce yet
    bool firstDelta = false;         // the camera ray's first hit is a mirror/dielectric
    bool sawDiffuse = false;         // some non-delta vertex precedes the current segment
    bool deltaSinceDiffuse = false;  // ≥1 delta bounce since the last non-delta vertex
    float prevPdf = 0;
    Vec3f prevP, prevN;
    // Emission found along the path, sorted into the AOV classes.
    auto addEmission = [&](const SampledSpectrum& c) {
        out.L += c;
        if (firstVertex) out.direct += c;
        if (firstDelta) out.specular += c;
        if (sawDiffuse && deltaSinceDiffuse) out.caustic += c; // L S+ D ... E
    };
    bool escapes = false; // the ray would miss: no need to cast it (EscapeTest)
    for (uint32_t depth = 0;;) {
        Hit h;
        if (escapes ||
            !(firstVertex ? intersectFirst(scene, ray, h, first) : scene.intersect(ray, h))) {
            if (const Light* env = scene.environment()) {
                float w = specular ? 1.0f
                                   : misEmissionWeight(scene, scene.environmentIndex(), prevP,
                                                       prevN, ray.d, kInfinity, prevPdf);
                addEmission(beta * env->Le(ray.d, wl) * w);
            }
            break;
        }
        if (firstVertex) {
            out.albedo = h.material->color();
            out.normal = h.frontFace ? h.ng : -h.ng;
            firstDelta = h.light < 0 && h.material->isDelta();
        }
        applyInteriorAbsorption(h, wl, beta);
        if (h.light >= 0) {
            SampledSpectrum le = scene.lights()[size_t(h.light)].Le(ray.d, wl);
            if (!le.isBlack()) {
                float w =
                    specular ? 1.0f
                             : misEmissionWeight(scene, h.light, prevP, prevN, ray.d, h.t, prevPdf);
                addEmission(beta * le * w);
            }
            break; // light quads absorb
        }
        if (depth == st.maxDepth) break;
        ++depth;
        const Material& mat = *h.material;
        Vec3f wo = -ray.d;
        if (!mat.isDelta()) {
            SampledSpectrum ld = beta * estimateDirect(scene, h, wo, wl, rng, true);
            out.L += ld;
            if (firstVertex) out.direct += ld;
            if (firstDelta) out.specular += ld;
            sawDiffuse = true;
            deltaSinceDiffuse = false;
        }
        // Wavelengths only where dispersion needs them: what the path found so far goes along.
        if (mat.isDispersive())
            sc.commit(wl, {&beta, &out.L, &out.direct, &out.specular, &out.caustic});
        BsdfSample bs =
            mat.sample(wo, h.ng, wl, rng.uniform(), rng.uniform2(), TransportMode::Radiance);
        if (!bs.valid()) break;
        beta *= bs.weight;
        if (beta.isBlack()) break;
        specular = bs.delta;
        if (bs.delta) deltaSinceDiffuse = true;
        prevPdf = bs.pdf;
        prevP = h.p;
        prevN = dot(wo, h.ng) >= 0 ? h.ng : -h.ng;
        firstVertex = false;
        // Russian roulette (pbrt-style): only once the throughput has dropped below 1, so
        // lossless specular chains (total internal reflection) run to max_depth.
        if (depth > st.rrDepth && beta.maxValue() < 1.0f) {
            float q = std::max(0.0f, 1.0f - beta.maxValue());
            if (rng.uniform() < q) break;
            beta *= 1.0f / (1.0f - q);
        }
        ray = spawnRay(h, bs.wi);
        escapes = scene.radianceEscape().escapes(h, ray);
    }
    return out;
}

namespace {

// A camera sample's outputs in RGB, summed over its dispersion replays.
struct PathRgb {
    Vec3f L{0, 0, 0}, direct{0, 0, 0}, caustic{0, 0, 0}, specular{0, 0, 0};
    Vec3f albedo{0, 0, 0}, normal{0, 0, 0};
    void add(const SpectralContext& sc, const PathSample& ps, const SampledWavelengths& wl) {
        L += sc.toRgb(ps.L, wl);
        direct += sc.toRgb(ps.direct, wl);
        caustic += sc.toRgb(ps.caustic, wl);
        specular += sc.toRgb(ps.specular, wl);
    }
    void scale(float f) { L *= f, direct *= f, caustic *= f, specular *= f; }
};

} // namespace

RenderResult PathTracer::render(const Scene& scene, const SceneDesc& desc, const PassInfo& pass,
                                const RenderControl& control) {
    RenderResult result;
    RenderStats& stats = result.stats;
    const SpectralContext& sc = scene.spectral();
    PathTracerSettings st;
    st.spp = std::max<uint32_t>(1, desc.render.spp);
    st.maxDepth = desc.render.maxDepth;
    st.seed = pass.seed;
    const int W = int(desc.render.width), H = int(desc.render.height);

    // AOVs the path tracer can produce; the others are reported, not faked.
    int aovDirect = -1, aovIndirect = -1, aovAlbedo = -1, aovNormal = -1, aovCaustic = -1,
        aovSpecular = -1;
    PixelLoopOptions opt;
    opt.spp = st.spp;
    opt.samples = pass.samples;
    for (Aov a : desc.render.aovs) {
        int idx = int(opt.aovNames.size());
        switch (a) {
        case Aov::Direct:
            aovDirect = idx;
            break;
        case Aov::Indirect:
            aovIndirect = idx;
            break;
        case Aov::Albedo:
            aovAlbedo = idx;
            break;
        case Aov::Normal:
            aovNormal = idx;
            break;
        case Aov::Caustic:
            aovCaustic = idx;
            break;
        case Aov::Specular:
            aovSpecular = idx;
            break;
        default:
            stats.warn(std::string("aov \"") + toString(a) +
                       "\" is not produced by the path tracer (no layer written)");
            continue;
        }
        opt.aovNames.emplace_back(toString(a));
    }

    // Effects simulated and why.
    bool specularSurfaces = scene.hasSpecular();
    bool deltaLights = scene.hasDeltaLight();
    bool areaOrEnv = false;
    for (auto& l : scene.lights())
        if (!l.isDelta() && l.power() > 0) areaOrEnv = true;
    if (!specularSurfaces)
        stats.effect("caustics", false, "no mirror or dielectric surfaces in the scene");
    else if (areaOrEnv)
        stats.effect("caustics", true,
                     "caustics from area/environment lights by BSDF sampling (noisy at low spp)");
    else
        stats.effect("caustics", false, "only delta lights: pt cannot render their caustics");
    if (specularSurfaces && deltaLights) {
        stats.effect("delta_light_caustics", false,
                     "point/spot light caustics through specular surfaces need photon mapping");
        stats.warn("the scene has point/spot lights and specular surfaces: the path tracer "
                   "cannot render caustics cast by delta lights (use pm or gpm)");
    }
    stats.effect("direct_lighting", true, "next-event estimation, MIS (power heuristic)");
    stats.effect("indirect_lighting", st.maxDepth > 1,
                 st.maxDepth > 1 ? "path tracing up to max_depth with Russian roulette"
                                 : "max_depth 1: direct lighting only");

    PhaseMemory memory(stats, "render");
    uint64_t rays0 = scene.rayCount();
    double t0 = nowSeconds();
    std::atomic<uint64_t> spectralPaths{0};
    const uint32_t splits = dispersionSplitsOf(sc, desc.render);
    result.image = renderPixels(W, H, opt, control, stats, [&](int x, int y, PixelSink& sink) {
        uint64_t committed = 0;
        const float wlOffset = pixelWavelengthOffset(st.seed, W, x, y);
        for (uint32_t s = 0; s < sink.samples(); ++s) {
            PathRgb sum;
            FirstHitCache firstHit;
            const uint32_t traced = traceDispersionSplits(
                sc, splits, goldenSequence(wlOffset, s), pixelRng(st.seed, W, x, y, s), committed,
                [&](Rng& rng, SampledWavelengths& wl, uint32_t k) {
                    Ray ray = generateCameraRay(scene, x, y, rng);
                    const PathSample ps = tracePath(scene, ray, wl, rng, st, &firstHit);
                    sum.add(sc, ps, wl);
                    if (k == 0) sum.albedo = ps.albedo, sum.normal = ps.normal;
                });
            sum.scale(1.0f / float(traced));
            sink.addSample(sum.L);
            if (aovDirect >= 0) sink.addAov(size_t(aovDirect), sum.direct);
            if (aovIndirect >= 0) sink.addAov(size_t(aovIndirect), sum.L - sum.direct);
            if (aovAlbedo >= 0) sink.addAov(size_t(aovAlbedo), sum.albedo);
            if (aovNormal >= 0) sink.addAov(size_t(aovNormal), sum.normal);
            if (aovCaustic >= 0) sink.addAov(size_t(aovCaustic), sum.caustic);
            if (aovSpecular >= 0) sink.addAov(size_t(aovSpecular), sum.specular);
        }
        spectralPaths.fetch_add(committed, std::memory_order_relaxed);
    });
    setSpectralPaths(stats, sc, spectralPaths.load());
    setDispersionSplits(stats, sc, splits, spectralPaths.load());
    double dt = nowSeconds() - t0;
    uint64_t rays = scene.rayCount() - rays0;
    stats.set("phases", "render_s", dt, "s");
    setPassCounts(stats, opt, W, H, rays, dt, st.maxDepth);
    return result;
}

std::unique_ptr<Integrator> makePathTracer() {
    return std::make_unique<PathTracer>();
}

} // namespace gpm
