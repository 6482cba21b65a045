// Mesh files through OpenMesh: formats, triangulation, topology warnings, unreadable input.
#include "scene_test_util.h"

#include "sceneformat/mesh_load.h"

#include <fcntl.h>
#include <sys/stat.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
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
    const TempDir t("mesh_load_test");
    MeshLoadResult r =
        loadMeshFile(t.write("inward_tetra.obj", "v 100 0 0\nv 101 0 0\nv 100 1 0\nv 100 0 1\n"
                                                 "f 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n")
                         .string());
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

namespace {
// A PLY file in a temp folder; the header and data are given as they go in the file.
struct TempPly {
    TempDir dir{"ply"};
    std::filesystem::path path;
    explicit TempPly(const std::string& bytes) : path(dir.write("mesh.ply", bytes)) {}
};

const char* kTetraFaces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

std::string le32(uint32_t w) {
    std::string s(4, '\0');
    for (int i = 0; i < 4; ++i) s[size_t(i)] = char((w >> (8 * i)) & 0xff);
    return s;
}
std::string be64(double d) {
    uint64_t u;
    std::memcpy(&u, &d, 8);
    std::string s(8, '\0');
    for (int i = 0; i < 8; ++i) s[size_t(i)] = char((u >> (8 * (7 - i))) & 0xff);
    return s;
}
} // namespace

// OpenMesh's own reader takes an obj_info line's words as header keywords: this one would
// declare 200 million vertices (fuzz_mesh_ply ran out of memory on such a file). By the spec
// the line is a comment, and the file is a tetrahedron.
TEST(MeshLoad, PlyObjInfoTextIsNotParsedAsHeader) {
    TempPly f(std::string("ply\nformat ascii 1.0\nobj_info element vertex 200000000\n") +
              "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
              "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
              "0 0 0\n1 0 0\n0 1 0\n0 0 1\n" +
              kTetraFaces);
    MeshLoadResult r = loadMeshFile(f.path.string());
    ASSERT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0]);
    EXPECT_EQ(r.mesh.positions.size(), 4u);
    EXPECT_EQ(r.mesh.triangleCount(), 4u);
    EXPECT_NEAR(signedVolume(r.mesh), 1.0 / 6, 1e-6);
}

// What OpenMesh's reader misreads, read by the spec: coordinates of an integer type, in z, y, x
// order, a list property on the vertices and another on the faces before the indices.
TEST(MeshLoad, PlyPropertiesAreReadByTheSpec) {
    TempPly ascii(std::string("ply\nformat ascii 1.0\ncomment any text\nelement vertex 4\n") +
                  "property int z\nproperty list uchar float extra\nproperty short y\n"
                  "property int x\nelement face 4\nproperty list uchar float uv\n"
                  "property list uchar uint vertex_indices\nend_header\n"
                  "0 2 9 9 0 0\n0 0 0 2\n0 1 .5 2 0\n2 3 7 8 9 0 0\n" +
                  "0 3 0 2 1\n1 5 3 0 1 3\n0 3 0 3 2\n2 1 1 3 1 2 3\n");
    MeshLoadResult r = loadMeshFile(ascii.path.string());
    ASSERT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0]);
    ASSERT_EQ(r.mesh.positions.size(), 4u);
    EXPECT_EQ(r.mesh.positions[1], Vec3f(2, 0, 0));
    EXPECT_EQ(r.mesh.positions[2], Vec3f(0, 2, 0));
    EXPECT_EQ(r.mesh.positions[3], Vec3f(0, 0, 2));
    EXPECT_EQ(r.mesh.triangleCount(), 4u);
    EXPECT_NEAR(signedVolume(r.mesh), 8.0 / 6, 1e-6);

    // The same tetrahedron, binary big-endian with double coordinates and a 32-bit list count.
    std::string body;
    const double pts[4][3] = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, 2}};
    for (auto& p : pts)
        for (double c : p) body += be64(c);
    const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    for (auto& t : faces) {
        body += std::string("\0\0\0\3", 4);
        for (int i : t) body += std::string("\0\0\0", 3) + char(i);
    }
    TempPly binary(std::string("ply\nformat binary_big_endian 1.0\nelement vertex 4\n") +
                   "property double x\nproperty double y\nproperty double z\nelement face 4\n"
                   "property list uint int vertex_indices\nend_header\n" +
                   body);
    MeshLoadResult b = loadMeshFile(binary.path.string());
    ASSERT_TRUE(b.ok()) << (b.errors.empty() ? "" : b.errors[0]);
    EXPECT_EQ(b.mesh.positions[3], Vec3f(0, 0, 2));
    EXPECT_NEAR(signedVolume(b.mesh), 8.0 / 6, 1e-6);
}

