// Coverage normalisation (docs/gpm.md, decision 8): a uniformly lit group bounded by a straight
// edge gives the right irradiance up to the edge; the literal eq. 4.1 is about half dark there.
#include "engine/grouping/grouped_map.h"
#include "tests/grouping/test_photons.h"

#include <gtest/gtest.h>

#include <random>

using namespace gpm;

namespace {
// A floor photon lit from above.
Photon photonAt(const Vec3f& p, uint32_t index) {
    return gpm::testing::testPhoton(p, {0, 1, 0}, 0, index);
}

// One group: photons uniform on the square [0, 1]² of the floor y = 0 (density `count` per m²),
// lit from above. Returns the mean irradiance estimate (power scale 1, albedo π so the estimate
// equals the irradiance) at queries on the line x = xq, z in [0.3, 0.7].
struct Square {
    std::vector<Photon> photons;
    std::vector<Vec3f> normals;
    HistorySet histories;
    Clustering clustering;
    GroupedPhotonMap map;
};

std::unique_ptr<Square> makeSquare(uint32_t count, bool coverage) {
    auto s = std::make_unique<Square>();
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<float> u(0, 1);
    for (uint32_t i = 0; i < count; ++i) {
        s->photons.push_back(photonAt({u(rng), 0, u(rng)}, i));
        s->normals.push_back({0, 1, 0});
        s->histories.add({0, 7, 0});
    }
    s->clustering = clusterHistories(s->histories, 3);
    GroupMapSettings gs;
    gs.coverageNormalisation = coverage;
    s->map.build(s->photons, s->normals, s->clustering, 1.0f, gs);
    return s;
}

// Mean estimate along the four edges of the square at distance `off` inside it (off = 0.5: the
// centre lines), each swept over [0.1, 0.9].
double meanIrradiance(const GroupedPhotonMap& map, float off, uint32_t nearest, double& meanR) {
    EstimateSettings es;
    es.nearest = nearest;
    double sum = 0, r = 0;
    int n = 0;
    GroupQueryContext ctx(map);
    for (int edge = 0; edge < 4; ++edge)
        for (float t = 0.1f; t <= 0.9f; t += 0.0015f, ++n) {
            float a = edge & 1 ? 1 - off : off;
            Vec3f q = edge < 2 ? Vec3f(a, 0, t) : Vec3f(t, 0, a);
            RadianceEstimate e = estimateRadianceDiffuse(map, ctx, q, {0, 1, 0}, Vec3f(kPi), es);
            sum += e.radiance.x;
            r += std::sqrt(e.radius2);
        }
    meanR = r / n;
    return sum / n;
}
} // namespace

TEST(Coverage, HalfPlaneEdgeIsNotDark) {
    const uint32_t count = 200000; // photons per m² (power 1 each): irradiance 200000
    auto on = makeSquare(count, true);
    auto off = makeSquare(count, false);
    ASSERT_EQ(on->map.groups().size(), 1u);
    const uint32_t N = 100;
    // Radius of an interior estimate: N photons over π d² at density `count`.
    const float dmax = std::sqrt(float(N) / (kPi * float(count)));
    double r;
    double inner = meanIrradiance(on->map, 0.5f, N, r);
    EXPECT_NEAR(inner / count, 1.0, 0.05) << "interior";
    // Edge estimates are compared with the interior one (the same kernel bias and noise).
    for (float frac : {0.1f, 0.3f, 0.6f}) {
        float x = frac * dmax; // distance from the edge x = 0
        double corrected = meanIrradiance(on->map, x, N, r);
        double literal = meanIrradiance(off->map, x, N, r);
        std::printf("edge distance %.1f dmax: corrected %.4f literal %.4f (of the interior), "
                    "mean radius %.4f (interior %.4f)\n",
                    frac, corrected / inner, literal / inner, r, dmax);
        EXPECT_NEAR(corrected / inner, 1.0, 0.04) << frac;
        if (frac == 0.1f) {
            EXPECT_LT(literal / inner, 0.7); // the literal eq. 4.1: about half dark
        }
    }
    // Coverage of the disk at the edge itself is one half (the pattern's resolution).
    std::vector<uint32_t> g{0};
    float c = on->map.coverageOf(g, {0.0f, 0, 0.5f}, {0, 1, 0}, dmax * dmax, KernelKind::Box);
    EXPECT_NEAR(c, 0.5, 0.07);
    EXPECT_FLOAT_EQ(
        on->map.coverageOf(g, {0.5f, 0, 0.5f}, {0, 1, 0}, dmax * dmax, KernelKind::Silverman),
        1.0f);
}

TEST(Coverage, ExactIntegralsUseTheEstimatesKernelProfiles) {
    // The grouped map's exact kernel integrals (radialPolyOf) and the estimate's weights
    // (kernelProfile) describe the same kernels.
    for (KernelKind k : {KernelKind::Box, KernelKind::Epanechnikov, KernelKind::Silverman}) {
        const GroupBoundary::RadialPoly q = radialPolyOf(k);
        for (int i = 0; i < 100; ++i) {
            const double t = i / 100.0;
            EXPECT_NEAR(q.c0 + t * (q.c1 + t * q.c2), kernelProfile(k, float(t)), 1e-6)
                << int(k) << " at " << t;
        }
    }
}

