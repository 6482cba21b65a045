// Outputs: EXR channels/metadata/precision read back, PNG tone map, stats files, atomic writes;
// the `gpm render` command end to end (good scene, bad scene).
#include "engine/output/output.h"
#include "engine/render.h"
#include "tests/engine/test_scenes.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace gpm;
namespace fs = std::filesystem;

namespace {
fs::path freshDir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("gpm_engine_test_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}
std::string readText(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}
} // namespace

TEST(Output, ToneMapIsMonotoneAndBounded) {
    EXPECT_EQ(acesFilm(0.0f), 0.0f);
    float prev = 0;
    for (float x = 0.01f; x < 100; x *= 1.5f) {
        float y = acesFilm(x);
        if (prev < 1.0f) { // strictly rising until it saturates
            EXPECT_GT(y, prev) << x;
        }
        EXPECT_LE(y, 1.0f);
        prev = y;
    }
    EXPECT_LT(acesFilm(1.0f), 0.9f); // a filmic shoulder, not a clip at 1
    EXPECT_NEAR(srgbOetf(0.0031308f), 0.04045f, 1e-4f);
    EXPECT_NEAR(srgbOetf(1.0f), 1.0f, 1e-6f);
    EXPECT_NEAR(srgbOetf(0.18f), 0.4614f, 1e-3f);
}

TEST(Output, WritesExrPngAndStatsAtomically) {
    SceneDesc s = test::baseScene(12, 8, 2);
    s.name = "out-test";
    s.render.aovs = {Aov::Direct, Aov::Normal};
    int white = test::addMaterial(s, test::matte("white", 0.5f));
    test::addFloor(s, 5, white);
    s.lights.push_back(test::pointLight(Vec3f(0, 2, 0), 20));
    RenderResult r = render(s);
    fs::path dir = freshDir("outputs") / "nested";
    for (bool f : {false, true}) {
        OutputOptions opt;
        opt.floatExr = f;
        writeOutputs(r, s, dir.string(), "out-test", opt);
        std::map<std::string, std::string> meta;
        Image back = readExr((dir / "out-test.exr").string(), &meta);
        ASSERT_EQ(back.width, 12);
        ASSERT_EQ(back.height, 8);
        EXPECT_TRUE(back.aovs.count("direct"));
        EXPECT_TRUE(back.aovs.count("normal"));
        EXPECT_EQ(meta["scene"], "out-test");
        EXPECT_EQ(meta["integrator"], "pt");
        EXPECT_EQ(meta["spp"], "2");
        EXPECT_EQ(meta["seed"], "7");
        EXPECT_FALSE(meta["version"].empty());
        for (size_t i = 0; i < back.pixels.size(); ++i) {
            float want = r.image.pixels[i].x;
            // Half keeps ~3 significant digits; float is exact.
            EXPECT_NEAR(back.pixels[i].x, want, f ? 0.0f : 2e-3f * std::max(want, 1e-2f));
        }
    }
    EXPECT_TRUE(fs::exists(dir / "out-test.png"));
    nlohmann::json j = nlohmann::json::parse(readText(dir / "out-test.stats.json"));
    EXPECT_EQ(j["scene"], "out-test");
    EXPECT_TRUE(j["stats"]["phases"].contains("render_s"));
    EXPECT_EQ(j["stats"]["image"]["nan_inf_pixels"], 0);
    EXPECT_NE(readText(dir / "out-test.stats.md").find("| phases | render_s |"), std::string::npos);
    // No temporary files are left behind.
    for (auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

// An adaptive render's sample counts stay exact in a half EXR (float channels for that layer):
// half would round 30,001 and turn 100,000 into infinity.
TEST(Output, SampleCountsAreExactInAHalfExr) {
    Image img(3, 1);
    img.pixels = {Vec3f(0.1f), Vec3f(0.2f), Vec3f(0.3f)};
    img.aovs["samples"] = {Vec3f(16), Vec3f(30001), Vec3f(100000)};
    img.aovs["direct"] = {Vec3f(0.5f), Vec3f(0.5f), Vec3f(0.5f)};
    fs::path dir = freshDir("samples_layer");
    writeExr((dir / "c.exr").string(), img, false, {});
    Image back = readExr((dir / "c.exr").string());
    ASSERT_TRUE(back.aovs.count("samples"));
    EXPECT_EQ(back.aovs["samples"][1], Vec3f(30001));
    EXPECT_EQ(back.aovs["samples"][2], Vec3f(100000));
    EXPECT_NEAR(back.aovs["direct"][0].x, 0.5f, 1e-3f);
    EXPECT_NEAR(back.pixels[2].x, 0.3f, 1e-3f);
}

TEST(RenderCommand, RendersAFileAndRejectsABadOne) {
    fs::path dir = freshDir("cli");
    std::ofstream(dir / "tiny.yaml") << R"(version: 1
name: tiny
render: {integrator: pt, width: 16, height: 12, spp: 2, max_depth: 3}
camera: {from: [0, 1, 3], to: [0, 0, 0], fov: 40}
materials:
  white: {type: matte, color: 0.7}
  diamond: {type: dielectric, ior: diamond}
lights:
  - {type: area, center: [0, 2, 0], size: [0.5, 0.5], normal: [0, -1, 0], power: 20}
objects:
  - {type: quad, vertices: [[-2,0,-2], [-2,0,2], [2,0,2], [2,0,-2]], material: white}
  - {type: sphere, center: [0, 0.4, 0], radius: 0.4, subdivisions: 2, material: diamond}
)";
    std::ofstream(dir / "bad.yaml") << "version: 1\nrender: {integrator: pt, widht: 3}\n";
    std::string bin = GPM_BINARY;
    std::string out = (dir / "out").string();
    int rc = std::system((bin + " render " + (dir / "tiny.yaml").string() + " -o " + out +
                          " --threads 2 --seed 3 > " + (dir / "log.txt").string() + " 2>&1")
                             .c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 0) << readText(dir / "log.txt");
    for (const char* ext : {".exr", ".png", ".stats.json", ".stats.md"})
        EXPECT_TRUE(fs::exists(fs::path(out) / (std::string("tiny") + ext))) << ext;
    // The terminal gets the one-row summary; the stats files keep every statistic and effect.
    std::string log = readText(dir / "log.txt");
    EXPECT_NE(log.find("| item | integrator | photons |"), std::string::npos) << log;
    EXPECT_NE(log.find("| tiny | pt |"), std::string::npos) << log;
    EXPECT_EQ(log.find("rays_per_s"), std::string::npos) << log;
    std::string md = readText(fs::path(out) / "tiny.stats.md");
    EXPECT_NE(md.find("rays_per_s"), std::string::npos);
    EXPECT_NE(md.find("spectral"), std::string::npos);
    rc = std::system((bin + " render " + (dir / "bad.yaml").string() + " -o " + out + " > " +
                      (dir / "bad.txt").string() + " 2>&1")
                         .c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 2);
    EXPECT_NE(readText(dir / "bad.txt").find("bad.yaml:"), std::string::npos)
        << readText(dir / "bad.txt");
}
