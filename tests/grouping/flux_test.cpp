// Flux conservation of the grouped caustic map (issue 5): the caustic irradiance integrated over
// the glass-sphere scene's floor must carry the floor's caustic photon flux, for pm's map and for
// the grouped map (minus the reported dropped share), up to the edge blur at the floor's rim.
#include "engine/grouping/grouped_map.h"
#include "engine/integrators/gpm/gpm_integrator.h"
#include "engine/photon_map/photon_tracer.h"
#include "engine/scene/scene.h"
#include "sceneformat/parser.h"
#include "tests/photon/pm_scenes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <string>

using namespace gpm;

namespace {
struct Traced {
    std::unique_ptr<Scene> scene;
    SceneDesc desc;
    PhotonPassResult pass;
};

Traced traceGlassSphere() {
    Traced t;
    // The scene of GpmRender.GlassSphereCausticStatsAndDeterminism (gpm_render_test.cpp): the
    // photon tests' glass-sphere box with the sphere at 3 subdivisions.
    std::string yaml = test::glassSphereScene(
        "integrator: gpm, width: 48, height: 48, spp: 2, max_depth: 8, "
        "photons: {caustic: 30000, global: 0, nearest: 50}, aovs: [caustic]");
    const size_t at = yaml.find("subdivisions: 4");
    EXPECT_NE(at, std::string::npos);
    if (at != std::string::npos) yaml.replace(at, 15, "subdivisions: 3");
    t.desc = test::parseOrDie(yaml);
    if (t.desc.objects.empty()) return t;
    t.scene = std::make_unique<Scene>(t.desc, SpectralContext{});
    PhotonTracerSettings st;
    st.causticTarget = t.desc.render.photons.caustic;
    st.maxDepth = t.desc.render.maxDepth;
    st.seed = t.desc.render.seed;
    st.recordHistories = true;
    t.pass = tracePhotons(*t.scene, st, RenderControl{});
    return t;
}

bool onFloor(const Photon& ph) {
    return std::abs(ph.position.y) < 1e-4f && ph.incident().y > 0;
}
double grey(const Vec3f& v) {
    return (double(v.x) + double(v.y) + double(v.z)) / 3.0;
}
// The flux (W, grey) of the photons landing on the floor's lit side.
double floorFluxOf(const std::vector<Photon>& photons, float powerScale) {
    double f = 0;
    for (const Photon& ph : photons)
        if (onFloor(ph)) f += grey(ph.relativePower()) * powerScale;
    return f;
}
double groupedFloorFlux(const GroupedPhotonMap& gm) {
    double f = 0;
    for (const PhotonGroup& g : gm.groups()) f += floorFluxOf(g.tree.photons(), gm.powerScale());
    return f;
}
// The grouped map with one setting changed: each large group normalised by its own share.
void buildPerGroup(const Traced& t, const GroupingReport& rep, GroupedPhotonMap& out,
                   bool perGroup = true) {
    std::vector<Vec3f> normals;
    receiverSidedHistories(t.pass.caustic, facetNormals(*t.scene), normals);
    GroupMapSettings ms;
    ms.boundaryM = t.desc.render.grouping.boundaryM;
    ms.perGroupCoverage = perGroup;
    out.build(t.pass.caustic.photons, normals, rep.merge.clustering, t.pass.caustic.powerScale, ms);
}

// Both lookups over one traced caustic map, with the floor's photon flux in each.
struct FluxSetup {
    explicit FluxSetup(const Traced& t)
        : tree(t.pass.caustic.photons), pm(&tree, t.pass.caustic.powerScale) {
        const PhotonMapData& map = t.pass.caustic;
        floorFlux = floorFluxOf(map.photons, map.powerScale);
        rep = buildGroupedMap(map, *t.scene, t.desc.render.grouping, RenderControl{}, gm);
        groupedFloor = groupedFloorFlux(gm);
        es.nearest = t.desc.render.photons.nearest;
    }
    PhotonKdTree tree;
    KdTreeLookup pm;
    GroupedPhotonMap gm;
    GroupingReport rep;
    EstimateSettings es;
    double floorFlux = 0, groupedFloor = 0;
};

// Irradiance (E = π L for albedo 1) integrated over the floor on a res × res grid of cell centres.
// unionCoverage: the estimate from one disk over all struck groups' photons, divided by the
// kernel share covered by the union of their boundaries (gather + kernelCoverage), instead of the
// render path's gatherWeighted.
struct FloorRect {
    float x0 = -1, z0 = -1, size = 2; // a square of the floor plane y = 0
};
double floorIntegral(const PhotonLookup& lookup, const EstimateSettings& es, int res,
                     bool unionCoverage = false, FloorRect rect = {}) {
    const double cell = double(rect.size) / res;
    const Vec3f n(0, 1, 0);
    std::vector<GatheredPhoton> got;
    std::unique_ptr<QueryContext> ctx = lookup.makeContext();
    double sum = 0;
    for (int j = 0; j < res; ++j)
        for (int i = 0; i < res; ++i) {
            Vec3f p(float(rect.x0 + (i + 0.5) * cell), 0.0f, float(rect.z0 + (j + 0.5) * cell));
            RadianceEstimate e;
            if (unionCoverage) {
                lookup.gather(*ctx, p, n, es.nearest, INFINITY, got);
                e = estimateFromPhotons(got, es.nearest, INFINITY, lookup.powerScale(), n,
                                        es.kernel, [](const Vec3f&) { return Vec3f(kInvPi); });
                if (e.used > 0 && e.radius2 > 0)
                    e.radiance =
                        e.radiance / lookup.kernelCoverage(*ctx, p, n, e.radius2, es.kernel);
            } else {
                e = estimateRadianceDiffuse(lookup, *ctx, p, n, Vec3f(1, 1, 1), es);
            }
            sum += grey(e.radiance) * kPi * cell * cell;
        }
    return sum;
}

// Candidate estimators on the grouped map, integrated like floorIntegral: the union gather with
// the coverage of each contributing group (perGroupCoverage), or each struck group estimated alone
// (its own N nearest and coverage) and summed.
double floorIntegralVariant(const GroupedPhotonMap& gm, const EstimateSettings& es, int res,
                            bool separate) {
    std::vector<std::pair<const Photon*, uint32_t>> ranges;
    for (uint32_t g = 0; g < gm.groups().size(); ++g)
        ranges.push_back({gm.groups()[g].tree.photons().data(), g});
    std::sort(ranges.begin(), ranges.end());
    auto groupOf = [&](const Photon* ph) {
        auto it = std::upper_bound(ranges.begin(), ranges.end(), std::make_pair(ph, UINT32_MAX));
        return (it - 1)->second;
    };
    const double cell = 2.0 / res;
    const Vec3f n(0, 1, 0);
    auto bsdf = [](const Vec3f&) { return Vec3f(kInvPi); };
    std::vector<uint32_t> struck;
    std::vector<GatheredPhoton> got, part;
    GroupQueryContext ctx(gm);
    double sum = 0;
    for (int j = 0; j < res; ++j)
        for (int i = 0; i < res; ++i) {
            Vec3f p(float(-1 + (i + 0.5) * cell), 0.0f, float(-1 + (j + 0.5) * cell));
            gm.struckGroupsLinear(p, n, struck);
            if (struck.empty()) continue;
            double L = 0;
            if (separate) {
                for (uint32_t g : struck) {
                    uint32_t one[1] = {g};
                    gm.gatherFromGroupTrees(ctx, one, p, es.nearest, INFINITY, got);
                    RadianceEstimate e = estimateFromPhotons(got, es.nearest, INFINITY,
                                                             gm.powerScale(), n, es.kernel, bsdf);
                    if (e.radius2 > 0)
                        L += grey(e.radiance) / gm.coverageOf(one, p, n, e.radius2, es.kernel);
                }
            } else {
                gm.gatherFromGroupTrees(ctx, struck, p, es.nearest, INFINITY, got);
                RadianceEstimate e = estimateFromPhotons(got, es.nearest, INFINITY, gm.powerScale(),
                                                         n, es.kernel, bsdf);
                if (!(e.radius2 > 0)) continue;
                for (uint32_t g : struck) {
                    part.clear();
                    for (auto& x : got)
                        if (groupOf(x.photon) == g) part.push_back(x);
                    if (part.empty()) continue;
                    // The same disk as the union's: the kernel over radius² e.radius2.
                    double s = 0;
                    bool exhausted = got.size() < es.nearest;
                    for (auto& x : part) {
                        float w = kernelWeight(es.kernel, x.d2, e.radius2);
                        if (exhausted && !(x.d2 < e.radius2)) w = 1.0f / (kPi * e.radius2);
                        s += grey(x.photon->relativePower()) * w;
                    }
                    uint32_t one[1] = {g};
                    L += s * kInvPi * gm.powerScale() /
                         gm.coverageOf(one, p, n, e.radius2, es.kernel);
                }
            }
            sum += L * kPi * cell * cell;
        }
    return sum;
}
} // namespace

