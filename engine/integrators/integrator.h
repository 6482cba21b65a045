// The integrator interface, the factory table, and render-pass pieces shared by pt, pm and gpm:
// the parallel tile loop (progress, cancel, NaN guard), direct lighting by next-event estimation,
// and following specular chains from the camera.
#pragma once

#include "core/rng.h"
#include "core/sampling.h"
#include "engine/progressive/pass.h"
#include "engine/render_control.h"
#include "engine/scene/interior.h"
#include "engine/scene/scene.h"
#include "engine/spectral/spectrum.h"
#include "scenedesc/scene_desc.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace gpm {

class Integrator {
public:
    virtual ~Integrator() = default;
    // One pass of a render (engine/progressive/pass.h): its photons and camera samples from
    // pass.seed, its photon estimates over disks shrunk by pass.radiusScale2. The Scene carries
    // the colour mode (scene.spectral()). Throws RenderCanceled when control.cancel is set.
    virtual RenderResult render(const Scene& scene, const SceneDesc& desc, const PassInfo& pass,
                                const RenderControl& control) = 0;
};

// Factory table (engine/integrators/factory.cpp): one entry per IntegratorKind. Throws
// std::runtime_error("integrator pm is not available in this build") for kinds not linked in.
std::unique_ptr<Integrator> makeIntegrator(IntegratorKind kind);
std::unique_ptr<Integrator> makePathTracer();          // engine/integrators/path_tracer.cpp
std::unique_ptr<Integrator> makePhotonMapIntegrator(); // engine/integrators/pm/ (D)
std::unique_ptr<Integrator> makeGpmIntegrator();       // engine/integrators/gpm/ (E)

// ---- the per-pixel loop -------------------------------------------------------------------

// Receives one pixel's samples. Each sample is checked: a NaN/Inf sample is counted and dropped
// (it contributes 0), so it never reaches the image.
class PixelSink {
public:
    // Adds one camera sample's RGB (already converted from the spectrum).
    void addSample(const Vec3f& rgb) {
        if (isFinite(rgb)) {
            m_sum += rgb;
            if (m_moments)
                m_sumSq +=
                    Vec3d(rgb.x * double(rgb.x), rgb.y * double(rgb.y), rgb.z * double(rgb.z));
        } else {
            ++m_nan;
        }
    }
    // How many camera samples this pixel takes in this pass (render.spp, or the adaptive plan's).
    uint32_t samples() const { return m_samples; }
    // Adds one sample's value for AOV layer `layer` (index into the names given to
    // renderPixels); call once per sample per layer (or less: missing samples count as 0).
    void addAov(size_t layer, const Vec3f& value) {
        if (layer >= m_aov.size()) return;
        if (isFinite(value))
            m_aov[layer] += value;
        else
            ++m_nan;
    }

private:
    friend struct PixelLoop;
    Vec3f m_sum{0, 0, 0};
    Vec3d m_sumSq{0, 0, 0};
    std::vector<Vec3f> m_aov;
    uint64_t m_nan = 0;
    uint32_t m_samples = 1;
    bool m_moments = false;
};

struct PixelLoopOptions {
    uint32_t spp = 1; // samples per pixel (PixelSink::samples); the image is their mean
    // Adaptive passes: per-pixel sample counts instead of spp, and the sums of squares written
    // back (PassSamples); a pixel of 0 samples is black in the pass image.
    PassSamples* samples = nullptr;
    std::vector<std::string> aovNames; // layers written into Image::aovs
    std::string phase = "render";      // RenderProgress::phase
    double progressBase = 0;           // overall = base + fraction·span
    double progressSpan = 1;
    int tileSize = 16;
    // Only rows [rowBegin, rowEnd) are rendered (rowEnd < 0: to the bottom), the rest stay 0:
    // benchmarks time bands of the image in alternation. Tiles start at multiples of tileSize,
    // so a band starting on one renders what the whole image would there, bit for bit.
    int rowBegin = 0, rowEnd = -1;
};

// Renders every pixel with fn(x, y, sink) in parallel over tiles (TBB), reporting progress at
// most every 100 ms and stopping on cancel (then throws RenderCanceled). Writes the averaged
// image and AOVs, and adds "counts"/"nan_samples" to `stats`.
using PixelFunction = std::function<void(int x, int y, PixelSink& sink)>;
Image renderPixels(int width, int height, const PixelLoopOptions& options,
                   const RenderControl& control, RenderStats& stats, const PixelFunction& fn);

// The render pass's "counts" (samples, spp, rays, rays per second of `seconds`, max_depth), as
// every integrator reports them: samples from the adaptive plan when there is one.
void setPassCounts(RenderStats& stats, const PixelLoopOptions& options, int width, int height,
                   uint64_t rays, double seconds, int64_t maxDepth);

// Sampler for the pixel sample (x, y, s): deterministic for any thread count.
inline Rng pixelRng(uint64_t seed, int width, int x, int y, uint32_t sample) {
    return Rng(seed, uint64_t(y) * uint64_t(width) + uint64_t(x), sample);
}

// The rotation of pixel (x, y)'s golden-ratio wavelength sequence in a pass: its sample s draws
// its hero wavelength (when its path commits) from goldenSequence(offset, s), so the wavelengths
// of a pixel's samples are stratified and its colour converges like its brightness.
inline float pixelWavelengthOffset(uint64_t seed, int width, int x, int y) {
    return Rng(seed ^ 0x6a09e667f3bcc909ull, uint64_t(y) * uint64_t(width) + uint64_t(x)).uniform();
}

// counts.spectral_paths (spectral mode): the camera samples whose path met a dispersive
// interface and so committed to wavelengths; the rest stayed RGB.
void setSpectralPaths(RenderStats& stats, const SpectralContext& sc, uint64_t committed);

