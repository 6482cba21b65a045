// Image metrics against synthetic images whose error and edge width are known in closed form.
#include "experiments/image_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

using namespace gpm;

namespace {
Image constant(int w, int h, float v) {
    Image im(w, h);
    for (auto& p : im.pixels) p = Vec3f(v);
    return im;
}
} // namespace

TEST(ImageMetrics, RmseOfConstantOffsetIsTheOffset) {
    Image ref = constant(16, 8, 0.5f), a = constant(16, 8, 0.6f);
    EXPECT_NEAR(rmse(a, ref), 0.1, 1e-6);
    EXPECT_NEAR(rmse(ref, ref), 0.0, 1e-12);
}

TEST(ImageMetrics, RelativeMseMatchesClosedForm) {
    Image ref = constant(4, 4, 2.0f), a = constant(4, 4, 3.0f);
    EXPECT_NEAR(relativeMse(a, ref, nullptr, 0.0), 0.25, 1e-9);
    EXPECT_NEAR(relativeMse(a, ref, nullptr, 1.0), 1.0 / 5.0, 1e-9);
}

TEST(ImageMetrics, ClampedRmseIgnoresOverexposure) {
    Image ref = constant(4, 4, 1.0f), a = constant(4, 4, 50.0f);
    EXPECT_NEAR(clampedRmse(a, ref), 0.0, 1e-12);
    EXPECT_GT(rmse(a, ref), 10.0);
}

TEST(ImageMetrics, MaskRestrictsTheError) {
    Image ref = constant(10, 1, 0.0f), a = ref;
    a.at(3, 0) = Vec3f(1.0f);
    Mask m{10, 1, std::vector<uint8_t>(10, 0)};
    m.inside[3] = 1;
    EXPECT_NEAR(rmse(a, ref, &m), 1.0, 1e-9);
    EXPECT_NEAR(rmse(a, ref), std::sqrt(0.1), 1e-6);
    EXPECT_EQ(m.count(), 1u);
    EXPECT_NEAR(meanLuminance(a, &m), 1.0, 1e-6);
}

TEST(ImageMetrics, SizeMismatchThrows) {
    EXPECT_THROW(rmse(constant(2, 2, 0), constant(3, 2, 0)), std::invalid_argument);
}

TEST(ImageMetrics, EdgeWidthOfLinearRampIsEightTenths) {
    // A ramp from 0 to 1 over 20 samples of spacing 0.5: the 10-90 rise is 0.8 * 10 = 8.
    std::vector<double> p(10, 0.0);
    for (int i = 0; i <= 20; ++i) p.push_back(i / 20.0);
    p.insert(p.end(), 10, 1.0);
    auto w = edgeWidth1090(p, 0.5);
    ASSERT_TRUE(w.has_value());
    EXPECT_NEAR(*w, 8.0, 1e-9);
}

TEST(ImageMetrics, EdgeWidthOfGaussianBlurredStep) {
    // The 10-90 width of a step blurred by a Gaussian of std σ is 2·1.28155·σ.
    double sigma = 3.0;
    std::vector<double> p;
    for (int i = -200; i <= 200; ++i) {
        double x = i * 0.1;
        p.push_back(0.5 * (1 + std::erf(x / (sigma * std::sqrt(2.0)))));
    }
    auto w = edgeWidth1090(p, 0.1);
    ASSERT_TRUE(w.has_value());
    EXPECT_NEAR(*w, 2 * 1.2815516 * sigma, 0.02);
}

TEST(ImageMetrics, FlatProfileHasNoEdge) {
    EXPECT_FALSE(edgeWidth1090(std::vector<double>(50, 0.3), 1.0).has_value());
}