namespace {
// A map over floor photons (their receiving normals up), one history each.
void buildFloorMap(GroupedPhotonMap& map, const std::vector<Photon>& photons,
                   const HistorySet& histories) {
    const std::vector<Vec3f> normals(photons.size(), Vec3f(0, 1, 0));
    map.build(photons, normals, clusterHistories(histories, 3), 1.0f, GroupMapSettings{});
}

// The Lambertian single pass and the general two-pass estimate at (q, n) (the same constant
// BSDF, not declared constant): the same photons found and used, the same disk, the same
// radiance up to float summation order. Returns the two-pass estimate.
RadianceEstimate expectPassesAgree(const GroupedPhotonMap& map, const Vec3f& q, const Vec3f& n,
                                   int i) {
    EstimateSettings es;
    es.nearest = 50;
    const Vec3f albedo(0.7f, 0.5f, 0.3f), f = albedo * kInvPi;
    GroupQueryContext ctx(map);
    const RadianceEstimate one = estimateRadianceDiffuse(map, ctx, q, n, albedo, es);
    const RadianceEstimate two =
        estimateRadiance(map, ctx, q, n, es, [&](const Vec3f&) { return f; });
    EXPECT_EQ(one.found, two.found) << i;
    EXPECT_EQ(one.used, two.used) << i;
    EXPECT_EQ(one.radius2, two.radius2) << i;
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(one.radiance[c], two.radiance[c], 1e-5f * (1 + two.radiance[c])) << i;
    return two;
}
} // namespace

// A Lambertian receiver's estimate is summed in the grouped map's own pass over the photons
// (WeightedGather::lambertian); it must equal the general two-pass estimate: the same photons
// found and used (those arriving from below are found but not used), the same disk, the same
// radiance up to float summation order.
TEST(Coverage, LambertianSinglePassMatchesTwoPasses) {
    std::vector<Photon> photons;
    HistorySet histories;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<float> u(0, 1);
    // Two overlapping groups on the floor; a tenth of the photons arrive from below the floor's
    // lit side (dot(wi, n) < 0) and must not count.
    for (uint32_t i = 0; i < 40000; ++i) {
        const bool second = i % 3 == 0;
        const float x = second ? 0.4f + 0.6f * u(rng) : 0.8f * u(rng), z = u(rng);
        Photon ph = photonAt({x, 0, z}, i);
        ph.setRelativePower({0.5f + u(rng), 1, 0.25f});
        if (i % 10 == 0) ph.direction = encodeOctahedral(normalize(Vec3f(0.3f, -1, 0)));
        photons.push_back(ph);
        histories.add({0, second ? 9u : 7u, 0});
    }
    GroupedPhotonMap map;
    buildFloorMap(map, photons, histories);
    ASSERT_EQ(map.groups().size(), 2u);
    int compared = 0, belowSeen = 0;
    for (int i = 0; i < 400; ++i) {
        const Vec3f q(1.05f * u(rng) - 0.02f, 0, 1.05f * u(rng) - 0.02f);
        const RadianceEstimate two = expectPassesAgree(map, q, {0, 1, 0}, i);
        compared += two.found > 0;
        belowSeen += two.used < two.found;
    }
    EXPECT_GT(compared, 350);
    EXPECT_GT(belowSeen, 300); // the side filter was exercised
}

// A Lambertian estimate skips a group's per-photon side test where the group's least incident
// cosine and the receiver's normal prove it for every photon (docs/gpm.md, decision 8). Groups
// from straight above, from near grazing and from both sides, read with the normal upright and
// tilted toward and away from the grazing light: the proof must give what the test gives, and
// be made for some groups and refused for others.
TEST(Coverage, LambertianSideProofMatchesThePerPhotonTest) {
    std::vector<Photon> photons;
    HistorySet histories;
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<float> u(0, 1);
    const Vec3f grazing = normalize(Vec3f(-std::tan(1.45f), 1, 0)); // 83 degrees from upright
    for (uint32_t i = 0; i < 60000; ++i) {
        const uint32_t kind = i % 3;
        Photon ph = photonAt({u(rng), 0, u(rng)}, i);
        ph.setRelativePower({0.5f + u(rng), 1, 0.25f});
        if (kind == 1) ph.direction = encodeOctahedral(grazing);
        if (kind == 2 && i % 7 == 0) ph.direction = encodeOctahedral(-grazing); // from below
        photons.push_back(ph);
        histories.add({0, 7u + kind, 0});
    }
    GroupedPhotonMap map;
    buildFloorMap(map, photons, histories);
    ASSERT_EQ(map.groups().size(), 3u);
    int compared = 0;
    // Upright; tilted 5 degrees toward the grazing light (its photons stay above the receiver);
    // 10 degrees away from it (some fall below: the proof must be refused).
    const Vec3f tilts[] = {{0, 1, 0},
                           {-std::sin(0.087f), std::cos(0.087f), 0},
                           {std::sin(0.175f), std::cos(0.175f), 0}};
    for (const Vec3f& n : tilts) {
        const GroupQueryCounters before = map.counters();
        int below = 0;
        for (int i = 0; i < 300; ++i) {
            const Vec3f q(0.1f + 0.8f * u(rng), 0, 0.1f + 0.8f * u(rng));
            const RadianceEstimate two = expectPassesAgree(map, q, n, i);
            compared += two.found > 0;
            below += two.used < two.found;
        }
        const GroupQueryCounters after = map.counters();
        const uint64_t groups = after.sideGroups - before.sideGroups;
        const uint64_t proven = after.sideProven - before.sideProven;
        EXPECT_GT(groups, 0u);
        // Upright and tilted toward the light, the two groups lit from one side are proven;
        // the two-sided group never is; tilted away, the grazing group is refused too.
        EXPECT_GT(proven, 0u);
        EXPECT_LT(proven, groups);
        EXPECT_GT(below, 0); // the two-sided group's photons from below were found and dropped
        if (n.x > 0) {
            EXPECT_LT(proven * 3, groups * 2);
        }
    }
    EXPECT_GT(compared, 800);
}
