// GemCad designs (sceneformat/gems/gemcad.h): the reader's syntax and errors, and the stones
// designs describe, against hand-checked solids and the built-in brilliant.
#include "core/files.h"
#include "scenedesc/printer.h"
#include "sceneformat/gems/cuts.h"
#include "sceneformat/gems/gemcad.h"
#include "tests/sceneformat/gem_checks_test.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

namespace gpm {
namespace {

GemCadDesign parseDesignOk(const std::string& text) {
    DesignParseResult r = parseGemCad(text);
    std::string all;
    for (auto& e : r.errors) all += e.format("test.asc") + "\n";
    EXPECT_TRUE(r.ok()) << all;
    return r.design.value_or(GemCadDesign{});
}

// The first error's line and message, for the bad-design cases.
std::pair<int, std::string> firstDesignError(const std::string& text) {
    DesignParseResult r = parseGemCad(text);
    if (r.ok()) {
        MeshData mesh;
        r.errors = buildDesign(*r.design, 0, mesh);
    }
    if (r.errors.empty()) return {-1, ""};
    return {r.errors[0].line, r.errors[0].message};
}

// A 2 x 2 square girdle from y = -0.7 to 0.5: four girdle facets, a table and a flat culet.
const char* kBoxDesign = "GemCad 5.0\n"
                         "g 96 0.0\n"
                         "y 4 y\n"
                         "I 1.54\n"
                         "H A box, checkable by hand\n"
                         "a 90.0 1.0 0 24 48 72 n G\n"
                         "a 0.0 0.5 n T\n"
                         "a -0.0 0.7 n C G flat culet\n";

TEST(GemCad, BoxDesignHasSixFacetsAndItsVolume) {
    GemCadDesign d = parseDesignOk(kBoxDesign);
    ASSERT_EQ(d.tiers.size(), 3u);
    EXPECT_EQ(d.gear, 96);
    EXPECT_EQ(d.symmetry, 4);
    EXPECT_TRUE(d.mirror);
    ASSERT_TRUE(d.ior.has_value());
    EXPECT_DOUBLE_EQ(*d.ior, 1.54);
    EXPECT_EQ(d.header, std::vector<std::string>{"A box, checkable by hand"});
    EXPECT_EQ(d.tiers[0].name, "G"); // a tier may be called G
    EXPECT_TRUE(d.tiers[2].below);   // -0 is the culet, not the table
    EXPECT_FALSE(d.tiers[1].below);
    EXPECT_EQ(d.tiers[2].instructions, "flat culet");
    MeshData mesh;
    ASSERT_TRUE(buildDesign(d, 0, mesh).empty());
    EXPECT_TRUE(gemtest::isClosed(mesh));
    EXPECT_EQ(mesh.facetCount, 6u);
    DesignMetrics m = measureDesign(d, mesh);
    EXPECT_NEAR(m.volume, 2.0 * 2.0 * 1.2, 1e-6 * 4.8); // float vertices
    EXPECT_NEAR(m.width, 2.0, 1e-6);
    EXPECT_NEAR(m.totalDepth, 0.6, 1e-6);
    EXPECT_EQ(m.facetsByTier,
              (std::vector<std::pair<std::string, int>>{{"G", 4}, {"T", 1}, {"C", 1}}));
    // Scaled to a girdle width of 0.5: every length by a quarter.
    ASSERT_TRUE(buildDesign(d, 0.5, mesh).empty());
    EXPECT_NEAR(measureDesign(d, mesh).volume, 4.8 / 64, 1e-6 * 4.8 / 64);
}

TEST(GemCad, CrlfBomLatin1AndContinuedTiersParse) {
    std::string text = "\xEF\xBB\xBFGemCad 5.0\r\ng 96\r\n"
                       "a 90.0 1.0 0 24\r\n48 72 n Gi\xE9\r\n" // continued; Latin-1 é
                       "a 0.0 0.5\r\n"
                       "a -0 0.7\r\n";
    GemCadDesign d = parseDesignOk(text);
    ASSERT_EQ(d.tiers.size(), 3u);
    EXPECT_EQ(d.tiers[0].indices, (std::vector<int>{0, 24, 48, 72}));
    EXPECT_EQ(d.tiers[0].name, "Gi\xC3\xA9"); // as UTF-8
    EXPECT_TRUE(d.tiers[2].below);
    MeshData mesh;
    ASSERT_TRUE(buildDesign(d, 0, mesh).empty());
    EXPECT_EQ(mesh.facetCount, 6u);
    // A negative gear runs the other way: the same box, mirrored, so the same volume.
    GemCadDesign r = parseDesignOk(
        std::string(kBoxDesign).replace(std::string(kBoxDesign).find("g 96"), 4, "g -96"));
    EXPECT_EQ(r.gear, -96);
    ASSERT_TRUE(buildDesign(r, 0, mesh).empty());
    EXPECT_NEAR(measureDesign(r, mesh).volume, 4.8, 1e-6 * 4.8);
}

// The built-in round brilliant written out as a design, one tier per facet, on a gear fine
// enough (0.000001°) to hold its azimuths: the same facets and volume as the generator.
TEST(GemCad, BrilliantWrittenAsADesignIsTheGenerator) {
    GemDesc gem;
    gem.proportions = defaultProportions(GemCut::Brilliant);
    std::vector<std::string> problems;
    const auto planes = gems::modifiedBrilliantPlanes(gems::roundOutline(1.0), gem, problems);
    ASSERT_TRUE(problems.empty());
    const long teeth = 360000000;
    std::string text = "GemCad 5.0\ng " + std::to_string(teeth) + " 0.0\n";
    std::map<std::string, int> kinds;
    for (const auto& p : planes) {
        const double psi = std::acos(std::min(1.0, std::abs(p.n.y))) / gems::kDeg;
        double phi = std::atan2(p.n.x, p.n.z) / gems::kDeg;
        if (phi < 0) phi += 360;
        const long index = std::lround(phi / 360.0 * double(teeth)) % teeth;
        char line[200];
        std::snprintf(line, sizeof line, "a %s%.12f %.15g %ld n %s\n", p.n.y < 0 ? "-" : "", psi,
                      p.d, index, p.kind.c_str());
        text += line;
        ++kinds[p.kind];
    }
    GemCadDesign d = parseDesignOk(text);
    MeshData fromDesign;
    ASSERT_TRUE(buildDesign(d, 0, fromDesign).empty());
    const MeshData generated = generateGem(gem);
    EXPECT_EQ(fromDesign.facetCount, generated.facetCount);
    std::map<std::string, int> designKinds;
    for (auto& [tier, n] : measureDesign(d, fromDesign).facetsByTier) designKinds[tier] += n;
    EXPECT_EQ(designKinds, kinds);
    const double v = measureGem(gem, generated).volume;
    EXPECT_NEAR(measureDesign(d, fromDesign).volume, v, 1e-6 * v);
    EXPECT_TRUE(gemtest::isClosed(fromDesign));
}

// The example design in scenes/designs: a sound 57-facet round whose facets meet in points.
TEST(GemCad, ExampleRoundDesignIsASoundBrilliant) {
    std::string text;
    ASSERT_TRUE(readFile(std::string(GPM_SOURCE_DIR) + "/scenes/designs/gpm_round.asc", text));
    GemCadDesign d = parseDesignOk(text);
    MeshData mesh;
    ASSERT_TRUE(buildDesign(d, 1.0, mesh).empty());
    GemDesc g; // the shared checks read the width and that the culet is pointed
    gemtest::expectSound(g, mesh, "gpm_round.asc");
    EXPECT_EQ(mesh.facetCount, 57u);
    EXPECT_EQ(mesh.positions.size(), 65u); // 10-digit distances: 4-facet corners merge
    DesignMetrics m = measureDesign(d, mesh);
    EXPECT_EQ(m.facetsByTier,
              (std::vector<std::pair<std::string, int>>{
                  {"P1", 8}, {"P2", 8}, {"G", 16}, {"C1", 8}, {"C2", 8}, {"C3", 8}, {"T", 1}}));
    EXPECT_NEAR(m.width, 1.0, 1e-6);
    EXPECT_NEAR(m.length, m.width, 1e-6);
    // Mains at 41° through the girdle's bottom edge: tan 41° / 2 below it.
    EXPECT_NEAR(m.pavilionDepth, std::tan(41 * gemtest::kDeg) / 2, 1e-6);
    ASSERT_TRUE(d.ior.has_value());
    EXPECT_DOUBLE_EQ(*d.ior, 2.42);
}

TEST(GemCad, BadDesignsSayWhatAndWhere) {
    const std::string head = "GemCad 5.0\ng 96 0.0\n";
    const std::string closed = "a 90.0 1.0 0 24 48 72\na 0.0 0.5\na -0 0.7\n";
    struct Case {
        std::string text;
        int line;
        std::string message;
    };
    const std::vector<Case> cases = {
        {"Gem Cad\n" + closed, 1, "first line must start with \"GemCad\""},
        {head + "a 4x.0 1.0 0\n" + closed, 3, "angle: \"4x.0\" is not a finite number"},
        {head + "a nan 1.0 0\n" + closed, 3, "not a finite number"},
        {head + "a 41.0 inf 0\n" + closed, 3, "distance: \"inf\" is not a finite number"},
        {head + "a 41.0 1.0 0 97\n" + closed, 3, "gear index 97 is outside the gear (0..96)"},
        {"GemCad 5.0\ng 0\n" + closed, 2, "a gear of 0 teeth"},
        {head + "a 41.0 0.0 0 24 48 72\n" + closed, 3, "distance: must be > 0"},
        {head + "a 90.0 1.0 0 24 48 72\na 0.0 0.5\n", 0, "no tier below the girdle"},
        {head + "a 90.0 1.0 0 24 48 72\na -0 0.7\n", 0, "no tier above the girdle"},
        {head + "a 0.0 0.5\na -0 0.7\na 45.0 1.0 0\n", 0, "open at the side"},
        {head + closed + "a 90.0 1.0 24\n", 6, "is the same plane as one of tier tier 1 (line 3)"},
        {head + closed + "a 90.0 5.0 12\n", 6, "cut away by the other facets"},
        {head + "x 1 2\n" + closed, 3, "unknown line \"x\""},
        {head + "12 24\n" + closed, 3, "no \"a\" line before it"},
        {head + "a 95.0 1.0 0\n" + closed, 3, "angle: must be within -90..90"},
        {head + "a 41.0 1.0 0 n\n" + closed, 3, "\"n\" must be followed by the tier's name"},
        {"", 0, "empty design"},
    };
    for (const Case& c : cases) {
        auto [line, message] = firstDesignError(c.text);
        EXPECT_EQ(line, c.line) << c.text;
        EXPECT_NE(message.find(c.message), std::string::npos) << message << "\n" << c.text;
    }
    // Every error carries the file and its place in the standard form.
    DesignParseResult r = parseGemCad(head + "a 41.0 1.0 0 97\n");
    ASSERT_FALSE(r.errors.empty());
    EXPECT_EQ(r.errors[0].format("d.asc").rfind("d.asc:3:14: gear index 97", 0), 0u)
        << r.errors[0].format("d.asc");
}

// A design as a scene object: the path rules, its size, its facets by tier, and its own errors
// at their place in the .asc file.
TEST(GemCadScene, DesignObjectIsCutAndItsErrorsPointIntoTheDesign) {
    const std::string object = "objects:\n  - {type: gem, material: glass, design: ";
    SceneDesc s = test::parseOk(test::kHeader + object + "designs/box.asc, diameter: 0.5}\n");
    ASSERT_EQ(s.objects.size(), 1u);
    ASSERT_TRUE(s.objects[0].mesh);
    const MeshData& m = *s.objects[0].mesh;
    EXPECT_EQ(m.facetCount, 6u);
    EXPECT_EQ(m.facetKinds, (std::vector<std::string>{"G", "G", "G", "G", "T", "C"}));
    float lo = INFINITY, hi = -INFINITY;
    for (const Vec3f& p : m.positions) lo = std::min(lo, p.x), hi = std::max(hi, p.x);
    EXPECT_NEAR(hi - lo, 0.5f, 1e-6f);
    // Printed back (and so hashed) with its path and size, and parsed again the same.
    const std::string printed = printScene(s);
    EXPECT_NE(printed.find("design: designs/box.asc"), std::string::npos) << printed;
    EXPECT_EQ(test::parseOk(printed).objects[0].gem.design, "designs/box.asc");

    std::vector<SceneError> errs =
        test::parseErrors(test::kHeader + object + "designs/bad_index.asc}\n");
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].file, "designs/bad_index.asc");
    EXPECT_EQ(std::make_pair(errs[0].line, errs[0].column), std::make_pair(3, 14));
    EXPECT_NE(errs[0].message.find("gear index 200"), std::string::npos);
    errs = test::parseErrors(test::kHeader + object + "designs/box.asc, cut: pear}\n");
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].path, "objects[0].cut");
    errs = test::parseErrors(test::kHeader + object + "../outside.asc}\n");
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].path, "objects[0].design");
    errs = test::parseErrors(test::kHeader + object + "designs/missing.asc}\n");
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_NE(errs[0].message.find("design file not found"), std::string::npos);
}

