// Adaptive sampling (render.adaptive, docs/progressive.md): after a few uniform passes, each pass
// gives its camera samples to the pixels in proportion to their estimated remaining error, with a
// floor so no pixel starves, and none to pixels already below the target error. Only camera
// samples move; photon passes go on as before.
//
// A pixel's error is the standard error of the mean of its own samples, from their per-sample
// variance (the pixel loop returns each pass's sums of squares): σ / √N. It is measured relative
// to the image's mean level, the unit of render.target_error, so the pixels that hold the
// whole-image error (bright highlights) get the samples, as the whole-image RMSE asks. Everything
// here is serial arithmetic on the passes' sums: the plan, and so the image, is the same for any
// thread count.
#pragma once

#include "core/image.h"
#include "engine/progressive/pass.h"

#include <cstdint>
#include <vector>

namespace gpm {

struct AdaptiveSettings {
    uint32_t spp = 16;       // the uniform passes' samples per pixel; every pass spends W·H·spp
    double target = 0;       // relative error at which a pixel stops (0: none stops)
    double floorShare = 0.2; // share of a pass's samples spread evenly over unconverged pixels
    uint32_t maxFactor = 64; // a pixel takes at most maxFactor·spp samples in one pass
};

// Uniform passes before the first adaptive one: at least 2, and 8 samples per pixel.
uint32_t adaptiveWarmupPasses(uint32_t spp);

// How a render's samples were spread (the "adaptive" stats section).
struct AdaptiveSummary {
    uint64_t total = 0; // camera samples over all passes
    uint64_t minPixel = 0, maxPixel = 0;
    double top1Share = 0;         // share of the samples in the 1% of pixels that took most
    uint64_t convergedPixels = 0; // pixels the last plan gave no samples (below the target)
    uint32_t adaptivePasses = 0;  // passes planned by error
};

class AdaptiveSampler {
public:
    AdaptiveSampler(int width, int height, const AdaptiveSettings& settings);

    // The samples of pass `index`: spp everywhere during warm-up, then by error. The plan's
    // total is 0 when every pixel is below the target (the render is done).
    PassSamples plan(uint32_t index);
    // Records a rendered pass: its plan (with the squares the pixel loop wrote) and its image
    // (each pixel the mean of its samples in that pass).
    void add(const PassSamples& samples, const Image& passImage);

    // Per pixel: samples taken over all passes.
    const std::vector<uint64_t>& counts() const { return m_count; }
    // Per pixel: the estimated error of its mean relative to the image level (∞ before a pixel
    // has two samples).
    std::vector<double> relativeErrors() const;
    AdaptiveSummary summary() const;
    // The per-pixel sample count as an image layer (the "samples" AOV).
    std::vector<Vec3f> countLayer() const;

private:
    int m_width, m_height;
    AdaptiveSettings m_settings;
    uint32_t m_warmup;
    std::vector<uint64_t> m_count;
    std::vector<Vec3d> m_sum, m_sumSq; // per pixel and channel, over every sample
    uint64_t m_converged = 0;
    uint32_t m_adaptivePasses = 0;
};

} // namespace gpm
