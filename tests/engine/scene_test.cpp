// The Embree scene: hits, global facet ids, robust spawning (no self-hits, no leaks at edges and
// vertices of closed meshes, no tunnelling through thin parts), ray counting and vertex-check
// retries, the stats a render gives of its gems, and per-phase peak memory.
#include "core/rng.h"
#include "core/sampling.h"
#include "engine/render.h"
#include "engine/scene/scene.h"
#include "sceneformat/gems/gem.h"
#include "tests/engine/test_scenes.h"

#include <gtest/gtest.h>

#include <cmath>

#include <sys/mman.h>

using namespace gpm;

TEST(Scene, HitFieldsAndGlobalFacets) {
    SceneDesc s = test::baseScene(8, 8, 1);
    int white = test::addMaterial(s, test::matte("white", 0.5f));
    test::addFloor(s, 2, white);
    test::addBox(s, Vec3f(-0.5f, 0.5f, -0.5f), Vec3f(0.5f, 1.5f, 0.5f), white);
    Scene scene(s, SpectralContext{});
    ASSERT_EQ(scene.objects().size(), 2u);
    EXPECT_EQ(scene.objects()[1].facetOffset, 1u); // the floor has one facet
    EXPECT_EQ(scene.facetCount(), 7u);
    Hit h;
    ASSERT_TRUE(scene.intersect(Ray{Vec3f(0, 3, 0), Vec3f(0, -1, 0)}, h));
    EXPECT_NEAR(h.t, 1.5f, 1e-5f);
    EXPECT_EQ(h.object, 1u);
    EXPECT_NEAR(h.ng.y, 1.0f, 1e-6f); // box is outward-facing: the top faces +y
    EXPECT_TRUE(h.frontFace);
    EXPECT_GE(h.facet, 1u);
    EXPECT_LT(h.facet, 7u);
    EXPECT_EQ(scene.facetObject(h.facet), 1u);
    EXPECT_NEAR(h.p.y, 1.5f, 1e-6f);
    EXPECT_EQ(h.material, &scene.objectMaterial(1));
    // Beside the box: the floor, facet 0.
    ASSERT_TRUE(scene.intersect(Ray{Vec3f(1.5f, 3, 0), Vec3f(0, -1, 0)}, h));
    EXPECT_EQ(h.object, 0u);
    EXPECT_EQ(h.facet, 0u);
    EXPECT_TRUE(scene.occluded(Ray{Vec3f(0, 3, 0), Vec3f(0, -1, 0)}, 10.0f));
    EXPECT_FALSE(scene.occluded(Ray{Vec3f(0, 3, 0), Vec3f(0, -1, 0)}, 1.0f));
    EXPECT_EQ(scene.rayCount(), 4u);
}

TEST(Scene, AreaLightQuadIsHitFromItsFrontAndBlocks) {
    SceneDesc s = test::baseScene(8, 8, 1);
    int white = test::addMaterial(s, test::matte("white", 0.5f));
    test::addFloor(s, 2, white);
    s.lights.push_back(test::areaLight(Vec3f(0, 2, 0), Vec3f(0.5f, 0.5f, 0), Vec3f(0, -1, 0), 10));
    Scene scene(s, SpectralContext{});
    Hit h;
    ASSERT_TRUE(scene.intersect(Ray{Vec3f(0, 1, 0), Vec3f(0, 1, 0)}, h));
    EXPECT_EQ(h.light, 0);
    EXPECT_EQ(h.object, kInvalidId);
    EXPECT_NEAR(h.ng.y, -1.0f, 1e-6f);
    EXPECT_TRUE(h.frontFace);
    EXPECT_FALSE(scene.lights()[0].Le(Vec3f(0, 1, 0), SampledWavelengths{}).isBlack());
    EXPECT_TRUE(scene.lights()[0].Le(Vec3f(0, -1, 0), SampledWavelengths{}).isBlack());
    EXPECT_EQ(h.facet, 1u); // after the floor's facet
}

namespace {
// Spawned rays from inside a closed mesh must hit it again (never escape), with finite values.
void expectNoLeak(const Scene& scene, const Vec3f& from, const Vec3f& target) {
    Vec3f d = normalize(target - from);
    Hit h;
    ASSERT_TRUE(scene.intersect(Ray{from, d}, h)) << "ray towards a vertex/edge escaped";
    EXPECT_TRUE(std::isfinite(h.t));
    EXPECT_TRUE(isFinite(h.p));
    EXPECT_FALSE(h.frontFace); // seen from inside
}
} // namespace

