// Photon mapping against the path tracer on the glass-sphere box (caustic region and whole image),
// bias shrinking with photon count, and a point-light caustic that only pm renders.
#include "pm_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

using namespace gpm;
using namespace gpm::test;

namespace {

constexpr int kRes = 64;

RenderResult renderScene(const std::string& renderKeys, float lightSize = 0.5f) {
    SceneDesc d = parseOrDie(glassSphereScene(renderKeys, lightSize));
    return render(d);
}

std::string pmKeys(uint64_t caustic, uint64_t global, uint32_t spp, uint32_t nearest = 50,
                   const std::string& extra = "") {
    return "integrator: pm, width: " + std::to_string(kRes) + ", height: " + std::to_string(kRes) +
           ", spp: " + std::to_string(spp) +
           ", max_depth: 10, aovs: [caustic], photons: {caustic: " + std::to_string(caustic) +
           ", global: " + std::to_string(global) + ", nearest: " + std::to_string(nearest) + extra +
           "}";
}

std::string ptKeys(uint32_t spp, uint64_t seed) {
    return "integrator: pt, width: " + std::to_string(kRes) + ", height: " + std::to_string(kRes) +
           ", spp: " + std::to_string(spp) + ", max_depth: 10, seed: " + std::to_string(seed);
}

const RenderStats::Effect* findEffect(const RenderStats& s, const std::string& name) {
    for (auto& e : s.effects())
        if (e.name == name) return &e;
    return nullptr;
}

} // namespace

// pm against a converged pt on the glass-sphere box. The pt reference (64x64, 1024 spp, ~5 s):
// two seeds differ by 0.8 % on the caustic region mean and 0.05 % on the image mean, so a 3 %
// tolerance leaves the photon-map bias room while catching a real disagreement (a missing
// caustic is -40 % in the region; missing indirect light is -15 % on the image).
TEST(PmConsistency, AgreesWithPathTracerAndBiasShrinks) {
    RenderResult pt = renderScene(ptKeys(1024, 1));
    const uint64_t counts[3] = {4000, 32000, 256000};
    RenderResult pm[3];
    for (int i = 0; i < 3; ++i) pm[i] = renderScene(pmKeys(counts[i], 100000, 16));
    const RenderResult& best = pm[2];
    auto mask = causticMask(best.image);
    auto ring = ringAround(mask, 3);
    size_t area = 0;
    for (char m : mask) area += m;
    ASSERT_GE(area, 30u) << "the caustic should cover dozens of pixels";

    double ptRegion = meanRadiance(pt.image.pixels, mask);
    double ptImage = meanRadiance(pt.image.pixels);
    double pmRegion = meanRadiance(best.image.pixels, mask);
    double pmImage = meanRadiance(best.image.pixels);
    std::printf("pt region %.4f image %.4f | pm region %.4f image %.4f\n", ptRegion, ptImage,
                pmRegion, pmImage);
    EXPECT_NEAR(pmRegion / ptRegion, 1.0, 0.03);
    EXPECT_NEAR(pmImage / ptImage, 1.0, 0.03);
    // The caustic is real light, not a rounding of direct light: it is most of the region.
    EXPECT_GT(meanRadiance(best.image.aovs.at("caustic"), mask), 0.3 * pmRegion);

    // Bias shrinks with photon count: per-pixel error against pt over the caustic and its
    // surround falls, and so does the search radius. (The surround's mean is printed, not
    // tested: its change with photon count, 0.3-1 %, is below its pixel noise at 16 spp.)
    std::vector<char> near(mask.size());
    for (size_t i = 0; i < mask.size(); ++i) near[i] = mask[i] || ring[i];
    double err[3], ringMean[3], radius[3];
    for (int i = 0; i < 3; ++i) {
        err[i] = rmse(pm[i].image.pixels, pt.image.pixels, near);
        ringMean[i] = meanRadiance(pm[i].image.pixels, ring);
        radius[i] = pm[i].stats.number("photons", "mean_radius");
        std::printf("pm %llu photons: rmse %.4f ring %.4f mean radius %.4f\n",
                    (unsigned long long)counts[i], err[i], ringMean[i], radius[i]);
        EXPECT_EQ(pm[i].stats.number("counts", "nan_samples"), 0);
    }
    EXPECT_GT(err[0], err[1]);
    EXPECT_GT(err[1], err[2]);
    EXPECT_GT(radius[0], radius[1]);
    EXPECT_GT(radius[1], radius[2]);
}