// Manual measurement (run with --gtest_also_run_disabled_tests): where the grouped map's flux goes.
TEST(CausticFlux, DISABLED_GlassSphereBreakdown) {
    Traced t = traceGlassSphere();
    ASSERT_TRUE(t.scene);
    const PhotonMapData& map = t.pass.caustic;
    const double floorFlux = floorFluxOf(map.photons, map.powerScale);
    PhotonKdTree tree(map.photons);
    KdTreeLookup pm(&tree, map.powerScale);
    GroupedPhotonMap gm;
    GroupingReport rep =
        buildGroupedMap(map, *t.scene, t.desc.render.grouping, RenderControl{}, gm);
    EstimateSettings es;
    es.nearest = t.desc.render.photons.nearest;
    double groupedFloor = 0, ownOutside = 0, ownOutsideFlux = 0;
    size_t floorGroups = 0;
    std::map<int, int> bySize; // log2 size -> groups
    for (uint32_t g = 0; g < gm.groups().size(); ++g) {
        const PhotonGroup& grp = gm.groups()[g];
        bool floor = false;
        std::vector<uint32_t> struck;
        for (const Photon& ph : grp.tree.photons()) {
            if (!onFloor(ph)) continue;
            floor = true;
            double f = grey(ph.relativePower()) * map.powerScale;
            groupedFloor += f;
            gm.struckGroupsLinear(ph.position, grp.normal, struck);
            if (std::find(struck.begin(), struck.end(), g) == struck.end())
                ++ownOutside, ownOutsideFlux += f;
        }
        if (floor) {
            ++floorGroups;
            int b = int(std::log2(double(grp.tree.size())));
            ++bySize[b];
        }
    }
    std::printf("photons %zu, on floor flux %.5f, grouped on floor %.5f (%.2f%%), dropped share "
                "%.2f%%, floor groups %zu\n",
                map.photons.size(), floorFlux, groupedFloor, 100 * groupedFloor / floorFlux,
                100 * rep.droppedFluxShare, floorGroups);
    std::printf(
        "grouped photons outside their own group's accept test: %.0f (%.3f%% of floor flux)\n",
        ownOutside, 100 * ownOutsideFlux / floorFlux);
    for (auto& [b, v] : bySize)
        std::printf("  groups of %d..%d photons: %d\n", 1 << b, (2 << b) - 1, v);
    // Per group alone: its own estimate integrated over its own boundary (64 x 64 over its box),
    // against its flux, by size.
    std::map<int, std::array<double, 4>> ratio; // log2 size -> flux, integral, literal, groups
    std::vector<GatheredPhoton> got;
    GroupQueryContext ctx(gm);
    for (uint32_t g = 0; g < gm.groups().size(); ++g) {
        const PhotonGroup& grp = gm.groups()[g];
        const auto& phs = grp.tree.photons();
        if (phs.empty() || !onFloor(phs[0])) continue;
        float x0 = 1e9f, x1 = -1e9f, z0 = 1e9f, z1 = -1e9f;
        double f = 0;
        for (const Photon& ph : phs) {
            x0 = std::min(x0, ph.position.x), x1 = std::max(x1, ph.position.x);
            z0 = std::min(z0, ph.position.z), z1 = std::max(z1, ph.position.z);
            f += grey(ph.relativePower()) * map.powerScale;
        }
        const int R = 64;
        double dx = (x1 - x0) / R, dz = (z1 - z0) / R, sum = 0, lit = 0;
        uint32_t one[1] = {g};
        for (int j = 0; j < R; ++j)
            for (int i = 0; i < R; ++i) {
                Vec3f p(x0 + float((i + 0.5) * dx), 0.0f, z0 + float((j + 0.5) * dz));
                if (!grp.boundary.contains(p)) continue;
                gm.gatherFrom(ctx, one, p, es.nearest, INFINITY, got);
                RadianceEstimate e =
                    estimateFromPhotons(got, es.nearest, INFINITY, gm.powerScale(), Vec3f(0, 1, 0),
                                        es.kernel, [](const Vec3f&) { return Vec3f(kInvPi); });
                if (e.radius2 <= 0) continue;
                float cov = gm.coverageOf(one, p, Vec3f(0, 1, 0), e.radius2, es.kernel);
                lit += grey(e.radiance) * kPi * dx * dz;
                sum += grey(e.radiance) / cov * kPi * dx * dz;
            }
        int b = int(std::log2(double(phs.size())));
        auto& r = ratio[b];
        r[0] += f, r[1] += sum, r[2] += lit, r[3] += 1;
    }
    for (auto& [b, r] : ratio)
        std::printf(
            "  size %4d..%4d: %3.0f groups, flux %.4f, own integral %.2f%% (literal %.2f%%)\n",
            1 << b, (2 << b) - 1, r[3], r[0], 100 * r[1] / r[0], 100 * r[2] / r[0]);
    {
        const double unionShare = floorIntegral(gm, es, 200, /*unionCoverage=*/true);
        const double a = floorIntegralVariant(gm, es, 200, false);
        const double b = floorIntegralVariant(gm, es, 200, true);
        std::printf("res 200, share of the grouped floor flux: one disk + the union's coverage "
                    "%.2f%%; one disk + each group's coverage %.2f%%; each group alone, summed "
                    "%.2f%%\n",
                    100 * unionShare / groupedFloor, 100 * a / groupedFloor,
                    100 * b / groupedFloor);
        // The same map with the large groups normalised by their union's share.
        GroupedPhotonMap g2;
        buildPerGroup(t, rep, g2, false);
        std::printf("as rendered with the union's share (perGroupCoverage off): %.2f%%\n",
                    100 * floorIntegral(g2, es, 200) / groupedFloor);
        // Where the union hides a group's edge: floor points struck by more than one group.
        size_t struckPts = 0, multi = 0;
        std::vector<uint32_t> st;
        for (int j2 = 0; j2 < 200; ++j2)
            for (int i2 = 0; i2 < 200; ++i2) {
                gm.struckGroupsLinear(Vec3f(-1 + (i2 + 0.5f) * 0.01f, 0, -1 + (j2 + 0.5f) * 0.01f),
                                      Vec3f(0, 1, 0), st);
                struckPts += !st.empty(), multi += st.size() > 1;
            }
        std::printf("floor points struck: %zu, by more than one group: %.1f%%\n", struckPts,
                    100.0 * double(multi) / double(std::max<size_t>(1, struckPts)));
    }
    for (int res : {200, 400}) {
        double ip = floorIntegral(pm, es, res), ig = floorIntegral(gm, es, res);
        std::printf("res %d: integral pm %.5f (%.2f%% of floor flux), gpm %.5f (%.2f%%, %.2f%% of "
                    "grouped)\n",
                    res, ip, 100 * ip / floorFlux, ig, 100 * ig / floorFlux,
                    100 * ig / groupedFloor);
    }
}

