// Issue 5's edge criterion on the round brilliant (scenes/dissertation/fig5_9_brilliant.yaml):
// PM blurs a caustic edge over its k-NN radius, GPM cuts each group at its outline, so GPM's
// edge is the narrower where that radius is wider than the beams' own penumbrae (docs/gpm.md,
// "Edge sharpness against photon count"). Measured as `gpm reproduce` does: the edge-normal width
// of the caustic layer over the floor part of PM's caustic region (floorCausticRegion).
#include "engine/analysis/caustic_region.h"
#include "engine/render.h"
#include "sceneformat/parser.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

using namespace gpm;

namespace {

// The full-size brilliant at 2 spp with 50k caustic photons and no global map (the caustic
// layer does not read it), its square area light `lightSize` wide.
SceneDesc brilliant(IntegratorKind k, float lightSize) {
    SceneParseResult r =
        parseSceneFile(std::string(GPM_SOURCE_DIR) + "/scenes/dissertation/fig5_9_brilliant.yaml");
    EXPECT_TRUE(r.ok());
    if (!r.ok()) return {};
    SceneDesc d = *r.scene;
    d.render.integrator = k;
    d.render.spp = 2;
    d.render.seed = 1;
    d.render.photons.caustic = 50000;
    d.render.photons.global = 0;
    d.render.aovs = {Aov::Caustic};
    for (LightDesc& l : d.lights)
        if (l.type == LightType::Area) l.size = {lightSize, lightSize, 0.0f};
    return d;
}

struct Edges {
    EdgeNormalWidth pm, gpm;
};
Edges measure(float lightSize) {
    SceneDesc pmDesc = brilliant(IntegratorKind::Pm, lightSize);
    RenderResult pm = render(pmDesc);
    RenderResult gpm = render(brilliant(IntegratorKind::Gpm, lightSize));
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
}