// The hero uniform of a camera sample's trace k of `splits` (render.dispersion_splits): u, then
// u + k/splits (mod 1), so the traces' heroes spread evenly through the sampling CDF (for 4, the
// hero and companions of the first).
inline float dispersionSplitU(float u, uint32_t k, uint32_t splits) {
    const float v = u + float(k) / float(splits);
    return std::min(v - std::floor(v), 0x1.fffffep-1f);
}

// render.dispersion_splits as this pass uses it: 1 outside spectral mode.
inline uint32_t dispersionSplitsOf(const SpectralContext& sc, const RenderSettings& r) {
    return sc.spectral() ? std::max<uint32_t>(1, r.dispersionSplits) : 1;
}

// One camera sample under dispersion splits: trace(rng, wl, k) runs with a copy of `start` and
// the hero from u; if that path committed to wavelengths it runs again for k = 1 … splits − 1
// from the same random numbers (the same camera ray and choices up to the first dispersive
// surface, since a path is RGB until then) with the next hero of the set. A path that never
// commits would replay identically, so it is traced once: the same as always averaging every
// trace, hence unbiased. Returns the traces run (the caller averages over them); `committed`
// counts the sample when its path committed.
template <class Trace>
uint32_t traceDispersionSplits(const SpectralContext& sc, uint32_t splits, float u,
                               const Rng& start, uint64_t& committed, Trace&& trace) {
    uint32_t traced = 0;
    for (uint32_t k = 0; k < splits; ++k) {
        Rng rng = start;
        SampledWavelengths wl = sc.deferWavelengths(dispersionSplitU(u, k, splits));
        trace(rng, wl, k);
        ++traced;
        if (!wl.spectral) break;
        if (k == 0) ++committed;
    }
    return traced;
}

// The dispersion splits' effect and counts (spectral mode): counts.dispersion_splits, and
// counts.dispersion_replays, the extra traces of the `committed` samples.
void setDispersionSplits(RenderStats& stats, const SpectralContext& sc, uint32_t splits,
                         uint64_t committed);

// Camera ray for pixel (x, y) with a uniform sub-pixel jitter and lens sample from rng.
Ray generateCameraRay(const Scene& scene, int x, int y, Rng& rng);

// ---- shared transport pieces -------------------------------------------------------------

// Visibility between a surface hit and a light sample at distance `dist` along unit `wi` (∞ for
// the environment), robust to the spawn offset and to the light's own geometry.
bool shadowRayUnoccluded(const Scene& scene, const Hit& hit, const Vec3f& wi, float dist);

inline float powerHeuristic(float fPdf, float gPdf) {
    float f = fPdf * fPdf, g = gPdf * gPdf;
    return f + g > 0 ? f / (f + g) : 0.0f;
}

// Direct light at a non-delta surface hit by next-event estimation. With at most
// kNeeAllLightsMax lights every light gets one sample and one shadow ray; with more, one light
// is chosen by power. With `mis`, non-delta lights are weighted by the power heuristic against
// BSDF sampling (the caller then adds BSDF-sampled emission with the complementary weight, see
// misEmissionWeight). Returns the contribution (radiance at wo, not yet multiplied by path
// throughput).
constexpr size_t kNeeAllLightsMax = 8;
// Probability that NEE samples light `lightIndex` (1 when every light is sampled).
float neeLightPmf(const Scene& scene, int lightIndex);
SampledSpectrum estimateDirect(const Scene& scene, const Hit& hit, const Vec3f& wo,
                               const SampledWavelengths& wl, Rng& rng, bool mis = true);

// MIS weight for emission found by BSDF sampling (bsdfPdf, from the previous vertex at
// prevP with normal prevN) on light `lightIndex` at distance dist along wi.
float misEmissionWeight(const Scene& scene, int lightIndex, const Vec3f& prevP, const Vec3f& prevN,
                        const Vec3f& wi, float dist, float bsdfPdf);

// Follows a camera ray through delta (mirror/dielectric) bounces until it reaches a non-delta
// surface, escapes, hits a light, or exceeds maxDepth. Emission met on the way (area lights,
// the environment) is accumulated into `emitted` (already weighted by throughput). Absorption
// inside dielectrics is applied. Russian roulette is not used (specular chains are short).
struct SpecularChain {
    bool diffuseHit = false; // true: `hit` is a non-delta surface to shade
    Hit hit;
    Vec3f wo; // direction towards the camera at `hit`
    SampledSpectrum throughput{1.0f};
    SampledSpectrum emitted;  // emission collected along the chain (× throughput)
    uint32_t depth = 0;       // bounces taken
    bool viaSpecular = false; // at least one delta bounce before `hit`
};
// The camera ray's hit, kept across the dispersion splits of one sample: their traces start
// from the same random numbers, so they cast the same camera ray and part only at the first
// dispersive surface. The first trace casts it; the replays read it (fewer rays, same image).
struct FirstHitCache {
    bool valid = false, found = false;
    Hit hit;
};
inline bool intersectFirst(const Scene& scene, const Ray& ray, Hit& h, FirstHitCache* cache) {
    if (!cache) return scene.intersect(ray, h);
    if (!cache->valid) {
        cache->found = scene.intersect(ray, cache->hit);
        cache->valid = true;
    }
    h = cache->hit;
    return cache->found;
}

// `first` (may be null): the camera ray's hit, shared by a sample's dispersion splits.
SpecularChain followSpecularChain(const Scene& scene, Ray ray, SampledWavelengths& wl, Rng& rng,
                                  uint32_t maxDepth, FirstHitCache* first = nullptr);

// Names of the AOV layers an integrator writes for the requested list (e.g. "direct").
std::vector<std::string> aovNames(const std::vector<Aov>& aovs);

} // namespace gpm