// The grouped caustic integrated over the floor keeps the floor's grouped photon flux, and matches
// pm's integral but for the dropped share. pm's own integral checks the harness (an unbiased
// estimator up to edge blur). The estimate from one disk over all struck groups, divided by the
// union's coverage, is measured too: it loses the flux of small groups lying inside larger ones
// (they share the larger group's disk), so the harness can tell the two apart (docs/gpm.md,
// decision 8).
TEST(CausticFlux, GroupedFloorIntegralKeepsTheFlux) {
    Traced t = traceGlassSphere();
    ASSERT_TRUE(t.scene);
    FluxSetup f(t);
    ASSERT_GT(f.floorFlux, 0);
    const double ip = floorIntegral(f.pm, f.es, 200), ig = floorIntegral(f.gm, f.es, 200);
    const double unionShare = floorIntegral(f.gm, f.es, 200, true);
    const double expected = ip * (1 - f.rep.droppedFluxShare);
    std::printf("floor flux %.4f (grouped %.4f, dropped %.2f%%); integral pm %.4f, gpm %.4f "
                "(%.2f%% of pm minus dropped; union coverage %.2f%%)\n",
                f.floorFlux, f.groupedFloor, 100 * f.rep.droppedFluxShare, ip, ig,
                100 * ig / expected, 100 * unionShare / expected);
    EXPECT_NEAR(ip / f.floorFlux, 1.0, 0.02);
    // The union's coverage keeps about 79 % here: the harness sees the small groups' lost flux.
    EXPECT_LT(unionShare / f.groupedFloor, 0.85);
    // The render path's estimate keeps about 99.4 % of pm's integral minus the dropped share.
    EXPECT_GT(ig / f.groupedFloor, 0.975);
    EXPECT_LT(ig / f.groupedFloor, 1.03);
    EXPECT_GT(ig / expected, 0.975);
    EXPECT_LT(ig / expected, 1.03);
    // The large groups by the union's share (GroupMapSettings::perGroupCoverage off) lose the
    // edges of large groups lying inside other large groups.
    GroupedPhotonMap gu;
    buildPerGroup(t, f.rep, gu, false);
    const double iu = floorIntegral(gu, f.es, 200);
    std::printf("union share for large groups: gpm %.4f (%.2f%% of pm minus dropped)\n", iu,
                100 * iu / expected);
    EXPECT_LT(iu, ig - 0.02 * expected);
}

