// The scene parser: defaults, every key read into SceneDesc, enums, colours, IOR forms,
// transforms, primitives, path rules, error collection and formatting.
#include "scene_test_util.h"

#include "sceneformat/primitives.h"

#include <cmath>
#include <filesystem>

using namespace gpm;
using namespace gpm::test;

TEST(Parser, MinimalSceneGetsDefaults) {
    SceneDesc s = parseOk("version: 1\nrender: {integrator: gpm}\n"
                          "lights: [{type: environment, color: 0.2}]\n");
    RenderSettings def;
    EXPECT_EQ(s.render.integrator, IntegratorKind::Gpm);
    EXPECT_EQ(s.render.width, 512u);
    EXPECT_EQ(s.render.height, 512u);
    EXPECT_EQ(s.render.spp, 16u);
    EXPECT_EQ(s.render.photons, def.photons);
    EXPECT_EQ(s.render.grouping, def.grouping);
    EXPECT_EQ(s.camera, CameraDesc{});
    EXPECT_TRUE(s.objects.empty());
    EXPECT_TRUE(s.ignoredForIntegrator.empty());
}

// The CLI, the study and the benchmarks name integrators as scene files do.
TEST(Parser, IntegratorNamesRoundTrip) {
    for (IntegratorKind k : {IntegratorKind::Gpm, IntegratorKind::Pm, IntegratorKind::Pt}) {
        IntegratorKind got = k == IntegratorKind::Pt ? IntegratorKind::Gpm : IntegratorKind::Pt;
        EXPECT_TRUE(integratorFromString(toString(k), got)) << toString(k);
        EXPECT_EQ(got, k);
    }
    IntegratorKind untouched = IntegratorKind::Pm;
    for (const char* bad : {"", "GPM", "gmp", "sppm", "pm "})
        EXPECT_FALSE(integratorFromString(bad, untouched)) << bad;
    EXPECT_EQ(untouched, IntegratorKind::Pm);
}

TEST(Parser, EveryRenderAndCameraKeyIsRead) {
    SceneDesc s = parseOk(R"(version: 1
name: full
render:
  integrator: pm
  width: 640
  height: 480
  spp: 64
  max_depth: 7
  seed: 18446744073709551615
  threads: 3
  spectral: off
  photons: {caustic: 1e6, global: 0, nearest: 200, max_radius: 0.05, kernel: cone, final_gather: 32}
  aovs: [direct, caustic, groups]
camera: {from: [1, 2, 3], to: [0, 0.5, 0], up: [0, 1, 0], fov: 28, aperture: 0.01, focus_distance: 3}
lights: [{type: environment, color: 0.2}]
)");
    const RenderSettings& r = s.render;
    EXPECT_EQ(s.name, "full");
    EXPECT_EQ(r.integrator, IntegratorKind::Pm);
    EXPECT_EQ(r.width, 640u);
    EXPECT_EQ(r.height, 480u);
    EXPECT_EQ(r.spp, 64u);
    EXPECT_EQ(r.maxDepth, 7u);
    EXPECT_EQ(r.seed, UINT64_MAX);
    EXPECT_EQ(r.threads, 3u);
    EXPECT_EQ(r.spectral, SpectralMode::Off);
    EXPECT_EQ(r.photons.caustic, 1000000u);
    EXPECT_EQ(r.photons.global, 0u);
    EXPECT_EQ(r.photons.nearest, 200u);
    EXPECT_FLOAT_EQ(r.photons.maxRadius, 0.05f);
    EXPECT_EQ(r.photons.kernel, KernelKind::Cone);
    EXPECT_EQ(r.photons.finalGather, 32u);
    EXPECT_EQ(r.aovs, (std::vector<Aov>{Aov::Direct, Aov::Caustic, Aov::Groups}));
    EXPECT_EQ(s.camera.from, Vec3f(1, 2, 3));
    EXPECT_EQ(s.camera.to, Vec3f(0, 0.5f, 0));
    EXPECT_FLOAT_EQ(s.camera.fov, 28);
    EXPECT_FLOAT_EQ(s.camera.aperture, 0.01f);
    EXPECT_FLOAT_EQ(s.camera.focusDistance, 3);
}

