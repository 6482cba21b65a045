// Adaptive sampling (engine/progressive/adaptive_sampler.h): the plan on synthetic moments, the
// weighted pass mean and its error, and renders where one region is noisy and the other flat.
#include "engine/progressive/adaptive_sampler.h"
#include "engine/progressive/pass_accumulator.h"
#include "tests/photon/pm_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

namespace gpm {
namespace {

using test::parseOrDie;

// A pass whose left half has per-sample spread `sigma` and right half none: each pixel's value
// is its mean and the squares are what `spp` samples of ±sigma around `level` give.
void addSyntheticPass(AdaptiveSampler& s, const PassSamples& plan, int w, int h, double sigma,
                      double level) {
    PassSamples done = plan;
    done.sumSquares.assign(plan.count.size(), Vec3d(0, 0, 0));
    Image img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t i = size_t(y) * size_t(w) + size_t(x);
            const double n = double(plan.count[i]), sd = x < w / 2 ? sigma : 0.0;
            img.pixels[i] = Vec3f(float(level));
            done.sumSquares[i] = Vec3d(n * (level * level + sd * sd));
        }
    s.add(done, img);
}

TEST(AdaptiveSampler, WarmUpIsUniformThenTheNoisyHalfGetsMostSamples) {
    const int w = 20, h = 10;
    AdaptiveSettings st;
    st.spp = 4;
    AdaptiveSampler s(w, h, st);
    const uint32_t warmup = adaptiveWarmupPasses(st.spp);
    EXPECT_EQ(warmup, 2u);
    EXPECT_EQ(adaptiveWarmupPasses(1), 8u);
    for (uint32_t p = 0; p < warmup; ++p) {
        PassSamples plan = s.plan(p);
        EXPECT_EQ(plan.total, uint64_t(w * h * 4));
        for (uint32_t c : plan.count) EXPECT_EQ(c, 4u);
        addSyntheticPass(s, plan, w, h, 1.0, 1.0);
    }
    PassSamples plan = s.plan(warmup);
    // The whole budget, to a sample, and no more than the cap anywhere.
    EXPECT_NEAR(double(plan.total), double(w * h * 4), 1.0);
    uint64_t left = 0, right = 0, sum = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const uint32_t c = plan.count[size_t(y) * w + x];
            EXPECT_LE(c, st.maxFactor * st.spp);
            (x < w / 2 ? left : right) += c;
            sum += c;
        }
    EXPECT_EQ(sum, plan.total);
    // The flat half keeps its floor (a fifth of an even share) and the noisy half the rest.
    EXPECT_NEAR(double(right), st.floorShare * double(plan.total) / 2, 2.0);
    EXPECT_GT(left, 8 * right);
    const AdaptiveSummary sum1 = s.summary();
    EXPECT_EQ(sum1.total, uint64_t(w * h * 4 * 2));
    EXPECT_EQ(sum1.adaptivePasses, 1u);
}

TEST(AdaptiveSampler, PixelsBelowTheTargetStopAndAllConvergedEndsTheRender) {
    const int w = 12, h = 6;
    AdaptiveSettings st;
    st.spp = 8;
    st.target = 0.05;
    AdaptiveSampler s(w, h, st);
    for (uint32_t p = 0; p < 2; ++p) addSyntheticPass(s, s.plan(p), w, h, 2.0, 1.0);
    PassSamples plan = s.plan(2);
    // Flat pixels whose 3x3 neighbourhood is flat too stop; the noisy half and its border go on.
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const uint32_t c = plan.count[size_t(y) * w + x];
            if (x >= w / 2 + 1) {
                EXPECT_EQ(c, 0u) << x << "," << y;
            } else if (x < w / 2) {
                EXPECT_GT(c, 0u) << x << "," << y;
            }
        }
    EXPECT_EQ(s.summary().convergedPixels, uint64_t((w / 2 - 1) * h));
    // A scene with no noise anywhere is done after its warm-up.
    AdaptiveSampler flat(w, h, st);
    for (uint32_t p = 0; p < 2; ++p) addSyntheticPass(flat, flat.plan(p), w, h, 0.0, 1.0);
    EXPECT_EQ(flat.plan(2).total, 0u);
}

