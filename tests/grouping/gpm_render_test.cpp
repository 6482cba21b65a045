// End-to-end gpm renders (small): the light-leakage scene (figs. 5.7/5.8), the glass-sphere
// caustic against pm, Table 5.1 stats, thread-count determinism.
#include "engine/render.h"
#include "sceneformat/parser.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

using namespace gpm;

namespace {
SceneDesc parse(const std::string& yaml) {
    SceneParseResult r = parseSceneText(yaml, "gpm_test.yaml", ".");
    std::string errors;
    for (auto& e : r.errors) errors += e.format() + "\n";
    EXPECT_TRUE(r.ok()) << errors;
    return r.ok() ? *r.scene : SceneDesc{};
}

// Two rooms split by a zero-thickness wall at x = 0; the only light is in the left room (the
// cool right-room light of fig. 5.8 is left out so the right room must be black).
std::string twoRooms(const std::string& integrator, uint32_t nearest) {
    return R"(version: 1
name: leak
render: {integrator: )" +
           integrator + R"(, width: 64, height: 32, spp: 2, max_depth: 6,
         photons: {caustic: 5000, global: 30000, nearest: )" +
           std::to_string(nearest) + R"(},
         grouping: {maps: [caustic, global]}, aovs: [indirect, caustic]}
camera: {from: [0, 1, 4.6], to: [0, 1, 0], up: [0, 1, 0], fov: 30}
materials:
  wall: {type: matte, color: 0.5}
  mirror: {type: mirror, color: 0.95}
lights:
  - {type: area, center: [-1, 1.99, 0], size: [0.5, 0.5], normal: [0, -1, 0], color: 1, power: 40}
objects:
  - {type: quad, material: wall, vertices: [[-2, 0, -1], [-2, 0, 1], [2, 0, 1], [2, 0, -1]]}
  - {type: quad, material: wall, vertices: [[-2, 2, -1], [2, 2, -1], [2, 2, 1], [-2, 2, 1]]}
  - {type: quad, material: wall, vertices: [[-2, 0, -1], [2, 0, -1], [2, 2, -1], [-2, 2, -1]]}
  - {type: quad, material: mirror, vertices: [[-2, 0, -1], [-2, 2, -1], [-2, 2, 1], [-2, 0, 1]]}
  - {type: quad, material: wall, vertices: [[2, 0, -1], [2, 0, 1], [2, 2, 1], [2, 2, -1]]}
  - {type: quad, material: wall, vertices: [[0, 0, -1], [0, 0, 1], [0, 2, 1], [0, 2, -1]]}
)";
}

std::string glassSphere(const std::string& integrator, const std::string& extra = "") {
    return R"(version: 1
name: sphere
render: {integrator: )" +
           integrator + R"(, width: 48, height: 48, spp: 2, max_depth: 8,
         photons: {caustic: 30000, global: 0, nearest: 50}, aovs: [caustic, groups])" +
           extra + R"(}
camera: {from: [0, 1.7, 3.0], to: [0.25, 0.15, 0], up: [0, 1, 0], fov: 40}
materials:
  wall: {type: matte, color: 0.5}
  glass: {type: dielectric, ior: 1.5}
lights:
  - {type: area, center: [-0.6, 1.99, 0], size: [0.5, 0.5], normal: [0, -1, 0], color: 1, power: 40}
objects:
  - {type: quad, material: wall, vertices: [[-1, 0, -1], [-1, 0, 1], [1, 0, 1], [1, 0, -1]]}
  - {type: quad, material: wall, vertices: [[-1, 2, -1], [1, 2, -1], [1, 2, 1], [-1, 2, 1]]}
  - {type: quad, material: wall, vertices: [[-1, 0, -1], [1, 0, -1], [1, 2, -1], [-1, 2, -1]]}
  - {type: quad, material: wall, vertices: [[-1, 0, -1], [-1, 2, -1], [-1, 2, 1], [-1, 0, 1]]}
  - {type: quad, material: wall, vertices: [[1, 0, -1], [1, 0, 1], [1, 2, 1], [1, 2, -1]]}
  - {type: sphere, material: glass, center: [0, 0.8, 0], radius: 0.3, subdivisions: 3}
)";
}

