// Oval, marquise, cushion, heart (the brilliant's facets on their outlines) and the princess
// (its own planes): outlines, a sweep of ratios and proportions, facet counts by kind, symmetry,
// Monte Carlo volume and the range messages.
#include "gem_checks_test.h"
#include "tests/test_util.h"

#include "sceneformat/gems/cuts.h"

namespace gpm {
namespace {
using namespace gemtest;

GemDesc fancyGem(GemCut cut, float ratio, float table, float crown, float pavilion) {
    GemDesc g;
    g.cut = cut;
    g.ratio = ratio;
    g.proportions = defaultProportions(cut);
    g.proportions.table = table;
    g.proportions.crownAngle = crown;
    g.proportions.pavilionAngle = pavilion;
    return g;
}

GemDesc fancyDefault(GemCut cut) {
    GemProportions p = defaultProportions(cut);
    return fancyGem(cut, defaultRatio(cut), p.table, p.crownAngle, p.pavilionAngle);
}

const std::map<std::string, int> kFancyBrilliantKinds = {
    {"table", 1},       {"star", 8},    {"bezel", 8},        {"upper_half", 16},
    {"lower_half", 16}, {"girdle", 16}, {"pavilion_main", 8}};
const std::map<std::string, int> kPrincessKinds = {{"table", 1},
                                                   {"bezel", 4},
                                                   {"crown_corner", 4},
                                                   {"girdle", 4},
                                                   {"pavilion_chevron_1", 4},
                                                   {"pavilion_chevron_2", 8},
                                                   {"pavilion_chevron_3", 8}};

constexpr GemCut kFancyCuts[] = {GemCut::Oval, GemCut::Marquise, GemCut::Cushion, GemCut::Princess,
                                 GemCut::Heart};
constexpr GemCut kFancyBrilliants[] = {GemCut::Oval, GemCut::Marquise, GemCut::Cushion,
                                       GemCut::Heart};

const std::map<std::string, int>& fancyKinds(GemCut c) {
    return c == GemCut::Princess ? kPrincessKinds : kFancyBrilliantKinds;
}

// Facet count, crown height, pavilion depth and volume (/ width³) of each default stone, as
// measured; docs/gems.md quotes them.
TEST(GemFancy, DefaultsHaveTheirFacetsAndFigures) {
    struct Expected {
        GemCut cut;
        uint32_t facets;
        double crown, volume;
    };
    const Expected expected[] = {{GemCut::Oval, 73, 0.1512, 0.2907},
                                 {GemCut::Marquise, 73, 0.1512, 0.3711},
                                 {GemCut::Cushion, 73, 0.1512, 0.2282},
                                 {GemCut::Princess, 33, 0.1000, 0.2450},
                                 {GemCut::Heart, 73, 0.1512, 0.1784}};
    for (const Expected& e : expected) {
        GemDesc g = fancyDefault(e.cut);
        ASSERT_TRUE(checkGem(g).empty()) << toString(e.cut);
        MeshData m = generateGem(g);
        expectSound(g, m, describe(g));
        EXPECT_EQ(m.facetCount, e.facets) << toString(e.cut);
        GemMetrics mt = measureGem(g, m);
        EXPECT_EQ(mt.facetsByKind, fancyKinds(e.cut)) << toString(e.cut);
        EXPECT_NEAR(mt.crownHeight, e.crown, 1e-4) << toString(e.cut);
        EXPECT_NEAR(mt.pavilionDepth, std::tan(40.75 * kDeg) / 2, 1e-5) << toString(e.cut);
        EXPECT_NEAR(mt.volume, e.volume, 1e-4) << toString(e.cut);
    }
}

TEST(GemFancy, SweepKeepsTheDesign) {
    // Under the sanitizers every fourth stone of the sweep (still every cut and every value of
    // each proportion): the whole sweep took 27 s there, for the same code paths.
    const int stride = test::sanitized() ? 4 : 1;
    int stones = 0, visited = 0;
    for (GemCut c : kFancyCuts) {
        auto [rlo, rhi] = ratioRange(c);
        for (float ratio : {rlo, (rlo + rhi) / 2, rhi})
            for (float pav = 38; pav <= 44; pav += 2)
                for (float crown = 30; crown <= 38; crown += 4)
                    for (float table : {0.50f, 0.55f, 0.60f, 0.65f, 0.70f}) {
                        if (visited++ % stride != 0) continue;
                        GemDesc g = fancyGem(c, ratio, table, crown, pav);
                        MeshData m = generateGem(g);
                        expectSound(g, m, describe(g));
                        EXPECT_EQ(countKinds(m), fancyKinds(c)) << describe(g);
                        // The princess's pavilion centre lines average the pavilion angle.
                        expectBrilliantDepths(g, m);
                        Box b = bounds(m);
                        EXPECT_NEAR(b.hi.x - b.lo.x, ratio, 1e-5) << describe(g); // length
                        EXPECT_NEAR(b.hi.x + b.lo.x, 0, 1e-5) << describe(g);     // centred
                        EXPECT_NEAR(b.hi.z - b.lo.z, 1, 1e-5) << describe(g);     // width
                        EXPECT_NEAR(b.hi.z + b.lo.z, 0, 1e-5) << describe(g);
                        ++stones;
                    }
    }
    EXPECT_EQ(stones, (5 * 3 * 4 * 3 * 5 + stride - 1) / stride);
}

TEST(GemFancy, MirrorSymmetric) {
    for (GemCut c : kFancyCuts) {
        MeshData m = generateGem(fancyDefault(c));
        // Every shape across the length axis; all but the heart across the width axis too.
        bool acrossWidth = c != GemCut::Heart;
        for (auto& p : m.positions) {
            double bestZ = 1e9, bestX = 1e9;
            for (auto& q : m.positions) {
                bestZ = std::min(bestZ, length(Vec3d(q.x, q.y, -q.z) - Vec3d(p)));
                bestX = std::min(bestX, length(Vec3d(-q.x, q.y, q.z) - Vec3d(p)));
            }
            EXPECT_LT(bestZ, 1e-6) << toString(c);
            if (acrossWidth) {
                EXPECT_LT(bestX, 1e-6) << toString(c);
            }
        }
    }
}

TEST(GemFancy, VolumeAgreesWithMonteCarlo) {
    uint64_t seed = 13;
    for (GemCut c : kFancyCuts) {
        auto [rlo, rhi] = ratioRange(c);
        for (float ratio : {rlo, rhi}) {
            GemDesc g = fancyDefault(c);
            g.ratio = ratio;
            MeshData m = generateGem(g);
            double v = measureGem(g, m).volume;
            auto [mc, err] = monteCarloVolume(m, 200000, seed++);
            EXPECT_NEAR(v, mc, 4 * err) << describe(g);
            EXPECT_NEAR(v, signedVolume(m), 1e-9);
        }
    }
}

// The key points lie on each outline, with its outward normal, in order around it (convex).
TEST(GemFancy, KeyPointsLieOnTheirOutlines) {
    const double w = 1;
    for (double ratio : {1.3, 1.5}) { // ellipse: (x/a)² + (z/b)² = 1, normal ∥ (x/a², z/b²)
        gems::KeyOutline o = gems::ovalOutline(w, ratio);
        double a = ratio / 2, b = 0.5;
        for (int i = 0; i < 16; ++i) {
            Vec3d p = o.point[i];
            EXPECT_NEAR(p.x * p.x / (a * a) + p.z * p.z / (b * b), 1, 1e-9);
            EXPECT_NEAR(length(cross(o.normal[i], Vec3d(p.x / (a * a), 0, p.z / (b * b)))), 0,
                        1e-9);
        }
    }
    for (double ratio : {1.75, 2.25}) { // circles through the points and the widest places
        gems::KeyOutline o = gems::marquiseOutline(w, ratio);
        double h = ratio / 2, c = (h * h - 0.25), r = 0.5 + c;
        for (int i = 0; i < 16; ++i) {
            if (i == 0 || i == 8) {
                EXPECT_NEAR(length(o.point[i] - Vec3d(i ? -h : h, 0, 0)), 0, 1e-12);
                EXPECT_NEAR(std::abs(o.normal[i].x), 1, 1e-12);
                continue;
            }
            Vec3d centre{0, 0, o.point[i].z > 0 ? -c : c};
            EXPECT_NEAR(length(o.point[i] - centre), r, 1e-9);
            EXPECT_NEAR(length(cross(o.normal[i], o.point[i] - centre)), 0, 1e-9);
        }
        EXPECT_GT(o.insetScale[0], 1); // the points' table corners sit further in
    }
    for (double ratio : {1.0, 1.2}) { // superellipse
        gems::KeyOutline o = gems::cushionOutline(w, ratio);
        double a = ratio / 2, b = 0.5, n = gems::kCushionExponent;
        for (int i = 0; i < 16; ++i) {
            Vec3d p = o.point[i];
            EXPECT_NEAR(std::pow(std::abs(p.x / a), n) + std::pow(std::abs(p.z / b), n), 1, 1e-9);
        }
        if (ratio == 1.0) { // the square's key 2 on its diagonal
            EXPECT_NEAR(o.point[2].x, o.point[2].z, 1e-9);
        }
    }
    for (double ratio : {0.9, 1.1}) { // heart: point, widest places, straight top's middle
        gems::KeyOutline o = gems::heartOutline(w, ratio);
        double h = ratio / 2, r = gems::kHeartLobe;
        EXPECT_NEAR(length(o.point[0] - Vec3d(h, 0, 0)), 0, 1e-12);
        EXPECT_NEAR(length(o.point[8] - Vec3d(-h, 0, 0)), 0, 1e-12);
        EXPECT_NEAR(o.normal[8].x, -1, 1e-12);
        EXPECT_NEAR(length(o.point[4] - Vec3d(-h + r, 0, 0.5)), 0, 1e-9);
        EXPECT_NEAR(o.normal[4].z, 1, 1e-9);
        for (int i = 5; i <= 7; ++i) // on the lobe
            EXPECT_NEAR(length(o.point[i] - Vec3d(-h + r, 0, 0.5 - r)), r, 1e-9);
        EXPECT_GT(o.insetScale[0], 1);
    }
    for (GemCut c : kFancyBrilliants) {
        auto [rlo, rhi] = ratioRange(c);
        for (double ratio : {double(rlo), double(rhi)}) {
            gems::KeyOutline o = gems::keyOutlineFor(c, w, ratio);
            for (int i = 0; i < 16; ++i) {
                const Vec3d &p = o.point[i], &q = o.point[(i + 1) % 16], &s = o.point[(i + 2) % 16];
                // Keys run from +x towards +z: every turn the same way (a convex outline).
                EXPECT_LT(cross(q - p, s - q).y, 0) << toString(c) << " key " << i;
                EXPECT_NEAR(length(o.normal[i]), 1, 1e-12);
                EXPECT_GT(dot(o.normal[i], p), 0) << toString(c) << " key " << i; // outward
                for (int j = 0; j < 16; ++j) // every key behind every key's tangent
                    EXPECT_LE(dot(o.normal[i], o.point[j] - p), 1e-12) << toString(c);
            }
        }
    }
}

// The points of the marquise and the heart are single girdle corners on the length axis.
TEST(GemFancy, PointsAreOnTheAxis) {
    for (GemCut c : {GemCut::Marquise, GemCut::Heart}) {
        GemDesc g = fancyDefault(c);
        MeshData m = generateGem(g);
        Box b = bounds(m);
        int atPoint = 0, atTop = 0;
        for (auto& p : m.positions) {
            if (p.x > b.hi.x - 1e-6) {
                ++atPoint;
                EXPECT_NEAR(p.z, 0, 1e-6) << toString(c);
                EXPECT_LE(std::abs(p.y), g.proportions.girdle / 2 + 1e-6);
            }
            if (p.x < b.lo.x + 1e-6) ++atTop;
        }
        EXPECT_EQ(atPoint, 2) << toString(c); // top and bottom of the girdle
        EXPECT_EQ(atTop, 2) << toString(c);   // the other point; the heart's top middle
    }
}

// Princess: straight girdle sides, a table with cut corners, one pointed culet in the middle.
TEST(GemFancy, PrincessTableSidesAndCulet) {
    for (float ratio : {1.0f, 1.05f})
        for (float table : {0.5f, 0.68f}) {
            GemDesc g = fancyGem(GemCut::Princess, ratio, table, 32, 40.75f);
            MeshData m = generateGem(g);
            Box t = kindBounds(m, "table");
            EXPECT_NEAR(t.hi.z - t.lo.z, table, 1e-5);
            EXPECT_NEAR(t.hi.x - t.lo.x, ratio - (1 - table), 1e-5);
            // Girdle facets are vertical rectangles on the sides of the length × width box.
            auto planes = facetPlanes(m);
            for (uint32_t f = 0; f < m.facetCount; ++f)
                if (m.facetKinds[f] == "girdle") {
                    EXPECT_NEAR(planes[f].normal.y, 0, 1e-6);
                    EXPECT_NEAR(std::abs(planes[f].normal.x) + std::abs(planes[f].normal.z), 1,
                                1e-6);
                }
            Box b = bounds(m);
            int lowest = 0;
            for (auto& p : m.positions)
                if (p.y < b.lo.y + 1e-6) {
                    ++lowest;
                    EXPECT_NEAR(std::hypot(double(p.x), double(p.z)), 0, 1e-6);
                }
            EXPECT_EQ(lowest, 1);
            // The chevron rows are steepest at the girdle: crown to culet, every facet convex.
            EXPECT_TRUE(isConvex(m, 1e-6));
        }
}

// A culet truncates the eight mains of the fancy brilliants as on the round one.
TEST(GemFancy, CuletAndExtremeGirdleStarAndHalves) {
    for (GemCut c : kFancyBrilliants) {
        GemDesc g = fancyDefault(c);
        g.proportions.culet = 0.03f;
        MeshData m = generateGem(g);
        expectSound(g, m, describe(g));
        EXPECT_EQ(countKinds(m)["culet"], 1) << toString(c);
        EXPECT_EQ(m.facetCount, 58u + 16u) << toString(c);
        for (float girdle : {0.005f, 0.06f})
            for (float star : {0.4f, 0.7f})
                for (float lower : {0.6f, 0.9f}) {
                    GemDesc e = fancyDefault(c);
                    e.ratio = ratioRange(c).second;
                    e.proportions.pavilionAngle = 37;
                    e.proportions.girdle = girdle;
                    e.proportions.star = star;
                    e.proportions.lowerHalf = lower;
                    MeshData me = generateGem(e);
                    expectSound(e, me, describe(e));
                    EXPECT_EQ(countKinds(me), kFancyBrilliantKinds) << describe(e);
                }
    }
}

TEST(GemFancy, RatioAndGirdleFacetMessages) {
    struct Case {
        GemCut cut;
        float ratio;
        const char* message;
    };
    const Case cases[] = {
        {GemCut::Oval, 1.2f, "ratio: 1.2 is outside 1.3..1.5 (length / width)"},
        {GemCut::Marquise, 2.5f, "ratio: 2.5 is outside 1.75..2.25 (length / width)"},
        {GemCut::Cushion, 1.3f, "ratio: 1.3 is outside 1..1.2 (length / width)"},
        {GemCut::Princess, 1.1f, "ratio: 1.1 is outside 1..1.05 (length / width)"},
        {GemCut::Heart, 0.8f, "ratio: 0.8 is outside 0.9..1.1 (length / width)"},
    };
    for (const Case& k : cases) {
        GemDesc g = fancyDefault(k.cut);
        g.ratio = k.ratio;
        auto msgs = checkGem(g);
        ASSERT_EQ(msgs.size(), 1u) << toString(k.cut);
        EXPECT_EQ(msgs[0], k.message);
        EXPECT_THROW(generateGem(g), std::invalid_argument);
    }
    GemDesc p = fancyDefault(GemCut::Princess);
    p.girdleFacets = 16;
    auto msgs = checkGem(p);
    ASSERT_EQ(msgs.size(), 1u);
    EXPECT_EQ(msgs[0], "girdle_facets: 16 is not supported for a princess (only 4)");
    p.girdleFacets = 4;
    EXPECT_TRUE(checkGem(p).empty());
    GemDesc h = fancyDefault(GemCut::Heart);
    h.girdleFacets = 16;
    EXPECT_TRUE(checkGem(h).empty());
}

} // namespace
} // namespace gpm
