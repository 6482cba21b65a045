// The bad-scene corpus (tests/data/bad_scenes, expectations in expected.txt): each file is
// rejected with the expected message at the expected line:column; and every example scene in
// scenes/ validates.
#include "scene_test_util.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace gpm;
using namespace gpm::test;
namespace fs = std::filesystem;

namespace {

struct Expect {
    int line = 0, column = 0;
    std::string path, fragment;
};

std::map<std::string, std::vector<Expect>> readExpectations() {
    std::map<std::string, std::vector<Expect>> out;
    std::ifstream in(std::string(GPM_TEST_DATA) + "/bad_scenes/expected.txt");
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        size_t bar = line.find(" | ");
        std::istringstream head(line.substr(0, bar));
        std::string file, loc;
        Expect e;
        head >> file >> loc >> e.path;
        std::sscanf(loc.c_str(), "%d:%d", &e.line, &e.column);
        e.fragment = line.substr(bar + 3);
        out[file].push_back(e);
    }
    return out;
}

std::vector<SceneError> validate(const std::string& path) {
    std::vector<SceneError> errs;
    if (isCatalogFile(path)) {
        CatalogParseResult r = parseCatalogFile(path);
        EXPECT_TRUE(r.hasErrors());
        EXPECT_TRUE(r.items.empty());
        errs = r.errors;
    } else {
        SceneParseResult r = parseSceneFile(path);
        EXPECT_FALSE(r.ok());
        errs = r.errors;
    }
    std::vector<SceneError> out;
    for (auto& e : errs)
        if (!e.warning) out.push_back(e);
    return out;
}

} // namespace

TEST(BadScenes, CorpusIsCompleteAndLarge) {
    auto expected = readExpectations();
    size_t files = 0;
    for (auto& entry : fs::directory_iterator(std::string(GPM_TEST_DATA) + "/bad_scenes")) {
        if (entry.path().extension() != ".yaml") continue;
        ++files;
        EXPECT_TRUE(expected.count(entry.path().filename().string()))
            << entry.path().filename() << " has no line in expected.txt";
    }
    EXPECT_EQ(files, expected.size());
    EXPECT_GE(files, 30u);
}

TEST(BadScenes, EachIsRejectedWithMessageAndLocation) {
    for (auto& [file, exps] : readExpectations()) {
        SCOPED_TRACE(file);
        std::string path = std::string(GPM_TEST_DATA) + "/bad_scenes/" + file;
        ASSERT_TRUE(fs::exists(path));
        std::vector<SceneError> errs = validate(path);
        std::string all;
        for (auto& e : errs) all += e.format() + "\n";
        ASSERT_EQ(errs.size(), exps.size()) << all;
        for (size_t i = 0; i < exps.size(); ++i) {
            const SceneError& e = errs[i];
            EXPECT_EQ(e.line, exps[i].line) << all;
            EXPECT_EQ(e.column, exps[i].column) << all;
            EXPECT_EQ(e.path, exps[i].path) << all;
            EXPECT_NE(e.message.find(exps[i].fragment), std::string::npos) << all;
            EXPECT_EQ(fs::path(e.file).filename().string(), file) << all;
            // The formatted form starts with file:line:column.
            std::string prefix =
                e.file + ":" + std::to_string(e.line) + ":" + std::to_string(e.column) + ": ";
            EXPECT_EQ(e.format().rfind(prefix, 0), 0u) << e.format();
        }
    }
}

TEST(BadScenes, ArbitraryPrefixesNeverCrash) {
    // Every truncation of every bad and good scene parses to a result (errors or a scene).
    std::vector<std::string> files;
    for (auto& entry : fs::directory_iterator(std::string(GPM_TEST_DATA) + "/bad_scenes"))
        if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
    files.push_back(std::string(GPM_SOURCE_DIR) + "/scenes/brilliant.yaml");
    ParseOptions opt;
    opt.buildMeshes = false;
    size_t parsed = 0;
    for (auto& f : files) {
        std::ifstream in(f);
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        for (size_t n = 0; n <= text.size(); n += 7) {
            SceneParseResult r = parseSceneText(text.substr(0, n), "cut.yaml", GPM_TEST_DATA, opt);
            EXPECT_TRUE(r.ok() || !r.errors.empty());
            ++parsed;
        }
    }
    EXPECT_GT(parsed, 300u);
}

