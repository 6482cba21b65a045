// `gpm gem` end to end: metrics on stdout, a mesh file OpenMesh reads back, exit status 2 and
// the checkGem message for bad parameters.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "sceneformat/gems/gem.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>
#include <utility>

namespace gpm {
namespace {

struct CliRun {
    int status;
    std::string out;
};

CliRun runGpm(const std::string& args) {
    std::string cmd = std::string(GPM_BINARY) + " gem " + args + " 2>&1";
    FILE* f = popen(cmd.c_str(), "r");
    CliRun r{-1, ""};
    if (!f) return r;
    char buf[512];
    while (fgets(buf, sizeof buf, f)) r.out += buf;
    int st = pclose(f);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

TEST(GemCli, WritesAPearThatReadsBack) {
    auto dir = std::filesystem::temp_directory_path() / "gpm_gem_cli_test";
    std::filesystem::create_directories(dir);
    for (const char* ext : {"ply", "obj", "off", "stl"}) {
        auto path = dir / (std::string("pear.") + ext);
        std::filesystem::remove(path);
        CliRun r = runGpm("--cut pear --ratio 1.6 --table 0.58 -o " + path.string());
        ASSERT_EQ(r.status, 0) << r.out;
        EXPECT_NE(r.out.find("pear, width 1, length/width 1.6: 73 facets"), std::string::npos)
            << r.out;
        EXPECT_NE(r.out.find("pavilion depth  43.08 %"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("star 8"), std::string::npos) << r.out;

        GemDesc g;
        g.cut = GemCut::Pear;
        g.ratio = 1.6f;
        g.proportions.table = 0.58f;
        MeshData m = generateGem(g);
        OpenMesh::TriMesh_ArrayKernelT<> om;
        ASSERT_TRUE(OpenMesh::IO::read_mesh(om, path.string())) << path;
        EXPECT_EQ(om.n_faces(), m.triangleCount()) << ext;
        if (std::string(ext) != "stl") {
            EXPECT_EQ(om.n_vertices(), m.positions.size()) << ext;
        }
        // Closed: every edge has two faces.
        for (auto e : om.edges()) EXPECT_FALSE(om.is_boundary(e)) << ext;
    }
    std::filesystem::remove_all(dir);
}

TEST(GemCli, BadParametersExitWithStatus2AndTheMessage) {
    CliRun r = runGpm("--cut brilliant --pavilion-angle 50");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.out.find("proportions.pavilion_angle: 50 is outside 37..45 degrees"),
              std::string::npos)
        << r.out;
    CliRun e = runGpm("--cut emerald --ratio 2");
    EXPECT_EQ(e.status, 2);
    EXPECT_NE(e.out.find("ratio: 2 is outside 1.35..1.65"), std::string::npos) << e.out;
    CliRun u = runGpm("--cut octagon");
    EXPECT_NE(u.status, 0);
}

TEST(GemCli, EveryFancyCutByName) {
    const std::pair<const char*, const char*> cuts[] = {
        {"oval", "oval, width 1, length/width 1.4: 73 facets"},
        {"marquise", "marquise, width 1, length/width 2: 73 facets"},
        {"cushion", "cushion, width 1, length/width 1: 73 facets"},
        {"princess", "princess, width 1, length/width 1: 33 facets"},
        {"heart", "heart, width 1, length/width 1: 73 facets"}};
    for (auto [cut, line] : cuts) {
        CliRun r = runGpm(std::string("--cut ") + cut);
        EXPECT_EQ(r.status, 0) << r.out;
        EXPECT_NE(r.out.find(line), std::string::npos) << r.out;
    }
    CliRun m = runGpm("--cut marquise --ratio 1.5");
    EXPECT_EQ(m.status, 2);
    EXPECT_NE(m.out.find("ratio: 1.5 is outside 1.75..2.25"), std::string::npos) << m.out;
}

TEST(GemCli, TolkowskyFigures) {
    CliRun r = runGpm("--table 0.53 --crown-angle 34.5 --pavilion-angle 40.75");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("crown height    16.15 %"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("pavilion depth  43.08 %"), std::string::npos) << r.out;
}

// `gpm gem --design`: a GemCad design's facets by tier and mesh, and a bad design's located error.
TEST(GemCli, DesignPrintsItsTiersAndWritesTheMesh) {
    const std::string seeds = std::string(GPM_SOURCE_DIR) + "/fuzz/corpus/fuzz_design/";
    auto dir = std::filesystem::temp_directory_path() / "gpm_gem_cli_design_test";
    std::filesystem::create_directories(dir);
    const auto ply = dir / "box.ply";
    std::filesystem::remove(ply);
    CliRun r = runGpm("--design " + seeds + "box.asc --diameter 0.5 -o " + ply.string());
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("6 facets"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("facets by tier: G 4 T 1 C 1"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("width           0.5,"), std::string::npos) << r.out;
    EXPECT_TRUE(std::filesystem::exists(ply));
    const auto bad = dir / "bad.asc";
    {
        std::FILE* f = std::fopen(bad.c_str(), "w");
        std::fputs("GemCad 5.0\na 41 1 0 200\n", f);
        std::fclose(f);
    }
    r = runGpm("--design " + bad.string());
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(bad.string() + ":2:10: gear index 200"), std::string::npos) << r.out;
    std::filesystem::remove_all(dir);
}

} // namespace
} // namespace gpm
