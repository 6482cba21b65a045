// The radiance estimate against analytic irradiance: uniform photon density on a plane, each
// kernel, the max-radius cap, and the below-the-surface direction filter.
#include "engine/photon_map/estimate.h"

#include <gtest/gtest.h>

#include <random>

using namespace gpm;

namespace {

// M photons uniform on the unit square in the y = 0 plane, relative power 1 each (white), incident
// directions above (or, for a share `below`, under) the plane.
PhotonKdTree planeMap(size_t m, float below, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0, 1);
    std::vector<Photon> ph(m);
    for (size_t i = 0; i < m; ++i) {
        Photon& p = ph[i];
        p = Photon{};
        p.position = Vec3f(u(rng), 0.0f, u(rng));
        p.setRelativePower(Vec3f(1, 1, 1));
        Vec3f wi = normalize(Vec3f(u(rng) - 0.5f, 0.2f + u(rng), u(rng) - 0.5f));
        if (u(rng) < below) wi.y = -wi.y;
        p.direction = encodeOctahedral(wi);
        p.index = uint32_t(i);
    }
    return PhotonKdTree(std::move(ph));
}

// Mean estimated radiance (green channel) over interior query points.
double meanEstimate(const PhotonKdTree& tree, float scale, const EstimateSettings& s, Vec3f albedo,
                    int queries, double* meanRadius = nullptr) {
    KdTreeLookup lookup(&tree, scale);
    QueryContext ctx(lookup);
    std::mt19937 rng(1234);
    std::uniform_real_distribution<float> u(0.1f, 0.9f);
    double sum = 0, rsum = 0;
    for (int q = 0; q < queries; ++q) {
        RadianceEstimate e = estimateRadianceDiffuse(lookup, ctx, Vec3f(u(rng), 0, u(rng)),
                                                     Vec3f(0, 1, 0), albedo, s);
        EXPECT_TRUE(isFinite(e.radiance));
        sum += e.radiance.y;
        rsum += std::sqrt(e.radius2);
    }
    if (meanRadius) *meanRadius = rsum / queries;
    return sum / queries;
}

} // namespace

TEST(Estimate, KernelsMatchUniformIrradiance) {
    const size_t m = 200000;
    const float watts = 10.0f; // total flux on the unit square: E = 10 W/m²
    PhotonKdTree tree = planeMap(m, 0.0f, 1);
    const Vec3f albedo(0.6f, 0.6f, 0.6f);
    const double expected = 0.6 / kPi * watts; // L = ρ/π E
    for (KernelKind k :
         {KernelKind::Silverman, KernelKind::Cone, KernelKind::Epanechnikov, KernelKind::Box}) {
        EstimateSettings s;
        s.kernel = k;
        s.nearest = 50;
        double got = meanEstimate(tree, watts / float(m), s, albedo, 4000);
        EXPECT_NEAR(got / expected, 1.0, 0.02) << toString(k);
    }
}

TEST(Estimate, MaxRadiusCapUsesTheCapDisk) {
    const size_t m = 200000;
    PhotonKdTree tree = planeMap(m, 0.0f, 2);
    EstimateSettings s;
    s.nearest = 500; // would need r ≈ 0.028; the cap cuts it to 0.01 (about 63 photons)
    s.maxRadius = 0.01f;
    double meanR = 0;
    double got = meanEstimate(tree, 1.0f / float(m), s, Vec3f(1, 1, 1), 3000, &meanR);
    EXPECT_NEAR(meanR, 0.01, 1e-6);
    EXPECT_NEAR(got / (1.0 / kPi), 1.0, 0.02);
}

TEST(Estimate, PhotonsFromBelowAreNotCounted) {
    const size_t m = 200000;
    PhotonKdTree tree = planeMap(m, 0.5f, 3); // half arrive from under the plane
    EstimateSettings s;
    s.nearest = 100;
    double got = meanEstimate(tree, 1.0f / float(m), s, Vec3f(1, 1, 1), 3000);
    EXPECT_NEAR(got / (0.5 / kPi), 1.0, 0.03);
    // Seen from below (normal flipped) the other half counts.
    KdTreeLookup lookup(&tree, 1.0f / float(m));
    QueryContext ctx(lookup);
    RadianceEstimate up =
        estimateRadianceDiffuse(lookup, ctx, {0.5f, 0, 0.5f}, {0, 1, 0}, {1, 1, 1}, s);
    RadianceEstimate down =
        estimateRadianceDiffuse(lookup, ctx, {0.5f, 0, 0.5f}, {0, -1, 0}, {1, 1, 1}, s);
    EXPECT_EQ(up.found, 100u);
    EXPECT_EQ(up.used + down.used, 100u);
}

TEST(Estimate, EmptyMapAndKernelNormalisation) {
    PhotonKdTree empty;
    KdTreeLookup lookup(&empty, 1.0f);
    QueryContext ctx(lookup);
    EstimateSettings s;
    RadianceEstimate e = estimateRadianceDiffuse(lookup, ctx, {0, 0, 0}, {0, 1, 0}, {1, 1, 1}, s);
    EXPECT_EQ(e.found, 0u);
    EXPECT_EQ(e.radiance, Vec3f(0, 0, 0));
    // Each kernel integrates to 1 over its disk (midpoint rule in r).
    for (KernelKind k :
         {KernelKind::Silverman, KernelKind::Cone, KernelKind::Epanechnikov, KernelKind::Box}) {
        const float r2 = 4.0f;
        double sum = 0;
        const int steps = 20000;
        for (int i = 0; i < steps; ++i) {
            double r = (i + 0.5) / steps * 2.0;
            sum += kernelWeight(k, float(r * r), r2) * 2 * kPi * r * (2.0 / steps);
        }
        EXPECT_NEAR(sum, 1.0, 1e-3) << toString(k);
    }
}