// A time limit or target error alone renders passes until it stops them; with `passes` given,
// whichever ends first.
TEST(Parser, TimeLimitOrTargetAloneMeansOpenEndedPasses) {
    const std::string head = "version: 1\nrender:\n  integrator: pt\n";
    const std::string lights = "lights: [{type: environment, color: 0.2}]\n";
    EXPECT_EQ(parseOk(head + lights).render.passes, 1u);
    EXPECT_EQ(parseOk(head + "  time_limit: 30\n" + lights).render.passes, kOpenEndedPasses);
    EXPECT_EQ(parseOk(head + "  target_error: 0.01\n" + lights).render.passes, kOpenEndedPasses);
    EXPECT_EQ(parseOk(head + "  time_limit: 30\n  passes: 3\n" + lights).render.passes, 3u);
}

// render.adaptive: unset (on only with a time limit or target), or a boolean; printed (and so
// hashed) only when set, so scenes without it print as before.
TEST(Parser, AdaptiveKeyIsABooleanPrintedOnlyWhenSet) {
    const std::string head = "version: 1\nrender:\n  integrator: pt\n";
    const std::string lights = "lights: [{type: environment, color: 0.2}]\n";
    SceneDesc unset = parseOk(head + lights);
    EXPECT_FALSE(unset.render.adaptive.has_value());
    EXPECT_EQ(printScene(unset).find("adaptive"), std::string::npos);
    for (bool on : {true, false}) {
        SceneDesc s = parseOk(head + "  adaptive: " + (on ? "true" : "false") + "\n" + lights);
        ASSERT_TRUE(s.render.adaptive.has_value());
        EXPECT_EQ(*s.render.adaptive, on);
        SceneDesc again = parseOk(printScene(s));
        EXPECT_EQ(again.render, s.render);
    }
    std::vector<SceneError> errs = parseErrors(head + "  adaptive: sometimes\n" + lights);
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].path, "render.adaptive");
    EXPECT_EQ(std::make_pair(errs[0].line, errs[0].column), std::make_pair(4, 13));
}

TEST(Parser, GroupingKeys) {
    SceneDesc s = parseOk(R"(version: 1
render:
  integrator: gpm
  grouping: {min_photons: 5, valid_fraction: 1, simplify_step: 0.1, boundary_m: 1.5, maps: [global, caustic]}
lights: [{type: environment, color: 0.2}]
)");
    const GroupingSettings& g = s.render.grouping;
    EXPECT_EQ(g.minPhotons, 5u);
    EXPECT_FLOAT_EQ(g.validFraction, 1.0f);
    EXPECT_FLOAT_EQ(g.simplifyStep, 0.1f);
    EXPECT_FLOAT_EQ(g.boundaryM, 1.5f);
    EXPECT_TRUE(g.groupCaustic);
    EXPECT_TRUE(g.groupGlobal);
}

TEST(Parser, KeysForAnotherIntegratorAreListedNotRejected) {
    const char* body = R"(
  photons: {caustic: 1000, nearest: 10}
  grouping: {boundary_m: 1.1}
lights: [{type: environment, color: 0.2}]
)";
    SceneDesc pt = parseOk(std::string("version: 1\nrender:\n  integrator: pt") + body);
    EXPECT_EQ(
        pt.ignoredForIntegrator,
        (std::vector<std::string>{"grouping.boundary_m", "photons.caustic", "photons.nearest"}));
    SceneDesc pm = parseOk(std::string("version: 1\nrender:\n  integrator: pm") + body);
    EXPECT_EQ(pm.ignoredForIntegrator, (std::vector<std::string>{"grouping.boundary_m"}));
    SceneDesc gpm = parseOk(std::string("version: 1\nrender:\n  integrator: gpm") + body);
    EXPECT_TRUE(gpm.ignoredForIntegrator.empty());
    EXPECT_EQ(pt.render.photons.caustic, 1000u); // still read and range-checked
}

