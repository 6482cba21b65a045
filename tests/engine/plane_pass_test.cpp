// The plane pass's kernels (engine/scene/plane_pass.h): SSE2, AVX and AVX-512 give the scalar
// reference's bits (the distance behind the nearest plane, the exit t, the exit plane) on a
// brilliant's planes for rays from inside, near its surface and outside, and break ties as it does,
// to the lowest plane.
#include "core/ray.h"
#include "core/rng.h"
#include "core/sampling.h"
#include "engine/scene/convex_solid.h"
#include "engine/scene/plane_pass.h"
#include "sceneformat/gems/gem.h"

#include <gtest/gtest.h>

#include <bit>
#include <functional>
#include <string>
#include <vector>

using namespace gpm;

namespace {

constexpr float kClearance = 1e-5f;

using Kernel = std::function<PlanePassResult(const PlaneSoa&, const Vec3f&, const Vec3f&)>;

// The kernels this machine runs, by name.
std::vector<std::pair<std::string, Kernel>> kernels() {
    std::vector<std::pair<std::string, Kernel>> k;
    k.push_back({"dispatch", [](const PlaneSoa& s, const Vec3f& o, const Vec3f& d) {
                     return planePass(s, o, d, kClearance);
                 }});
#if defined(__x86_64__)
    k.push_back({"sse2", [](const PlaneSoa& s, const Vec3f& o, const Vec3f& d) {
                     return planePassSse(s, o, d, kClearance);
                 }});
    if (planePassHasAvx())
        k.push_back({"avx", [](const PlaneSoa& s, const Vec3f& o, const Vec3f& d) {
                         return planePassAvx(s, o, d, kClearance);
                     }});
    if (planePassHasAvx512())
        k.push_back({"avx512", [](const PlaneSoa& s, const Vec3f& o, const Vec3f& d) {
                         return planePassAvx512(s, o, d, kClearance);
                     }});
#endif
    return k;
}

// Whether a kernel's answer is the reference's: `behind` always, bit for bit; the exit where the
// origin is inside (behind >= clearance), bit for bit and the same plane.
::testing::AssertionResult sameAnswer(const PlanePassResult& ref, const PlanePassResult& got) {
    if (std::bit_cast<uint32_t>(ref.behind) != std::bit_cast<uint32_t>(got.behind))
        return ::testing::AssertionFailure() << "behind " << got.behind << " != " << ref.behind;
    if (!(ref.behind >= kClearance)) return ::testing::AssertionSuccess();
    if (std::bit_cast<uint32_t>(ref.t) != std::bit_cast<uint32_t>(got.t) || ref.plane != got.plane)
        return ::testing::AssertionFailure() << "t " << got.t << " plane " << got.plane
                                             << " != " << ref.t << " plane " << ref.plane;
    return ::testing::AssertionSuccess();
}

// A direction with some components zeroed (the planes it runs along have dot(n, d) = 0 exactly).
Vec3f withZeros(Vec3f d, uint32_t pattern) {
    if (pattern & 1) d.x = 0;
    if (pattern & 2) d.y = 0;
    if (pattern & 4) d.z = 0;
    return lengthSquared(d) > 0 ? normalize(d) : Vec3f(0, 1, 0);
}

} // namespace

TEST(PlanePass, KernelsGiveTheReferenceBitsOnABrilliant) {
    MeshData m = generateGem(GemDesc{});
    const ConvexSolid solid = convexSolidOf(m);
    ASSERT_TRUE(solid.convex);
    ASSERT_GT(solid.planes(), 50u);
    const PlaneArrays planes(solid);
    const PlaneSoa soa = planes.soa();
    Bounds3f b;
    for (const Vec3f& p : m.positions) b.expand(p);
    const Vec3f centre = (b.lo + b.hi) * 0.5f, half = (b.hi - b.lo) * 0.6f;
    Rng rng(21, 0);
    int inside = 0, nearSurface = 0;
    for (int i = 0; i < 200000; ++i) {
        // Origins over a box a little larger than the stone's; every eighth in a facet's clearance
        // band (a point of the facet moved along its normal), where inside flips.
        Vec3f o = centre + half * (Vec3f(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0f -
                                   Vec3f(1, 1, 1));
        if (i % 8 == 0) {
            const uint32_t tri = rng.uniformInt(uint32_t(m.triangles.size()));
            const auto& t = m.triangles[tri];
            const Vec2f u = sampleUniformTriangle(rng.uniform2());
            o = m.positions[t[0]] * (1 - u.x - u.y) + m.positions[t[1]] * u.x +
                m.positions[t[2]] * u.y;
            o -= solid.normals[solid.planeOfTriangle[tri]] * (kClearance * (rng.uniform() * 4 - 1));
        }
        Vec3f d = sampleUniformSphere(rng.uniform2());
        if (i % 5 == 0) d = withZeros(d, 1 + rng.uniformInt(6));
        const PlanePassResult ref = planePassScalar(soa, o, d);
        inside += ref.behind >= kClearance;
        nearSurface += std::abs(ref.behind) < 4 * kClearance;
        for (const auto& [name, kernel] : kernels())
            ASSERT_TRUE(sameAnswer(ref, kernel(soa, o, d))) << name << ", ray " << i;
    }
    // Both sides of the clearance were exercised.
    EXPECT_GT(inside, 40000);
    EXPECT_GT(nearSurface, 1000);
}

TEST(PlanePass, TiesGoToTheLowestPlane) {
    // A unit cube's six planes, each listed several times (the copies in other lanes and other
    // blocks), then padding. Rays from the centre meet every copy of a face at the same
    // t; along a diagonal, three faces at once.
    const Vec3f faces[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    const int order[] = {4, 0, 2, 5, 1, 3, 0, 2, 4, 3, 1, 5, 2, 0, 4, 5, 3, 1, 0, 2, 4};
    std::vector<float> nx, ny, nz, off;
    for (int f : order)
        nx.push_back(faces[f].x), ny.push_back(faces[f].y), nz.push_back(faces[f].z),
            off.push_back(0.5f);
    while (nx.size() % PlaneSoa::kPlaneBlock)
        nx.push_back(0), ny.push_back(0), nz.push_back(0), off.push_back(1e30f);
    const PlaneSoa soa{nx.data(), ny.data(), nz.data(), off.data(), nx.size()};
    auto lowestFacing = [&](const Vec3f& d) { // the first listed plane whose face d meets first
        uint32_t best = UINT32_MAX;
        float bestT = kInfinity;
        for (size_t i = 0; i < std::size(order); ++i) {
            const float dn = dot(faces[order[i]], d);
            if (dn > 0 && 0.5f / dn < bestT) bestT = 0.5f / dn, best = uint32_t(i);
        }
        return best;
    };
    int ties = 0;
    for (int sx = -1; sx <= 1; ++sx)
        for (int sy = -1; sy <= 1; ++sy)
            for (int sz = -1; sz <= 1; ++sz) {
                if (!sx && !sy && !sz) continue;
                const Vec3f d = Vec3f(float(sx), float(sy), float(sz));
                const PlanePassResult ref = planePassScalar(soa, Vec3f(0, 0, 0), d);
                EXPECT_EQ(ref.plane, lowestFacing(d));
                ++ties;
                for (const auto& [name, kernel] : kernels())
                    EXPECT_TRUE(sameAnswer(ref, kernel(soa, Vec3f(0, 0, 0), d)))
                        << name << " along " << sx << " " << sy << " " << sz;
            }
    EXPECT_EQ(ties, 26);
}