TEST(ExampleScenes, AllValidateAndStonesRestOnTheFloor) {
    size_t scenes = 0;
    for (auto& entry : fs::recursive_directory_iterator(std::string(GPM_SOURCE_DIR) + "/scenes")) {
        if (entry.path().extension() != ".yaml") continue;
        SCOPED_TRACE(entry.path().string());
        ++scenes;
        std::vector<SceneDesc> descs;
        // The dissertation's scenes share scenes/data (the bunny); `gpm reproduce` allows it.
        ParseOptions opt;
        if (entry.path().parent_path().filename() == "dissertation")
            opt.allowedPaths.push_back(std::string(GPM_SOURCE_DIR) + "/scenes/data");
        if (isCatalogFile(entry.path().string())) {
            CatalogParseResult r = parseCatalogFile(entry.path().string(), opt);
            for (auto& e : r.errors) EXPECT_TRUE(e.warning) << e.format();
            ASSERT_FALSE(r.items.empty());
            for (auto& item : r.items) descs.push_back(item.scene);
        } else {
            SceneParseResult r = parseSceneFile(entry.path().string(), opt);
            for (auto& e : r.errors) EXPECT_TRUE(e.warning) << e.format();
            ASSERT_TRUE(r.ok());
            descs.push_back(*r.scene);
        }
        for (const SceneDesc& s : descs) {
            EXPECT_FALSE(s.lights.empty());
            for (const ObjectDesc& o : s.objects) {
                ASSERT_NE(o.mesh, nullptr);
                if (o.type != ObjectType::Gem && o.type != ObjectType::Mesh) continue;
                // Gems and meshes sit on the floor (y = 0): touching, not sunk, not floating.
                float y = minY(*o.mesh);
                EXPECT_GE(y, -1e-4f) << s.name << " " << o.id;
                EXPECT_LT(y, 0.02f) << s.name << " " << o.id;
            }
            // Gem scenes need an environment light (or a room) to sparkle.
            bool gem = false, env = false;
            for (auto& o : s.objects) gem |= o.type == ObjectType::Gem;
            for (auto& l : s.lights) env |= l.type == LightType::Environment;
            if (gem) {
                EXPECT_TRUE(env) << s.name;
            }
        }
    }
    EXPECT_GE(scenes, 8u);
}

TEST(ValidateCli, ExitStatusAndOutput) {
    auto run = [](const std::string& args, std::string& out) {
        std::string cmd = std::string(GPM_BINARY) + " validate " + args + " 2>&1";
        FILE* p = popen(cmd.c_str(), "r");
        char buf[4096];
        out.clear();
        while (p && std::fgets(buf, sizeof buf, p)) out += buf;
        int status = pclose(p);
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    };
    std::string out;
    std::string src = GPM_SOURCE_DIR, data = GPM_TEST_DATA;
    EXPECT_EQ(run(src + "/scenes/glass_sphere.yaml " + src + "/scenes/catalogs/demo.yaml", out), 0)
        << out;
    EXPECT_NE(out.find("glass_sphere.yaml: OK"), std::string::npos) << out;
    EXPECT_NE(out.find("demo.yaml: OK (8 items)"), std::string::npos) << out;
    EXPECT_EQ(run(data + "/bad_scenes/multiple_errors.yaml " + src + "/scenes/emerald.yaml", out),
              2);
    EXPECT_NE(out.find("multiple_errors.yaml:4:10: render.width: -5 is out of range"),
              std::string::npos)
        << out;
    EXPECT_NE(out.find("multiple_errors.yaml:6:15: camera.fov"), std::string::npos) << out;
    EXPECT_NE(out.find("emerald.yaml: OK"), std::string::npos) << out;
    EXPECT_EQ(run("--print " + src + "/scenes/two_rooms.yaml", out), 0);
    EXPECT_NE(out.find("nearest: 500"), std::string::npos) << out;
    EXPECT_NE(out.find("maps: [caustic, global]"), std::string::npos) << out;
    // --allow-paths lets a scene reference a folder outside its own.
    EXPECT_EQ(run(data + "/bad_scenes/path_escape.yaml", out), 2);
    EXPECT_EQ(
        run("--allow-paths " + data + "/meshes " + data + "/bad_scenes/path_escape.yaml", out), 0)
        << out;
}