TEST(PmConsistency, PointLightCausticOnlyPmRenders) {
    std::string keys = "width: 48, height: 48, spp: 4, aovs: [caustic, direct], "
                       "photons: {caustic: 50000, global: 0}";
    RenderResult pm = render(parseOrDie(pointCausticScene("integrator: pm, " + keys)));
    RenderResult pt = render(parseOrDie(pointCausticScene("integrator: pt, " + keys)));
    auto mask = causticMask(pm.image);
    size_t area = 0;
    for (char m : mask) area += m;
    EXPECT_GE(area, 4u);
    double pmRegion = meanRadiance(pm.image.pixels, mask);
    double ptRegion = meanRadiance(pt.image.pixels, mask);
    std::printf("caustic pixels %zu: pm %.4f pt %.4f\n", area, pmRegion, ptRegion);
    EXPECT_GT(pmRegion, 2.0 * ptRegion + 1e-3);
    const RenderStats::Effect* e = findEffect(pm.stats, "caustic_map");
    ASSERT_NE(e, nullptr);
    EXPECT_TRUE(e->simulated);
    bool warned = false;
    for (auto& w : pt.stats.warnings())
        if (w.find("caustic") != std::string::npos) warned = true;
    EXPECT_TRUE(warned) << "pt must warn that it cannot render point-light caustics";
}

TEST(PmRender, MapRulesAndStats) {
    // Nothing specular: no caustic map. A lone plane lit by a point light: no global map.
    std::string lonePlane = R"(version: 1
render: {integrator: pm, width: 16, height: 16, spp: 1}
camera: {from: [0, 2, 2], to: [0, 0, 0]}
materials: {floor: {type: matte, color: 0.5}}
lights: [{type: point, position: [0, 1, 0], power: 10}]
objects: [{type: quad, material: floor, vertices: [[-1, 0, -1], [-1, 0, 1], [1, 0, 1], [1, 0, -1]]}]
)";
    RenderResult r = render(parseOrDie(lonePlane));
    const RenderStats::Effect* c = findEffect(r.stats, "caustic_map");
    const RenderStats::Effect* g = findEffect(r.stats, "global_map");
    ASSERT_TRUE(c && g);
    EXPECT_FALSE(c->simulated);
    EXPECT_NE(c->reason.find("no mirror or dielectric"), std::string::npos) << c->reason;
    EXPECT_FALSE(g->simulated);
    EXPECT_NE(g->reason.find("no diffuse-diffuse path"), std::string::npos) << g->reason;
    EXPECT_EQ(r.stats.number("photons", "emitted"), 0);

    // photons.global: 0 and photons.caustic: 0 are honoured and said.
    RenderResult z = render(parseOrDie(glassSphereScene(
        "integrator: pm, width: 16, height: 16, spp: 1, photons: {caustic: 0, global: 0}")));
    EXPECT_EQ(findEffect(z.stats, "caustic_map")->reason, "photons.caustic: 0");
    EXPECT_EQ(findEffect(z.stats, "global_map")->reason, "photons.global: 0");

    // Both maps in the glass-sphere box, with their counts and sizes.
    RenderResult b = render(parseOrDie(glassSphereScene(
        "integrator: pm, width: 16, height: 16, spp: 1, photons: {caustic: 3000, global: 2000}")));
    EXPECT_TRUE(findEffect(b.stats, "caustic_map")->simulated);
    EXPECT_TRUE(findEffect(b.stats, "global_map")->simulated);
    EXPECT_GE(b.stats.number("photons", "caustic_stored"), 3000);
    EXPECT_GE(b.stats.number("photons", "global_stored"), 2000);
    EXPECT_EQ(b.stats.number("photons", "bytes_per_photon"), 32);
    EXPECT_EQ(b.stats.number("memory", "caustic_map_bytes"),
              32 * b.stats.number("photons", "caustic_stored"));
    EXPECT_GT(b.stats.number("photons", "queries"), 0);
    EXPECT_NEAR(b.stats.number("photons", "mean_photons_found"), 50, 1e-9);
    for (const char* k : {"photon_pass_s", "kdtree_build_s", "render_s"})
        EXPECT_NE(b.stats.find("phases", k), nullptr) << k;
}

