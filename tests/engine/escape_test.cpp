// EscapeTest, the rays not cast because they would miss: every ray it lets go misses (or, for
// photons, meets only a light quad) when cast after all, and it lets go most rays that leave the
// stone or the floor and miss.
#include "core/rng.h"
#include "core/sampling.h"
#include "engine/scene/scene.h"
#include "sceneformat/gems/gem.h"
#include "tests/engine/test_scenes.h"

#include <gtest/gtest.h>

#include <cstdio>

using namespace gpm;

namespace {

// A brilliant above a floor (its culet 0.07 clear of it), a square light above and aside.
SceneDesc stoneOnFloor() {
    SceneDesc s = test::baseScene(8, 8, 1);
    int floor = test::addMaterial(s, test::matte("floor", 0.8f));
    int stone = test::addMaterial(s, test::glass("glass", 2.4));
    test::addFloor(s, 3, floor, -0.5f);
    test::addMesh(s, generateGem(GemDesc{}), stone, ObjectType::Gem);
    s.lights.push_back(test::areaLight(Vec3f(0.8f, 1.5f, 0.3f), Vec3f(0.5f, 0.5f, 0),
                                       Vec3f(-0.8f, -1.5f, -0.3f), 10));
    return s;
}

} // namespace

TEST(EscapeTest, RaysItLetsGoWouldMiss) {
    SceneDesc desc = stoneOnFloor();
    Scene scene(desc, SpectralContext{});
    ASSERT_NE(scene.convexSolid(1), nullptr);
    ASSERT_TRUE(scene.photonEscape().enabled());
    ASSERT_TRUE(scene.radianceEscape().enabled());
    Rng rng(5, 0);
    int spawned = 0, missing = 0, photonGo = 0, radianceGo = 0, photonWrong = 0, radianceWrong = 0,
        lightHits = 0, uncaughtOffFloor = 0;
    for (int i = 0; i < 40000; ++i) {
        // From a sphere around the stone towards a point of the stone's box or the floor near it,
        // then off the surface met in a uniformly random direction (in or out).
        Vec3f o = sampleUniformSphere(rng.uniform2()) * 2.5f;
        Vec3f target(rng.uniform() - 0.5f, rng.uniform() - 0.5f, rng.uniform() - 0.5f);
        if (i % 4 == 0) target.y = -0.5f; // a quarter at the floor
        Hit h;
        if (!scene.intersect(Ray{o, normalize(target * 1.2f - o)}, h) || h.light >= 0) continue;
        Ray r = spawnRay(h, sampleUniformSphere(rng.uniform2()));
        Hit h2;
        bool hits = scene.intersect(r, h2);
        bool p = scene.photonEscape().escapes(h, r), q = scene.radianceEscape().escapes(h, r);
        ++spawned;
        missing += !hits;
        lightHits += hits && h2.light >= 0;
        photonGo += p;
        radianceGo += q;
        photonWrong += p && hits && h2.light < 0;
        uncaughtOffFloor += !hits && !q && h.object == 0;
        radianceWrong += q && hits;
    }
    std::printf("%d spawned rays: %d miss when cast, %d meet the light; let go: %d (photons), "
                "%d (radiance)\n",
                spawned, missing, lightHits, photonGo, radianceGo);
    ASSERT_GT(spawned, 20000);
    EXPECT_EQ(photonWrong, 0) << "a photon ray let go would have met an object";
    EXPECT_EQ(radianceWrong, 0) << "a radiance ray let go would have met something";
    // Missing rays it does not let go: off the floor through the stone's box, and a few
    // within the boxes' margins.
    std::printf("missing rays not let go: %d, %d of them off the floor\n", missing - radianceGo,
                uncaughtOffFloor);
    EXPECT_GE(radianceGo + uncaughtOffFloor, int(0.99 * missing));
    EXPECT_GE(photonGo, radianceGo);
    EXPECT_GT(lightHits, 50);
    EXPECT_GT(photonGo, radianceGo) << "photons pass through the light's box";
}

// A list of boxes is slower than Embree's BVH for many objects: the test switches itself off.
TEST(EscapeTest, OffForManyObjects) {
    SceneDesc desc = stoneOnFloor();
    int grey = test::addMaterial(desc, test::matte("grey", 0.5f));
    for (int i = 0; i < int(EscapeTest::kMaxBoxes); ++i)
        test::addBox(desc, Vec3f(2.0f + float(i), 0, 0), Vec3f(2.5f + float(i), 0.5f, 0.5f), grey);
    Scene scene(desc, SpectralContext{});
    EXPECT_FALSE(scene.photonEscape().enabled());
    EXPECT_FALSE(scene.radianceEscape().enabled());
    Hit h;
    ASSERT_TRUE(scene.intersect(Ray{Vec3f(0, 2, 0), Vec3f(0, -1, 0)}, h));
    EXPECT_FALSE(scene.photonEscape().escapes(h, spawnRay(h, Vec3f(0, 1, 0))));
}

// Planarity is the geometry's, whatever the object's type: a flat mesh is planar, a bent quad
// is not, closed solids never are. The escape test and pm's map plan both read it.
TEST(EscapeTest, PlanarityIsTheGeometrys) {
    SceneDesc s = test::baseScene(8, 8, 1);
    int grey = test::addMaterial(s, test::matte("grey", 0.5f));
    test::addFloor(s, 2, grey); // 0: a quad
    test::addQuad(s, {Vec3f(3, 0, 0), Vec3f(3, 0, 1), Vec3f(4, 0.2f, 1), Vec3f(4, 0, 0)}, grey);
    MeshData flat = makeQuad({Vec3f(0, 1, 5), Vec3f(1, 1, 5), Vec3f(1, 2, 5), Vec3f(0, 2, 5)});
    test::addMesh(s, flat, grey, ObjectType::Mesh);                     // 2: a flat mesh
    test::addBox(s, Vec3f(-1, 0, -1), Vec3f(-0.5f, 0.5f, -0.5f), grey); // 3: closed
    Scene scene(s, SpectralContext{});
    EXPECT_TRUE(scene.isPlanar(0));
    EXPECT_FALSE(scene.isPlanar(1)) << "one corner 0.2 off the others' plane";
    EXPECT_TRUE(scene.isPlanar(2));
    EXPECT_FALSE(scene.isPlanar(3));
    EXPECT_FALSE(scene.isPlanar(4)) << "out of range";
    // Off the flat mesh, away from every other box: not cast.
    Hit h;
    ASSERT_TRUE(scene.intersect(Ray{Vec3f(0.5f, 1.5f, 6), Vec3f(0, 0, -1)}, h));
    ASSERT_EQ(h.object, 2u);
    const Ray back = spawnRay(h, Vec3f(0, 0, 1));
    Hit h2;
    EXPECT_FALSE(scene.intersect(back, h2));
    EXPECT_TRUE(scene.photonEscape().escapes(h, back));
}