TEST(ImageMetrics, RadialEdgeWidthOfSoftDisk) {
    // A bright disk of radius 20 px whose edge falls linearly over 6 px: 10-90 width 4.8 px.
    Image im(80, 80);
    for (int y = 0; y < 80; ++y)
        for (int x = 0; x < 80; ++x) {
            double r = std::hypot(x + 0.5 - 40.0, y + 0.5 - 40.0);
            im.at(x, y) = Vec3f(float(std::clamp((23.0 - r) / 6.0, 0.0, 1.0)));
        }
    auto w = radialEdgeWidth(im, Vec2f(40, 40), 35.0f, 32);
    ASSERT_TRUE(w.has_value());
    EXPECT_NEAR(*w, 4.8, 0.3);
    auto c = centroid(im);
    ASSERT_TRUE(c.has_value());
    EXPECT_NEAR(c->x, 40.0, 0.05);
    EXPECT_NEAR(c->y, 40.0, 0.05);
}

TEST(ImageMetrics, DifferenceMaskFindsTheAddedLight) {
    Image base = constant(8, 8, 0.2f), with = base;
    with.at(2, 5) = Vec3f(0.9f);
    Mask m = differenceMask(with, base, 0.1);
    EXPECT_EQ(m.count(), 1u);
    EXPECT_TRUE(m.inside[5 * 8 + 2]);
    EXPECT_EQ(thresholdMask(with, 0.5).count(), 1u);
}

// Edge-normal width against images whose 10-90 width is known: a step blurred by a Gaussian of σ
// s has erf edges whose 10-90 width is 2·1.28155·s = 2.563 s.
namespace {
constexpr double kWidthPerSigma = 2 * 1.2815516;

double blurredStep(double signedDistance, double sigma) {
    return 0.5 * (1 + std::erf(signedDistance / (sigma * std::sqrt(2.0))));
}

// A straight edge through the image centre at `degrees` (the gradient's direction), bright side
// at value 1, dark at 0.
Image stepImage(int size, double degrees, double sigma) {
    Image im(size, size);
    double a = degrees * M_PI / 180, nx = std::cos(a), ny = std::sin(a);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            double d = (x + 0.5 - size / 2.0) * nx + (y + 0.5 - size / 2.0) * ny;
            im.at(x, y) = Vec3f(float(blurredStep(d, sigma)));
        }
    return im;
}

struct Disk {
    double x, y, r;
};
// Bright disks with blurred rims (erf across the rim; close to a blurred disk for r >> σ).
Image disksImage(int w, int h, const std::vector<Disk>& disks, double sigma) {
    Image im(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double v = 0;
            for (const Disk& d : disks)
                v = std::max(v, blurredStep(d.r - std::hypot(x + 0.5 - d.x, y + 0.5 - d.y), sigma));
            im.at(x, y) = Vec3f(float(v));
        }
    return im;
}

// `n` non-overlapping disks of radius r at seeded positions in a w x h image.
std::vector<Disk> scatteredDisks(int n, int w, int h, double r, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(2 * r, w - 2 * r), uy(2 * r, h - 2 * r);
    std::vector<Disk> out;
    for (int tries = 0; int(out.size()) < n && tries < 100000; ++tries) {
        Disk d{ux(rng), uy(rng), r};
        bool clear = true;
        for (const Disk& o : out) clear = clear && std::hypot(d.x - o.x, d.y - o.y) > 3 * r;
        if (clear) out.push_back(d);
    }
    return out;
}
} // namespace

TEST(EdgeNormalWidth, BlurredStepAtSeveralAnglesGivesTheAnalyticWidth) {
    for (double sigma : {1.0, 2.0, 3.0})
        for (double deg : {0.0, 30.0, 45.0, 120.0}) {
            auto w = edgeNormalWidth(stepImage(128, deg, sigma));
            ASSERT_TRUE(w.has_value()) << "σ " << sigma << " at " << deg << "°";
            double expect = kWidthPerSigma * sigma;
            EXPECT_NEAR(w->median, expect, 0.1 * expect) << "σ " << sigma << " at " << deg << "°";
            // One straight edge across 128 px, edge pixels kept 2 px apart.
            EXPECT_GT(w->edges, 30u);
            EXPECT_LT(w->stdError, 0.05 * expect);
            std::printf("step σ %.0f at %3.0f°: %.3f ± %.3f px over %zu edges (analytic %.3f)\n",
                        sigma, deg, w->median, w->stdError, w->edges, expect);
        }
}

