// Catalogs: expansion of matrix × set overrides into validated items, item names, errors located
// at the override that caused them.
#include "scene_test_util.h"
#include "sceneformat/gems/gem.h"

#include <cstring>
#include <filesystem>
#include <fstream>

using namespace gpm;
using namespace gpm::test;
namespace fs = std::filesystem;

namespace {

const char* kBase = R"(version: 1
render: {integrator: gpm, spp: 4, width: 64, height: 48}
camera: {fov: 40}
materials:
  floor: {type: matte, color: 0.8}
  diamond: {type: dielectric, ior: diamond}
  cz: {type: dielectric, ior: cubic_zirconia}
lights: [{type: environment, color: 0.2}]
objects:
  - {id: floor, type: quad, material: floor, vertices: [[-1, 0, -1], [-1, 0, 1], [1, 0, 1], [1, 0, -1]]}
  - {id: stone, type: gem, material: diamond}
)";

CatalogParseResult parseCat(const TempDir& t, const std::string& text) {
    t.write("base.yaml", kBase);
    return parseCatalogText(text, "cat.yaml", t.path.string());
}

} // namespace

TEST(Catalog, DemoCatalogExpandsToEightValidatedItems) {
    std::string path = std::string(GPM_SOURCE_DIR) + "/scenes/catalogs/demo.yaml";
    EXPECT_TRUE(isCatalogFile(path));
    EXPECT_FALSE(isCatalogFile(std::string(GPM_SOURCE_DIR) + "/scenes/brilliant.yaml"));
    CatalogParseResult r = parseCatalogFile(path);
    for (auto& e : r.errors) ADD_FAILURE() << e.format();
    ASSERT_EQ(r.items.size(), 8u);
    EXPECT_EQ(r.name, "cut-study");
    EXPECT_EQ(r.items[0].name, "brilliant-diamond");
    EXPECT_EQ(r.items[7].name, "heart-diamond");
    EXPECT_EQ(r.items[7].matrix, (std::vector<std::pair<std::string, std::string>>{
                                     {"stone.cut", "heart"}, {"stone.material", "diamond"}}));
    EXPECT_EQ(r.items[7].overrides.size(), 3u); // render.spp from `set` too
    for (size_t i = 0; i < r.items.size(); ++i) {
        const CatalogItem& item = r.items[i];
        EXPECT_EQ(item.scene.render.width, 320u);
        EXPECT_EQ(item.scene.render.spp, 16u);
        EXPECT_EQ(item.scene.name, item.name);
        ASSERT_EQ(item.scene.objects.size(), 2u);
        EXPECT_NE(item.scene.objects[1].mesh, nullptr);
        EXPECT_EQ(item.scene.objects[1].gem.cut, kAllCuts[i]); // every cut, in GemCut's order
    }
    // The floor is shared between items; different cuts are not.
    EXPECT_EQ(r.items[0].scene.objects[0].mesh, r.items[7].scene.objects[0].mesh);
    EXPECT_NE(r.items[0].scene.objects[1].mesh, r.items[2].scene.objects[1].mesh);
}

// cuts.yaml: every cut in three materials; the same cut's mesh is shared across materials.
TEST(Catalog, CutsCatalogSharesACutsMeshAcrossMaterials) {
    CatalogParseResult r =
        parseCatalogFile(std::string(GPM_SOURCE_DIR) + "/scenes/catalogs/cuts.yaml");
    for (auto& e : r.errors) ADD_FAILURE() << e.format();
    ASSERT_EQ(r.items.size(), 24u);
    EXPECT_EQ(r.items[1].name, "brilliant-cubic_zirconia");
    EXPECT_EQ(r.items[23].name, "heart-sapphire");
    EXPECT_EQ(r.items[0].scene.objects[1].mesh, r.items[1].scene.objects[1].mesh);
    EXPECT_NE(r.items[0].scene.objects[1].mesh, r.items[3].scene.objects[1].mesh);
    EXPECT_EQ(r.items[4].scene.objects[1].material, "cubic_zirconia");
    EXPECT_EQ(r.items[4].scene.objects[1].materialIndex, 2u);
}