// The exact kernel share of a disk holding a whole boundary (from the boundary's moments) against
// a brute-force integral over its outline, on the traced groups of the glass-sphere scene.
TEST(CausticFlux, ExactShareOfAWholeBoundaryMatchesBruteForce) {
    Traced t = traceGlassSphere();
    ASSERT_TRUE(t.scene);
    GroupedPhotonMap gm;
    buildGroupedMap(t.pass.caustic, *t.scene, t.desc.render.grouping, RenderControl{}, gm);
    size_t checked = 0;
    for (uint32_t g = 0; g < gm.groups().size() && checked < 40; g += 7) {
        const PhotonGroup& grp = gm.groups()[g];
        if (grp.boundary.kind() != GroupBoundary::Kind::Polygon) continue;
        const BoundaryPlane& pl = grp.boundary.plane();
        const std::vector<Vec2f> loop = grp.boundary.outline();
        // A point off C, and a disk just holding the outline.
        const Vec2f q{0.3f * grp.outlineReach, -0.2f * grp.outlineReach};
        const Vec3f p = pl.origin + pl.u * q.x + pl.v * q.y;
        float reach = 0;
        for (const Vec2f& v : loop) reach = std::max(reach, std::sqrt(dot(v - q, v - q)));
        const float r2 = 1.1f * reach * reach;
        for (KernelKind k : {KernelKind::Box, KernelKind::Epanechnikov, KernelKind::Silverman}) {
            const float exact = gm.groupCoverage(g, p, grp.normal, r2, k, -1, true);
            const int R = 600; // 300 left a 1.4 % quadrature error on small polygons
            const double h = 2.0 * reach / R;
            double brute = 0;
            for (int j = 0; j < R; ++j)
                for (int i = 0; i < R; ++i) {
                    Vec2f y{float(q.x - reach + (i + 0.5) * h), float(q.y - reach + (j + 0.5) * h)};
                    if (pointInPolygonWinding(loop, y))
                        brute += kernelWeight(k, dot(y - q, y - q), r2) * h * h;
                }
            ASSERT_NEAR(exact, brute, 0.01 * brute + 1e-4) << "group " << g << " kernel " << int(k);
        }
        ++checked;
    }
    EXPECT_GT(checked, 10u);
}

