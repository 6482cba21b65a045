// PlaneExit, rays from inside a stone answered by its facet planes: the same facet and distance
// as a brute-force double-precision search over every triangle of the scene, never a miss, and
// off when something else lies inside the stone.
#include "core/rng.h"
#include "core/sampling.h"
#include "engine/scene/scene.h"
#include "sceneformat/gems/gem.h"
#include "tests/engine/test_scenes.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>

using namespace gpm;

namespace {

using V3 = std::array<double, 3>;
V3 toD(const Vec3f& v) {
    return {v.x, v.y, v.z};
}
V3 sub(const V3& a, const V3& b) {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
V3 crossD(const V3& a, const V3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dotD(const V3& a, const V3& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// The nearest triangle of the scene along the ray, in double precision, and how close the hit
// lies to the triangle's edges (its smallest barycentric coordinate times the edge scale).
struct Reference {
    double t = INFINITY;
    uint32_t facet = kInvalidId;
    double edgeDistance = 0;
};

Reference bruteForce(const Scene& scene, const Ray& ray) {
    Reference best;
    const V3 o = toD(ray.o), d = toD(ray.d);
    for (const SceneObject& obj : scene.objects()) {
        const MeshData& m = *obj.mesh;
        for (size_t t = 0; t < m.triangles.size(); ++t) {
            const V3 a = toD(m.positions[m.triangles[t][0]]);
            const V3 e1 = sub(toD(m.positions[m.triangles[t][1]]), a);
            const V3 e2 = sub(toD(m.positions[m.triangles[t][2]]), a);
            const V3 p = crossD(d, e2);
            const double det = dotD(e1, p);
            if (std::abs(det) < 1e-300) continue;
            const V3 s = sub(o, a);
            const double u = dotD(s, p) / det;
            const V3 q = crossD(s, e1);
            const double v = dotD(d, q) / det, tt = dotD(e2, q) / det;
            if (u < 0 || v < 0 || u + v > 1 || !(tt > ray.tmin) || tt >= best.t) continue;
            best.t = tt;
            best.facet = obj.facetOffset + m.facetIds[t];
            const double scale = std::sqrt(std::max(dotD(e1, e1), dotD(e2, e2)));
            best.edgeDistance = std::min({u, v, 1 - u - v}) * scale;
        }
    }
    return best;
}

// A brilliant of diameter 1 resting on its floor by the culet, and a light above.
SceneDesc stoneResting() {
    SceneDesc s = test::baseScene(8, 8, 1);
    int floor = test::addMaterial(s, test::matte("floor", 0.8f));
    int stone = test::addMaterial(s, test::glass("glass", 2.4));
    MeshData gem = generateGem(GemDesc{});
    float lowest = INFINITY;
    for (const Vec3f& p : gem.positions) lowest = std::min(lowest, p.y);
    test::addFloor(s, 3, floor, lowest);
    test::addMesh(s, std::move(gem), stone, ObjectType::Gem);
    s.lights.push_back(test::areaLight(Vec3f(0.8f, 1.5f, 0.3f), Vec3f(0.5f, 0.5f, 0),
                                       Vec3f(-0.8f, -1.5f, -0.3f), 10));
    return s;
}

// Rays into the stone and on between its facets by reflection, as a photon runs inside; calls
// f(ray, hit) for every ray from inside.
// `cast` counts the rays cast, those from outside in `first`.
struct Cast {
    int first = 0;
};
template <typename F> int insideRays(const Scene& scene, int paths, F&& f, Cast* cast = nullptr) {
    Rng rng(11, 0);
    int n = 0;
    for (int i = 0; i < paths; ++i) {
        Vec3f o = sampleUniformSphere(rng.uniform2()) * 2.5f;
        Vec3f target(rng.uniform() - 0.5f, rng.uniform() * 0.6f - 0.2f, rng.uniform() - 0.5f);
        Hit h;
        if (cast) ++cast->first;
        if (!scene.intersect(Ray{o, normalize(target - o)}, h) || h.object != 1) continue;
        // Into the stone in a uniformly random direction, then up to six mirror bounces.
        Vec3f d = sampleUniformSphere(rng.uniform2());
        if (dot(d, h.ng) > 0) d = -d;
        for (int bounce = 0; bounce < 7; ++bounce) {
            Ray r = spawnRay(h, d);
            Hit h2;
            bool found = scene.intersect(r, h2);
            f(r, found, h2);
            ++n;
            if (!found || h2.object != 1) break;
            d = reflect(-d, h2.ng);
            h = h2;
        }
    }
    return n;
}

} // namespace

TEST(PlaneExit, SameFacetAndDistanceAsBruteForce) {
    SceneDesc desc = stoneResting();
    Scene scene(desc, SpectralContext{});
    scene.resetRayCount();
    int misses = 0, wrongFacet = 0, nearEdge = 0, far = 0;
    double worstDt = 0;
    Cast cast;
    int n = insideRays(
        scene, 3000,
        [&](const Ray& r, bool found, const Hit& h) {
            Reference ref = bruteForce(scene, r);
            if (!found) {
                ++misses;
                return;
            }
            // On an edge shared by two facets either answer is right.
            if (ref.edgeDistance < 1e-5) {
                ++nearEdge;
                return;
            }
            wrongFacet += h.facet != ref.facet;
            worstDt = std::max(worstDt, std::abs(double(h.t) - ref.t));
            far += std::abs(double(h.t) - ref.t) > 1e-5;
        },
        &cast);
    std::printf("%d rays from inside: %llu answered by planes, %d near an edge, worst |dt| %.3g\n",
                n, (unsigned long long)scene.planeExitCount(), nearEdge, worstDt);
    ASSERT_GT(n, 5000);
    EXPECT_EQ(misses, 0) << "light leaked out of the stone";
    EXPECT_EQ(wrongFacet, 0);
    EXPECT_EQ(far, 0) << "worst |t - t_ref| " << worstDt;
    EXPECT_LT(nearEdge, n / 100);
    // The planes answered nearly all of them (the rest start within the clearance of a plane).
    EXPECT_GT(double(scene.planeExitCount()), 0.95 * n) << scene.planeExitCount() << " of " << n;
    // Each ray counted once in rayCount, whichever answered it.
    EXPECT_EQ(scene.rayCount(), uint64_t(n + cast.first));
}

TEST(PlaneExit, OffWhenSomethingIsInsideTheStone) {
    SceneDesc desc = stoneResting();
    int dark = test::addMaterial(desc, test::matte("inclusion", 0.1f));
    test::addBox(desc, Vec3f(-0.05f, -0.05f, -0.05f), Vec3f(0.05f, 0.05f, 0.05f), dark);
    Scene scene(desc, SpectralContext{});
    scene.resetRayCount();
    int inclusionHits = 0, wrong = 0;
    int n = insideRays(scene, 1500, [&](const Ray& r, bool found, const Hit& h) {
        Reference ref = bruteForce(scene, r);
        inclusionHits += found && h.object == 2;
        wrong += found && ref.edgeDistance > 1e-5 && h.facet != ref.facet;
    });
    ASSERT_GT(n, 1000);
    EXPECT_EQ(scene.planeExitCount(), 0u);
    EXPECT_GT(inclusionHits, 0);
    EXPECT_EQ(wrong, 0);
}
