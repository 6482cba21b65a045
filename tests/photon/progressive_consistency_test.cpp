// The photon methods converge with passes: on the glass-sphere caustic, against a stored long
// path-traced reference (tests/data/progressive/glass_sphere_reference.yaml says how it was
// rendered), the error of pm and gpm falls with passes as their estimate disks shrink, their mean
// over the caustic reaches the reference, and a render that keeps its starting radius (pm) or
// redraws its beams every pass (gpm) keeps its bias. A wide estimate (400 nearest of 4,000 caustic
// photons a pass) makes the bias plain: it spreads the caustic into its dark surround.
#include "engine/output/output.h"
#include "tests/photon/pm_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace gpm;
using namespace gpm::test;

namespace {

// The reference: pt, 64x64, 16384 spp.
const Image& reference() {
    static const Image ref =
        readExr(std::string(GPM_TEST_DATA) + "/progressive/glass_sphere_pt_reference.exr");
    return ref;
}

// A render and the mean of its first `early` passes, read as the render goes (onPass): the same
// image as a render of `early` passes, since a pass's seed and radius depend on its index only,
// for a fraction of the cost of rendering them again.
struct WithEarly {
    RenderResult result, early;
};
WithEarly renderWithEarly(const SceneDesc& d, uint32_t early) {
    WithEarly w;
    RenderControl control;
    control.onPassInterval = 0;
    control.onPass = [&](const RenderResult& r) {
        if (r.stats.number("passes", "passes") == double(early)) w.early = r;
    };
    w.result = render(d, control);
    return w;
}

SceneDesc progressiveScene(const std::string& integrator, uint32_t passes, uint32_t causticPhotons,
                           uint32_t nearest, const std::string& alpha = "0.6666667", int seed = 3) {
    return parseOrDie(glassSphereScene(
        "integrator: " + integrator + ", width: 64, height: 64, spp: 4, max_depth: 10, seed: " +
        std::to_string(seed) + ", passes: " + std::to_string(passes) +
        ", aovs: [caustic], photons: {caustic: " + std::to_string(causticPhotons) +
        ", global: 20000, nearest: " + std::to_string(nearest) + ", alpha: " + alpha + "}"));
}

RenderResult progressive(const std::string& integrator, uint32_t passes, uint32_t causticPhotons,
                         uint32_t nearest, const std::string& alpha = "0.6666667", int seed = 3) {
    return render(progressiveScene(integrator, passes, causticPhotons, nearest, alpha, seed));
}

// One pass's RMSE near the caustic as the root mean square over four seeds: a single pass's
// error moves by about ±10 % with the seed, too much for a ratio against it.
template <typename Render>
double onePassRmse(const Render& renderSeed, const std::vector<char>& near, const Image& ref) {
    double sum = 0;
    for (int seed = 3; seed < 7; ++seed) {
        double e = rmse(renderSeed(seed).image.pixels, ref.pixels, near);
        sum += e * e;
    }
    return std::sqrt(sum / 4);
}

} // namespace

namespace {

struct Near {
    std::vector<char> mask, ring, near;
};

// The caustic region from a long pm render's caustic layer (as the pm consistency test takes it)
// and its 3-pixel surround.
const Near& nearTheCaustic() {
    static const Near n = [] {
        Near r;
        r.mask = causticMask(progressive("pm", 1, 400000, 50).image);
        r.ring = ringAround(r.mask, 3);
        r.near.resize(r.mask.size());
        for (size_t i = 0; i < r.mask.size(); ++i) r.near[i] = r.mask[i] || r.ring[i];
        return r;
    }();
    return n;
}

} // namespace

TEST(ProgressiveConsistency, PmErrorAndBiasFallWithPassesAndTheMeanReachesTheReference) {
    ASSERT_EQ(reference().width, 64);
    const Near& n = nearTheCaustic();
    const double refRegion = meanRadiance(reference().pixels, n.mask);
    const double refRing = meanRadiance(reference().pixels, n.ring);
    const WithEarly run = renderWithEarly(progressiveScene("pm", 64, 4000, 400), 16);
    const RenderResult &sixteen = run.early, &many = run.result;
    ASSERT_FALSE(sixteen.image.pixels.empty());
    // The same 64 passes with the starting radius kept: the mean of 1-pass renders.
    const RenderResult kept = progressive("pm", 64, 4000, 400, "1");
    const double e1 =
        onePassRmse([](int seed) { return progressive("pm", 1, 4000, 400, "0.6666667", seed); },
                    n.near, reference());
    const double e16 = rmse(sixteen.image.pixels, reference().pixels, n.near);
    const double e64 = rmse(many.image.pixels, reference().pixels, n.near);
    const double eKept = rmse(kept.image.pixels, reference().pixels, n.near);
    const double region = meanRadiance(many.image.pixels, n.mask) / refRegion;
    const double ringShrunk = meanRadiance(many.image.pixels, n.ring) / refRing - 1;
    const double ringKept = meanRadiance(kept.image.pixels, n.ring) / refRing - 1;
    std::printf("pm: RMSE near the caustic: 1 pass %.4f, 16 passes %.4f, 64 passes %.4f (radius "
                "kept: %.4f); caustic mean / reference at 64 passes %.4f; light spread into the "
                "surround at 64 passes %+.2f%% (radius kept: %+.2f%%)\n",
                e1, e16, e64, eKept, region, 100 * ringShrunk, 100 * ringKept);
    EXPECT_LE(e16, 0.5 * e1);
    EXPECT_LT(e64, e16);
    EXPECT_NEAR(region, 1.0, 0.01);
    // The kept radius is measurably biased (its surround holds the caustic's blur) and converges
    // to that bias; the shrinking one has lost most of it.
    EXPECT_GT(ringKept, 0.03);
    EXPECT_LT(std::abs(ringShrunk), 0.5 * ringKept);
    EXPECT_LT(e64, eKept);
    EXPECT_EQ(many.stats.number("image", "nan_inf_pixels"), 0);
}