TEST(Scene, RaysThroughVerticesAndEdgesOfClosedMeshDoNotLeak) {
    SceneDesc s = test::baseScene(8, 8, 1);
    int g = test::addMaterial(s, test::glass("glass", 1.5));
    test::addSphere(s, Vec3f(0.1f, 0.2f, 0.3f), 0.7f, 3, g);
    Scene scene(s, SpectralContext{});
    const MeshData& m = *scene.objects()[0].mesh;
    Vec3f c(0.1f, 0.2f, 0.3f);
    for (auto& p : m.positions) expectNoLeak(scene, c, p);
    for (auto& t : m.triangles)
        for (int e = 0; e < 3; ++e) {
            Vec3f mid = (m.positions[t[size_t(e)]] + m.positions[t[size_t((e + 1) % 3)]]) * 0.5f;
            expectNoLeak(scene, c, mid);
        }
    // From outside, aimed exactly at every vertex: the ray enters and, continued from the spawned
    // origin, exits; it never slips between triangles.
    for (auto& p : m.positions) {
        Vec3f from = c + (p - c) * 3.0f + Vec3f(0.01f, 0.02f, 0.0f);
        Vec3f d = normalize(p - from);
        Hit h1;
        ASSERT_TRUE(scene.intersect(Ray{from, d}, h1));
        EXPECT_TRUE(h1.frontFace);
        Hit h2;
        ASSERT_TRUE(scene.intersect(spawnRay(h1, d), h2)) << "leaked through a vertex";
        EXPECT_FALSE(h2.frontFace);
        EXPECT_GT(h2.t, 0.0f);
    }
}

TEST(Scene, SpawnedRaysNeitherSelfHitNorTunnel) {
    // A thin slab (thickness 1e-3 of its size, 1e-4 of its distance from the origin: a gem's
    // girdle is ~2e-2 of its diameter) at three scales, so a fixed epsilon would self-hit or
    // tunnel at one of them; the relative offset must do neither.
    for (float scale : {1e-3f, 1.0f, 1e3f}) {
        SceneDesc s = test::baseScene(8, 8, 1);
        int g = test::addMaterial(s, test::glass("glass", 1.5));
        Vec3f off(6 * scale, 5 * scale, -6 * scale);
        test::addBox(s, off + Vec3f(-1, -0.0005f, -1) * scale, off + Vec3f(1, 0.0005f, 1) * scale,
                     g);
        Scene scene(s, SpectralContext{});
        Hit h;
        Vec3f dir = normalize(Vec3f(0.3f, -1, 0.2f));
        ASSERT_TRUE(scene.intersect(Ray{off + Vec3f(0, 1, 0) * scale - dir * 0.0f, dir}, h));
        ASSERT_TRUE(h.frontFace);
        // Continue into the slab: must hit the bottom face, not the top again.
        Hit h2;
        ASSERT_TRUE(scene.intersect(spawnRay(h, dir), h2)) << "tunnelled at scale " << scale;
        EXPECT_FALSE(h2.frontFace);
        EXPECT_LT(dot(h2.ng, h.ng), 0.0f); // the opposite face
        EXPECT_NEAR(h2.p.y, off.y - 0.0005f * scale, 1e-4f * scale);
        // Reflect off the bottom from inside: must hit the top from inside.
        Vec3f r = reflect(-dir, h2.ng);
        Hit h3;
        ASSERT_TRUE(scene.intersect(spawnRay(h2, r), h3)) << "escaped at scale " << scale;
        EXPECT_FALSE(h3.frontFace);
        EXPECT_NEAR(h3.p.y, off.y + 0.0005f * scale, 1e-4f * scale);
        // Leaving outward from the top: no hit at all.
        Hit h4;
        EXPECT_FALSE(scene.intersect(spawnRay(h, -dir), h4));
    }
}

TEST(Scene, GrazingRaysAlongEdgesAndFacesGiveFiniteHits) {
    SceneDesc s = test::baseScene(8, 8, 1);
    int g = test::addMaterial(s, test::glass("glass", 2.4));
    test::addBox(s, Vec3f(-1, -1, -1), Vec3f(1, 1, 1), g);
    Scene scene(s, SpectralContext{});
    // Along an edge, in a face's plane, and just inside/outside a face: a hit (if any) must be
    // finite and on the box; no NaN anywhere.
    const Ray rays[] = {
        {Vec3f(-3, 1, 1), Vec3f(1, 0, 0)},
        {Vec3f(-3, 1, 0.3f), Vec3f(1, 0, 0)},
        {Vec3f(-3, 1 - 1e-6f, 0.3f), Vec3f(1, 0, 0)},
        {Vec3f(-3, 1 + 1e-6f, 0.3f), Vec3f(1, 0, 0)},
        {Vec3f(-3, -3, 1), normalize(Vec3f(1, 1, 0))},
        {Vec3f(0, 0, 0), Vec3f(0, 1, 0)},
    };
    for (const Ray& r : rays) {
        Hit h;
        if (scene.intersect(r, h)) {
            EXPECT_TRUE(std::isfinite(h.t));
            EXPECT_TRUE(isFinite(h.p));
            EXPECT_TRUE(isFinite(h.ng));
            EXPECT_LE(maxComponent(vabs(h.p)), 1.0f + 1e-5f);
        }
    }
    // Strictly inside the slab of the top face: must hit the box (the x = -1 side).
    Hit h;
    ASSERT_TRUE(scene.intersect(Ray{Vec3f(-3, 1 - 1e-6f, 0.3f), Vec3f(1, 0, 0)}, h));
    EXPECT_NEAR(h.p.x, -1.0f, 1e-5f);
}