TEST(PmRender, ImageIdenticalForOneAndTwoThreads) {
    std::string keys = "integrator: pm, width: 24, height: 24, spp: 2, "
                       "photons: {caustic: 5000, global: 5000, final_gather: 4}, threads: ";
    RenderResult a = render(parseOrDie(glassSphereScene(keys + "1")));
    RenderResult b = render(parseOrDie(glassSphereScene(keys + "2")));
    ASSERT_EQ(a.image.pixels.size(), b.image.pixels.size());
    EXPECT_EQ(0, std::memcmp(a.image.pixels.data(), b.image.pixels.data(),
                             a.image.pixels.size() * sizeof(Vec3f)));
    EXPECT_TRUE(findEffect(a.stats, "final_gather")->simulated);
}

TEST(PmRender, FinalGatherAgreesWithDirectGlobalReading) {
    // Soft indirect read from the global map directly, or by final gathering (64 rays): the two
    // estimate the same light, so the image means agree closely.
    std::string base = "integrator: pm, width: 32, height: 32, spp: 4, ";
    RenderResult direct =
        render(parseOrDie(glassSphereScene(base + "photons: {caustic: 20000, global: 50000}")));
    RenderResult gather = render(parseOrDie(
        glassSphereScene(base + "photons: {caustic: 20000, global: 50000, final_gather: 32}")));
    double a = meanRadiance(direct.image.pixels), b = meanRadiance(gather.image.pixels);
    std::printf("image mean: global read directly %.4f, final gather %.4f\n", a, b);
    EXPECT_NEAR(b / a, 1.0, 0.03);
}

namespace {
// RMSE over all pixels (channel-averaged squares).
double rmseAll(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
    return rmse(a, b, std::vector<char>(a.size(), 1));
}
} // namespace

TEST(PmRender, PixelReuseMatchesPerSampleEstimates) {
    // The glass-sphere box at 8 spp, both maps read directly (no final gather, so every photon
    // query is a cacheable estimate). Same seed: the camera paths and the photon maps are the
    // same, only reused samples see a neighbour's estimate instead of their own.
    const std::string keys =
        "integrator: pm, width: 64, height: 64, spp: 8, max_depth: 8, aovs: [caustic, indirect], "
        "photons: {caustic: 10000, global: 5000, nearest: 50}, seed: ";
    auto renderWith = [&](float reuse, uint64_t seed) {
        SceneDesc d = parseOrDie(glassSphereScene(keys + std::to_string(seed)));
        d.render.photons.pixelReuse = reuse;
        return render(d);
    };
    RenderResult off = renderWith(0.0f, 3), on = renderWith(0.1f, 3), other = renderWith(0.0f, 4);
    const double offQueries = off.stats.number("photons", "queries");
    const double onQueries = on.stats.number("photons", "queries");
    const double onReused = on.stats.number("photons", "reused_estimates");
    EXPECT_EQ(off.stats.number("photons", "reused_estimates"), 0);
    EXPECT_EQ(off.stats.number("photons", "pixel_reuse"), 0);
    EXPECT_NEAR(on.stats.number("photons", "pixel_reuse"), 0.1, 1e-6);
    // Every estimate is either made (a query) or reused: the totals match exactly.
    EXPECT_EQ(onQueries + onReused, offQueries);
    const double share = onReused / offQueries;
    EXPECT_GT(share, 0.5);

    const double meanOff = meanRadiance(off.image.pixels), meanOn = meanRadiance(on.image.pixels);
    const double reuseErr = rmseAll(off.image.pixels, on.image.pixels);
    const double seedErr = rmseAll(off.image.pixels, other.image.pixels);
    std::printf("pixel reuse 0.1: %.0f of %.0f estimates reused (%.1f%%), queries %.0f -> %.0f; "
                "image mean %.5f vs %.5f (%+.3f%%); rmse reuse %.6f, other seed %.6f (%.1f%%)\n",
                onReused, offQueries, 100 * share, offQueries, onQueries, meanOff, meanOn,
                100 * (meanOn / meanOff - 1), reuseErr, seedErr, 100 * reuseErr / seedErr);
    ASSERT_GT(meanOff, 0);
    EXPECT_NEAR(meanOn / meanOff, 1.0, 0.01);
    EXPECT_GT(seedErr, 0);
    EXPECT_LT(reuseErr, 0.25 * seedErr);
    EXPECT_GT(reuseErr, 0) << "reuse changed nothing: the test would not see a wrong estimate";
    // The same on the photon estimates alone (caustic + indirect layers; reuse changes nothing
    // else), where the seed-to-seed difference is the photon maps' noise rather than the
    // direct-light sampling noise that dominates the image's.
    auto photonPart = [](const RenderResult& r) {
        std::vector<Vec3f> px = r.image.aovs.at("caustic");
        const auto& ind = r.image.aovs.at("indirect");
        for (size_t i = 0; i < px.size(); ++i) px[i] += ind[i];
        return px;
    };
    const double photonReuseErr = rmseAll(photonPart(off), photonPart(on));
    const double photonSeedErr = rmseAll(photonPart(off), photonPart(other));
    std::printf("photon layers: rmse reuse %.6f, other seed %.6f (%.1f%%)\n", photonReuseErr,
                photonSeedErr, 100 * photonReuseErr / photonSeedErr);
    // Sharing over the whole radius (the maximum) moves the photon layers further (measured:
    // about 20 % of the seed difference); 0.1 stays well below that.
    RenderResult full = renderWith(1.0f, 3);
    const double fullErr = rmseAll(photonPart(off), photonPart(full));
    std::printf("pixel reuse 1: %.1f%% reused; photon layers rmse %.6f (%.1f%% of other seed)\n",
                100 * full.stats.number("photons", "reused_estimates") / offQueries, fullErr,
                100 * fullErr / photonSeedErr);
    EXPECT_LT(photonReuseErr, 0.1 * photonSeedErr);
    EXPECT_GT(fullErr, photonReuseErr);
    for (const RenderResult* r : {&off, &on, &full})
        EXPECT_EQ(r->stats.number("counts", "nan_samples"), 0);

    // One sample per pixel: nothing to share, whatever the setting.
    SceneDesc one = parseOrDie(glassSphereScene(
        "integrator: pm, width: 24, height: 24, spp: 1, photons: {caustic: 5000, global: 5000}"));
    one.render.photons.pixelReuse = 0.5f;
    RenderResult r1 = render(one);
    EXPECT_GT(r1.stats.number("photons", "queries"), 0);
    EXPECT_EQ(r1.stats.number("photons", "reused_estimates"), 0);
    EXPECT_EQ(r1.stats.number("photons", "pixel_reuse"), 0);
}