namespace {
// The round brilliant (scenes/brilliant.yaml, the scene) traced with `caustic` photons.
Traced traceBrilliant(uint32_t caustic) {
    Traced t;
    SceneParseResult r = parseSceneFile(std::string(GPM_SOURCE_DIR) + "/scenes/brilliant.yaml");
    EXPECT_TRUE(r.ok());
    if (!r.ok()) return t;
    t.desc = *r.scene;
    t.desc.render.photons.caustic = caustic;
    t.desc.render.photons.global = 0;
    SpectralContext sc;
    sc.mode = ColorMode::Spectral; // as `spectral: auto` decides for the dispersive diamond
    t.scene = std::make_unique<Scene>(t.desc, sc);
    PhotonTracerSettings st;
    st.causticTarget = caustic;
    st.maxDepth = t.desc.render.maxDepth;
    st.seed = t.desc.render.seed;
    st.recordHistories = true;
    t.pass = tracePhotons(*t.scene, st, RenderControl{});
    return t;
}
// The square of the floor holding every floor photon of the map, with a margin.
FloorRect floorRectOf(const std::vector<Photon>& photons) {
    float x0 = INFINITY, x1 = -INFINITY, z0 = INFINITY, z1 = -INFINITY;
    for (const Photon& ph : photons)
        if (onFloor(ph)) {
            x0 = std::min(x0, ph.position.x), x1 = std::max(x1, ph.position.x);
            z0 = std::min(z0, ph.position.z), z1 = std::max(z1, ph.position.z);
        }
    const float size = 1.05f * std::max(x1 - x0, z1 - z0);
    return {0.5f * (x0 + x1) - 0.5f * size, 0.5f * (z0 + z1) - 0.5f * size, size};
}
} // namespace

