// Progressive renders: the pass schedule (a fake clock), the pass accumulator's mean and error
// estimate, bit-identical passes for any thread count, and outputs replaced as passes finish.
#include "engine/output/output.h"
#include "engine/progressive/pass.h"
#include "engine/progressive/pass_accumulator.h"
#include "engine/progressive/pass_schedule.h"
#include "tests/photon/pm_scenes.h"
#include "tests/test_util.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <random>
#include <thread>

using namespace gpm;
using gpm::test::glassSphereScene;
using gpm::test::parseOrDie;

namespace {

std::string stopReason(const RenderStats& s) {
    const RenderStats::Entry* e = s.find("passes", "stop_reason");
    return e ? std::get<std::string>(e->value) : "";
}

} // namespace

TEST(PassSchedule, AlwaysOnePassThenStopsBeforeAPassPredictedPastTheLimit) {
    PassBudget b;
    b.passes = 100;
    b.timeLimit = 10;
    PassSchedule s(b);
    ASSERT_TRUE(s.startNext(50)); // the first pass starts even past the limit
    s.passDone(0, 4, -1);
    EXPECT_TRUE(s.startNext(4)); // 4 + 4 <= 10
    s.passDone(4, 6, -1);        // mean 3
    EXPECT_TRUE(s.startNext(7)); // 7 + 3 = 10: ends at the limit, still inside
    s.passDone(7, 10, -1);
    EXPECT_FALSE(s.startNext(10)); // 10 + 3 > 10
    EXPECT_EQ(s.reason(), StopReason::TimeLimit);
    EXPECT_EQ(s.passesDone(), 3u);

    // Passes that grow: the last one's length predicts the next, not the mean.
    PassSchedule g(b);
    ASSERT_TRUE(g.startNext(0));
    g.passDone(0, 1, -1);
    EXPECT_TRUE(g.startNext(1));
    g.passDone(1, 5, -1); // mean 2.5, last 4
    EXPECT_DOUBLE_EQ(g.predictedPassSeconds(), 4);
    EXPECT_FALSE(g.startNext(7)); // 7 + 4 > 10 (7 + 2.5 would not be)
}

TEST(PassSchedule, StopsAtThePassCountAndAtTheTargetError) {
    PassBudget b;
    b.passes = 2;
    PassSchedule s(b);
    EXPECT_TRUE(s.startNext(0));
    s.passDone(0, 1, -1);
    EXPECT_TRUE(s.startNext(1));
    s.passDone(1, 2, 0.5);
    EXPECT_FALSE(s.startNext(2));
    EXPECT_EQ(s.reason(), StopReason::Passes);

    PassBudget t;
    t.passes = 1000;
    t.targetError = 0.1;
    PassSchedule e(t);
    EXPECT_TRUE(e.startNext(0));
    e.passDone(0, 1, -1); // unknown after one pass: go on
    EXPECT_TRUE(e.startNext(1));
    e.passDone(1, 2, 0.2);
    EXPECT_TRUE(e.startNext(2));
    e.passDone(2, 3, 0.09);
    EXPECT_FALSE(e.startNext(3));
    EXPECT_EQ(e.reason(), StopReason::TargetError);
}

// The pass in words, as `gpm render` and the job queue show it.
TEST(PassProgress, DescribedWithItsPlanAndError) {
    RenderProgress p;
    EXPECT_EQ(describePass(p), ""); // one pass: nothing to say
    p.pass = 3, p.passesPlanned = 16;
    EXPECT_EQ(describePass(p), "pass 3/16");
    p.estimatedError = 0.0213;
    EXPECT_EQ(describePass(p), "pass 3/16, estimated error 0.0213");
    EXPECT_EQ(describePass(p, true), "pass 3/16 err 0.021");
    p.passesPlanned = 0; // a time budget: no plan
    EXPECT_EQ(describePass(p), "pass 3, estimated error 0.0213");
}