TEST(AdaptiveSampler, SummaryCountsTheTopPercent) {
    AdaptiveSettings st;
    st.spp = 1;
    AdaptiveSampler s(10, 10, st);
    PassSamples plan = s.plan(0);
    plan.count.assign(100, 1);
    plan.count[37] = 100;
    plan.total = 199;
    plan.sumSquares.assign(100, Vec3d(0, 0, 0));
    s.add(plan, Image(10, 10));
    const AdaptiveSummary sum = s.summary();
    EXPECT_EQ(sum.total, 199u);
    EXPECT_EQ(sum.maxPixel, 100u);
    EXPECT_EQ(sum.minPixel, 1u);
    EXPECT_NEAR(sum.top1Share, 100.0 / 199.0, 1e-12);
    EXPECT_EQ(s.countLayer()[37], Vec3f(100.0f));
}

// Equal counts weight every pass alike: the mean and error of the unweighted accumulator.
TEST(PassAccumulatorWeighted, EqualCountsGiveTheUniformMeanAndError) {
    std::mt19937 gen(3);
    std::normal_distribution<float> noise(2.0f, 0.5f);
    PassAccumulator plain(8, 4), weighted(8, 4);
    const std::vector<uint32_t> counts(32, 5);
    for (int p = 0; p < 6; ++p) {
        Image img(8, 4);
        for (auto& px : img.pixels) px = Vec3f(noise(gen), noise(gen), noise(gen));
        plain.add(img);
        weighted.add(img, &counts);
    }
    const Image a = plain.mean(), b = weighted.mean();
    for (size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.pixels[i][c], b.pixels[i][c], 1e-6);
    ASSERT_TRUE(weighted.error().known);
    EXPECT_NEAR(weighted.error().rmse, plain.error().rmse, 1e-9 * plain.error().rmse + 1e-12);
    Image img(8, 4);
    EXPECT_THROW(weighted.add(img), std::invalid_argument); // counts on every pass or none
}

// Unequal counts: the mean is every sample's mean, and the error the batch estimate, checked
// against the formula evaluated by hand.
TEST(PassAccumulatorWeighted, UnequalCountsMeanOfAllSamplesAndBatchError) {
    PassAccumulator acc(1, 1, {});
    const double v[3] = {1.0, 4.0, 2.0};
    const uint32_t n[3] = {2, 1, 0};
    for (int p = 0; p < 3; ++p) {
        Image img(1, 1);
        img.pixels[0] = Vec3f(float(v[p]));
        std::vector<uint32_t> c = {n[p]};
        acc.add(img, &c);
    }
    const double m = (2 * 1.0 + 1 * 4.0) / 3.0; // the third pass took no samples
    EXPECT_NEAR(acc.mean().pixels[0].x, m, 1e-6);
    const double spread = 4 * (1.0 - m) * (1.0 - m) + 1 * (4.0 - m) * (4.0 - m);
    const double var = 2.0 / 1.0 * spread / 9.0; // k = 2 batches, N = 3
    ASSERT_TRUE(acc.error().known);
    EXPECT_NEAR(acc.error().rmse, std::sqrt(var), 1e-9);
}

// A wall lit evenly by a large light on the right, and on the left a glass sphere through which
// the path tracer sees that light only by chance: a noisy region and a flat one.
std::string noisyAndFlatScene(const std::string& render) {
    return R"(version: 1
name: adaptive_regions
render: {integrator: pt, width: 48, height: 32, max_depth: 8, )" +
           render + R"(}
camera: {from: [0, 1, 3], to: [0, 1, 0], up: [0, 1, 0], fov: 40}
materials:
  wall: {type: matte, color: 0.6}
  glass: {type: dielectric, ior: 1.5}
lights:
  - {type: area, center: [0.4, 2.6, 2.0], size: [1.5, 1.5], normal: [0, -0.6, -1], color: 1, power: 30}
objects:
  - {type: quad, material: wall, vertices: [[-3, -1, -0.5], [3, -1, -0.5], [3, 3, -0.5], [-3, 3, -0.5]]}
  - {type: sphere, material: glass, center: [-0.55, 1.0, 0.6], radius: 0.4, subdivisions: 4}
)";
}