// Issue 5 on its own scene: the brilliant's floor caustic integrated over the floor, pm and gpm
// on the same photons, against the floor's photon flux (gpm: minus the reported dropped share).
TEST(CausticFlux, BrilliantFloorIntegralKeepsTheFlux) {
    // Under the sanitizers a lighter run of the same check (GPM_SANITIZED=1, scripts/test.sh).
    const char* san = std::getenv("GPM_SANITIZED");
    const bool light = san && std::string(san) == "1";
    Traced t = traceBrilliant(light ? 60000 : 200000);
    ASSERT_TRUE(t.scene);
    FluxSetup f(t);
    ASSERT_GT(f.floorFlux, 0);
    const FloorRect rect = floorRectOf(t.pass.caustic.photons);
    const int res = light ? 300 : 500;
    const double ip = floorIntegral(f.pm, f.es, res, false, rect);
    const double ig = floorIntegral(f.gm, f.es, res, false, rect);
    std::printf("brilliant, %zu caustic photons: floor flux %.4f (grouped %.4f = %.2f%%, dropped "
                "share %.2f%%); floor %.3f m square, %d x %d; integral pm %.4f (%.2f%% of the "
                "floor flux), gpm %.4f (%.2f%% of the grouped floor flux)\n",
                t.pass.caustic.photons.size(), f.floorFlux, f.groupedFloor,
                100 * f.groupedFloor / f.floorFlux, 100 * f.rep.droppedFluxShare, rect.size, res,
                res, ip, 100 * ip / f.floorFlux, ig, 100 * ig / f.groupedFloor);
    EXPECT_NEAR(ip / f.floorFlux, 1.0, 0.02);
    // Measured 99.5 % of the grouped floor flux, 98.7 % of pm's integral minus the dropped share
    // (pm's own 100.9 % is the harness's bias: the estimate's edge blur on a 1.4 cm grid).
    EXPECT_GT(ig / f.groupedFloor, 0.975);
    EXPECT_LT(ig / f.groupedFloor, 1.03);
    EXPECT_GT(ig / (ip * (1 - f.rep.droppedFluxShare)), 0.975);
    // A floor-only map: its grid's sub-cells skip the axis every group's plane faces, and the
    // grid still answers exactly what a linear scan over all groups does.
    const std::array<uint32_t, 3> sub = f.gm.gridSubcells();
    EXPECT_EQ(sub[1], 1u);
    EXPECT_EQ(sub[0] * sub[2], 64u);
    {
        std::mt19937_64 rng(5);
        std::uniform_real_distribution<float> ux(rect.x0, rect.x0 + rect.size),
            uz(rect.z0, rect.z0 + rect.size);
        std::vector<uint32_t> grid, linear;
        size_t hits = 0, mismatches = 0;
        // Heights off the floor: a hit point's rounding, and up to past the plane test's
        // tolerance for small groups (1e-3 of the radius).
        const float heights[] = {0, 1e-7f, -1e-7f, 5e-5f, -5e-5f, 2e-4f, -1e-3f};
        for (int q = 0; q < 7000; ++q) {
            // Half the points near floor photons (where the groups are), half anywhere.
            Vec3f p(ux(rng), heights[q % 7], uz(rng));
            if (q % 2) {
                const Photon& ph = t.pass.caustic.photons[rng() % t.pass.caustic.photons.size()];
                if (onFloor(ph)) p = ph.position + Vec3f(0.003f * float(q % 5), heights[q % 7], 0);
            }
            f.gm.struckGroups(p, Vec3f(0, 1, 0), grid);
            f.gm.struckGroupsLinear(p, Vec3f(0, 1, 0), linear);
            mismatches += grid != linear;
            hits += !grid.empty();
        }
        EXPECT_GT(hits, 1500u);
        // Points within the boundary test's tolerance band of an edge are where a grid built on
        // a wrong tolerance would disagree.
        EXPECT_EQ(mismatches, 0u);
    }
    // Traced boundaries (with concave gaps and sliver sectors) against the winding number of
    // their own outline, at random points of their boxes away from the outline.
    {
        std::mt19937_64 rng(6);
        std::uniform_real_distribution<float> u(0, 1);
        size_t checked = 0, disagree = 0;
        const auto& groups = f.gm.groups();
        for (size_t g = 0; g < groups.size(); g += std::max<size_t>(1, groups.size() / 400)) {
            const GroupBoundary& b = groups[g].boundary;
            if (b.kind() != GroupBoundary::Kind::Polygon) continue;
            const std::vector<Vec2f> loop = b.outline();
            Vec2f lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
            for (const Vec2f& v : loop)
                lo = {std::min(lo.x, v.x), std::min(lo.y, v.y)},
                hi = {std::max(hi.x, v.x), std::max(hi.y, v.y)};
            // The test's own tolerance band: eps max(l, 1) / l from an edge of length l.
            float band = b.tolerance();
            for (size_t i = 0; i < loop.size(); ++i) {
                const Vec2f d = loop[(i + 1) % loop.size()] - loop[i];
                const float l = std::sqrt(dot(d, d));
                if (l > 0) band = std::max(band, b.tolerance() * std::max(l, 1.0f) / l);
            }
            const float away = 1e-4f * std::max(hi.x - lo.x, hi.y - lo.y) + 2 * band;
            for (int k = 0; k < 200; ++k) {
                const Vec2f q(lo.x + u(rng) * (hi.x - lo.x), lo.y + u(rng) * (hi.y - lo.y));
                float best = INFINITY;
                for (size_t i = 0; i < loop.size(); ++i) {
                    const Vec2f a = loop[i], d = loop[(i + 1) % loop.size()] - a;
                    const float t =
                        dot(d, d) > 0 ? std::clamp(dot(q - a, d) / dot(d, d), 0.0f, 1.0f) : 0.0f;
                    const Vec2f e = a + d * t - q;
                    best = std::min(best, dot(e, e));
                }
                if (best < away * away) continue;
                ++checked;
                const bool c2 = b.contains2d(q), w2 = pointInPolygonWinding(loop, q);
                disagree += c2 != w2;
            }
        }
        EXPECT_GT(checked, 20000u);
        EXPECT_EQ(disagree, 0u);
    }
    // The union's share for the large groups instead of each group's own: the old estimate.
    GroupedPhotonMap gu;
    buildPerGroup(t, f.rep, gu, false);
    const double iu = floorIntegral(gu, f.es, res, false, rect);
    std::printf("with the union's share for large groups: %.2f%%\n", 100 * iu / f.groupedFloor);
    EXPECT_LT(iu, ig - 0.02 * f.groupedFloor);
}