TEST(PassSeeds, PassZeroKeepsTheSceneSeedAndLaterPassesDiffer) {
    EXPECT_EQ(passSeed(7, 0), 7u);
    EXPECT_NE(passSeed(7, 1), 7u);
    EXPECT_NE(passSeed(7, 1), passSeed(7, 2));
    EXPECT_NE(passSeed(7, 1), passSeed(8, 1));
    EXPECT_EQ(progressiveRadiusScale2(0), 1.0f);
    double prod = 1;
    for (uint32_t i = 1; i <= 200; ++i) {
        prod *= (i + kProgressiveAlpha) / (i + 1.0);
        ASSERT_NEAR(progressiveRadiusScale2(i), prod, 1e-6 * prod) << i;
    }
}

// Passes of known noise: the estimated RMSE of the mean follows σ/√n (a chi-square check: the
// estimate pools 3·W·H variance estimates, so it lands within a few percent of the truth).
TEST(PassAccumulator, MeanAndErrorOfKnownNoise) {
    const int W = 32, H = 16;
    const double sigma = 0.2, level = 1.0;
    PassAccumulator acc(W, H);
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0, sigma);
    EXPECT_FALSE(acc.error().known);
    for (int p = 0; p < 16; ++p) {
        Image img(W, H);
        img.aovs["caustic"].assign(size_t(W) * H, Vec3f(0.5f));
        for (auto& px : img.pixels)
            px = Vec3f(float(level + noise(rng)), float(level + noise(rng)),
                       float(level + noise(rng)));
        acc.add(img);
        if (p == 0) {
            EXPECT_FALSE(acc.error().known);
        }
    }
    const PassError e = acc.error();
    ASSERT_TRUE(e.known);
    EXPECT_NEAR(e.rmse, sigma / 4, 0.05 * sigma / 4);
    EXPECT_NEAR(e.relativeRmse, e.rmse / level, 0.02 * e.rmse);
    // A constant layer has no error; its mean is its value.
    EXPECT_NEAR(acc.error("caustic").rmse, 0.0, 1e-9);
    const Image m = acc.mean();
    EXPECT_FLOAT_EQ(m.aovs.at("caustic")[7].y, 0.5f);
    double mean = 0;
    for (auto& px : m.pixels) mean += (px.x + px.y + px.z) / 3.0;
    EXPECT_NEAR(mean / (W * H), level, 0.01);
}