// gpm over passes, with each beam carried from pass to pass (its merged history and its boundary
// grown from every pass's photons) and with every pass's boundaries drawn anew. Carried, gpm
// converges as pm does; redrawn, the light each pass's boundaries cut off stays lost.
TEST(ProgressiveConsistency, GpmCarriedBeamsConvergeWhereRedrawnOnesKeepTheirBias) {
    const Near& n = nearTheCaustic();
    const double refRegion = meanRadiance(reference().pixels, n.mask);
    auto scene = [](uint32_t passes, bool carry, int seed = 3) {
        return parseOrDie(glassSphereScene(
            "integrator: gpm, width: 64, height: 64, spp: 4, max_depth: 10, seed: " +
            std::to_string(seed) + ", passes: " + std::to_string(passes) +
            ", aovs: [caustic], photons: {caustic: 4000, global: 20000, nearest: 400}, "
            "grouping: {carry_beams: " +
            (carry ? "true" : "false") + "}"));
    };
    auto run = [&](uint32_t passes, bool carry, int seed = 3) {
        return render(scene(passes, carry, seed));
    };
    const WithEarly carried = renderWithEarly(scene(64, true), 16);
    const RenderResult &sixteen = carried.early, &many = carried.result;
    ASSERT_FALSE(sixteen.image.pixels.empty());
    const RenderResult redrawn = run(64, false);
    const double e1 =
        onePassRmse([&](int seed) { return run(1, true, seed); }, n.near, reference());
    const double e16 = rmse(sixteen.image.pixels, reference().pixels, n.near);
    const double e64 = rmse(many.image.pixels, reference().pixels, n.near);
    const double eRedrawn = rmse(redrawn.image.pixels, reference().pixels, n.near);
    const double region = meanRadiance(many.image.pixels, n.mask) / refRegion;
    const double regionRedrawn = meanRadiance(redrawn.image.pixels, n.mask) / refRegion;
    std::printf("gpm: RMSE near the caustic: 1 pass %.4f, 16 passes %.4f, 64 passes %.4f "
                "(boundaries redrawn: %.4f); caustic mean / reference at 64 passes %.4f "
                "(redrawn: %.4f); dropped flux in the last pass %.2f%% (redrawn: %.2f%%)\n",
                e1, e16, e64, eRedrawn, region, regionRedrawn,
                many.stats.number("grouping", "caustic_dropped_flux_share"),
                redrawn.stats.number("grouping", "caustic_dropped_flux_share"));
    // gpm's grouped estimate keeps more bias at 16 passes than pm's: 0.49-0.53 of one pass's
    // error measured over two random streams, so the bound is 0.6.
    EXPECT_LE(e16, 0.6 * e1);
    EXPECT_LT(e64, e16);
    EXPECT_NEAR(region, 1.0, 0.01);
    EXPECT_LT(e64, eRedrawn);
    EXPECT_GT(std::abs(regionRedrawn - 1), 2 * std::abs(region - 1));
    EXPECT_EQ(many.stats.number("image", "nan_inf_pixels"), 0);
}

// The estimated error (pixel variance across passes / passes) against the true error of the same
// render: the same scene with 16x the passes stands in for the truth.
TEST(ProgressiveConsistency, EstimatedErrorTracksTheTrueError) {
    for (const char* integrator : {"pt", "pm"}) {
        const SceneDesc d =
            parseOrDie(glassSphereScene(std::string("integrator: ") + integrator +
                                        ", width: 32, height: 32, spp: 2, seed: 9, passes: 256, "
                                        "photons: {caustic: 4000, global: 8000, nearest: 50}"));
        const WithEarly run = renderWithEarly(d, 16);
        const RenderResult &r16 = run.early, &r256 = run.result;
        ASSERT_FALSE(r16.image.pixels.empty());
        const std::vector<char> all(r16.image.pixels.size(), 1);
        const double truth = rmse(r16.image.pixels, r256.image.pixels, all);
        // The estimate after pass 16: its row of the convergence table.
        const RenderStats::Table* table = r16.stats.table("convergence");
        ASSERT_TRUE(table && table->rows.size() == 16);
        const double estimate = table->rows.back()[3];
        std::printf("%s: estimated RMSE after 16 passes %.5f, against 256 passes %.5f\n",
                    integrator, estimate, truth);
        EXPECT_GT(estimate, truth / 1.5) << integrator;
        EXPECT_LT(estimate, truth * 1.5) << integrator;
    }
}