TEST(Parser, MaterialsColoursAndIorForms) {
    SceneDesc s = parseOk(R"(version: 1
render: {integrator: gpm}
materials:
  grey: {type: matte, color: 0.25}
  red: {type: matte, color: [0.63, 0.065, 0.05]}
  mirror: {type: mirror}
  glass: {type: dielectric, ior: 1.5}
  diamond: {type: dielectric, ior: diamond}
  flint: {type: dielectric, ior: {cauchy: [1.62, 0.0102]}}
  custom: {type: dielectric, ior: {sellmeier: {b: [0.3306, 4.3356], c: [0.030625, 0.011236]}}}
  ruby: {type: dielectric, ior: sapphire, absorption: [0.2, 3.0, 3.0], color: 0.9}
lights: [{type: environment, color: 0.2}]
)");
    ASSERT_EQ(s.materials.size(), 8u);
    EXPECT_EQ(s.materials[0].color, Vec3f(0.25f));
    EXPECT_EQ(s.materials[1].color, Vec3f(0.63f, 0.065f, 0.05f));
    EXPECT_EQ(s.materials[2].type, MaterialType::Mirror);
    EXPECT_EQ(s.materials[2].color, Vec3f(1.0f));
    EXPECT_EQ(s.materials[3].ior.kind, IorDesc::Kind::Constant);
    EXPECT_DOUBLE_EQ(s.materials[3].ior.constant, 1.5);
    EXPECT_EQ(s.materials[3].color, Vec3f(1.0f));
    EXPECT_EQ(s.materials[4].ior.preset, "diamond");
    EXPECT_NEAR(s.materials[4].ior.eval(589.3), 2.4173, 1e-4);
    EXPECT_EQ(s.materials[5].ior.kind, IorDesc::Kind::Cauchy);
    EXPECT_NEAR(s.materials[5].ior.eval(1000), 1.62 + 0.0102, 1e-12);
    EXPECT_EQ(s.materials[6].ior.kind, IorDesc::Kind::Sellmeier);
    EXPECT_NEAR(s.materials[6].ior.eval(589.3), 2.4173, 1e-4); // the diamond formula again
    EXPECT_EQ(s.materials[7].absorption, Vec3f(0.2f, 3.0f, 3.0f));
    EXPECT_EQ(s.materials[7].color, Vec3f(0.9f));
    EXPECT_TRUE(s.hasDispersiveMaterial());
}

TEST(Parser, SellmeierPoleInsideTheVisibleIsAnError) {
    auto errs = parseErrors(R"(version: 1
render: {integrator: pt}
materials:
  bad: {type: dielectric, ior: {sellmeier: {b: [1.0], c: [0.25]}}}
)");
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].path, "materials.bad.ior");
    EXPECT_NE(errs[0].message.find("visible range"), std::string::npos);
}

TEST(Parser, LightsOfEveryType) {
    SceneDesc s = parseOk(R"(version: 1
render: {integrator: pt}
lights:
  - {type: area, center: [0, 2.9, 0], size: [0.5, 0.25], normal: [0, -2, 0], color: 1, power: 40}
  - {type: point, position: [1.5, 2.5, 0], color: [0.6, 0.7, 1.0], power: 20}
  - {type: spot, position: [0, 3, 0], direction: [0, -1, 0], angle: 25, temperature: 3200, power: 20}
  - {type: environment, color: 0.2}
  - {type: area, size: 0.3}
)");
    ASSERT_EQ(s.lights.size(), 5u);
    EXPECT_EQ(s.lights[0].type, LightType::Area);
    EXPECT_EQ(s.lights[0].size, Vec3f(0.5f, 0.25f, 0));
    EXPECT_EQ(s.lights[0].normal, Vec3f(0, -2, 0)); // kept as written; need not be unit length
    EXPECT_FLOAT_EQ(s.lights[0].power, 40);
    EXPECT_EQ(s.lights[1].color, Vec3f(0.6f, 0.7f, 1.0f));
    EXPECT_EQ(s.lights[2].type, LightType::Spot);
    ASSERT_TRUE(s.lights[2].temperature.has_value());
    EXPECT_FLOAT_EQ(*s.lights[2].temperature, 3200);
    EXPECT_FLOAT_EQ(s.lights[2].angle, 25);
    EXPECT_EQ(s.lights[3].type, LightType::Environment);
    EXPECT_EQ(s.lights[3].color, Vec3f(0.2f));
    EXPECT_EQ(s.lights[4].size, Vec3f(0.3f, 0.3f, 0));
}

TEST(Parser, EnvironmentLightTakesNoPower) {
    auto errs = parseErrors("version: 1\nrender: {integrator: pt}\n"
                            "lights: [{type: environment, color: 0.2, power: 3}]\n");
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].path, "lights[0].power");
    EXPECT_NE(errs[0].message.find("does not apply to environment lights"), std::string::npos);
}