TEST(EdgeNormalWidth, BlurredDiskGivesTheAnalyticWidth) {
    double sigma = 2.0, expect = kWidthPerSigma * sigma;
    auto w = edgeNormalWidth(disksImage(96, 96, {{48, 48, 24}}, sigma));
    ASSERT_TRUE(w.has_value());
    EXPECT_NEAR(w->median, expect, 0.1 * expect);
    EXPECT_GT(w->edges, 30u);
    std::printf("disk σ 2: %.3f ± %.3f px over %zu edges (analytic %.3f)\n", w->median, w->stdError,
                w->edges, expect);
}

TEST(EdgeNormalWidth, ScatteredDisksGiveTheWidthWhereverTheCentroidIs) {
    // The brilliant-like case: many small beams, no one rim around the centroid.
    const int W = 320, H = 240;
    double sigma = 1.2, expect = kWidthPerSigma * sigma;
    std::optional<EdgeNormalWidth> few, many;
    for (int n : {6, 40}) {
        Image im = disksImage(W, H, scatteredDisks(n, W, H, 7, 7), sigma);
        Mask region = thresholdMask(im, 0.02);
        auto w = edgeNormalWidth(im, &region);
        ASSERT_TRUE(w.has_value()) << n << " disks";
        EXPECT_NEAR(w->median, expect, 0.1 * expect) << n << " disks";
        // The same disks measured over only the image's left half: the region's centroid moves
        // by tens of pixels, the width does not.
        Mask left = region;
        for (int y = 0; y < H; ++y)
            for (int x = W / 2; x < W; ++x) left.inside[size_t(y) * W + x] = 0;
        auto c0 = centroid(im, &region), c1 = centroid(im, &left);
        ASSERT_TRUE(c0 && c1);
        auto wl = edgeNormalWidth(im, &left);
        ASSERT_TRUE(wl.has_value());
        EXPECT_NEAR(wl->median, w->median, 0.05 * expect) << n << " disks";
        EXPECT_LT(wl->edges, w->edges);
        std::printf("%d disks σ 1.2: %.3f ± %.3f px over %zu edges; left half (centroid moved "
                    "%.0f px): %.3f ± %.3f px over %zu (analytic %.3f)\n",
                    n, w->median, w->stdError, w->edges, std::hypot(c1->x - c0->x, c1->y - c0->y),
                    wl->median, wl->stdError, wl->edges, expect);
        (n == 6 ? few : many) = w;
    }
    EXPECT_GT(many->edges, 4 * few->edges);
    EXPECT_LT(many->stdError, few->stdError);
}

TEST(EdgeNormalWidth, NoisyStepStaysNearTheAnalyticWidth) {
    // A unit step blurred by σ 2 at 30°, plus white noise of σ 0.03 (fixed seed).
    Image im = stepImage(128, 30, 2.0);
    std::mt19937 rng(2026);
    std::normal_distribution<float> n(0.0f, 0.03f);
    for (auto& p : im.pixels) p = Vec3f(p.x + n(rng));
    auto w = edgeNormalWidth(im);
    ASSERT_TRUE(w.has_value());
    double expect = kWidthPerSigma * 2.0;
    EXPECT_NEAR(w->median, expect, 0.1 * expect);
    EXPECT_GT(w->edges, 30u);
    std::printf("noisy step σ 2 at 30°, noise 0.03: %.3f ± %.3f px over %zu edges (analytic "
                "%.3f)\n",
                w->median, w->stdError, w->edges, expect);
}

