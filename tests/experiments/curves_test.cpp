// Lower envelopes, tolerant targets and whole-overlap leads of gpm study's curves.
#include "experiments/curves.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace gpm;

TEST(Curves, NonMonotoneTimesUseTheLowerEnvelope) {
    // Budget 4 was timed faster than budget 2 (0.42 s vs 0.64 s), as under load.
    ErrorCurve a{{0.3, 0.64, 0.42, 1.0}, {0.4, 0.2, 0.1, 0.05}};
    ErrorCurve env = lowerEnvelope(a);
    ASSERT_EQ(env.time, (std::vector<double>{0.3, 0.42, 0.64, 1.0}));
    ASSERT_EQ(env.error, (std::vector<double>{0.4, 0.1, 0.1, 0.05}));
    // 0.2 is reached between 0.3 s and 0.42 s (halfway in log error), not at budget 2's 0.64 s.
    auto t = timeToReach(a, 0.2, 0.0);
    ASSERT_TRUE(t.has_value());
    EXPECT_NEAR(*t, std::sqrt(0.3 * 0.42), 1e-12);
    EXPECT_NEAR(*errorAt(a, 0.5), 0.1, 1e-12); // the best reached by 0.5 s, not budget 2's 0.2
    // A flat 0.15 is overtaken once, on the 0.3-0.42 s segment.
    ErrorCurve b{{0.1, 2.0}, {0.15, 0.15}};
    auto x = crossovers(a, b);
    ASSERT_EQ(x.size(), 1u);
    EXPECT_TRUE(x[0].aBecomesBetter);
    double u = std::log(0.15 / 0.4) / std::log(0.1 / 0.4);
    EXPECT_NEAR(x[0].time, 0.3 * std::pow(0.42 / 0.3, u), 1e-9);
}

TEST(Curves, NearTieCountsAsReachedWithinTolerance) {
    ErrorCurve a{{1, 2, 4}, {0.3, 0.2, 0.1775}};
    EXPECT_FALSE(timeToReach(a, 0.1774, 0.0).has_value());
    auto t = timeToReach(a, 0.1774); // 0.1775 is within 0.5% of 0.1774
    ASSERT_TRUE(t.has_value());
    EXPECT_GT(*t, 2.0);
    EXPECT_LE(*t, 4.0);
    EXPECT_FALSE(timeToReach(a, 0.17).has_value()); // 4% away is still never
}

TEST(Curves, BetterThroughoutWithoutACrossing) {
    ErrorCurve a{{1, 2, 4, 8}, {0.5, 0.25, 0.125, 0.0625}},
        b{{1.5, 3, 6, 12}, {0.8, 0.4, 0.2, 0.1}};
    EXPECT_TRUE(crossovers(a, b).empty());
    ASSERT_TRUE(betterThroughout(a, b).has_value());
    EXPECT_TRUE(*betterThroughout(a, b));
    EXPECT_FALSE(*betterThroughout(b, a));
    // Curves that cross have no whole-overlap leader; neither have disjoint ones.
    ErrorCurve flat{{1, 100}, {0.1, 0.1}}, fast{{1, 2, 5, 20, 100}, {1, 0.5, 0.2, 0.05, 0.01}};
    EXPECT_FALSE(betterThroughout(flat, fast).has_value());
    ErrorCurve later{{20, 40}, {0.01, 0.005}};
    EXPECT_FALSE(betterThroughout(a, later).has_value());
}
