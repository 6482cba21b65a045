// Round brilliant: topology, facet counts, proportions against trigonometry, volume.
#include "gem_checks_test.h"

namespace gpm {
namespace {
using namespace gemtest;

GemDesc brilliant(float table, float crown, float pavilion) {
    GemDesc g;
    g.proportions.table = table;
    g.proportions.crownAngle = crown;
    g.proportions.pavilionAngle = pavilion;
    return g;
}

const std::map<std::string, int> kBrilliantKinds = {
    {"table", 1},       {"star", 8},    {"bezel", 8},        {"upper_half", 16},
    {"lower_half", 16}, {"girdle", 16}, {"pavilion_main", 8}};

TEST(GemBrilliant, DefaultHas57FacetsPlus16GirdleFacets) {
    GemDesc g;
    MeshData m = generateGem(g);
    expectSound(g, m, describe(g));
    EXPECT_EQ(countKinds(m), kBrilliantKinds);
    EXPECT_EQ(m.facetCount, 57u + 16u);
    EXPECT_EQ(measureGem(g, m).facetsByKind, kBrilliantKinds);
}

TEST(GemBrilliant, CuletIsThe58thFacetAndMainsBecomePentagons) {
    GemDesc g;
    g.proportions.culet = 0.03f;
    MeshData m = generateGem(g);
    expectSound(g, m, describe(g));
    auto kinds = countKinds(m);
    EXPECT_EQ(kinds["culet"], 1);
    EXPECT_EQ(m.facetCount, 58u + 16u);
    // The culet is an octagon c wide across its flats, at the depth the mains reach there.
    Box c = kindBounds(m, "culet");
    EXPECT_NEAR(c.lo.y, c.hi.y, 1e-6);
    EXPECT_NEAR(c.hi.z - c.lo.z, 0.03, 1e-5); // flats face the mains, at 0° and 90°
    EXPECT_NEAR(c.hi.x - c.lo.x, 0.03, 1e-5);
    EXPECT_NEAR(measureGem(g, m).pavilionDepth, (0.5 - 0.015) * std::tan(40.75 * kDeg), 1e-5);
}

// Tolkowsky (1919): table 53 %, crown 34.5°, pavilion 40.75° give crown 16.2 %, pavilion 43.1 %.
TEST(GemBrilliant, TolkowskyProportions) {
    GemDesc g = brilliant(0.53f, 34.5f, 40.75f);
    GemMetrics m = measureGem(g, generateGem(g));
    EXPECT_NEAR(m.crownHeight, 0.162, 0.0006);
    EXPECT_NEAR(m.pavilionDepth, 0.431, 0.0006);
    EXPECT_NEAR(m.totalDepth, m.crownHeight + 0.02 + m.pavilionDepth, 1e-6);
}

TEST(GemBrilliant, SweepOfProportionsMatchesTrigonometry) {
    int stones = 0;
    for (float pav = 38; pav <= 44; pav += 1)
        for (float crown = 30; crown <= 38; crown += 2)
            for (float table = 0.50f; table <= 0.651f; table += 0.05f) {
                GemDesc g = brilliant(table, crown, pav);
                MeshData m = generateGem(g);
                expectSound(g, m, describe(g));
                EXPECT_EQ(countKinds(m), kBrilliantKinds) << describe(g);
                expectBrilliantDepths(g, m);
                ++stones;
            }
    EXPECT_EQ(stones, 7 * 5 * 4);
}

// Star tips and lower-half tips where the design puts them (independent trigonometry).
TEST(GemBrilliant, StarAndLowerHalfTipsFollowTheirLengths) {
    for (float star : {0.4f, 0.55f, 0.7f})
        for (float lower : {0.6f, 0.8f, 0.9f}) {
            GemDesc g;
            g.proportions.star = star;
            g.proportions.lowerHalf = lower;
            MeshData m = generateGem(g);
            expectSound(g, m, describe(g));
            const double t = g.proportions.table, c = g.proportions.crownAngle * kDeg;
            const double p = g.proportions.pavilionAngle * kDeg, half = g.proportions.girdle / 2;
            double edge = 0.5 * t * std::cos(22.5 * kDeg); // table edge at the star azimuth
            double tipR = edge + star * (0.5 - edge);
            double tipH = (0.5 - tipR * std::cos(22.5 * kDeg)) * std::tan(c);
            EXPECT_NEAR(kindBounds(m, "star").lo.y, half + tipH, 1e-6) << star;
            EXPECT_NEAR(kindBounds(m, "lower_half").lo.y, -half - lower * 0.5 * std::tan(p), 1e-6)
                << lower;
        }
}

TEST(GemBrilliant, GirdleIsA16GonOfTheDiameterAndItsThickness) {
    for (float girdle : {0.005f, 0.03f, 0.06f}) {
        GemDesc g;
        g.diameter = 2.5f;
        g.proportions.girdle = girdle;
        MeshData m = generateGem(g);
        expectSound(g, m, describe(g));
        Box b = kindBounds(m, "girdle");
        EXPECT_NEAR(b.hi.y - b.lo.y, girdle * 2.5, 1e-6);
        EXPECT_NEAR(b.hi.y + b.lo.y, 0, 1e-6); // centred on y = 0
        double maxR = 0;
        for (auto& p : m.positions) maxR = std::max(maxR, std::hypot(double(p.x), double(p.z)));
        EXPECT_NEAR(maxR, 1.25, 1e-6);
        EXPECT_NEAR(bounds(m).hi.x, 1.25, 1e-6); // a girdle corner on +x
    }
}

TEST(GemBrilliant, ScalesWithTheDiameter) {
    GemDesc a, b;
    b.diameter = 3;
    MeshData ma = generateGem(a), mb = generateGem(b);
    ASSERT_EQ(ma.positions.size(), mb.positions.size());
    for (size_t i = 0; i < ma.positions.size(); ++i)
        EXPECT_NEAR(length(Vec3d(mb.positions[i]) - Vec3d(ma.positions[i]) * 3.0), 0, 1e-5);
    EXPECT_NEAR(measureGem(b, mb).volume, 27 * measureGem(a, ma).volume, 1e-5);
    EXPECT_NEAR(measureGem(b, mb).crownHeight, measureGem(a, ma).crownHeight, 1e-6);
}

TEST(GemBrilliant, VolumeAgreesWithMonteCarlo) {
    for (auto [t, c, p] :
         {std::tuple{0.53f, 34.5f, 40.75f}, {0.6f, 30.0f, 38.0f}, {0.5f, 38.0f, 44.0f}}) {
        GemDesc g = brilliant(t, c, p);
        MeshData m = generateGem(g);
        double v = measureGem(g, m).volume;
        auto [mc, err] = monteCarloVolume(m, 200000, 7);
        EXPECT_NEAR(v, mc, 4 * err) << describe(g);
        EXPECT_NEAR(v, signedVolume(m), 1e-9);
    }
}

// Eightfold symmetry: turning the vertex set by 45° about y maps it onto itself.
TEST(GemBrilliant, EightfoldSymmetric) {
    GemDesc g;
    g.proportions.girdle = 0.005f; // refined girdle points must keep the symmetry too
    MeshData m = generateGem(g);
    double cs = std::cos(45 * kDeg), sn = std::sin(45 * kDeg);
    for (auto& p : m.positions) {
        Vec3d q{p.x * cs - p.z * sn, p.y, p.x * sn + p.z * cs};
        double best = 1e9;
        for (auto& r : m.positions) best = std::min(best, length(Vec3d(r) - q));
        EXPECT_LT(best, 1e-5);
    }
}

} // namespace
} // namespace gpm