TEST(Scene, RenderStatsListEachGemsFacetsByKind) {
    SceneDesc s = test::baseScene(8, 8, 1);
    int glass = test::addMaterial(s, test::glass("glass", 2.4));
    GemDesc g; // the round brilliant's defaults
    ObjectDesc& o = test::addMesh(s, generateGem(g), glass, ObjectType::Gem);
    o.id = "stone";
    o.gem = g;
    s.lights.push_back(test::pointLight(Vec3f(0, 3, 0), 10));
    RenderResult r = render(s);
    const RenderStats::Entry* e = r.stats.find("gems", "stone");
    ASSERT_NE(e, nullptr);
    EXPECT_EQ(std::get<std::string>(e->value),
              "73 facets: bezel 8, girdle 16, lower_half 16, pavilion_main 8, star 8, table 1, "
              "upper_half 16");
}

// The vertex check re-casts only rays that may have slipped through a closed mesh. Rays leaving
// a convex stone's surface outward (a photon escaping towards the sky) are told apart from rays
// inside it by the facet planes, so their misses cost no retry; rays inside still get one where
// they need it (RaysThroughVerticesAndEdgesOfClosedMeshDoNotLeak holds with the same check).
TEST(Scene, RaysLeavingAConvexStoneAreNotCastAgain) {
    SceneDesc s = test::baseScene(8, 8, 1);
    int glass = test::addMaterial(s, test::glass("glass", 1.5));
    GemDesc g; // the round brilliant's defaults
    test::addMesh(s, generateGem(g), glass, ObjectType::Gem);
    Scene scene(s, SpectralContext{});
    const Vec3f c = scene.boundingCenter();
    Rng rng(11, 0);
    int escaped = 0;
    for (int i = 0; i < 2000; ++i) {
        // From inside the stone to its surface, then out again along a random outward direction.
        Vec3f d = sampleUniformSphere(rng.uniform2());
        Hit h;
        ASSERT_TRUE(scene.intersect(Ray{c, d}, h));
        Vec3f out = sampleUniformSphere(rng.uniform2());
        if (dot(out, h.ng) < 0) out = -out;
        Hit h2;
        escaped += !scene.intersect(spawnRay(h, out), h2);
    }
    EXPECT_EQ(escaped, 2000) << "a ray leaving a convex solid met it again";
    EXPECT_EQ(scene.retryCount(), 0u);
    // Rays from inside aimed at every vertex still never escape.
    const MeshData& m = *scene.objects()[0].mesh;
    for (const Vec3f& p : m.positions) expectNoLeak(scene, c, p);
}

// Per-phase peaks: each phase reports one, none exceeds the process's peak, and a phase that
// holds 64 MiB reports at least that much.
TEST(Scene, EachPhaseReportsItsPeakMemory) {
    RenderStats stats;
    {
        // Mapped and unmapped directly: an allocator (or ASan's quarantine) may keep freed
        // memory resident, and the idle phase below must start without the block.
        const size_t size = size_t(64) << 20;
        void* m = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        ASSERT_NE(m, MAP_FAILED);
        char* block = static_cast<char*>(m);
        ScopedPhase phase(stats, "hold");
        for (size_t i = 0; i < size; i += 4096) block[i] = char(i >> 12);
        phase.stop();
        EXPECT_EQ(block[4096], char(1));
        munmap(m, size);
    }
    { ScopedPhase phase(stats, "idle"); }
    const double hold = stats.number("memory", "peak_rss_hold");
    const double idle = stats.number("memory", "peak_rss_idle");
    EXPECT_GE(hold, 64.0 * 1048576.0);
    EXPECT_GT(idle, 0.0);
    EXPECT_LT(idle, hold - 32.0 * 1048576.0) << "the idle phase saw the earlier phase's block";
    // The kernel's RSS counters are cached per thread and synced every 64 faults: readings of
    // one peak can differ by a few hundred KiB.
    EXPECT_GE(double(peakRssBytes()), hold - 1048576.0);
}
