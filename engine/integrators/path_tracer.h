// Unidirectional path tracer (`integrator: pt`): NEE with MIS for area/environment lights, delta
// lights by NEE only, Russian roulette after 3 bounces, spectral when the scene calls for it.
#pragma once

#include "engine/integrators/integrator.h"

namespace gpm {

struct PathTracerSettings {
    uint32_t spp = 16;
    uint32_t maxDepth = 10;
    uint64_t seed = 1;
    uint32_t rrDepth = 3; // Russian roulette starts after this many bounces
};

// Per-sample result (RGB-mode or spectral values; convert with SpectralContext::toRgb).
struct PathSample {
    SampledSpectrum L;        // total radiance
    SampledSpectrum direct;   // emission seen directly + NEE at the first non-delta vertex
    SampledSpectrum caustic;  // emission reached through >= 1 delta bounce after a diffuse vertex
    SampledSpectrum specular; // everything seen through a mirror/dielectric first hit
    Vec3f albedo{0, 0, 0};    // first hit's colour (linear RGB)
    Vec3f normal{0, 0, 0};    // first hit's geometric normal, facing the camera
};

// Radiance along one camera ray (exposed for tests and benchmarks).
// `first` (may be null): the camera ray's hit, shared by a sample's dispersion splits.
PathSample tracePath(const Scene& scene, Ray ray, SampledWavelengths& wl, Rng& rng,
                     const PathTracerSettings& settings, FirstHitCache* first = nullptr);

class PathTracer final : public Integrator {
public:
    RenderResult render(const Scene& scene, const SceneDesc& desc, const PassInfo& pass,
                        const RenderControl& control) override;
};

} // namespace gpm