TEST(EdgeNormalWidth, SharperEdgesAreMeasurablyNarrower) {
    const int W = 320, H = 240;
    auto disks = scatteredDisks(30, W, H, 7, 11);
    auto sharp = edgeNormalWidth(disksImage(W, H, disks, 1.0));
    auto soft = edgeNormalWidth(disksImage(W, H, disks, 1.6));
    ASSERT_TRUE(sharp && soft);
    EXPECT_LT(sharp->median + 2 * std::hypot(sharp->stdError, soft->stdError), soft->median);
}

TEST(EdgeNormalWidth, FlatOrNoiseOnlyImageHasNoEdge) {
    EXPECT_FALSE(edgeNormalWidth(constant(64, 64, 0.4f)).has_value());
    // Pure noise: every step is below the contrast floor (10% of the 99th percentile) or none.
    Image im = constant(64, 64, 1.0f);
    std::mt19937 rng(5);
    std::normal_distribution<float> n(0.0f, 0.01f);
    for (auto& p : im.pixels) p = Vec3f(p.x + n(rng));
    auto w = edgeNormalWidth(im);
    EXPECT_FALSE(w.has_value()) << (w ? w->edges : 0) << " edges";
}

TEST(EdgeNormalWidth, HotPixelsAreNotEdges) {
    // Photon noise's hot pixels are spikes, not steps: alone they give no edge, and beside a
    // blurred step they leave its width.
    std::mt19937 rng(9);
    std::uniform_int_distribution<int> at(4, 123);
    Image spots = constant(128, 128, 0.05f);
    for (int k = 0; k < 60; ++k) spots.at(at(rng), at(rng)) = Vec3f(1.0f);
    auto none = edgeNormalWidth(spots);
    EXPECT_FALSE(none.has_value()) << (none ? none->edges : 0) << " edges";
    Image im = stepImage(128, 30, 2.0);
    for (int k = 0; k < 60; ++k) {
        int x = at(rng), y = at(rng);
        im.at(x, y) = Vec3f(im.at(x, y).x + 1.0f);
    }
    auto w = edgeNormalWidth(im);
    ASSERT_TRUE(w.has_value());
    double expect = kWidthPerSigma * 2.0;
    EXPECT_NEAR(w->median, expect, 0.1 * expect);
    std::printf("step σ 2 at 30° with 60 hot pixels: %.3f ± %.3f px over %zu edges (analytic "
                "%.3f)\n",
                w->median, w->stdError, w->edges, expect);
}

TEST(ImageMetrics, ColourErrorSplitsGreyFromChroma) {
    Image ref = constant(4, 4, 0.5f);
    Image grey = constant(4, 4, 0.6f);
    ColourError g = colourError(grey, ref);
    EXPECT_NEAR(g.rgb, 0.1, 1e-6);
    EXPECT_NEAR(g.luminance, 0.1, 1e-6); // Rec.709 weights sum to 1
    EXPECT_NEAR(g.chroma, 0.0, 1e-7) << "a grey error has no colour";
    EXPECT_NEAR(g.meanRatio.y, 1.2, 1e-6);
    // A pure colour error d = (+0.1, −0.1, 0): mean 0, so it is all chroma; Y(d) = −0.0503.
    Image red = ref;
    for (auto& p : red.pixels) p = Vec3f(0.6f, 0.4f, 0.5f);
    ColourError c = colourError(red, ref);
    EXPECT_NEAR(c.rgb, std::sqrt(0.02 / 3), 1e-6);
    EXPECT_NEAR(c.chroma, c.rgb, 1e-6);
    EXPECT_NEAR(c.luminance, 0.1 * (0.7152 - 0.2126), 1e-6);
    // Over a mask: only its pixels count.
    Mask m{4, 4, std::vector<uint8_t>(16, 0)};
    m.inside[5] = 1;
    red.pixels[5] = Vec3f(0.5f, 0.5f, 0.5f);
    EXPECT_EQ(colourError(red, ref, &m).rgb, 0.0);
}