double meanRegion(const Image& img, const std::vector<Vec3f>& px, int x0, int x1) {
    double s = 0;
    size_t n = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = x0; x < x1; ++x) {
            const Vec3f& v = px[size_t(y) * size_t(img.width) + size_t(x)];
            s += (v.x + v.y + v.z) / 3.0;
            ++n;
        }
    return n ? s / double(n) : 0.0;
}

bool allFinite(const Image& img) {
    for (auto& p : img.pixels)
        if (!isFinite(p)) return false;
    for (auto& [name, layer] : img.aovs)
        for (auto& p : layer)
            if (!isFinite(p)) return false;
    return true;
}
} // namespace

TEST(GpmRender, NoLightLeaksThroughAZeroThicknessWall) {
    RenderResult pm = render(parse(twoRooms("pm", 500)));
    RenderResult gp = render(parse(twoRooms("gpm", 500)));
    ASSERT_TRUE(allFinite(gp.image));
    const int W = pm.image.width;
    // The right room: image columns right of the wall's projection (x = 0 at the centre), with a
    // margin for the wall's edge pixels.
    double pmRight = meanRegion(pm.image, pm.image.pixels, W / 2 + 2, W);
    double gpRight = meanRegion(gp.image, gp.image.pixels, W / 2 + 2, W);
    double pmLeft = meanRegion(pm.image, pm.image.pixels, 0, W / 2 - 2);
    double gpLeft = meanRegion(gp.image, gp.image.pixels, 0, W / 2 - 2);
    std::printf("right room: pm %.5f gpm %.6f; left room: pm %.4f gpm %.4f\n", pmRight, gpRight,
                pmLeft, gpLeft);
    // pm with N = 500 leaks visibly: 2e-3 linear is about 15/255 after sRGB encoding.
    EXPECT_GT(pmRight, 2e-3);
    EXPECT_LT(gpRight, 0.01 * pmRight); // gpm: the right room stays black
    EXPECT_GT(gpLeft, 0.5 * pmLeft);    // while the left room is lit alike
    EXPECT_LT(gpLeft, 1.5 * pmLeft);
    EXPECT_GT(gp.stats.number("grouping", "global_valid_groups"), 0);
}

TEST(GpmRender, GlassSphereCausticStatsAndDeterminism) {
    RenderResult pm = render(parse(glassSphere("pm")));
    SceneDesc d = parse(glassSphere("gpm", ", threads: 2"));
    RenderResult gp = render(d);
    ASSERT_TRUE(allFinite(gp.image));
    const auto& cpm = pm.image.aovs.at("caustic");
    const auto& cgp = gp.image.aovs.at("caustic");
    double mpm = meanRegion(pm.image, cpm, 0, pm.image.width);
    double mgp = meanRegion(gp.image, cgp, 0, gp.image.width);
    std::printf("mean caustic: pm %.5f gpm %.5f; valid share %.1f%%, rounds %.0f, dropped %.1f%%\n",
                mpm, mgp, gp.stats.number("grouping", "caustic_valid_photon_share"),
                gp.stats.number("grouping", "merge_rounds"),
                gp.stats.number("grouping", "caustic_dropped_flux_share"));
    std::printf("mean coverage %.4f, clamped %.2f%%\n",
                gp.stats.number("grouping", "caustic_mean_coverage"),
                gp.stats.number("grouping", "caustic_coverage_clamped_share"));
    ASSERT_GT(mpm, 0);
    EXPECT_GT(mgp, 0.5 * mpm); // the grouped map carries the caustic's energy (minus noise)
    EXPECT_LT(mgp, 1.5 * mpm);
    // Table 5.1 columns and the grouping stats are present.
    for (const char* k : {"photon_pass_s", "cluster_s", "merge_s", "render_s"})
        EXPECT_NE(gp.stats.find("phases", k), nullptr) << k;
    EXPECT_GE(gp.stats.number("grouping", "caustic_valid_photon_share"), 0.0);
    EXPECT_NE(gp.stats.find("grouping", "caustic_lod_csv"), nullptr);
    EXPECT_GT(gp.stats.number("grouping", "caustic_queries"), 0);
    EXPECT_TRUE(gp.image.aovs.count("groups"));
    // Same image for any thread count.
    d.render.threads = 1;
    RenderResult one = render(d);
    ASSERT_EQ(one.image.pixels.size(), gp.image.pixels.size());
    size_t differ = 0;
    for (size_t i = 0; i < one.image.pixels.size(); ++i)
        differ += !(one.image.pixels[i] == gp.image.pixels[i]);
    EXPECT_EQ(differ, 0u);
}

