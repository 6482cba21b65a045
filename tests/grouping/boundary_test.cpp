// Group boundaries: shapes, degenerate groups, and the sector test against a winding-number
// point-in-polygon on the boundary's own outline.
#include "engine/grouping/boundary.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

using namespace gpm;

namespace {
using Pts = std::vector<Vec3f>;
const Vec3f kUp{0, 1, 0};

// Photons on the y = 0.5 plane (a floor), given 2-D (x, z) positions.
Pts onFloor(const std::vector<Vec2f>& xz) {
    Pts p;
    for (auto& v : xz) p.push_back({v.x, 0.5f, v.y});
    return p;
}

std::vector<Vec2f> sample(size_t n, uint64_t seed, auto&& inside, float lo = -2, float hi = 2) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(lo, hi);
    std::vector<Vec2f> out;
    while (out.size() < n) {
        Vec2f p(u(rng), u(rng));
        if (inside(p)) out.push_back(p);
    }
    return out;
}

float distToLoop(const std::vector<Vec2f>& loop, Vec2f q) {
    float best = INFINITY;
    for (size_t i = 0; i < loop.size(); ++i) {
        Vec2f a = loop[i], b = loop[(i + 1) % loop.size()], d = b - a;
        float t = dot(d, d) > 0 ? std::clamp(dot(q - a, d) / dot(d, d), 0.0f, 1.0f) : 0.0f;
        Vec2f c = a + d * t - q;
        best = std::min(best, std::sqrt(dot(c, c)));
    }
    return best;
}

// Every photon inside; the sector test agrees with winding on random points away from edges.
void checkBoundary(const GroupBoundary& b, const Pts& pts, uint64_t seed, float extent = 3) {
    for (size_t i = 0; i < pts.size(); ++i) {
        bool in = b.contains(pts[i]);
        EXPECT_TRUE(in) << "photon " << i << " outside its own boundary";
    }
    auto loop = b.outline();
    for (auto& v : loop) ASSERT_TRUE(std::isfinite(v.x) && std::isfinite(v.y));
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(-extent, extent);
    int checked = 0, inside = 0;
    for (int k = 0; k < 20000; ++k) {
        Vec3f x(u(rng), 0.5f, u(rng));
        Vec2f q = b.plane().project(x);
        if (distToLoop(loop, q) < 1e-4f) continue;
        bool ref = pointInPolygonWinding(loop, q);
        ASSERT_EQ(b.contains(x), ref) << "at (" << x.x << ", " << x.z << ")";
        ++checked;
        inside += ref;
    }
    EXPECT_GT(checked, 15000);
    EXPECT_LT(inside, checked) << "no random point fell outside";
}

