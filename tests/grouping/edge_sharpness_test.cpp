// Issue 5's edge criterion on the round brilliant (scenes/dissertation/fig5_9_brilliant.yaml):
// PM blurs a caustic edge over its k-NN radius, GPM cuts each group at its outline, so GPM's
// edge is the narrower where that radius is wider than the beams' own penumbrae (docs/gpm.md,
// "Edge sharpness against photon count"). Measured as `gpm reproduce` does: the edge-normal width
// of the caustic layer over the floor part of PM's caustic region (floorCausticRegion).
#include "experiments/caustic_region.h"
#include "engine/photon_map/kd_tree.h"
#include "engine/photon_map/photon_tracer.h"
#include "engine/render.h"
#include "engine/scene/scene.h"
#include "sceneformat/parser.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace gpm;

namespace {

// The full-size brilliant at 2 spp with 50k caustic photons and no global map (the caustic
// layer does not read it), its square area light `lightSize` wide.
SceneDesc brilliant(IntegratorKind k, float lightSize, uint32_t caustic = 50000) {
    SceneParseResult r =
        parseSceneFile(std::string(GPM_SOURCE_DIR) + "/scenes/dissertation/fig5_9_brilliant.yaml");
    EXPECT_TRUE(r.ok());
    if (!r.ok()) return {};
    SceneDesc d = *r.scene;
    d.render.integrator = k;
    d.render.spp = 2;
    d.render.seed = 1;
    d.render.photons.caustic = caustic;
    d.render.photons.global = 0;
    d.render.aovs = {Aov::Caustic};
    for (LightDesc& l : d.lights)
        if (l.type == LightType::Area) l.size = {lightSize, lightSize, 0.0f};
    return d;
}

struct Edges {
    EdgeNormalWidth pm, gpm;
};
Edges measure(float lightSize, uint32_t caustic = 50000) {
    SceneDesc pmDesc = brilliant(IntegratorKind::Pm, lightSize, caustic);
    RenderResult pm = render(pmDesc);
    RenderResult gpm = render(brilliant(IntegratorKind::Gpm, lightSize, caustic));
    auto region = floorCausticRegion(pm.image, pmDesc, 3);
    EXPECT_TRUE(region.has_value());
    if (!region) return {};
    auto p = edgeNormalWidth(aovImage(pm.image, "caustic"), &*region);
    auto g = edgeNormalWidth(aovImage(gpm.image, "caustic"), &*region);
    EXPECT_TRUE(p && g);
    if (!p || !g) return {};
    std::printf("light %.2f m, floor region %zu px: PM %.3f +- %.3f px (%zu edges), GPM %.3f +- "
                "%.3f px (%zu edges)\n",
                lightSize, region->count(), p->median, p->stdError, p->edges, g->median,
                g->stdError, g->edges);
    return {*p, *g};
}

double margin(const EdgeNormalWidth& a, const EdgeNormalWidth& b) {
    return 2 * std::hypot(a.stdError, b.stdError);
}

} // namespace

TEST(EdgeSharpness, GpmNarrowerThanPmWhereTheKnnRadiusExceedsThePenumbra) {
    // Three full-size renders: a numerical check, too slow under the sanitizers, whose render
    // path GpmRender.* and CausticFlux.* already run there.
    if (const char* san = std::getenv("GPM_SANITIZED"); san && std::string(san) == "1")
        GTEST_SKIP() << "numerical check; skipped under the sanitizers";
    // A 2 cm light: the beams' penumbrae are narrower than PM's 50-nearest radius at 50k
    // photons. Measured here: PM 3.37 ± 0.15 px, GPM 1.50 ± 0.03 px (gpm reproduce's 16 spp
    // run with the global map: PM 3.35, GPM 1.55).
    Edges small = measure(0.02f);
    EXPECT_LT(small.gpm.median + margin(small.gpm, small.pm), small.pm.median);
    EXPECT_LT(small.gpm.median, 0.75 * small.pm.median);
    // The dissertation's 0.25 m light: each beam's penumbra is wider than that radius, and GPM's
    // edge, cut at outlines that hold the whole penumbra, follows the penumbra, not the photon
    // count. Measured here: GPM 3.41 ± 0.24 px, PM 3.58 ± 0.26 px (as wide as PM's).
    Edges big = measure(0.25f);
    EXPECT_GT(big.gpm.median, small.gpm.median + margin(big.gpm, small.gpm));
    EXPECT_GT(big.gpm.median, 1.5 * small.gpm.median);
    // The scene's own light at 20k photons, where PM's 50-nearest radius (~18 px median) is
    // wider than the penumbra: the criterion, on the round brilliant as it is. Measured
    // here: PM 5.75 ± 0.29 px, GPM 4.40 ± 0.39 px (two combined standard errors: 0.98 px).
    Edges own = measure(0.25f, 20000);
    EXPECT_LT(own.gpm.median + margin(own.gpm, own.pm), own.pm.median);
}

