// OpenMesh-based mesh file reading (OBJ, PLY, OFF, STL) and the topology checks on the result.
#include "sceneformat/mesh_load.h"

#include "sceneformat/mesh_checks.h"

// MeshIO must come before the mesh kernel header so the readers are registered.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <mutex>
#include <sstream>
#include <unordered_map>

namespace gpm {
namespace {

using namespace detail;

using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;

struct PosKey {
    float x, y, z;
    bool operator==(const PosKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PosHash {
    size_t operator()(const PosKey& k) const {
        auto h = [](float f) {
            uint32_t u;
            std::memcpy(&u, &f, 4);
            return size_t(u);
        };
        return h(k.x) * 73856093u ^ h(k.y) * 19349663u ^ h(k.z) * 83492791u;
    }
};

// OpenMesh reports dropped faces only on its error stream; capture it while reading.
std::mutex g_omerrMutex;

// OpenMesh's mostream::disconnect() never deletes the target connect() allocated (16 B lost per
// pair), so OpenMesh's error stream is redirected once per process into this capture buffer and
// emptied per load; OpenMesh's messages are reported through our own errors instead of stderr.
std::ostringstream& omerrCapture() {
    static std::ostringstream* capture = [] {
        auto* s = new std::ostringstream;
        ::omerr().disconnect(std::cerr);
        ::omerr().connect(*s);
        return s;
    }();
    return *capture;
}

} // namespace

MeshLoadResult loadMeshFile(const std::string& path) {
    MeshLoadResult r;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        r.errors.push_back("mesh file not found: " + path);
        return r;
    }
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl") {
        r.errors.push_back("unsupported mesh format \"" + ext +
                           "\" (use .obj, .ply, .off or .stl)");
        return r;
    }
    std::string why, canonicalPly;
    if (ext == ".ply" && !plyToCanonical(path, canonicalPly, why)) {
        r.errors.push_back("cannot read mesh file: " + why);
        return r;
    }
    if (ext == ".off" && !offCountsOk(path, why)) {
        r.errors.push_back("cannot read mesh file: " + why);
        return r;
    }
    std::string objText; // read once: scanned here, then given to OpenMesh
    if (ext == ".obj") {
        std::ifstream file(path, std::ios::binary);
        objText.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
        blankMaterialLibraries(objText);
        scanObj(objText, r.errors);
        if (!r.errors.empty()) return r;
    }
    OmMesh om;
    std::string msgs;
    bool read = false;
    {
        std::lock_guard<std::mutex> lock(g_omerrMutex);
        std::ostringstream& log = omerrCapture();
        log.str("");
        log.clear();
        OpenMesh::IO::Options opt;
        if (ext == ".ply") {
            std::istringstream canonical(std::move(canonicalPly));
            read = OpenMesh::IO::read_mesh(om, canonical, ".ply", opt);
        } else if (ext == ".obj") {
            std::istringstream obj(std::move(objText));
            read = OpenMesh::IO::read_mesh(om, obj, ".obj", opt);
        } else {
            read = OpenMesh::IO::read_mesh(om, path, opt);
        }
        ::omerr().flush();
        msgs = log.str();
        log.str("");
    }
    if (!read) {
        r.errors.push_back("cannot read mesh file (not a valid " + ext.substr(1) + " file)");
        return r;
    }
    size_t dropped = 0;
    for (size_t p = 0; (p = msgs.find("ImporterT: Face", p)) != std::string::npos; ++p) ++dropped;
    if (dropped > 0)
        r.errors.push_back(std::to_string(dropped) +
                           " face(s) cannot be triangulated (fewer than 3 distinct vertices or an "
                           "invalid vertex index)");
    if (om.n_faces() == 0) r.errors.push_back("the mesh has no faces");

    size_t nanCount = 0;
    r.mesh.positions.reserve(om.n_vertices());
    for (auto vh : om.vertices()) {
        auto p = om.point(vh);
        Vec3f v(p[0], p[1], p[2]);
        if (!isFinite(v)) ++nanCount;
        r.mesh.positions.push_back(v);
    }
    if (nanCount > 0)
        r.errors.push_back(std::to_string(nanCount) + " vertex coordinate(s) are NaN or infinite");
    if (!r.errors.empty()) return r;

