// The receiver entry of a history: facet plus side (decision 1 in docs/gpm.md), facet normals
// and the specular meshes the merge simplifies, on a real Scene.
#include "engine/integrators/gpm/gpm_integrator.h"
#include "engine/scene/scene.h"
#include "sceneformat/parser.h"
#include "tests/grouping/test_photons.h"

#include <gtest/gtest.h>

using namespace gpm;

namespace {
const char* kScene = R"(version: 1
name: receiver
render: {integrator: gpm, width: 8, height: 8}
materials:
  wall: {type: matte, color: 0.5}
  glass: {type: dielectric, ior: 1.5}
lights:
  - {type: point, position: [-1, 1, 0], color: 1, power: 10}
objects:
  - {type: quad, material: wall, vertices: [[-2, 0, -1], [-2, 0, 1], [2, 0, 1], [2, 0, -1]]}
  - {type: quad, material: wall, vertices: [[0, 0, -1], [0, 0, 1], [0, 2, 1], [0, 2, -1]]}
  - {type: sphere, material: glass, center: [-1, 0.5, 0], radius: 0.2, subdivisions: 1}
)";

using gpm::testing::testPhoton;
} // namespace

TEST(GpmReceiver, SideSplitsTheTwoFacesOfAWallAndFacetsKeepQuadsWhole) {
    SceneParseResult r = parseSceneText(kScene, "receiver.yaml", ".");
    ASSERT_TRUE(r.ok());
    SceneDesc desc = *r.scene;
    Scene scene(desc, SpectralContext{});
    ASSERT_GE(scene.objects().size(), 3u);
    const SceneObject& floor = scene.objects()[0];
    const SceneObject& wall = scene.objects()[1];
    // A quad is one facet over its two triangles.
    ASSERT_EQ(floor.mesh->triangles.size(), 2u);
    EXPECT_EQ(floor.mesh->facetIds[0], floor.mesh->facetIds[1]);
    std::vector<Vec3f> fn = facetNormals(scene);
    ASSERT_EQ(fn.size(), scene.facetCount());
    uint32_t floorF = floor.facetOffset + floor.mesh->facetIds[0];
    uint32_t wallF = wall.facetOffset + wall.mesh->facetIds[0];
    EXPECT_NEAR(std::abs(fn[floorF].y), 1.0f, 1e-5f);
    EXPECT_NEAR(std::abs(fn[wallF].x), 1.0f, 1e-5f);

    // Four photons with the same raw history [light 0, receiver]: two on the floor (one per
    // triangle), one on each side of the wall.
    PhotonMapData map;
    map.photons = {testPhoton({-1.5f, 0, 0.5f}, {0, 1, 0}, floorF, 0),
                   testPhoton({1.5f, 0, -0.5f}, {0, 1, 0}, floorF, 1),
                   testPhoton({0, 1, 0}, {-1, 0, 0}, wallF, 2),
                   testPhoton({0, 1, 0}, {1, 0, 0}, wallF, 3)};
    for (auto& p : map.photons) {
        map.histories.ids.push_back(0);
        map.histories.ids.push_back(p.facet);
        map.histories.offsets.push_back(map.histories.ids.size());
    }
    std::vector<Vec3f> normals;
    HistorySet h = receiverSidedHistories(map, fn, normals);
    ASSERT_EQ(h.size(), 4u);
    EXPECT_TRUE(historiesEqual(h[0], h[1]));  // both floor triangles: one beam
    EXPECT_FALSE(historiesEqual(h[2], h[3])); // the wall's two sides: never one group
    EXPECT_EQ(h[2].back() / 2, wallF);
    EXPECT_EQ(h[3].back() / 2, wallF);
    EXPECT_EQ(h[0][0], 0u); // the light index stays first
    // Oriented normals face where each photon came from.
    for (size_t i = 0; i < 4; ++i) EXPECT_GT(dot(normals[i], map.photons[i].incident()), 0.99f);

    // Only the dielectric sphere is a merge candidate, with global facet ids.
    std::vector<MergeMesh> spec = specularMeshes(scene);
    ASSERT_EQ(spec.size(), 1u);
    const SceneObject& ball = scene.objects()[2];
    EXPECT_EQ(spec[0].triangles.size(), ball.mesh->triangles.size());
    for (size_t t = 0; t < spec[0].facets.size(); ++t)
        EXPECT_EQ(spec[0].facets[t], ball.facetOffset + ball.mesh->facetIds[t]);
}