// Counts the data cannot hold are refused before anything is allocated for them.
TEST(MeshLoad, PlyCountsBeyondTheDataAreErrors) {
    const std::string head = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
                             "property float x\nproperty float y\nproperty float z\n";
    std::string verts;
    for (int i = 0; i < 9; ++i) verts += le32(i == 3 || i == 7 ? 0x3f800000u : 0u);
    struct Case {
        const char* what;
        std::string file;
        const char* error;
    } cases[] = {
        {"list longer than the file",
         head + "element face 1\nproperty list int int vertex_indices\nend_header\n" + verts +
             le32(0x7fffffff) + le32(0) + le32(1) + le32(2),
         "face 0"},
        {"negative list length",
         head + "element face 1\nproperty list int int vertex_indices\nend_header\n" + verts +
             le32(0xffffffffu),
         "negative length"},
        {"negative vertex index",
         head + "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + verts +
             "\3" + le32(0) + le32(1) + le32(0xfffffffeu),
         "vertex index -2"},
        {"more vertices than bytes",
         "ply\nformat binary_little_endian 1.0\nelement vertex 900000000\nproperty float x\n"
         "property float y\nproperty float z\nelement face 1\n"
         "property list uchar int vertex_indices\nend_header\n" +
             verts,
         "more elements than the file holds"},
        {"second vertex element", head + "element vertex 1\nproperty float x\nend_header\n",
         "declared twice"},
        {"no coordinates",
         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nelement face 0\n"
         "property list uchar int vertex_indices\nend_header\n1\n",
         "x, y and z"},
        {"ascii word for a number",
         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
         "0 0 0 1 0 0 0 1 zero\n3 0 1 2\n",
         "vertex 2: property \"z\""},
    };
    for (auto& c : cases) {
        SCOPED_TRACE(c.what);
        TempPly f(c.file);
        MeshLoadResult r = loadMeshFile(f.path.string());
        ASSERT_FALSE(r.ok());
        ASSERT_FALSE(r.errors.empty());
        EXPECT_NE(r.errors[0].find(c.error), std::string::npos) << r.errors[0];
    }
}

// OpenMesh's OBJ reader opens an mtllib file relative to the OBJ and reads it whole (`mtllib
// ../../dev/zero` exhausted memory). The loader must open no file but the mesh: here the
// material library is a FIFO, which a reader that opens it makes writable.
TEST(MeshLoad, ObjMaterialLibrariesAreNeverOpened) {
    const TempDir t("mtllib");
    const std::filesystem::path fifo = t.path / "trap.mtl";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    // Up to the root, then down to the FIFO: the same file from the OBJ's folder (OpenMesh reading
    // a file) and from the working directory (OpenMesh reading a stream).
    std::string up;
    for (int i = 0; i < 32; ++i) up += "../";
    const std::filesystem::path obj =
        t.write("tetra.obj", "  mtllib " + up + fifo.relative_path().string() +
                                 "\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                 "usemtl none\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
    auto loading = std::async(std::launch::async, [&] { return loadMeshFile(obj.string()); });
    bool opened = false;
    while (loading.wait_for(std::chrono::milliseconds(5)) != std::future_status::ready) {
        const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK); // ENXIO while no reader
        if (fd >= 0) {
            opened = true;
            ::close(fd); // end of file for the reader: let it finish
        }
    }
    MeshLoadResult r = loading.get();
    EXPECT_FALSE(opened) << "the loader opened the OBJ's material library";
    ASSERT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0]);
    EXPECT_EQ(r.mesh.triangleCount(), 4u);
    EXPECT_NEAR(signedVolume(r.mesh), 1.0 / 6, 1e-6);
}

// COFF faces may end in a colour, and OpenMesh's reader then takes the rest of each face's line
// as that colour. The OFF check must walk the faces the same way: it once read the colour as the
// next face's size and refused the file (or, had the walks diverged the other way, let OpenMesh
// run on past the data).
TEST(MeshLoad, OffFaceColoursAreTheRestOfTheLine) {
    const TempDir t("coff");
    MeshLoadResult r = loadMeshFile(
        t.write("tetra.off", "COFF\n4 4 6\n0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n"
                             "0 0 1 255 255 255\n3 0 2 1 255 0 0\n3 0 1 3 0 255 0\n"
                             "3 0 3 2 0 0 255 128\n3 1 2 3\n")
            .string());
    ASSERT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0]);
    EXPECT_EQ(r.mesh.triangleCount(), 4u);
    EXPECT_NEAR(signedVolume(r.mesh), 1.0 / 6, 1e-6);
}