// Andrew's monotone chain: the convex hull area (reference for convex groups).
double hullArea(std::vector<Vec2f> p) {
    std::sort(p.begin(), p.end(),
              [](Vec2f a, Vec2f b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
    std::vector<Vec2f> h(2 * p.size());
    size_t k = 0;
    for (size_t i = 0; i < p.size(); ++i) {
        while (k >= 2 && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
        h[k++] = p[i];
    }
    for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
        while (k >= t && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
        h[k++] = p[i];
    }
    h.resize(k - 1);
    double a = 0;
    for (size_t i = 0; i < h.size(); ++i) a += cross(h[i], h[(i + 1) % h.size()]);
    return a / 2;
}

double loopArea(const std::vector<Vec2f>& loop) {
    double a = 0;
    for (size_t i = 0; i < loop.size(); ++i) a += cross(loop[i], loop[(i + 1) % loop.size()]);
    return a / 2;
}
} // namespace

TEST(Boundary, ConvexDiskIsItsHull) {
    auto xz = sample(400, 1, [](Vec2f p) { return dot(p, p) <= 1; });
    Pts pts = onFloor(xz);
    GroupBoundary b = GroupBoundary::build(pts, kUp, 1.25f);
    ASSERT_EQ(b.kind(), GroupBoundary::Kind::Polygon);
    EXPECT_EQ(b.concaveGaps(), 0u);
    checkBoundary(b, pts, 11);
    std::vector<Vec2f> proj;
    for (auto& p : pts) proj.push_back(b.plane().project(p));
    EXPECT_NEAR(std::abs(loopArea(b.outline())), hullArea(proj), 1e-4); // exactly the hull
    // The dissertation's literal window opens false gaps among random photons (docs/gpm.md).
    GroupBoundary lit = GroupBoundary::build(pts, kUp, 1.25f, GroupBoundary::Window::Literal);
    EXPECT_GT(lit.concaveGaps(), 40u);
    checkBoundary(lit, pts, 21);
    EXPECT_GT(loopArea(b.outline()), 0); // counter-clockwise
    EXPECT_FALSE(b.contains({1.2f, 0.5f, 0}));
    EXPECT_TRUE(b.contains({0.5f, 0.5f, 0.5f}));
}

TEST(Boundary, ConcaveWedgeGoesBackToPivot) {
    // A "pac-man": the unit disk without the wedge |angle| < 45 degrees, dense at the centre so
    // the pivot sits at the mouth's apex.
    auto body = [](Vec2f p) { return dot(p, p) <= 1 && !(p.x > 0 && std::abs(p.y) < p.x); };
    auto xz = sample(600, 2, body);
    for (int k = 0; k < 30; ++k) xz.push_back({-0.01f * float(k % 5), 0.002f * float(k / 5)});
    Pts pts = onFloor(xz);
    GroupBoundary b = GroupBoundary::build(pts, kUp, 1.25f);
    ASSERT_EQ(b.kind(), GroupBoundary::Kind::Polygon);
    EXPECT_GE(b.concaveGaps(), 1u);
    checkBoundary(b, pts, 12);
    EXPECT_FALSE(b.contains({0.6f, 0.5f, 0.0f})); // inside the mouth
    EXPECT_TRUE(b.contains({-0.6f, 0.5f, 0.0f}));
}

TEST(Boundary, LShapedAndTwoLobed) {
    auto L = [](Vec2f p) {
        return p.x >= 0 && p.y >= 0 && p.x <= 2 && p.y <= 2 && (p.x <= 1 || p.y <= 1);
    };
    Pts l = onFloor(sample(500, 3, L, 0, 2));
    GroupBoundary bl = GroupBoundary::build(l, kUp, 1.25f);
    checkBoundary(bl, l, 13);
    EXPECT_LE(std::abs(loopArea(bl.outline())), 4.0); // never more than the bounding square

    auto lobes = [](Vec2f p) {
        Vec2f a = p - Vec2f(-1.2f, 0), c = p - Vec2f(1.2f, 0);
        return dot(a, a) <= 0.36f || dot(c, c) <= 0.36f;
    };
    Pts two = onFloor(sample(500, 4, lobes));
    GroupBoundary b2 = GroupBoundary::build(two, kUp, 1.0f);
    ASSERT_EQ(b2.kind(), GroupBoundary::Kind::Polygon);
    checkBoundary(b2, two, 14);
    EXPECT_GE(b2.concaveGaps(), 1u); // the far lobe is reached through C
    EXPECT_FALSE(b2.contains({0.0f, 0.5f, 1.0f}));
}

TEST(Boundary, ThreePhotonsAreATriangle) {
    Pts pts = onFloor({{0, 0}, {1, 0}, {0, 1}});
    for (float m : {1.0f, 1.25f, 1.5f}) {
        GroupBoundary b = GroupBoundary::build(pts, kUp, m);
        ASSERT_EQ(b.kind(), GroupBoundary::Kind::Polygon);
        EXPECT_NEAR(std::abs(loopArea(b.outline())), 0.5, 1e-5);
        checkBoundary(b, pts, 15);
        EXPECT_TRUE(b.contains({0.25f, 0.5f, 0.25f}));
        EXPECT_FALSE(b.contains({0.6f, 0.5f, 0.6f}));
    }
}

// A very short outer edge (two boundary photons 1e-5 apart, as close pairs on a dense caustic
// are) has the same thin tolerance band as any other edge. The band was once eps / length: here
// 0.15, a bulge three times the group's own radius, and on the brilliant it made the grid's
// margins (the largest band of a group) wider than its cells.
TEST(Boundary, ShortEdgeKeepsAThinBand) {
    const float rad = 0.05f;
    std::vector<Vec2f> xz;
    const int sides = 24;
    for (int i = 0; i < sides; ++i) {
        float a = 2 * kPi * float(i) / float(sides);
        xz.push_back({0.3f + rad * std::cos(a), 0.2f + rad * std::sin(a)});
    }
    // Vertex 0 split in two along the circle: an outer edge of length 1e-5.
    xz.push_back({0.3f + rad, 0.2f + 1e-5f});
    for (Vec2f v : sample(
             60, 3, [](Vec2f q) { return dot(q, q) < 0.7f * 0.7f; }, -1, 1))
        xz.push_back({0.3f + rad * v.x, 0.2f + rad * v.y});
    Pts pts = onFloor(xz);
    GroupBoundary b = GroupBoundary::build(pts, kUp, 1.25f);
    ASSERT_EQ(b.kind(), GroupBoundary::Kind::Polygon);
    EXPECT_LE(b.edgeTolerance(), 1e-5f);
    checkBoundary(b, pts, 21, 0.4f);
    // Just outside the short edge, radially (10 bands and 1 mm out), and just inside it.
    for (float out : {10 * b.edgeTolerance(), 1e-3f, 1e-2f}) {
        Vec3f x(0.3f + rad + out, 0.5f, 0.2f + 0.5e-5f);
        EXPECT_FALSE(b.contains(x)) << out;
        EXPECT_FALSE(pointInPolygonWinding(b.outline(), b.plane().project(x)));
    }
    EXPECT_TRUE(b.contains({0.3f + rad - 1e-3f, 0.5f, 0.2f + 0.5e-5f}));
    // The disk test honours the same band: decided clear of the edge only beyond it.
    const Vec2f q = b.plane().project({0.3f + rad + 1e-3f, 0.5f, 0.2f});
    EXPECT_FALSE(b.containsDisk2d(q, 1e-4f));
}

TEST(Boundary, CollinearBecomesAThinStrip) {
    Pts pts;
    for (int i = 0; i < 20; ++i) pts.push_back({float(i) * 0.1f, 0.5f, 0.3f});
    GroupBoundary b = GroupBoundary::build(pts, kUp, 1.25f);
    ASSERT_EQ(b.kind(), GroupBoundary::Kind::Strip);
    checkBoundary(b, pts, 16);
    EXPECT_TRUE(b.contains({0.55f, 0.5f, 0.3f}));
    EXPECT_FALSE(b.contains({0.55f, 0.5f, 0.5f})); // 0.2 off the line: outside the strip
    EXPECT_FALSE(b.contains({2.5f, 0.5f, 0.3f}));
    // Two photons (after merging, a noise group can't reach here, but a caller might pass it).
    GroupBoundary two = GroupBoundary::build(Pts{{0, 0, 0}, {1, 0, 0}}, kUp, 1.25f);
    EXPECT_EQ(two.kind(), GroupBoundary::Kind::Strip);
}

TEST(Boundary, CoincidentBecomesATinyDisk) {
    Pts pts(10, Vec3f(0.3f, 0.5f, 0.7f));
    GroupBoundary b = GroupBoundary::build(pts, kUp, 1.25f);
    ASSERT_EQ(b.kind(), GroupBoundary::Kind::Disk);
    EXPECT_TRUE(b.contains(pts[0]));
    EXPECT_FALSE(b.contains({0.31f, 0.5f, 0.7f}));
    // Most photons on one spot plus a few around it: still a valid polygon, no NaN.
    Pts mixed(50, Vec3f(0, 0.5f, 0));
    mixed.push_back({1, 0.5f, 0});
    mixed.push_back({0, 0.5f, 1});
    mixed.push_back({-1, 0.5f, -1});
    GroupBoundary bm = GroupBoundary::build(mixed, kUp, 1.25f);
    ASSERT_EQ(bm.kind(), GroupBoundary::Kind::Polygon);
    checkBoundary(bm, mixed, 17);
    GroupBoundary empty = GroupBoundary::build(Pts{}, kUp, 1.25f);
    EXPECT_FALSE(empty.contains({0, 0, 0}));
}

TEST(Boundary, TiltedPlaneAndFittedNormal) {
    // Photons on a 30-degree tilted plane; once with the true normal, once with none (fitted).
    Vec3f n = normalize(Vec3f(0, std::cos(0.5236f), std::sin(0.5236f)));
    Frame f(n);
    auto xz = sample(300, 5, [](Vec2f p) { return dot(p, p) <= 1; });
    Pts pts;
    for (auto& v : xz) pts.push_back(Vec3f(1, 2, 3) + f.s * v.x + f.t * v.y);
    for (Vec3f given : {n, Vec3f(0, 0, 0)}) {
        GroupBoundary b = GroupBoundary::build(pts, given, 1.25f);
        ASSERT_EQ(b.kind(), GroupBoundary::Kind::Polygon);
        for (auto& p : pts) EXPECT_TRUE(b.contains(p));
        EXPECT_FALSE(b.contains(Vec3f(1, 2, 3) + f.s * 1.3f));
        EXPECT_NEAR(std::abs(dot(b.plane().n, n)), 1.0f, 1e-4f);
    }
}

// The exact kernel mass over boundary ∩ disk (kernelMass2d) against a brute-force integral on a
// fine grid with the winding-number test, for convex, concave (gaps back to C), two-lobed, strip
// and disk boundaries, disks centred inside, outside and across edges, for all three kernels.
TEST(Boundary, KernelMassOverDiskMatchesBruteForce) {
    const GroupBoundary::RadialPoly kernels[3] = {{1, 0, 0}, {2, -2, 0}, {3, -6, 3}};
    std::vector<GroupBoundary> shapes;
    shapes.push_back(GroupBoundary::build(
        onFloor(sample(300, 11, [](Vec2f p) { return dot(p, p) < 1.0f; })), kUp, 1.25f));
    shapes.push_back(GroupBoundary::build( // an L: concave, with gaps back to C
        onFloor(sample(
            400, 12, [](Vec2f p) { return p.x < -0.5f || p.y < -0.5f; }, -1.5f, 1.5f)),
        kUp, 1.25f));
    shapes.push_back(GroupBoundary::build( // two lobes
        onFloor(sample(400, 13,
                       [](Vec2f p) {
                           Vec2f a = p - Vec2f(-0.8f, 0), b = p - Vec2f(0.8f, 0);
                           return dot(a, a) < 0.36f || dot(b, b) < 0.36f || std::abs(p.y) < 0.1f;
                       })),
        kUp, 1.25f));
    shapes.push_back(GroupBoundary::build(onFloor({{-1, -0.5f}, {0, 0}, {1, 0.5f}}), kUp, 1.25f));
    shapes.push_back(
        GroupBoundary::build(onFloor({{0.2f, 0.1f}, {0.2f, 0.1f}, {0.2f, 0.1f}}), kUp, 1.25f));
    ASSERT_EQ(shapes[1].kind(), GroupBoundary::Kind::Polygon);
    EXPECT_GT(shapes[1].concaveGaps(), 0u);
    ASSERT_EQ(shapes[3].kind(), GroupBoundary::Kind::Strip);
    ASSERT_EQ(shapes[4].kind(), GroupBoundary::Kind::Disk);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<float> u(-1.6f, 1.6f), ur(0.05f, 1.2f);
    int checked = 0, partial = 0, hinted = 0;
    for (size_t s = 0; s < shapes.size(); ++s) {
        const GroupBoundary& b = shapes[s];
        const std::vector<Vec2f> loop = b.outline();
        const int trials = s < 3 ? 40 : 8;
        for (int t = 0; t < trials; ++t) {
            Vec2f q(u(rng), u(rng));
            float r = ur(rng);
            if (s >= 3) { // the tiny shapes: disks around them, some holding them whole
                const Vec2f c = loop[0];
                q = c + Vec2f(u(rng), u(rng)) * 0.4f, r = 0.05f + 0.5f * ur(rng);
            }
            const int R = 300;
            const double cell = 2.0 * r / R;
            double brute[3] = {0, 0, 0};
            for (int j = 0; j < R; ++j)
                for (int i = 0; i < R; ++i) {
                    Vec2f y(float(q.x - r + (i + 0.5) * cell), float(q.y - r + (j + 0.5) * cell));
                    const Vec2f d = y - q;
                    const double x = double(dot(d, d)) / (double(r) * r);
                    if (x >= 1 || !pointInPolygonWinding(loop, y)) continue;
                    for (int k = 0; k < 3; ++k) {
                        const GroupBoundary::RadialPoly& K = kernels[k];
                        brute[k] += (K.c0 + x * (K.c1 + x * K.c2)) / (kPi * r * r) * cell * cell;
                    }
                }
            for (int k = 0; k < 3; ++k) {
                const double exact = b.kernelMass2d(q, r, kernels[k]);
                ASSERT_NEAR(exact, brute[k], 0.004 + 0.01 * brute[k])
                    << "shape " << s << " kernel " << k << " q (" << q.x << ", " << q.y << ") r "
                    << r;
                // Told that q is inside (a struck group), the winding comes for free: same mass.
                if (b.contains2d(q) && pointInPolygonWinding(loop, q)) {
                    ASSERT_NEAR(b.kernelMass2d(q, r, kernels[k], true), exact, 1e-9);
                    ++hinted;
                }
            }
            ++checked;
            partial += brute[2] > 0.02 && brute[2] < 0.98;
        }
    }
    EXPECT_EQ(checked, 136);
    EXPECT_GT(hinted, 60);  // the hinted path ran on many of them
    EXPECT_GT(partial, 30); // most disks cross an edge: the case the formula is for
    // Whole disks: inside a big convex boundary, and wholly outside it.
    const GroupBoundary big = GroupBoundary::build(
        onFloor({{-5, -5}, {5, -5}, {5, 5}, {-5, 5}, {0, 0.1f}, {0.3f, -2}}), kUp, 1.25f);
    for (const auto& K : kernels) {
        EXPECT_NEAR(big.kernelMass2d({0.5f, 0.5f}, 1.0f, K), 1.0, 1e-9);
        EXPECT_NEAR(big.kernelMass2d({12, 0}, 1.0f, K), 0.0, 1e-9);
    }
}
