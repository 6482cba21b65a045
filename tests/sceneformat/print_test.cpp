// printScene: the defaulted scene back as YAML; parse(print(x)) == x for the example scenes and a
// scene using every key.
#include "scene_test_util.h"

#include <filesystem>

using namespace gpm;
using namespace gpm::test;

namespace {

void expectSameScene(const SceneDesc& a, const SceneDesc& b) {
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.render, b.render);
    EXPECT_EQ(a.camera, b.camera);
    EXPECT_EQ(a.materials, b.materials);
    EXPECT_EQ(a.lights, b.lights);
    EXPECT_EQ(a.ignoredForIntegrator, b.ignoredForIntegrator);
    ASSERT_EQ(a.objects.size(), b.objects.size());
    for (size_t i = 0; i < a.objects.size(); ++i) {
        const ObjectDesc &x = a.objects[i], &y = b.objects[i];
        SCOPED_TRACE("object " + std::to_string(i));
        EXPECT_EQ(x.id, y.id);
        EXPECT_EQ(x.type, y.type);
        EXPECT_EQ(x.material, y.material);
        EXPECT_EQ(x.materialIndex, y.materialIndex);
        EXPECT_EQ(x.transformText, y.transformText);
        EXPECT_EQ(x.transform.m, y.transform.m);
        EXPECT_EQ(x.gem, y.gem);
        EXPECT_EQ(x.file, y.file); // meshes compare by file reference
        EXPECT_EQ(x.resolvedFile, y.resolvedFile);
        EXPECT_EQ(x.quad, y.quad);
        EXPECT_EQ(x.center, y.center);
        EXPECT_EQ(x.radius, y.radius);
        EXPECT_EQ(x.subdivisions, y.subdivisions);
        EXPECT_EQ(x.boxMin, y.boxMin);
        EXPECT_EQ(x.boxMax, y.boxMax);
        ASSERT_EQ(x.mesh != nullptr, y.mesh != nullptr);
        if (x.mesh && x.type != ObjectType::Mesh) {
            EXPECT_EQ(x.mesh->positions, y.mesh->positions);
            EXPECT_EQ(x.mesh->triangles, y.mesh->triangles);
        }
    }
}

void roundTrip(const SceneDesc& s, const std::string& baseDir) {
    std::string text = printScene(s);
    SceneParseResult r = parseSceneText(text, "printed.yaml", baseDir);
    for (auto& e : r.errors)
        if (!e.warning) ADD_FAILURE() << e.format() << "\n" << text;
    ASSERT_TRUE(r.ok());
    expectSameScene(s, *r.scene);
    EXPECT_EQ(printScene(*r.scene), text); // printing is a fixed point
}

} // namespace

TEST(Print, EveryKeyRoundTrips) {
    SceneDesc s = parseOk(R"(version: 1
name: "every key: yes"
render:
  integrator: gpm
  width: 33
  height: 17
  spp: 3
  max_depth: 5
  seed: 123456789012345
  threads: 2
  spectral: on
  photons: {caustic: 1234, global: 0, nearest: 7, max_radius: 0.1, kernel: epanechnikov, final_gather: 4}
  grouping: {min_photons: 4, valid_fraction: 0.8, simplify_step: 0.07, boundary_m: 1.1, maps: [global]}
  aovs: [albedo, normal]
camera: {from: [0.1, 2.2, 3.3], to: [0, 0.25, 0], up: [0, 1, 0.1], fov: 28.5, aperture: 0.02, focus_distance: 3.1}
materials:
  white: {type: matte, color: [0.7, 0.6, 0.5]}
  chrome: {type: mirror, color: 0.9}
  flint: {type: dielectric, ior: {cauchy: [1.62, 0.0102]}}
  custom: {type: dielectric, ior: {sellmeier: {b: [0.3306, 4.3356], c: [0.030625, 0.011236]}}}
  ruby: {type: dielectric, ior: sapphire, absorption: [0.2, 3.0, 3.0], color: 0.95}
  plain: {type: dielectric, ior: 1.333}
lights:
  - {type: area, center: [0, 2.9, 0], size: [0.5, 0.3], normal: [0, -1, 0.1], color: 1, power: 40}
  - {type: point, position: [1.5, 2.5, 0], color: [0.6, 0.7, 1.0], power: 20}
  - {type: spot, position: [0, 3, 0], direction: [0, -1, 0], angle: 25, temperature: 3200, power: 20}
  - {type: environment, color: 0.2}
objects:
  - {id: stone, type: gem, cut: emerald, ratio: 1.4, diameter: 0.9, material: ruby,
     proportions: {table: 0.6, crown_angle: 33, corner: 0.2},
     transform: [{rotate: {axis: [1, 0, 0], degrees: 20}}, {translate: [0, 0.45, 0]}]}
  - {id: cube, type: mesh, file: meshes/cube.obj, material: white, transform: [{scale: [1, 2, -1]}]}
  - {type: quad, vertices: [[-5, 0, -5], [-5, 0, 5], [5, 0, 5], [5, 0, -5]], material: white}
  - {type: sphere, center: [0, 0.5, 0], radius: 0.5, subdivisions: 2, material: flint,
     transform: [{matrix: [1, 0, 0, 0.1, 0, 1, 0, 0.2, 0, 0, 1, 0.3, 0, 0, 0, 1]}]}
  - {type: box, min: [-1, 0, -1], max: [1, 2, 1], material: chrome}
)");
    roundTrip(s, GPM_TEST_DATA);
}

TEST(Print, OnePassWithATimeLimitStaysOnePass) {
    // Without `passes: 1` written out, the limit alone would read back as "passes until then".
    SceneDesc s = parseOk("version: 1\nrender: {integrator: pt, passes: 1, time_limit: 30}\n"
                          "lights: [{type: environment, color: 0.2}]\n");
    ASSERT_EQ(s.render.passes, 1u);
    EXPECT_EQ(parseOk(printScene(s)).render.passes, 1u);
    roundTrip(s, GPM_TEST_DATA);
}

TEST(Print, IgnoredKeysSurviveARoundTrip) {
    SceneDesc s =
        parseOk("version: 1\nrender:\n  integrator: pt\n  photons: {caustic: 10}\n  grouping: {}\n"
                "lights: [{type: environment, color: 0.2}]\n");
    EXPECT_EQ(s.ignoredForIntegrator, (std::vector<std::string>{"grouping", "photons.caustic"}));
    roundTrip(s, GPM_TEST_DATA);
}

TEST(Print, ExampleScenesRoundTrip) {
    for (auto& entry :
         std::filesystem::directory_iterator(std::string(GPM_SOURCE_DIR) + "/scenes")) {
        if (entry.path().extension() != ".yaml") continue;
        SCOPED_TRACE(entry.path().string());
        SceneParseResult r = parseSceneFile(entry.path().string());
        ASSERT_TRUE(r.ok());
        roundTrip(*r.scene, entry.path().parent_path().string());
    }
}
