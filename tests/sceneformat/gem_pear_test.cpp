// Pear: a brilliant's 57 facets on a teardrop outline; outline, symmetry, proportions, volume.
#include "gem_checks_test.h"

namespace gpm {
namespace {
using namespace gemtest;

GemDesc pear(float ratio, float table, float crown, float pavilion) {
    GemDesc g;
    g.cut = GemCut::Pear;
    g.ratio = ratio;
    g.proportions.table = table;
    g.proportions.crownAngle = crown;
    g.proportions.pavilionAngle = pavilion;
    return g;
}

const std::map<std::string, int> kPearKinds = {
    {"table", 1},       {"star", 8},    {"bezel", 8},        {"upper_half", 16},
    {"lower_half", 16}, {"girdle", 16}, {"pavilion_main", 8}};

TEST(GemPear, DefaultHasTheBrilliantFacets) {
    GemDesc g;
    g.cut = GemCut::Pear;
    g.ratio = defaultRatio(GemCut::Pear);
    MeshData m = generateGem(g);
    expectSound(g, m, describe(g));
    EXPECT_EQ(countKinds(m), kPearKinds);
    g.proportions.culet = 0.02f;
    MeshData c = generateGem(g);
    expectSound(g, c, describe(g));
    EXPECT_EQ(countKinds(c)["culet"], 1);
    EXPECT_EQ(c.facetCount, 58u + 16u);
}

TEST(GemPear, SweepKeepsTheDesign) {
    for (float ratio : {1.45f, 1.6f, 1.75f})
        for (float pav = 38; pav <= 44; pav += 2)
            for (float crown = 30; crown <= 38; crown += 4)
                for (float table = 0.50f; table <= 0.651f; table += 0.05f) {
                    GemDesc g = pear(ratio, table, crown, pav);
                    MeshData m = generateGem(g);
                    expectSound(g, m, describe(g));
                    EXPECT_EQ(countKinds(m), kPearKinds) << describe(g);
                    // The sides of the round end carry the crown and pavilion angles.
                    expectBrilliantDepths(g, m);
                    Box b = bounds(m);
                    EXPECT_NEAR(b.hi.x - b.lo.x, ratio, 1e-5); // length along x
                    EXPECT_NEAR(b.hi.x + b.lo.x, 0, 1e-5);     // centred
                    EXPECT_NEAR(b.hi.z - b.lo.z, 1, 1e-5);     // width along z
                }
}

TEST(GemPear, PointAtPlusXOnTheAxisAndMirrorSymmetric) {
    GemDesc g = pear(1.6f, 0.56f, 34.5f, 40.75f);
    MeshData m = generateGem(g);
    Box b = bounds(m);
    int atPoint = 0;
    for (auto& p : m.positions)
        if (p.x > b.hi.x - 1e-6) {
            ++atPoint;
            EXPECT_NEAR(p.z, 0, 1e-6);
            EXPECT_LE(std::abs(p.y), g.proportions.girdle / 2 + 1e-6);
        }
    EXPECT_EQ(atPoint, 2); // top and bottom of the girdle at the point
    for (auto& p : m.positions) {
        double best = 1e9;
        for (auto& q : m.positions) best = std::min(best, length(Vec3d(q.x, q.y, -q.z) - Vec3d(p)));
        EXPECT_LT(best, 1e-6);
    }
    // The round end is a half circle of the width: girdle vertices there lie on it.
    double cx = b.lo.x + 0.5;
    for (auto& p : m.positions)
        if (std::abs(p.y) > g.proportions.girdle / 2 - 1e-6 && p.x < cx - 1e-6 &&
            std::abs(std::abs(p.y) - g.proportions.girdle / 2) < 1e-6) {
            double r = std::hypot(p.x - cx, double(p.z));
            EXPECT_LE(r, 0.5 + 1e-6);
            EXPECT_GE(r, 0.5 * std::cos(11.25 * kDeg) - 1e-6); // key points or refined chords
        }
}

TEST(GemPear, VolumeAgreesWithMonteCarlo) {
    for (float ratio : {1.45f, 1.75f}) {
        GemDesc g = pear(ratio, 0.56f, 34.5f, 40.75f);
        MeshData m = generateGem(g);
        auto [mc, err] = monteCarloVolume(m, 200000, 5);
        EXPECT_NEAR(measureGem(g, m).volume, mc, 4 * err) << ratio;
    }
}

TEST(GemPear, ThinAndThickGirdleExtremeStarAndHalves) {
    for (float girdle : {0.005f, 0.06f})
        for (float star : {0.4f, 0.7f})
            for (float lower : {0.6f, 0.9f}) {
                GemDesc g = pear(1.75f, 0.56f, 34.5f, 37.0f);
                g.proportions.girdle = girdle;
                g.proportions.star = star;
                g.proportions.lowerHalf = lower;
                MeshData m = generateGem(g);
                expectSound(g, m, describe(g));
                EXPECT_EQ(countKinds(m), kPearKinds);
            }
}

} // namespace
} // namespace gpm