// `ior: design`: the file's index, or with a dispersion the Cauchy law through n(589.3 nm) with
// that B-G spread; a material no design gives an index to is refused at its `ior`.
TEST(GemCadScene, IorDesignTakesTheFilesIndexAndDispersion) {
    auto scene = [](const std::string& design) {
        return "version: 1\nrender: {integrator: pt}\nmaterials:\n  stone: {type: dielectric, "
               "ior: design}\nlights:\n  - {type: point, position: [0, 2, 0], power: 10}\n"
               "objects:\n  - {type: gem, material: stone, design: " +
               design + "}\n";
    };
    SceneDesc s = test::parseOk(scene("designs/box.asc"));
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[0].ior.kind, IorDesc::Kind::Constant);
    EXPECT_DOUBLE_EQ(s.materials[0].ior.constant, 1.54);
    s = test::parseOk(scene("designs/box_dispersive.asc"));
    const IorDesc& ior = s.materials[0].ior;
    ASSERT_TRUE(ior.dispersive());
    EXPECT_NEAR(ior.eval(589.3), 2.417, 1e-9);
    EXPECT_NEAR(ior.eval(430.8) - ior.eval(686.7), 0.044, 1e-9);
    // Printed as written, so the scene round-trips.
    EXPECT_NE(printScene(s).find("ior: design"), std::string::npos);
    EXPECT_EQ(test::parseOk(printScene(s)).materials[0].ior, ior);
    // No design to take it from: a gem cut by the generator, or none at all.
    std::string noDesign = scene("designs/box.asc");
    noDesign.replace(noDesign.find("design: designs/box.asc"), 23, "cut: brilliant");
    std::vector<SceneError> errs = test::parseErrors(noDesign);
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].path, "materials.stone.ior");
    EXPECT_EQ(errs[0].line, 4);
    // Two designs of different indices in one material: refused, not the first one's index.
    errs =
        test::parseErrors(scene("designs/box.asc") +
                          "  - {type: gem, material: stone, design: designs/box_dispersive.asc}\n");
    ASSERT_EQ(errs.size(), 1u);
    EXPECT_EQ(errs[0].path, "materials.stone.ior");
    EXPECT_NE(errs[0].message.find("disagree: designs/box.asc gives 1.54"), std::string::npos)
        << errs[0].message;
}

} // namespace
} // namespace gpm