TEST(Parser, PrimitivesAreBuiltInWorldSpace) {
    SceneDesc s = parseOk(kHeader + R"(objects:
  - {id: floor, type: quad, material: white, vertices: [[-1, 0, -1], [-1, 0, 1], [1, 0, 1], [1, 0, -1]]}
  - {type: sphere, material: glass, center: [0, 1, 0], radius: 0.5, subdivisions: 3}
  - {type: box, material: white, min: [0, 0, 0], max: [1, 2, 3], transform: [{translate: [10, 0, 0]}]}
)");
    ASSERT_EQ(s.objects.size(), 3u);
    const MeshData& q = *s.objects[0].mesh;
    EXPECT_EQ(q.triangleCount(), 2u);
    EXPECT_EQ(q.facetCount, 1u);
    EXPECT_EQ(q.facetIds, (std::vector<uint32_t>{0, 0}));
    // Counter-clockwise seen from +y: the front faces up.
    Vec3f n = cross(q.positions[q.triangles[0][1]] - q.positions[q.triangles[0][0]],
                    q.positions[q.triangles[0][2]] - q.positions[q.triangles[0][0]]);
    EXPECT_GT(n.y, 0);
    EXPECT_EQ(s.objects[1].materialIndex, 1u);
    const MeshData& sp = *s.objects[1].mesh;
    EXPECT_EQ(sp.triangleCount(), 20u * 64u); // 20·4^3
    EXPECT_EQ(sp.facetCount, sp.triangleCount());
    for (auto& p : sp.positions) EXPECT_NEAR(length(p - Vec3f(0, 1, 0)), 0.5f, 1e-5f);
    double sphereVolume = 4.0 / 3.0 * 3.14159265358979 * 0.125;
    EXPECT_NEAR(signedVolume(sp), sphereVolume,
                0.03 * sphereVolume); // outward, close to the sphere
    const MeshData& b = *s.objects[2].mesh;
    EXPECT_EQ(b.triangleCount(), 12u);
    EXPECT_EQ(b.facetCount, 6u);
    EXPECT_NEAR(signedVolume(b), 6.0, 1e-9);
    for (auto& p : b.positions) EXPECT_GE(p.x, 10.0f);
}

TEST(Parser, SphereTriangleCountRule) {
    for (uint32_t sub = 0; sub <= 5; ++sub) {
        MeshData m = makeSphere({0, 0, 0}, 1, sub);
        EXPECT_EQ(m.triangleCount(), 20u << (2 * sub));
        EXPECT_EQ(m.positions.size(), 10u * (1u << (2 * sub)) + 2u);
        EXPECT_GT(signedVolume(m), 0);
    }
}

TEST(Parser, TransformsApplyInListOrder) {
    auto firstVertex = [](const std::string& t) {
        SceneDesc s = parseOk(kHeader +
                              "objects:\n  - {type: box, material: white, min: [1, 1, 1], "
                              "max: [2, 2, 2], transform: " +
                              t + "}\n");
        return s.objects[0].mesh->positions[0]; // the min corner
    };
    // translate then scale: (1 + 1) * 2 = 4; scale then translate: 1 * 2 + 1 = 3.
    EXPECT_EQ(firstVertex("[{translate: [1, 1, 1]}, {scale: 2}]"), Vec3f(4, 4, 4));
    EXPECT_EQ(firstVertex("[{scale: 2}, {translate: [1, 1, 1]}]"), Vec3f(3, 3, 3));
    Vec3f r = firstVertex("[{rotate: {axis: [0, 0, 1], degrees: 90}}]");
    EXPECT_NEAR(r.x, -1, 1e-6);
    EXPECT_NEAR(r.y, 1, 1e-6);
    EXPECT_NEAR(r.z, 1, 1e-6);
    Vec3f m = firstVertex("[{matrix: [1, 0, 0, 5, 0, 1, 0, 6, 0, 0, 1, 7, 0, 0, 0, 1]}]");
    EXPECT_EQ(m, Vec3f(6, 7, 8));
    Vec3f sx = firstVertex("[{scale: [1, 2, 3]}]");
    EXPECT_EQ(sx, Vec3f(1, 2, 3));
}

TEST(Parser, MirroringTransformKeepsMeshesOutward) {
    SceneDesc s = parseOk(kHeader + R"(objects:
  - {type: box, material: white, transform: [{scale: [-1, 1, 1]}]}
  - {type: sphere, material: white, subdivisions: 2, transform: [{scale: [1, -2, 1]}]}
)");
    EXPECT_NEAR(signedVolume(*s.objects[0].mesh), 1.0, 1e-9);
    EXPECT_GT(signedVolume(*s.objects[1].mesh), 0);
    EXPECT_LT(s.objects[0].transform.det3(), 0);
}