TEST(Catalog, SetRenderCameraAndMaterialOverrides) {
    TempDir t("catalog_test");
    CatalogParseResult r = parseCat(t, R"(catalog: study
base: base.yaml
matrix:
  render.spp: [1, 2]
  materials.diamond.ior: [diamond, 2.0, {cauchy: [2.4, 0.01]}]
set: {camera.fov: 25, stone.proportions.table: 0.6, render.photons.caustic: 5000}
)");
    for (auto& e : r.errors) ADD_FAILURE() << e.format();
    ASSERT_EQ(r.items.size(), 6u);
    EXPECT_EQ(r.items[0].scene.render.spp, 1u);
    EXPECT_EQ(r.items[3].scene.render.spp, 2u);
    EXPECT_EQ(r.items[0].scene.materials[1].ior.preset, "diamond");
    EXPECT_DOUBLE_EQ(r.items[1].scene.materials[1].ior.constant, 2.0);
    EXPECT_EQ(r.items[2].scene.materials[1].ior.kind, IorDesc::Kind::Cauchy);
    for (auto& item : r.items) {
        EXPECT_FLOAT_EQ(item.scene.camera.fov, 25);
        EXPECT_FLOAT_EQ(item.scene.objects[1].gem.proportions.table, 0.6f);
        EXPECT_EQ(item.scene.render.photons.caustic, 5000u);
        EXPECT_EQ(item.scene.render.width, 64u); // untouched base values stay
        EXPECT_EQ(item.overrides.size(), 5u);
    }
    // Names carry the matrix values only (a number with its key's last part), filesystem-safe.
    EXPECT_EQ(r.items[1].name, "spp=1-ior=2.0");
    EXPECT_EQ(r.items[2].name, "spp=1-cauchy-2.4-0.01");
    EXPECT_EQ(r.items[3].name, "spp=2-diamond");
    for (auto& item : r.items)
        for (char c : item.name)
            EXPECT_TRUE(std::isalnum((unsigned char)c) || std::strchr("._=-", c)) << item.name;
}

// A repeated value makes the same name twice: the later item gets "-2", "-3", ... in expansion
// order, skipping a name another item has by itself (the material "a-2" here); reading the
// catalog again names every item the same.
TEST(Catalog, ItemNamesAreUniqueAndStable) {
    TempDir t("catalog_test");
    std::string base = kBase;
    base.replace(base.find("  cz:"), 0,
                 "  a: {type: dielectric, ior: 1.5}\n  a-2: {type: matte}\n");
    t.write("base.yaml", base);
    const std::string text = "catalog: names\nbase: base.yaml\nmatrix:\n"
                             "  stone.material: [a, a, a-2, a]\n";
    CatalogParseResult r = parseCatalogText(text, "cat.yaml", t.path.string());
    for (auto& e : r.errors) ADD_FAILURE() << e.format();
    std::vector<std::string> names;
    for (auto& item : r.items) names.push_back(item.name);
    EXPECT_EQ(names, (std::vector<std::string>{"a", "a-3", "a-2", "a-4"}));
    for (auto& item : r.items) EXPECT_EQ(item.scene.name, item.name);
    CatalogParseResult again = parseCatalogText(text, "cat.yaml", t.path.string());
    ASSERT_EQ(again.items.size(), names.size());
    for (size_t i = 0; i < names.size(); ++i) EXPECT_EQ(again.items[i].name, names[i]);
}

TEST(Catalog, ValueNamesSayWhatANumberIs) {
    EXPECT_EQ(catalogValueName("stone.cut", "brilliant"), "brilliant");
    EXPECT_EQ(catalogValueName("stone.proportions.pavilion_angle", "40.75"),
              "pavilion_angle=40.75");
    EXPECT_EQ(catalogValueName("aov.caustic", "true"), "caustic=true");
    EXPECT_EQ(catalogValueName("camera.from", "[0, 1, 3]"), "from=0-1-3");
    EXPECT_EQ(catalogValueName("materials.a.ior", "{cauchy: [2.4, 0.01]}"), "cauchy-2.4-0.01");
    EXPECT_EQ(catalogValueName("lights.x.name", "a b"), "a-b");
    EXPECT_EQ(catalogValueName("lights.x.name", "..x"), "x"); // never a hidden file
}