TEST(PassAccumulator, OnePassMeanIsThatPassBitForBit) {
    Image img(3, 2);
    img.pixels = {Vec3f(0.1f, 1e-30f, 3e20f),
                  Vec3f(1.f / 3),
                  Vec3f(0),
                  Vec3f(7),
                  Vec3f(1e-7f),
                  Vec3f(0.999999f)};
    PassAccumulator acc(3, 2);
    acc.add(img);
    const Image m = acc.mean();
    for (size_t i = 0; i < img.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(m.pixels[i][c], img.pixels[i][c]);
    Image other(4, 2);
    EXPECT_THROW(acc.add(other), std::invalid_argument);
}

// The same seed and passes give the same image for 1 and 2 threads, for every integrator.
TEST(ProgressiveRender, BitIdenticalForOneAndTwoThreadsWithFourPasses) {
    for (const char* integrator : {"pt", "pm", "gpm"}) {
        SceneDesc d = parseOrDie(glassSphereScene(
            std::string("integrator: ") + integrator +
            ", width: 40, height: 30, spp: 2, passes: 4, photons: {caustic: 4000, global: 2000}"));
        auto [a, b] = renderOnOneAndTwoThreads(d);
        EXPECT_EQ(a.stats.number("passes", "passes"), 4) << integrator;
        EXPECT_EQ(stopReason(a.stats), "passes");
        EXPECT_EQ(differingPixels(a.image, b.image), 0u) << integrator;
        // Four passes are not one pass four times: the passes have their own seeds.
        d.render.passes = 1;
        RenderResult one = render(d);
        size_t same = 0;
        for (size_t i = 0; i < a.image.pixels.size(); ++i)
            same += a.image.pixels[i] == one.image.pixels[i];
        EXPECT_LT(same, a.image.pixels.size() / 2) << integrator;
    }
}

// The time limit with a fake clock that advances 1 s per reading: the render reads it once at
// the start and twice per pass, so every pass takes 1 s and starts 1 s after the last ended.
TEST(ProgressiveRender, TimeLimitNeverStartsAPassPredictedToEndPastIt) {
    SceneDesc d = parseOrDie(glassSphereScene(
        "integrator: pt, width: 16, height: 12, spp: 1, passes: 1000, time_limit: 10"));
    double t = 0;
    RenderControl c;
    c.clock = [&t] { return t++; };
    RenderResult r = render(d, c);
    EXPECT_EQ(stopReason(r.stats), "time_limit");
    // Passes start at 1, 3, 5, 7, 9 and end at 2, ..., 10; one at 11 would end at 12.
    EXPECT_EQ(r.stats.number("passes", "passes"), 5);
    const RenderStats::Table* table = r.stats.table("convergence");
    ASSERT_NE(table, nullptr);
    ASSERT_EQ(table->rows.size(), 5u);
    for (const auto& row : table->rows) EXPECT_LE(row[1], 10.0);
    EXPECT_LT(table->rows[0][3], 0); // no error estimate after one pass
    EXPECT_GT(table->rows[4][3], 0);

    // A limit shorter than one pass still renders one.
    d.render.timeLimit = 0.5f;
    t = 0;
    RenderResult one = render(d, c);
    EXPECT_EQ(one.stats.number("passes", "passes"), 1);
    EXPECT_EQ(stopReason(one.stats), "time_limit");
}

TEST(ProgressiveRender, TargetErrorStopsWhenTheEstimateIsBelowIt) {
    SceneDesc d = parseOrDie(glassSphereScene(
        "integrator: pt, width: 16, height: 12, spp: 2, passes: 400, target_error: 0.2"));
    RenderResult r = render(d);
    EXPECT_EQ(stopReason(r.stats), "target_error");
    const double passes = r.stats.number("passes", "passes");
    EXPECT_GE(passes, 2);
    EXPECT_LT(passes, 400);
    EXPECT_LE(r.stats.number("passes", "est_relative_rmse"), 0.2);
}

TEST(ProgressiveRender, CancelWithPassesDoneEndsWithThemWhenAsked) {
    SceneDesc d = parseOrDie(
        glassSphereScene("integrator: pt, width: 16, height: 12, spp: 1, passes: 1000000"));
    std::atomic<bool> cancel{false};
    RenderControl c;
    c.cancel = &cancel;
    c.finishOnCancel = true;
    c.onPassInterval = 0;
    int seen = 0;
    c.onPass = [&](const RenderResult& partial) {
        EXPECT_EQ(partial.stats.number("passes", "passes"), ++seen);
        if (seen == 3) cancel = true;
    };
    RenderResult r = render(d, c);
    EXPECT_EQ(stopReason(r.stats), "canceled");
    EXPECT_EQ(r.stats.number("passes", "passes"), 3);
    c.finishOnCancel = false;
    seen = 0;
    cancel = false;
    EXPECT_THROW(render(d, c), RenderCanceled);
}

// Outputs written after every pass by write-then-rename: a reader polling the EXR while a
// 20-pass render runs reads a whole file every time.
TEST(ProgressiveRender, OutputsReplacedAtomicallyWhileItRenders) {
    gpm::test::TempDir dir("progressive");
    SceneDesc d =
        parseOrDie(glassSphereScene("integrator: pt, width: 48, height: 36, spp: 1, passes: 20"));
    const std::string exr = (dir.path / "img.exr").string();
    std::atomic<bool> done{false};
    std::atomic<int> reads{0}, broken{0};
    std::thread reader([&] {
        while (!done) {
            if (std::filesystem::exists(exr)) {
                try {
                    Image img = readExr(exr);
                    if (img.width != 48 || img.height != 36) ++broken;
                    ++reads;
                } catch (const std::exception&) {
                    ++broken;
                }
            }
            std::this_thread::yield();
        }
    });
    RenderControl c;
    c.onPassInterval = 0;
    int written = 0;
    c.onPass = [&](const RenderResult& partial) {
        writeOutputs(partial, d, dir.path.string(), "img");
        ++written;
    };
    RenderResult r = render(d, c);
    done = true;
    reader.join();
    EXPECT_EQ(written, 20);
    EXPECT_GT(reads.load(), 0);
    EXPECT_EQ(broken.load(), 0);
}