    r.mesh.triangles.reserve(om.n_faces());
    for (auto fh : om.faces()) {
        std::array<uint32_t, 3> t{};
        int k = 0;
        for (auto vh : om.fv_range(fh)) {
            if (k < 3) t[k] = uint32_t(vh.idx());
            ++k;
        }
        if (k != 3) {
            ++dropped;
            continue;
        }
        Vec3d a(r.mesh.positions[t[0]]), b(r.mesh.positions[t[1]]), c(r.mesh.positions[t[2]]);
        if (length(cross(b - a, c - a)) <= 0.0) {
            ++r.degenerateFaces;
            continue;
        }
        r.mesh.triangles.push_back(t);
    }
    if (r.mesh.triangles.empty()) {
        r.errors.push_back("the mesh has no non-degenerate triangles");
        return r;
    }
    r.mesh.facetIds.resize(r.mesh.triangles.size());
    for (size_t i = 0; i < r.mesh.facetIds.size(); ++i) r.mesh.facetIds[i] = uint32_t(i);
    r.mesh.facetCount = uint32_t(r.mesh.triangles.size());

    // Edge use counts on welded positions: 1 = open edge, > 2 = non-manifold.
    std::unordered_map<PosKey, uint32_t, PosHash> weld;
    std::vector<uint32_t> wid(r.mesh.positions.size());
    for (size_t i = 0; i < r.mesh.positions.size(); ++i) {
        const Vec3f& p = r.mesh.positions[i];
        wid[i] = weld.emplace(PosKey{p.x, p.y, p.z}, uint32_t(weld.size())).first->second;
    }
    std::unordered_map<uint64_t, uint32_t> edges;
    edges.reserve(r.mesh.triangles.size() * 3);
    for (auto& t : r.mesh.triangles)
        for (int e = 0; e < 3; ++e) {
            uint64_t a = wid[t[e]], b = wid[t[(e + 1) % 3]];
            if (a > b) std::swap(a, b);
            ++edges[(a << 32) | b];
        }
    for (auto& [key, count] : edges) {
        if (count == 1) ++r.openEdges;
        if (count > 2) ++r.nonManifoldEdges;
    }
    if (r.openEdges)
        r.warnings.push_back(std::to_string(r.openEdges) +
                             " open (boundary) edge(s): the mesh is not closed");
    if (r.nonManifoldEdges)
        r.warnings.push_back(std::to_string(r.nonManifoldEdges) +
                             " non-manifold edge(s) (shared by more than two faces)");
    if (r.degenerateFaces)
        r.warnings.push_back(std::to_string(r.degenerateFaces) +
                             " degenerate (zero-area) face(s) removed");

    // Signed volume about the centroid (so an open mesh, e.g. the holed bunny, does not depend on
    // where the file's origin is); a flat or open sheet sums to rounding noise, so only a volume
    // beyond a millionth of the bounding box's diagonal cubed counts as inward.
    Vec3d centroid(0, 0, 0), lo(r.mesh.positions[0]), hi(r.mesh.positions[0]);
    for (const Vec3f& p : r.mesh.positions) {
        Vec3d q(p);
        centroid = centroid + q;
        lo = vmin(lo, q);
        hi = vmax(hi, q);
    }
    centroid = centroid / double(r.mesh.positions.size());
    for (auto& t : r.mesh.triangles) {
        Vec3d a = Vec3d(r.mesh.positions[t[0]]) - centroid,
              b = Vec3d(r.mesh.positions[t[1]]) - centroid,
              c = Vec3d(r.mesh.positions[t[2]]) - centroid;
        r.signedVolume += dot(a, cross(b, c)) / 6.0;
    }
    const double diagonal = length(hi - lo);
    r.windsInward = r.signedVolume < -1e-6 * diagonal * diagonal * diagonal;
    if (r.windsInward)
        r.warnings.push_back("mesh winds inward (signed volume < 0): a dielectric acts as a hollow "
                             "in glass; reverse its faces");
    return r;
}

} // namespace gpm
