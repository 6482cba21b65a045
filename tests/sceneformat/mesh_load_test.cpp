// Mesh files through OpenMesh: formats, triangulation, topology warnings, unreadable input.
#include "scene_test_util.h"

#include "sceneformat/mesh_load.h"

#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace gpm;
using namespace gpm::test;

namespace {
MeshLoadResult load(const std::string& name) {
    return loadMeshFile(std::string(GPM_TEST_DATA) + "/meshes/" + name);
}

bool mentionsInward(const MeshLoadResult& r) {
    for (auto& w : r.warnings)
        if (w.find("winds inward") != std::string::npos) return true;
    return false;
}
} // namespace

TEST(MeshLoad, ClosedMeshesInEveryFormat) {
    struct Case {
        const char* file;
        size_t triangles;
        double volume;
    } cases[] = {{"cube.obj", 12, 1.0}, {"tetra.off", 4, 1.0 / 6}, {"tetra.stl", 4, 1.0 / 6}};
    for (auto& c : cases) {
        SCOPED_TRACE(c.file);
        MeshLoadResult r = load(c.file);
        ASSERT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0]);
        EXPECT_EQ(r.mesh.triangleCount(), c.triangles);
        EXPECT_EQ(r.mesh.facetCount, c.triangles);
        EXPECT_EQ(r.openEdges, 0u);
        EXPECT_EQ(r.nonManifoldEdges, 0u);
        EXPECT_TRUE(r.warnings.empty());
        EXPECT_NEAR(signedVolume(r.mesh), c.volume, 1e-6); // outward orientation kept
    }
}

TEST(MeshLoad, PolygonsAreFanTriangulated) {
    MeshLoadResult r = load("hexagon.obj");
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.mesh.triangleCount(), 4u);
    EXPECT_EQ(r.openEdges, 6u);
}

TEST(MeshLoad, TopologyProblemsAreWarningsWithCounts) {
    MeshLoadResult open = load("open_square.ply");
    ASSERT_TRUE(open.ok());
    EXPECT_EQ(open.mesh.triangleCount(), 2u);
    EXPECT_EQ(open.openEdges, 4u);
    ASSERT_EQ(open.warnings.size(), 1u);
    EXPECT_NE(open.warnings[0].find("4 open"), std::string::npos);

    MeshLoadResult nm = load("nonmanifold.obj");
    ASSERT_TRUE(nm.ok());
    EXPECT_EQ(nm.mesh.triangleCount(), 3u);
    EXPECT_EQ(nm.nonManifoldEdges, 1u);
    EXPECT_EQ(nm.openEdges, 6u);

    MeshLoadResult deg = load("degenerate.obj");
    ASSERT_TRUE(deg.ok());
    EXPECT_EQ(deg.degenerateFaces, 1u);
    EXPECT_EQ(deg.mesh.triangleCount(), 2u);
    bool mentioned = false;
    for (auto& w : deg.warnings) mentioned |= w.find("1 degenerate") != std::string::npos;
    EXPECT_TRUE(mentioned);
}

// tetra.off with every face reversed, far from the origin: closed, so only the winding differs.
TEST(MeshLoad, InwardWindingIsAWarningAndKept) {
    namespace fs = std::filesystem;
    fs::path dir = fs::temp_directory_path() / ("gpm_mesh_load_test_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const fs::path file = dir / "inward_tetra.obj";
    std::ofstream(file) << "v 100 0 0\nv 101 0 0\nv 100 1 0\nv 100 0 1\n"
                           "f 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n";
    MeshLoadResult r = loadMeshFile(file.string());
    fs::remove_all(dir);
    ASSERT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0]);
    EXPECT_EQ(r.openEdges, 0u);
    EXPECT_TRUE(r.windsInward);
    EXPECT_NEAR(r.signedVolume, -1.0 / 6, 1e-6);
    EXPECT_NEAR(signedVolume(r.mesh), -1.0 / 6, 1e-4); // not flipped: the file's winding stays
    ASSERT_EQ(r.warnings.size(), 1u);
    EXPECT_EQ(r.warnings[0], "mesh winds inward (signed volume < 0): a dielectric acts as a hollow "
                             "in glass; reverse its faces");

    // The outward files, and flat open sheets (volume zero up to rounding), do not warn.
    for (const char* name : {"tetra.off", "cube.obj", "open_square.ply", "hexagon.obj"}) {
        SCOPED_TRACE(name);
        MeshLoadResult o = load(name);
        ASSERT_TRUE(o.ok());
        EXPECT_FALSE(o.windsInward);
        EXPECT_FALSE(mentionsInward(o));
    }
}

TEST(MeshLoad, UnusableFilesAreErrors) {
    EXPECT_FALSE(load("nothere.obj").ok());
    EXPECT_FALSE(load("garbage.obj").ok());
    MeshLoadResult ply =
        loadMeshFile(std::string(GPM_TEST_DATA) + "/bad_scenes/meshes/garbage.ply");
    ASSERT_FALSE(ply.ok());
    EXPECT_NE(ply.errors[0].find("PLY header"), std::string::npos);
    MeshLoadResult nan = loadMeshFile(std::string(GPM_TEST_DATA) + "/bad_scenes/meshes/nan.obj");
    ASSERT_FALSE(nan.ok());
    EXPECT_NE(nan.errors[0].find("finite"), std::string::npos);
    MeshLoadResult face =
        loadMeshFile(std::string(GPM_TEST_DATA) + "/bad_scenes/meshes/bad_face.obj");
    ASSERT_FALSE(face.ok());
    EXPECT_NE(face.errors[0].find("cannot be triangulated"), std::string::npos);
    MeshLoadResult txt = loadMeshFile(std::string(GPM_TEST_DATA) + "/bad_scenes/expected.txt");
    ASSERT_FALSE(txt.ok());
    EXPECT_NE(txt.errors[0].find("unsupported mesh format"), std::string::npos);
}

TEST(MeshLoad, StanfordBunny) {
    MeshLoadResult r = loadMeshFile(std::string(GPM_SOURCE_DIR) + "/scenes/data/bunny.ply");
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.mesh.triangleCount() + r.degenerateFaces, 69451u);
    EXPECT_EQ(r.mesh.positions.size(), 34834u);
    EXPECT_GT(r.openEdges, 0u); // the scanned bunny has holes in its base
    // Wound outward since its faces were reversed (it was -7.39e-4: an air bubble in glass).
    EXPECT_GT(r.signedVolume, 7e-4);
    EXPECT_FALSE(r.windsInward);
    EXPECT_FALSE(mentionsInward(r));
}
