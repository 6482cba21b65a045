// checkGem: every range names its key and limits; a stone that cannot close is refused too.
#include "gem_checks_test.h"

#include <random>
#include <stdexcept>

namespace gpm {
namespace {

GemDesc cut(GemCut c) {
    GemDesc g;
    g.cut = c;
    g.ratio = defaultRatio(c);
    g.proportions = defaultProportions(c);
    return g;
}

bool mentions(const std::vector<std::string>& msgs, const std::string& s) {
    for (auto& m : msgs)
        if (m.find(s) != std::string::npos) return true;
    return false;
}

TEST(GemCheck, DefaultsOfEveryCutAreValid) {
    for (GemCut c : kAllCuts) EXPECT_TRUE(checkGem(cut(c)).empty()) << toString(c);
}

TEST(GemCheck, PavilionAngleMessageNamesKeyAndRange) {
    GemDesc g = cut(GemCut::Brilliant);
    g.proportions.pavilionAngle = 50;
    auto msgs = checkGem(g);
    ASSERT_EQ(msgs.size(), 1u);
    EXPECT_EQ(msgs[0], "proportions.pavilion_angle: 50 is outside 37..45 degrees");
    EXPECT_THROW(generateGem(g), std::invalid_argument);
}

TEST(GemCheck, EveryProportionIsRangeChecked) {
    struct Case {
        const char* key;
        void (*set)(GemProportions&, float);
        float bad;
    };
    const Case cases[] = {
        {"proportions.table", [](GemProportions& p, float v) { p.table = v; }, 0.8f},
        {"proportions.table", [](GemProportions& p, float v) { p.table = v; }, 0.4f},
        {"proportions.crown_angle", [](GemProportions& p, float v) { p.crownAngle = v; }, 41},
        {"proportions.crown_angle", [](GemProportions& p, float v) { p.crownAngle = v; }, 20},
        {"proportions.pavilion_angle", [](GemProportions& p, float v) { p.pavilionAngle = v; }, 36},
        {"proportions.girdle", [](GemProportions& p, float v) { p.girdle = v; }, 0.001f},
        {"proportions.girdle", [](GemProportions& p, float v) { p.girdle = v; }, 0.1f},
        {"proportions.star", [](GemProportions& p, float v) { p.star = v; }, 0.8f},
        {"proportions.lower_half", [](GemProportions& p, float v) { p.lowerHalf = v; }, 0.5f},
        {"proportions.culet", [](GemProportions& p, float v) { p.culet = v; }, 0.1f},
        {"proportions.culet", [](GemProportions& p, float v) { p.culet = v; }, -0.01f},
        {"proportions.corner", [](GemProportions& p, float v) { p.corner = v; }, 0.3f},
        {"proportions.table", [](GemProportions& p, float v) { p.table = v; }, NAN},
    };
    for (GemCut c : kAllCuts)
        for (const Case& k : cases) {
            GemDesc g = cut(c);
            k.set(g.proportions, k.bad);
            auto msgs = checkGem(g);
            ASSERT_EQ(msgs.size(), 1u) << k.key << " " << k.bad;
            EXPECT_EQ(msgs[0].rfind(std::string(k.key) + ": ", 0), 0u) << msgs[0];
            EXPECT_NE(msgs[0].find(" is outside "), std::string::npos) << msgs[0];
        }
}

TEST(GemCheck, DiameterRatioAndGirdleFacets) {
    for (float d : {0.0f, -1.0f, INFINITY, NAN}) {
        GemDesc g = cut(GemCut::Brilliant);
        g.diameter = d;
        EXPECT_TRUE(mentions(checkGem(g), "diameter: ")) << d;
    }
    GemDesc b = cut(GemCut::Brilliant);
    b.ratio = 1.5f;
    EXPECT_TRUE(mentions(checkGem(b), "ratio: 1.5 does not apply"));
    GemDesc e = cut(GemCut::Emerald);
    e.ratio = 1.2f;
    EXPECT_TRUE(mentions(checkGem(e), "ratio: 1.2 is outside 1.35..1.65"));
    GemDesc p = cut(GemCut::Pear);
    p.ratio = 2.0f;
    EXPECT_TRUE(mentions(checkGem(p), "ratio: 2 is outside 1.45..1.75"));
    p.ratio = 1.0f; // GemDesc's own default: a pear needs its ratio
    EXPECT_FALSE(checkGem(p).empty());
    GemDesc gf = cut(GemCut::Brilliant);
    gf.girdleFacets = 32;
    EXPECT_TRUE(mentions(checkGem(gf), "girdle_facets: 32"));
    gf.girdleFacets = 16;
    EXPECT_TRUE(checkGem(gf).empty());
    // Several problems are all reported.
    GemDesc many = cut(GemCut::Pear);
    many.ratio = 3;
    many.proportions.table = 0.9f;
    many.proportions.crownAngle = 60;
    EXPECT_EQ(checkGem(many).size(), 3u);
}

// In range one by one, but the star tips would rise above a wide table: the crown would pierce
// itself. The check says which key to change, and generateGem refuses the stone.
TEST(GemCheck, StarTooShortForAWideTableDoesNotClose) {
    for (GemCut c : {GemCut::Brilliant, GemCut::Pear, GemCut::Oval, GemCut::Marquise,
                     GemCut::Cushion, GemCut::Heart}) {
        GemDesc g = cut(c);
        g.proportions.table = 0.70f;
        g.proportions.star = 0.3f;
        auto msgs = checkGem(g);
        ASSERT_EQ(msgs.size(), 1u);
        EXPECT_EQ(msgs[0].rfind("proportions.star: 0.3 is too short", 0), 0u) << msgs[0];
        EXPECT_THROW(generateGem(g), std::invalid_argument);
        g.proportions.star = 0.5f;
        if (c == GemCut::Brilliant) {
            EXPECT_TRUE(checkGem(g).empty());
        }
    }
}

// The whole parameter box at its corners and centre: every stone either passes every structural
// check or is refused by checkGem; none is generated broken.
TEST(GemCheck, ParameterBoxCornersAreSoundOrRefused) {
    int built = 0, refused = 0;
    for (GemCut c : kAllCuts) {
        auto [rlo, rhi] = ratioRange(c);
        for (float r : {rlo, rhi})
            for (float t : {0.45f, 0.70f})
                for (float cr : {25.0f, 40.0f})
                    for (float pv : {37.0f, 45.0f})
                        for (float gd : {0.005f, 0.06f})
                            for (float s : {0.3f, 0.7f})
                                for (float cu : {0.0f, 0.05f}) {
                                    GemDesc g = cut(c);
                                    g.ratio = r;
                                    g.proportions = {t, cr, pv, gd, s, 0.75f, cu, 0.15f};
                                    if (!checkGem(g).empty()) {
                                        ++refused;
                                        continue;
                                    }
                                    MeshData m = generateGem(g);
                                    gemtest::expectSound(g, m, gemtest::describe(g));
                                    ++built;
                                }
    }
    EXPECT_EQ(built + refused, 8 * 128);
    // Table 0.70 with star 0.3 on the six cuts with stars (all but emerald and princess).
    EXPECT_EQ(refused, 6 * 32);
}

// Random stones from the whole parameter box (fixed seed): each is sound, or refused only for
// the star/table rule.
TEST(GemCheck, RandomProportionsAreSoundOrRefusedForTheStarRule) {
    std::mt19937 rng(20261214);
    auto uni = [&](double lo, double hi) {
        return float(std::uniform_real_distribution<double>(lo, hi)(rng));
    };
    int refused = 0;
    for (int i = 0; i < 480; ++i) {
        GemCut c = kAllCuts[i % 8];
        GemDesc g = cut(c);
        auto [rlo, rhi] = ratioRange(c);
        g.ratio = c == GemCut::Brilliant ? 1.0f : uni(rlo, rhi);
        g.diameter = uni(0.1, 10);
        g.proportions = {uni(0.45, 0.70), uni(25, 40),   uni(37, 45),  uni(0.005, 0.06),
                         uni(0.3, 0.7),   uni(0.6, 0.9), uni(0, 0.05), uni(0.05, 0.25)};
        if (i % 4 == 0) g.proportions.culet = 0;
        auto msgs = checkGem(g);
        if (!msgs.empty()) {
            ++refused;
            ASSERT_EQ(msgs.size(), 1u) << gemtest::describe(g);
            EXPECT_EQ(msgs[0].rfind("proportions.star: ", 0), 0u) << msgs[0];
            EXPECT_NE(c, GemCut::Emerald);
            EXPECT_NE(c, GemCut::Princess);
            continue;
        }
        MeshData m = generateGem(g);
        gemtest::expectSound(g, m, gemtest::describe(g));
    }
    EXPECT_LT(refused, 480 / 5);
}

// Tolerances scale with the stone: a 1 mm and a 1 km stone are built alike.
TEST(GemCheck, TinyAndHugeStonesAreSound) {
    for (GemCut c : kAllCuts)
        for (float d : {1e-3f, 1e3f}) {
            GemDesc g = cut(c);
            g.diameter = d;
            MeshData m = generateGem(g);
            gemtest::expectSound(g, m, gemtest::describe(g) + " diameter " + std::to_string(d));
            GemDesc unit = cut(c);
            MeshData u = generateGem(unit);
            EXPECT_EQ(m.facetCount, u.facetCount);
            EXPECT_EQ(m.triangleCount(), u.triangleCount());
            EXPECT_NEAR(measureGem(g, m).volume / (double(d) * d * d), measureGem(unit, u).volume,
                        1e-5);
        }
}

} // namespace
} // namespace gpm
