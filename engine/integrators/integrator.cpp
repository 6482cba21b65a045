// Shared render-pass pieces: the parallel tile loop, camera rays, next-event estimation, MIS
// weights and specular chains.
#include "engine/integrators/integrator.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <mutex>
#include <stdexcept>

namespace gpm {

struct PixelLoop {
    static void reset(PixelSink& s, size_t layers, uint32_t samples, bool moments) {
        s.m_sum = Vec3f(0, 0, 0);
        s.m_sumSq = Vec3d(0, 0, 0);
        s.m_samples = samples;
        s.m_moments = moments;
        s.m_aov.assign(layers, Vec3f(0, 0, 0));
        s.m_nan = 0;
    }
    static const Vec3f& sum(const PixelSink& s) { return s.m_sum; }
    static const Vec3d& sumSq(const PixelSink& s) { return s.m_sumSq; }
    static const std::vector<Vec3f>& aov(const PixelSink& s) { return s.m_aov; }
    static uint64_t nan(const PixelSink& s) { return s.m_nan; }
};

Image renderPixels(int width, int height, const PixelLoopOptions& opt, const RenderControl& control,
                   RenderStats& stats, const PixelFunction& fn) {
    Image img(width, height);
    for (auto& name : opt.aovNames) img.aovs[name].assign(size_t(width) * height, Vec3f(0, 0, 0));
    std::vector<std::vector<Vec3f>*> layers;
    for (auto& name : opt.aovNames) layers.push_back(&img.aovs[name]);

    const int ts = std::max(1, opt.tileSize);
    const int rowBegin = std::clamp(opt.rowBegin, 0, height);
    const int rowEnd = opt.rowEnd < 0 ? height : std::clamp(opt.rowEnd, rowBegin, height);
    const int tilesX = (width + ts - 1) / ts;
    const int tileY0 = rowBegin / ts, tileY1 = (rowEnd + ts - 1) / ts;
    const int tileCount = tilesX * (tileY1 - tileY0);
    const uint32_t spp = std::max<uint32_t>(1, opt.spp);
    const float invSpp = 1.0f / float(spp);
    PassSamples* plan = opt.samples;
    if (plan) {
        if (plan->count.size() != size_t(width) * size_t(height))
            throw std::invalid_argument("renderPixels: the sample plan is not the image's size");
        plan->sumSquares.assign(plan->count.size(), Vec3d(0, 0, 0));
    }
    std::atomic<uint64_t> nanSamples{0};
    std::atomic<int> tilesDone{0};
    std::atomic<bool> canceled{false};
    std::mutex progressMutex;
    double lastReport = nowSeconds();

    auto report = [&](bool force) {
        if (!control.onProgress) return;
        std::unique_lock<std::mutex> lk(progressMutex, std::try_to_lock);
        if (!lk.owns_lock()) return;
        double now = nowSeconds();
        if (!force && now - lastReport < 0.1) return;
        lastReport = now;
        RenderProgress p;
        p.phase = opt.phase;
        p.fraction = double(tilesDone.load()) / double(std::max(1, tileCount));
        p.overall = opt.progressBase + p.fraction * opt.progressSpan;
        control.onProgress(p);
    };

    tbb::parallel_for(
        tbb::blocked_range<int>(0, tileCount, 1), [&](const tbb::blocked_range<int>& r) {
            PixelSink sink;
            for (int tile = r.begin(); tile != r.end(); ++tile) {
                if (canceled.load(std::memory_order_relaxed) || control.canceled()) {
                    canceled = true;
                    return;
                }
                int tx = tile % tilesX, ty = tileY0 + tile / tilesX;
                int x0 = tx * ts, y0 = std::max(rowBegin, ty * ts);
                int x1 = std::min(width, x0 + ts), y1 = std::min(rowEnd, ty * ts + ts);
                uint64_t tileNan = 0;
                for (int y = y0; y < y1; ++y)
                    for (int x = x0; x < x1; ++x) {
                        const size_t idx = size_t(y) * width + x;
                        const uint32_t n = plan ? plan->count[idx] : spp;
                        PixelLoop::reset(sink, layers.size(), n, plan != nullptr);
                        fn(x, y, sink);
                        // 1/n as the uniform loop always took it: bit-identical images.
                        const float inv = !plan ? invSpp : n > 0 ? 1.0f / float(n) : 0.0f;
                        img.pixels[idx] = PixelLoop::sum(sink) * inv;
                        const auto& a = PixelLoop::aov(sink);
                        for (size_t l = 0; l < layers.size(); ++l) (*layers[l])[idx] = a[l] * inv;
                        if (plan) plan->sumSquares[idx] = PixelLoop::sumSq(sink);
                        tileNan += PixelLoop::nan(sink);
                    }
                nanSamples += tileNan;
                ++tilesDone;
                report(false);
            }
        });
    if (canceled || control.canceled()) throw RenderCanceled();
    report(true);
    stats.add("counts", "nan_samples", double(nanSamples.load()), "samples");
    return img;
}

void setPassCounts(RenderStats& stats, const PixelLoopOptions& opt, int width, int height,
                   uint64_t rays, double seconds, int64_t maxDepth) {
    const uint64_t samples =
        opt.samples ? opt.samples->total : uint64_t(width) * uint64_t(height) * opt.spp;
    stats.set("counts", "samples", int64_t(samples), "samples");
    stats.set("counts", "spp", int64_t(opt.spp), "");
    stats.set("counts", "rays", int64_t(rays), "rays");
    stats.set("counts", "rays_per_s", seconds > 0 ? double(rays) / seconds : 0.0, "rays/s");
    stats.set("counts", "max_depth", maxDepth, "");
}

void setSpectralPaths(RenderStats& stats, const SpectralContext& sc, uint64_t committed) {
    if (sc.spectral()) stats.set("counts", "spectral_paths", int64_t(committed), "samples");
}

void setDispersionSplits(RenderStats& stats, const SpectralContext& sc, uint32_t splits,
                         uint64_t committed) {
    if (!sc.spectral()) return;
    stats.set("counts", "dispersion_splits", int64_t(splits), "traces");
    stats.set("counts", "dispersion_replays", int64_t(committed * (splits - 1)), "samples");
    stats.effect("dispersion_splits", splits > 1,
                 splits > 1 ? "camera samples that reach a dispersive surface are traced for " +
                                  std::to_string(splits) + " hero wavelengths and averaged"
                            : "render.dispersion_splits 1: one hero wavelength per sample");
}

Ray generateCameraRay(const Scene& scene, int x, int y, Rng& rng) {
    float fx = float(x) + rng.uniform();
    float fy = float(y) + rng.uniform();
    Vec2f lens = rng.uniform2();
    return scene.camera().generateRay(fx, fy, lens);
}

bool shadowRayUnoccluded(const Scene& scene, const Hit& hit, const Vec3f& wi, float dist) {
    if (std::isinf(dist)) return !scene.occluded(spawnRay(hit, wi), kInfinity);
    // Aim from the offset origin at the light point itself and stop short of it by more than
    // both the spawn offset and the light surface's own rounding, so neither the receiver nor
    // the light's quad occludes (a fixed 1e-4·dist margin is smaller than the spawn offset on a
    // large floor near the origin).
    Vec3f q = hit.p + wi * dist;
    Vec3f o = offsetRayOrigin(hit, wi);
    Vec3f d = q - o;
    float len = length(d);
    if (!(len > 0)) return true;
    d = d / len;
    float margin = std::max(1e-4f * len, 2e-5f * maxComponent(vabs(q)));
    if (len <= margin) return true;
    return !scene.occluded(Ray{o, d, 0.0f, kInfinity}, len - margin);
}

namespace {
// One light sample + shadow ray for light li chosen with probability pmf.
SampledSpectrum directFromLight(const Scene& scene, int li, float pmf, const Hit& hit,
                                const Vec3f& wo, const Vec3f& n, const SampledWavelengths& wl,
                                const Vec2f& u, bool mis) {
    const Light& light = scene.lights()[size_t(li)];
    const Material& mat = *hit.material;
    LightLiSample ls = light.sampleLi(hit.p, n, u, wl);
    if (!ls.valid() || ls.Li.isBlack()) return {};
    SampledSpectrum f = mat.eval(wo, ls.wi, hit.ng, wl);
    if (f.isBlack()) return {};
    float cosI = std::abs(dot(ls.wi, hit.ng));
    if (!shadowRayUnoccluded(scene, hit, ls.wi, ls.dist)) return {};
    SampledSpectrum c = f * ls.Li * (cosI / (ls.pdf * pmf));
    if (mis && !ls.delta) c *= powerHeuristic(pmf * ls.pdf, mat.pdf(wo, ls.wi, hit.ng));
    return c;
}
} // namespace

float neeLightPmf(const Scene& scene, int lightIndex) {
    if (scene.lights().size() <= kNeeAllLightsMax)
        return scene.lights()[size_t(lightIndex)].power() > 0 ? 1.0f : 0.0f;
    return scene.lightSampler().pmf(lightIndex);
}

SampledSpectrum estimateDirect(const Scene& scene, const Hit& hit, const Vec3f& wo,
                               const SampledWavelengths& wl, Rng& rng, bool mis) {
    Vec3f n = dot(wo, hit.ng) >= 0 ? hit.ng : -hit.ng;
    const auto& lights = scene.lights();
    if (lights.size() <= kNeeAllLightsMax) {
        // Few lights: one sample of every light (lower variance than choosing one by power,
        // which would starve a small key light next to an environment's large flux).
        SampledSpectrum sum;
        for (size_t i = 0; i < lights.size(); ++i) {
            Vec2f u = rng.uniform2();
            if (lights[i].power() <= 0) continue;
            sum += directFromLight(scene, int(i), 1.0f, hit, wo, n, wl, u, mis);
        }
        return sum;
    }
    float uLight = rng.uniform();
    Vec2f u = rng.uniform2();
    float pmf = 0;
    int li = scene.lightSampler().sample(uLight, pmf);
    if (li < 0 || pmf <= 0) return {};
    return directFromLight(scene, li, pmf, hit, wo, n, wl, u, mis);
}

float misEmissionWeight(const Scene& scene, int lightIndex, const Vec3f& prevP, const Vec3f& prevN,
                        const Vec3f& wi, float dist, float bsdfPdf) {
    if (lightIndex < 0) return 1.0f;
    const Light& light = scene.lights()[size_t(lightIndex)];
    float lightPdf = neeLightPmf(scene, lightIndex) * light.pdfLi(prevP, prevN, wi, dist);
    return powerHeuristic(bsdfPdf, lightPdf);
}

SpecularChain followSpecularChain(const Scene& scene, Ray ray, SampledWavelengths& wl, Rng& rng,
                                  uint32_t maxDepth, FirstHitCache* first) {
    SpecularChain c;
    if (!wl.spectral) c.throughput.v[3] = 0; // RGB in v[0..2] until a dispersive interface
    bool escapes = false;                    // the ray would miss: no need to cast it (EscapeTest)
    for (bool camera = true;; camera = false) {
        Hit h;
        if (escapes || !(camera ? intersectFirst(scene, ray, h, first) : scene.intersect(ray, h))) {
            if (const Light* env = scene.environment())
                c.emitted += c.throughput * env->Le(ray.d, wl);
            return c;
        }
        applyInteriorAbsorption(h, wl, c.throughput);
        if (h.light >= 0) {
            c.emitted += c.throughput * scene.lights()[size_t(h.light)].Le(ray.d, wl);
            return c;
        }
        if (!h.material->isDelta()) {
            c.diffuseHit = true;
            c.hit = h;
            c.wo = -ray.d;
            return c;
        }
        if (c.depth >= maxDepth) return c;
        if (h.material->isDispersive()) scene.spectral().commit(wl, {&c.throughput, &c.emitted});
        BsdfSample bs = h.material->sample(-ray.d, h.ng, wl, rng.uniform(), rng.uniform2(),
                                           TransportMode::Radiance);
        if (!bs.valid()) return c;
        c.throughput *= bs.weight;
        ++c.depth;
        c.viaSpecular = true;
        if (c.throughput.isBlack()) return c;
        ray = spawnRay(h, bs.wi);
        escapes = scene.radianceEscape().escapes(h, ray);
    }
}

std::vector<std::string> aovNames(const std::vector<Aov>& aovs) {
    std::vector<std::string> names;
    for (Aov a : aovs) names.emplace_back(toString(a));
    return names;
}

} // namespace gpm