TEST(Catalog, OverrideErrorsAreLocatedAtTheOverride) {
    TempDir t("catalog_test");
    CatalogParseResult r = parseCat(t, R"(catalog: study
base: base.yaml
matrix:
  stone.cut: [brilliant, emerald, octagon]
  ston.material: [diamond]
set:
  materials.ruby.ior: 1.7
  stone.materal: cz
  stone.proportions.pavilion_angle: 60
)");
    EXPECT_TRUE(r.hasErrors());
    EXPECT_TRUE(r.items.empty());
    std::vector<std::string> got;
    for (auto& e : r.errors) got.push_back(e.format());
    ASSERT_EQ(got.size(), 5u) << ::testing::PrintToString(got);
    EXPECT_EQ(got[0].rfind("cat.yaml:4:35: stone.cut: invalid value \"octagon\"", 0), 0u) << got[0];
    EXPECT_EQ(got[1].rfind("cat.yaml:5:3: ston.material: no object with id \"ston\" in the base "
                           "scene (did you mean \"stone\"?)",
                           0),
              0u)
        << got[1];
    EXPECT_EQ(got[2].rfind(
                  "cat.yaml:7:3: materials.ruby.ior: the base scene has no material \"ruby\"", 0),
              0u)
        << got[2];
    EXPECT_EQ(got[3].rfind("cat.yaml:8:18: stone.materal: unknown key \"materal\" (did you mean "
                           "\"material\"?)",
                           0),
              0u)
        << got[3];
    EXPECT_EQ(
        got[4].rfind("cat.yaml:9:37: stone.proportions.pavilion_angle: 60 is outside 37..45", 0),
        0u)
        << got[4];
}

TEST(Catalog, StructuralErrors) {
    TempDir t("catalog_test");
    auto first = [&](const std::string& text) {
        CatalogParseResult r = parseCat(t, text);
        EXPECT_TRUE(r.hasErrors());
        std::string all;
        for (auto& e : r.errors) all += e.format() + "\n";
        return all;
    };
    EXPECT_NE(first("catalog: c\nbase: nothere.yaml\nset: {render.spp: 2}\n")
                  .find("base scene not found"),
              std::string::npos);
    EXPECT_NE(first("catalog: c\nbase: ../base.yaml\nset: {render.spp: 2}\n")
                  .find("leaves the scene's folder"),
              std::string::npos);
    EXPECT_NE(first("catalog: c\nbase: base.yaml\nmatrix: {render.spp: []}\n").find("empty list"),
              std::string::npos);
    EXPECT_NE(first("catalog: c\nbase: base.yaml\n").find("needs \"matrix\" or \"set\""),
              std::string::npos);
    EXPECT_NE(first("catalog: c\nbase: base.yaml\nmatrx: {render.spp: [1]}\n")
                  .find("did you mean \"matrix\""),
              std::string::npos);
    EXPECT_NE(
        first("catalog: c\nbase: base.yaml\nmatrix: {render.spp: [1]}\nset: {render.spp: 2}\n")
            .find("overridden twice"),
        std::string::npos);
    // An error in the base scene itself is reported once, in the base file.
    t.write("broken.yaml", "version: 1\nrender: {integrator: gpm, spp: -1}\n");
    CatalogParseResult r =
        parseCatalogText("catalog: c\nbase: broken.yaml\nmatrix: {camera.fov: [20, 30]}\n",
                         "cat.yaml", t.path.string());
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_NE(r.errors[0].file.find("broken.yaml"), std::string::npos);
    EXPECT_EQ(r.errors[0].line, 2);
}
