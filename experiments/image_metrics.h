// Error and sharpness metrics between rendered images, used by tests, `gpm study` and reproduce.
#pragma once

#include "core/image.h"
#include "engine/spectral/spectrum.h" // luminance: Rec.709 Y of a linear RGB value

#include <cstdint>
#include <optional>
#include <vector>

namespace gpm {

// A per-pixel selection (true = inside), same size as the image it goes with.
struct Mask {
    int width = 0, height = 0;
    std::vector<uint8_t> inside;
    size_t count() const;
};

// Root mean squared error over all channels (and over the mask's pixels when given).
double rmse(const Image& a, const Image& ref, const Mask* mask = nullptr);
// As rmse, but with both images clamped to [0, 1] first (a display-referred error, as pbrt's
// imgtool reports); robust to fireflies.
double clampedRmse(const Image& a, const Image& ref, const Mask* mask = nullptr);
// Relative MSE: mean of (a - ref)² / (ref² + eps) over channels (and the mask).
double relativeMse(const Image& a, const Image& ref, const Mask* mask = nullptr, double eps = 1e-2);
// The error against a reference in brightness and colour: per pixel d = a − ref, its luminance
// Y(d), and its chroma d − mean(d)·(1, 1, 1), the part no grey error has (what colour noise
// adds; orthogonal to grey, so chroma² ≤ rgb²). Root mean squares over the mask's pixels (rgb
// and chroma over their channels).
struct ColourError {
    double rgb = 0, luminance = 0, chroma = 0;
    Vec3d meanRatio{0, 0, 0}; // each channel's mean over the mask / the reference's
};
ColourError colourError(const Image& a, const Image& ref, const Mask* mask = nullptr);
// Mean luminance (over the mask when given).
double meanLuminance(const Image& a, const Mask* mask = nullptr);

// Pixels whose luminance in `image` exceeds `threshold` (absolute).
Mask thresholdMask(const Image& image, double threshold);
// Pixels whose luminance differs between `with` and `without` by more than `threshold`:
// e.g. the caustic region, from a render with caustics and one without.
Mask differenceMask(const Image& with, const Image& without, double threshold);

// Luminance profile along the segment p0 → p1 (pixel coordinates), `samples` bilinear samples.
std::vector<double> sampleLine(const Image& image, Vec2f p0, Vec2f p1, int samples);

// 10%-90% rise distance of a step-like profile, in units of `spacing` per sample: the distance
// between the first crossings of lo + 0.1 (hi - lo) and lo + 0.9 (hi - lo), where lo and hi are
// the means of the first and last `plateau` samples. Nothing when the step is below minContrast.
std::optional<double> edgeWidth1090(const std::vector<double>& profile, double spacing,
                                    int plateau = 4, double minContrast = 1e-6);

// Median 10-90 width (pixels) of the edges crossed by `rays` radial lines of length `radius`
// from `centre` (pixel coordinates): each line's profile is read from the outside inward so a
// bright region gives a rising step. Lines with no usable step are skipped. Nothing if none.
std::optional<double> radialEdgeWidth(const Image& image, Vec2f centre, float radius,
                                      int rays = 64);

// Edge-normal 10-90% width: the sharpness of every edge in a region, with no centre assumed (a
// caustic of many scattered beams has no single rim around a centroid). Definition:
//  1. Luminance L; its Sobel gradient g (per pixel) at interior pixels.
//  2. Edge pixels: region pixels where |g| is a local maximum along g's direction (non-maximum
//     suppression against the two bilinear neighbours 1 px either way) and |g| is in the region's
//     top `topFraction` or at least half the region's greatest |g|. They are taken strongest
//     first, skipping any within `minSeparation` px of one already taken (neighbours along one
//     edge measure nearly the same profile).
//  3. At each, L is sampled bilinearly every `step` px along ±g/|g|, up the gradient until the
//     profile stops rising (drops below its running maximum by more than `riseTolerance` of the
//     rise so far, or by 3 noise σ, σ the robust RMS of L minus its 3x3 mean in the region), and
//     down until it stops falling likewise, or `maxLength` px either way. hi is the mean of the
//     span's samples within 3 noise σ of its maximum, lo likewise of its minimum (the extremes
//     themselves when noise-free; a noisy plateau's maximum is a noise peak).
//  4. The edge counts if hi - lo >= `minContrast` × the region's 99th percentile of L and
//     >= `minNoiseContrast` noise σ (so photon-noise speckle is not read as edges); its width
//     is the distance between the crossings of lo + 0.1 (hi - lo) and lo + 0.9 (hi - lo) nearest
//     the edge pixel (a Gaussian-blurred step of σ s gives 2.563 s). It must be a step, not a
//     spike or a thin line: over the `minPlateau` px beyond the 90% crossing the profile's mean
//     stays above lo + 0.75 (hi - lo), and beyond the 10% crossing below lo + 0.25 (hi - lo)
//     (a single hot pixel of photon noise would otherwise read as a 1-2 px edge).
// Bilinear reconstruction of point-sampled edges reads them about 0.1-0.2 px wide (+6% at s = 1,
// +2% at s = 2 in the tests).
// The result is the median width over the edges used, their number, and the median's standard
// error by a bootstrap of `bootstrap` resamples with a fixed seed. The widths of edge pixels on
// one beam are not independent, so the error is a lower bound when a few long edges dominate.
struct EdgeNormalOptions {
    double topFraction = 0.05;
    double minContrast = 0.1, minNoiseContrast = 6.0;
    float step = 0.25f, maxLength = 16.0f, minSeparation = 2.0f, minPlateau = 1.5f;
    double riseTolerance = 0.05;
    int bootstrap = 400;
    uint64_t seed = 12345;
};
struct EdgeNormalWidth {
    double median = 0, stdError = 0; // pixels
    size_t edges = 0;                // edge pixels measured
};
// Nothing when fewer than 3 edges are usable. `region` null means the whole image.
std::optional<EdgeNormalWidth> edgeNormalWidth(const Image& image, const Mask* region = nullptr,
                                               const EdgeNormalOptions& options = {});

// Luminance-weighted centroid (pixel coordinates) of the masked pixels.
std::optional<Vec2f> centroid(const Image& image, const Mask* mask = nullptr);

} // namespace gpm

namespace gpm {
// Pixel noise without a reference: RMS of the luminance minus its 3x3 box mean, over interior
// pixels (and the mask). White noise of standard deviation σ on a smooth image gives σ·√(8/9).
double boxResidualNoise(const Image& image, const Mask* mask = nullptr);
// Image with just one AOV layer as its pixels (empty image when the layer is missing).
Image aovImage(const Image& image, const std::string& layer);
} // namespace gpm