double regionMean(const Image& img, int x0, int x1) {
    double s = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = x0; x < x1; ++x) s += (img.at(x, y).x + img.at(x, y).y + img.at(x, y).z) / 3;
    return s / double(img.height * (x1 - x0));
}

double rmseAgainst(const Image& a, const Image& ref) {
    return test::rmse(a.pixels, ref.pixels, std::vector<char>(a.pixels.size(), 1));
}

TEST(AdaptiveRender, NoisyRegionGetsTheSamplesAndTheImageIsCloserToTheReference) {
    const RenderResult ref =
        render(parseOrDie(noisyAndFlatScene("spp: 16, passes: 64, seed: 99, adaptive: false")));
    const RenderResult uni =
        render(parseOrDie(noisyAndFlatScene("spp: 4, passes: 12, adaptive: false")));
    const RenderResult ada =
        render(parseOrDie(noisyAndFlatScene("spp: 4, passes: 12, adaptive: true")));
    // The same samples in all: the adaptive passes spend what the uniform ones do.
    const double total = ada.stats.number("adaptive", "samples");
    EXPECT_NEAR(total, uni.stats.number("counts", "samples"), 0.001 * total);
    EXPECT_EQ(ada.stats.number("counts", "samples"), total);
    ASSERT_TRUE(ada.image.aovs.count("samples"));
    EXPECT_FALSE(uni.image.aovs.count("samples"));
    const auto& counts = ada.image.aovs.at("samples");
    double left = 0, right = 0, all = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 48; ++x) (x < 24 ? left : right) += counts[size_t(y) * 48 + x].x;
    all = left + right;
    EXPECT_NEAR(all, total, 0.5);
    EXPECT_GT(left, 0.6 * all) << "left " << left << " right " << right; // measured 0.63
    // Closer to the reference over the whole image...
    const double eUni = rmseAgainst(uni.image, ref.image), eAda = rmseAgainst(ada.image, ref.image);
    EXPECT_LT(eAda, 0.8 * eUni) << "uniform " << eUni << ", adaptive " << eAda; // measured 0.64
    // ...and the flat region's mean is what it was: within 0.5% of the reference (measured
    // 0.19%, with a third fewer samples there than uniform sampling gave it; uniform 0.06%).
    const double refRight = regionMean(ref.image, 36, 48);
    EXPECT_NEAR(regionMean(ada.image, 36, 48), refRight, 0.005 * refRight);
    // The stats say how the samples were spread.
    EXPECT_GT(ada.stats.number("adaptive", "top1_share"), 0.01);
    EXPECT_EQ(ada.stats.number("adaptive", "warmup_passes"), 2);
}

TEST(AdaptiveRender, BitIdenticalForOneAndTwoThreads) {
    for (const char* integrator : {"pt", "pm", "gpm"}) {
        SceneDesc d = parseOrDie(test::glassSphereScene(
            std::string("integrator: ") + integrator +
            ", width: 40, height: 30, spp: 2, passes: 6, adaptive: true, photons: {caustic: "
            "4000, global: 2000}"));
        auto [a, b] = test::renderOnOneAndTwoThreads(d);
        EXPECT_GE(a.stats.number("adaptive", "adaptive_passes"), 1) << integrator;
        EXPECT_EQ(test::differingPixels(a.image, b.image), 0u) << integrator;
        EXPECT_EQ(a.image.aovs.at("samples"), b.image.aovs.at("samples")) << integrator;
    }
}

TEST(AdaptiveRender, OnByDefaultOnlyForTimeAndErrorBudgets) {
    auto effect = [](const RenderStats& s) {
        for (auto& e : s.effects())
            if (e.name == "adaptive_sampling") return e.simulated ? 1 : 0;
        return -1;
    };
    SceneDesc d = parseOrDie(noisyAndFlatScene("spp: 1, passes: 3"));
    EXPECT_EQ(effect(render(d).stats), 0);
    d.render.timeLimit = 600;
    EXPECT_EQ(effect(render(d).stats), 1);
    d.render.adaptive = false;
    EXPECT_EQ(effect(render(d).stats), 0);
}

} // namespace
} // namespace gpm