TEST(Parser, GemObjectIsGeneratedAndPlaced) {
    SceneDesc s = parseOk(R"(version: 1
render: {integrator: gpm}
materials: {diamond: {type: dielectric, ior: diamond}}
lights: [{type: environment, color: 0.2}]
objects:
  - {id: stone, type: gem, material: diamond, diameter: 2, transform: [{translate: [0, 5, 0]}]}
  - {type: gem, cut: emerald, material: diamond}
  - {type: gem, cut: pear, material: diamond, ratio: 1.5}
)");
    ASSERT_EQ(s.objects.size(), 3u);
    const MeshData& m = *s.objects[0].mesh;
    EXPECT_GT(m.triangleCount(), 50u);
    EXPECT_EQ(m.facetIds.size(), m.triangleCount());
    EXPECT_GT(signedVolume(m), 0);
    float lo = minY(m);
    EXPECT_LT(lo, 5.0f);                           // the pavilion hangs below the translated girdle
    EXPECT_GT(lo, 5.0f - 2);                       // but less than a diameter
    EXPECT_FLOAT_EQ(s.objects[1].gem.ratio, 1.5f); // emerald default ratio
    EXPECT_FLOAT_EQ(s.objects[2].gem.ratio, 1.5f);
    EXPECT_EQ(s.objects[2].gem.cut, GemCut::Pear);
}

TEST(Parser, MeshFileIsLoadedAndTransformed) {
    SceneDesc s =
        parseOk(kHeader + "objects:\n  - {type: mesh, material: white, file: meshes/cube.obj, "
                          "transform: [{scale: 2}, {translate: [0, 1, 0]}]}\n");
    const ObjectDesc& o = s.objects[0];
    EXPECT_EQ(o.file, "meshes/cube.obj");
    EXPECT_TRUE(std::filesystem::path(o.resolvedFile).is_absolute());
    EXPECT_EQ(o.mesh->triangleCount(), 12u);
    EXPECT_NEAR(signedVolume(*o.mesh), 8.0, 1e-6);
    EXPECT_FLOAT_EQ(minY(*o.mesh), 1.0f);
}

TEST(Parser, PathsMayNotLeaveTheSceneFolderUnlessAllowed) {
    std::string scene =
        kHeader + "objects:\n  - {type: mesh, material: white, file: ../data/meshes/cube.obj}\n";
    // tests/data/../data/meshes is tests/data/meshes: inside after normalisation, so fine.
    parseOk(scene);
    std::string escape =
        kHeader + "objects:\n  - {type: mesh, material: white, file: ../CMakeLists.txt}\n";
    auto errs = parseErrors(escape);
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_NE(errs[0].message.find("leaves the scene's folder"), std::string::npos);
    // With the parent allowed, the escape passes the path rule (and fails as a mesh format).
    ParseOptions opt;
    opt.allowedPaths = {std::string(GPM_TEST_DATA) + "/.."};
    auto errs2 = parseErrors(escape, opt);
    ASSERT_EQ(errs2.size(), 1u);
    EXPECT_NE(errs2[0].message.find("unsupported mesh format"), std::string::npos);
    std::string abs = kHeader + "objects:\n  - {type: mesh, material: white, file: " +
                      std::string(GPM_TEST_DATA) + "/meshes/cube.obj}\n";
    EXPECT_NE(parseErrors(abs)[0].message.find("absolute path"), std::string::npos);
    opt.allowedPaths = {std::string(GPM_TEST_DATA) + "/meshes"};
    parseOk(abs, opt);
}

TEST(Parser, AllErrorsOfAFileAreReportedInOrder) {
    auto errs = parseErrors(R"(version: 1
render: {integrator: pt, spp: 0, widht: 5}
materials:
  white: {type: matte, color: 2}
objects:
  - {type: sphere, material: whit, radius: -1}
  - {type: box, material: white, min: [0, 0, .nan]}
)");
    ASSERT_EQ(errs.size(), 6u);
    EXPECT_EQ(errs[0].path, "render.spp");
    EXPECT_EQ(errs[1].path, "render.widht");
    EXPECT_NE(errs[1].message.find("did you mean \"width\""), std::string::npos);
    EXPECT_EQ(errs[2].path, "materials.white.color");
    EXPECT_EQ(errs[3].path, "objects[0].material");
    EXPECT_EQ(errs[4].path, "objects[0].radius");
    EXPECT_EQ(errs[5].path, "objects[1].min[2]");
    for (size_t i = 1; i < errs.size(); ++i)
        EXPECT_LE(std::make_pair(errs[i - 1].line, errs[i - 1].column),
                  std::make_pair(errs[i].line, errs[i].column));
}