// Manual experiment (not in the suite; --gtest_also_run_disabled_tests
// --gtest_filter='EdgeSharpness.*'): pm's 50-nearest radius on the floor, in pixels, over the floor
// part of pm's caustic region (as measured above, from a 1 spp pm render), at rising photon
// counts under the scene's 0.25 m light: the blur pm adds to an edge, against the penumbra.
TEST(EdgeSharpness, DISABLED_KnnRadiusOnTheFloorInPixels) {
    for (uint64_t n : {20000u, 50000u, 250000u, 1000000u}) {
        SceneDesc d = brilliant(IntegratorKind::Pm, 0.25f);
        d.render.photons.caustic = n;
        d.render.spp = 1;
        RenderResult pm = render(d);
        auto region = floorCausticRegion(pm.image, d, 3);
        ASSERT_TRUE(region.has_value());
        SpectralContext sc;
        sc.mode = ColorMode::Spectral;
        Scene scene(d, sc);
        PhotonTracerSettings st;
        st.causticTarget = n;
        st.maxDepth = d.render.maxDepth;
        st.seed = d.render.seed;
        PhotonPassResult pass = tracePhotons(scene, st, RenderControl{});
        PhotonKdTree tree(pass.caustic.photons);
        const CameraDesc& c = d.camera;
        const int w = pm.image.width, h = pm.image.height;
        Vec3f fwd = normalize(c.to - c.from), right = normalize(cross(fwd, c.up)),
              up = cross(right, fwd);
        float t = std::tan(c.fov * float(M_PI) / 360.0f);
        // The brightest tenth of the region too: edges are measured where the gradient is
        // strongest, in the densest parts, where the k-NN radius is smallest.
        Image caustic = aovImage(pm.image, "caustic");
        std::vector<double> lum;
        for (size_t i = 0; i < caustic.pixels.size(); ++i)
            if (region->inside[i]) lum.push_back(luminance(caustic.pixels[i]));
        std::nth_element(lum.begin(), lum.begin() + lum.size() * 9 / 10, lum.end());
        const double bright = lum[lum.size() * 9 / 10];
        std::vector<double> across, along, acrossBright;
        std::vector<PhotonNeighbor> got;
        for (int y = 0; y < h; y += 3)
            for (int x = 0; x < w; x += 3) {
                if (!region->inside[size_t(y) * w + x]) continue;
                // The pixel centre's ray (projectToPixel inverted) meets the floor y = 0.
                float nx = (x + 0.5f - w * 0.5f) / (h * 0.5f),
                      ny = (h * 0.5f - y - 0.5f) / (h * 0.5f);
                Vec3f dir = fwd + right * (nx * t) + up * (ny * t);
                if (dir.y >= 0) continue;
                Vec3f p = c.from + dir * (-c.from.y / dir.y);
                if (tree.nearest(p, d.render.photons.nearest, INFINITY, got) <
                    d.render.photons.nearest)
                    continue;
                float r = std::sqrt(got[0].d2);
                Vec2f q = projectToPixel(c, w, h, p);
                // The disk's semi-axes on screen: across the view (along `right`, in the floor)
                // and along the floor away from the camera (foreshortened).
                Vec3f away = normalize(Vec3f(fwd.x, 0.0f, fwd.z));
                Vec2f a = projectToPixel(c, w, h, p + right * r),
                      b = projectToPixel(c, w, h, p + away * r);
                across.push_back(std::hypot(a.x - q.x, a.y - q.y));
                if (luminance(caustic.pixels[size_t(y) * w + x]) >= bright)
                    acrossBright.push_back(across.back());
                along.push_back(std::hypot(b.x - q.x, b.y - q.y));
            }
        ASSERT_FALSE(acrossBright.empty());
        auto med = [](std::vector<double> v) {
            std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
            return v[v.size() / 2];
        };
        std::printf("%7llu caustic photons: floor region %zu px, 50-nearest radius median %.2f px "
                    "across, %.2f px along the floor (%zu points); in its brightest tenth %.2f px "
                    "across\n",
                    (unsigned long long)n, region->count(), med(across), med(along), across.size(),
                    med(acrossBright));
    }
}