TEST(RenderPasses, AlternatedBandsRenderWhatOneRenderDoes) {
    // timeRenderPasses (the benchmarks' fair pm/gpm ratio) prepares each integrator once and
    // renders in bands of tile rows, alternating: every band must render what a whole render
    // does there, bit for bit, and every round be timed. 40 rows are three tile rows (16, 16, 8).
    const std::string keys = "width: 24, height: 40, spp: 4, max_depth: 8, "
                             "photons: {caustic: 8000, global: 4000, nearest: 20}";
    SceneDesc d = parseOrDie(glassSphereScene("integrator: pm, " + keys));
    const std::vector<IntegratorKind> kinds = {IntegratorKind::Pm, IntegratorKind::Gpm};
    std::vector<RenderPassTimes> t = timeRenderPasses(d, kinds, 2, 3);
    ASSERT_EQ(t.size(), 2u);
    for (size_t i = 0; i < kinds.size(); ++i) {
        SceneDesc one = d;
        one.render.integrator = kinds[i];
        RenderResult whole = render(one);
        EXPECT_EQ(t[i].integrator, kinds[i]);
        ASSERT_EQ(t[i].wallSeconds.size(), 2u);
        ASSERT_EQ(t[i].cpuSeconds.size(), 2u);
        for (double s : t[i].wallSeconds) EXPECT_GT(s, 0);
        EXPECT_EQ(t[i].prepare.number("photons", "caustic_stored"),
                  whole.stats.number("photons", "caustic_stored"));
        EXPECT_EQ(t[i].queries, whole.stats.number("photons", "queries"));
        EXPECT_EQ(t[i].reused, whole.stats.number("photons", "reused_estimates"));
        ASSERT_EQ(t[i].image.pixels.size(), whole.image.pixels.size());
        EXPECT_EQ(0, std::memcmp(t[i].image.pixels.data(), whole.image.pixels.data(),
                                 whole.image.pixels.size() * sizeof(Vec3f)))
            << toString(kinds[i]);
        EXPECT_GT(meanRadiance(whole.image.pixels), 0);
    }
    // The two integrators trace the same photons (one seed).
    EXPECT_EQ(t[0].prepare.number("photons", "emitted"), t[1].prepare.number("photons", "emitted"));
    // Path tracing has no photon pass to prepare.
    EXPECT_THROW(timeRenderPasses(d, {IntegratorKind::Pt}, 1), std::invalid_argument);
}