TEST(Parser, ErrorFormat) {
    auto errs = parseErrors(kHeader + "objects:\n  - {type: sphere, material: glas}\n");
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(
        errs[0].format(),
        "test.yaml:9:30: objects[0].material: unknown material \"glas\" (did you mean \"glass\"?)");
    SceneError w;
    w.file = "a.yaml";
    w.warning = true;
    w.message = "m";
    EXPECT_EQ(w.format(), "a.yaml: warning: m");
}

TEST(Parser, CheckOnlyModeValidatesWithoutMeshes) {
    ParseOptions opt;
    opt.buildMeshes = false;
    SceneDesc s =
        parseOk(kHeader + "objects:\n  - {type: sphere, material: white, subdivisions: 8}\n"
                          "  - {type: mesh, material: white, file: meshes/cube.obj}\n",
                opt);
    EXPECT_EQ(s.objects.size(), 2u);
    EXPECT_EQ(s.objects[0].mesh, nullptr);
    auto errs = parseErrors(
        kHeader + "objects:\n  - {type: mesh, material: white, file: nothere.obj}\n", opt);
    EXPECT_NE(errs[0].message.find("not found"), std::string::npos);
}

TEST(Parser, SceneFileNameAndSource) {
    std::string path = std::string(GPM_SOURCE_DIR) + "/scenes/glass_sphere.yaml";
    SceneParseResult r = parseSceneFile(path);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.scene->sourceFile, path);
    EXPECT_EQ(r.scene->name, "glass_sphere");
    SceneParseResult missing = parseSceneFile("/nonexistent/scene.yaml");
    EXPECT_FALSE(missing.ok());
    ASSERT_EQ(missing.errors.size(), 1u);
}

TEST(Parser, EmptyValuesAreReportedAtTheirKey) {
    auto errs =
        parseErrors("version: 1\nrender:\nmaterials:\n  white:\nobjects:\n  - type: sphere\n"
                    "    material:\n\n");
    ASSERT_EQ(errs.size(), 3u);
    EXPECT_EQ(std::make_pair(errs[0].line, errs[0].column), std::make_pair(2, 1));
    EXPECT_EQ(errs[0].path, "render");
    EXPECT_EQ(std::make_pair(errs[1].line, errs[1].column), std::make_pair(4, 3));
    EXPECT_EQ(std::make_pair(errs[2].line, errs[2].column), std::make_pair(7, 5));
    EXPECT_EQ(errs[2].path, "objects[0].material");
}

TEST(Parser, PixelReuseIsReadRangeCheckedAndPrinted) {
    auto scene = [](const std::string& integrator, const std::string& photons) {
        return "version: 1\nrender:\n  integrator: " + integrator + "\n  photons: {" + photons +
               "}\nlights: [{type: environment, color: 0.2}]\n";
    };
    SceneDesc s = parseOk(scene("pm", "pixel_reuse: 0.25"));
    EXPECT_FLOAT_EQ(s.render.photons.pixelReuse, 0.25f);
    EXPECT_FLOAT_EQ(parseOk(scene("pm", "caustic: 10")).render.photons.pixelReuse, 0.1f);
    EXPECT_EQ(parseOk(scene("gpm", "pixel_reuse: 0")).render.photons.pixelReuse, 0.0f);
    EXPECT_EQ(parseOk(scene("gpm", "pixel_reuse: 1")).render.photons.pixelReuse, 1.0f);
    auto errs = parseErrors(scene("pm", "pixel_reuse: -0.1"));
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].path, "render.photons.pixel_reuse");
    EXPECT_NE(errs[0].message.find("out of range"), std::string::npos) << errs[0].message;

    // Printed back, and the printed scene parses to the same settings (a fixed point).
    std::string text = printScene(s);
    EXPECT_NE(text.find("pixel_reuse: 0.25\n"), std::string::npos) << text;
    SceneDesc again = parseOk(text);
    EXPECT_EQ(again.render.photons, s.render.photons);
    EXPECT_EQ(printScene(again), text);
    // pt ignores it: listed, and kept through a print.
    SceneDesc pt = parseOk(scene("pt", "pixel_reuse: 0.25"));
    EXPECT_EQ(pt.ignoredForIntegrator, std::vector<std::string>{"photons.pixel_reuse"});
    SceneDesc ptAgain = parseOk(printScene(pt));
    EXPECT_EQ(ptAgain.ignoredForIntegrator, pt.ignoredForIntegrator);
    EXPECT_FLOAT_EQ(ptAgain.render.photons.pixelReuse, 0.25f);
}
