// One render pass's identity: its index, its seed stream, and how far the photon estimates have
// shrunk their disks by then (progressive photon mapping). Every integrator renders in passes
// (docs/progressive.md); a pass's samples depend only on (render.seed, pass index), never on
// timing (gpm's carried beams also read the passes before it).
#pragma once

#include "core/math.h"
#include "core/rng.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace gpm {

// The shrink exponent of progressive photon mapping: each pass's squared estimate radius is
// (i + α) / (i + 1) of the one before (Knaus & Zwicker 2011), so bias and variance both vanish.
constexpr double kProgressiveAlpha = 2.0 / 3.0;

// An adaptive pass's camera samples (engine/progressive/adaptive_sampler.h): how many each pixel
// takes, planned before the pass, and what the pixel loop measured of them. Pixel (x, y) takes
// samples 0 .. count - 1 of its stream, so its samples follow from the pass and the pixel only.
struct PassSamples {
    std::vector<uint32_t> count;   // per pixel, row-major (in)
    uint64_t total = 0;            // the sum of count
    std::vector<Vec3d> sumSquares; // per pixel: the sum over its samples of each channel squared
};

struct PassInfo {
    uint32_t index = 0;     // 0-based
    uint64_t seed = 1;      // passSeed(render.seed, index): photons and camera samples
    float radiusScale2 = 1; // the photon estimate disk's squared radius, relative to pass 0's
    // Adaptive sampling: this pass's per-pixel sample counts (the pixel loop writes sumSquares);
    // null: render.spp samples in every pixel.
    PassSamples* samples = nullptr;
};

// Pass 0 keeps the scene's seed (a 1-pass render is what gpm rendered before passes existed);
// later passes get independent streams derived from (seed, index).
inline uint64_t passSeed(uint64_t seed, uint32_t index) {
    return index == 0 ? seed : mix64(seed ^ mix64(0x9e3779b97f4a7c15ull * uint64_t(index)));
}

// Π_{j=1..index} (j + α) / (j + 1) = Γ(index + 1 + α) / (Γ(1 + α) Γ(index + 2)): 1 for pass 0,
// about index^(α-1) later (0.44 in the 16th pass, 0.28 in the 64th for α = 2/3).
inline float progressiveRadiusScale2(uint32_t index, double alpha = kProgressiveAlpha) {
    if (index == 0) return 1.0f;
    const double n = double(index);
    return float(
        std::exp(std::lgamma(n + 1 + alpha) - std::lgamma(1 + alpha) - std::lgamma(n + 2)));
}

inline PassInfo passInfo(uint64_t seed, uint32_t index, double alpha = kProgressiveAlpha) {
    return {index, passSeed(seed, index), progressiveRadiusScale2(index, alpha)};
}

} // namespace gpm