// Manual experiment (not in the suite): the dissertation's scenes at reduced resolution, printing
// Table 5.1's columns and the LOD curve. Run with --gtest_also_run_disabled_tests
// --gtest_filter='GpmExperiments.*'.
TEST(GpmExperiments, DISABLED_Table51AndLodCurves) {
    for (const char* file :
         {"glass_sphere.yaml", "bunny.yaml", "two_rooms.yaml", "brilliant.yaml"}) {
        SceneParseResult r = parseSceneFile(std::string(GPM_SOURCE_DIR) + "/scenes/" + file);
        if (!r.ok()) {
            std::printf("%s: does not parse\n", file);
            continue;
        }
        SceneDesc d = *r.scene;
        d.render.width = 128;
        d.render.height =
            std::max(32u, uint32_t(128.0 * r.scene->render.height / r.scene->render.width));
        d.render.spp = 2;
        for (IntegratorKind k : {IntegratorKind::Pm, IntegratorKind::Gpm}) {
            d.render.integrator = k;
            RenderResult res = render(d);
            const RenderStats& s = res.stats;
            std::printf("%-18s %-3s cluster %.3f s, merge %.3f s (%g rounds), photon pass %.2f s, "
                        "render %.2f s; valid %.1f%%, dropped flux %.1f%%, groups %g\n",
                        file, toString(k), s.number("phases", "cluster_s"),
                        s.number("phases", "merge_s"), s.number("grouping", "merge_rounds"),
                        s.number("phases", "photon_pass_s"), s.number("phases", "render_s"),
                        s.number("grouping", "caustic_valid_photon_share"),
                        s.number("grouping", "caustic_dropped_flux_share"),
                        s.number("grouping", "caustic_groups"));
            if (k == IntegratorKind::Gpm)
                if (auto* e = s.find("grouping", "caustic_lod_csv"))
                    std::printf("%s", std::get<std::string>(e->value).c_str());
        }
    }
}

TEST(GpmRender, PixelReuseKeepsTheLeakAtZero) {
    // The two rooms at 4 spp, both maps grouped: sharing estimates among a pixel's samples (up to
    // the whole radius, the maximum) must not carry the left room's light across the wall; the
    // floor, ceiling and back wall are single facets spanning both rooms, so only the region key
    // (the struck groups) keeps a right-room sample from a left-room estimate.
    SceneDesc d = parse(twoRooms("gpm", 500));
    d.render.spp = 4;
    double leftOff = 0;
    for (float reuse : {0.0f, 0.1f, 1.0f}) {
        SCOPED_TRACE(reuse);
        d.render.photons.pixelReuse = reuse;
        RenderResult r = render(d);
        ASSERT_TRUE(allFinite(r.image));
        const int W = r.image.width;
        // The right room as in NoLightLeaksThroughAZeroThicknessWall: every value exactly 0.
        float peak = 0;
        for (const std::vector<Vec3f>* layer :
             {&r.image.pixels, &r.image.aovs.at("indirect"), &r.image.aovs.at("caustic")})
            for (int y = 0; y < r.image.height; ++y)
                for (int x = W / 2 + 2; x < W; ++x) {
                    const Vec3f& v = (*layer)[size_t(y) * size_t(W) + size_t(x)];
                    peak = std::max({peak, v.x, v.y, v.z});
                }
        const double left = meanRegion(r.image, r.image.pixels, 0, W / 2 - 2);
        const double reused = r.stats.number("photons", "reused_estimates");
        std::printf("pixel_reuse %.1f: reused %.0f of %.0f estimates; right room peak %g, left "
                    "room mean %.4f\n",
                    reuse, reused, reused + r.stats.number("photons", "queries"), peak, left);
        EXPECT_EQ(peak, 0.0f);
        if (reuse == 0) {
            EXPECT_EQ(reused, 0);
            leftOff = left;
        } else {
            EXPECT_GT(reused, 0);
        }
        EXPECT_GT(left, 0.1); // the lit room is lit
        EXPECT_NEAR(left / leftOff, 1.0, 0.01);
    }
}
