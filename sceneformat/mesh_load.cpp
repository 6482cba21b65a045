// OpenMesh-based mesh file reading (OBJ, PLY, OFF, STL) and the topology checks on the result.
#include "sceneformat/mesh_load.h"

// MeshIO must come before the mesh kernel header so the readers are registered.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <unordered_map>

namespace gpm {
namespace {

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

// Bytes one PLY scalar takes in binary files; 0 for an unknown type name.
int plyTypeBytes(const std::string& t) {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" ||
        t == "float32")
        return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
}

struct PlyProperty {
    bool list = false;
    std::string countType; // list only
    int bytes = 0;         // scalar size, or the list item size
};
struct PlyElement {
    unsigned long long count = 0;
    std::vector<PlyProperty> props;
};

// A binary list count of type `type` (signed types may be negative: refused by the caller).
bool readPlyCount(std::istream& in, const std::string& type, bool bigEndian, long long& v) {
    int n = plyTypeBytes(type);
    unsigned char b[8] = {};
    if (n == 0 || n > 4 || type.find("float") != std::string::npos) return false;
    if (!in.read(reinterpret_cast<char*>(b), n)) return false;
    uint64_t u = 0;
    for (int i = 0; i < n; ++i) u |= uint64_t(b[bigEndian ? n - 1 - i : i]) << (8 * i);
    const bool isSigned = type[0] != 'u';
    if (isSigned && (u >> (8 * n - 1)))
        v = (long long)u - (1ll << (8 * n));
    else
        v = (long long)u;
    return true;
}

// OpenMesh's PLY reader loops forever on some broken headers, dereferences a missing element
// for a property declared before any element, reserves whatever counts the header claims and
// reads a list of whatever length a list count says, past the end of the file: check the header,
// then walk the data (ascii tokens or binary sizes) and refuse anything that does not fit.
bool plyHeaderOk(const std::string& path, std::string& why) {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    int n = 0;
    bool format = false, ascii = false, bigEndian = false;
    std::vector<PlyElement> elements;
    std::set<std::string> names;
    auto bad = [&](const std::string& what) {
        why = "bad PLY header line " + std::to_string(n) + ": " + what + " (\"" + line + "\")";
        return false;
    };
    bool header = false;
    while (std::getline(in, line) && n++ < 10000) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        std::istringstream ls(line);
        std::string word;
        ls >> word;
        if (n == 1) {
            if (word != "ply") return why = "not a PLY file (no \"ply\" on the first line)", false;
            continue;
        }
        if (word == "end_header") {
            header = true;
            break;
        }
        if (word == "format") {
            std::string kind, version, extra;
            ls >> kind >> version >> extra;
            if ((kind != "ascii" && kind != "binary_little_endian" &&
                 kind != "binary_big_endian") ||
                version != "1.0" || !extra.empty())
                return bad("expected \"format ascii|binary_little_endian|binary_big_endian 1.0\"");
            format = true;
            ascii = kind == "ascii";
            bigEndian = kind == "binary_big_endian";
        } else if (word == "element") {
            std::string name, num, extra;
            ls >> name >> num >> extra;
            if (name.empty() || num.empty() || !extra.empty() ||
                num.find_first_not_of("0123456789") != std::string::npos || num.size() > 12)
                return bad("expected \"element NAME COUNT\"");
            elements.push_back({std::stoull(num), {}});
            names.insert(name);
        } else if (word == "property") {
            if (elements.empty()) return bad("property before any element");
            std::string type, itemType, name, extra;
            ls >> type;
            PlyProperty p;
            if (type == "list") {
                p.list = true;
                ls >> p.countType >> itemType >> name >> extra;
                p.bytes = plyTypeBytes(itemType);
                if (plyTypeBytes(p.countType) == 0 || p.bytes == 0 || name.empty() ||
                    !extra.empty())
                    return bad("expected \"property list COUNT_TYPE ITEM_TYPE NAME\"");
            } else {
                ls >> name >> extra;
                p.bytes = plyTypeBytes(type);
                if (p.bytes == 0 || name.empty() || !extra.empty())
                    return bad("expected \"property TYPE NAME\"");
            }
            elements.back().props.push_back(p);
        } else if (word != "comment" && word != "obj_info" && !word.empty()) {
            return bad("unknown keyword");
        }
    }
    if (!header) return why = "PLY header has no end_header", false;
    if (!format) return why = "PLY header without a format line", false;
    if (!names.count("vertex") || !names.count("face"))
        return why = "PLY header without \"element vertex\" and \"element face\"", false;

    // Every element must fit in what follows the header; each unit needs at least one byte.
    std::error_code ec;
    long double left = (long double)std::filesystem::file_size(path, ec) - (long double)in.tellg();
    long double need = 0;
    for (auto& e : elements) need += (long double)e.count * (long double)e.props.size();
    if (need > left) return why = "PLY header declares more elements than the file holds", false;
    const char* truncated = "PLY data ends before the elements its header declares";
    for (auto& e : elements)
        for (unsigned long long i = 0; i < e.count; ++i)
            for (auto& p : e.props) {
                long long len = 1;
                if (ascii) {
                    std::string tok;
                    if (p.list) {
                        if (!(in >> tok)) return why = truncated, false;
                        char* end = nullptr;
                        len = std::strtoll(tok.c_str(), &end, 10);
                        if (*end != '\0' || len < 0)
                            return why = "PLY list length \"" + tok + "\" is not a count", false;
                    }
                    for (long long k = 0; k < len; ++k)
                        if (!(in >> tok)) return why = truncated, false;
                } else {
                    if (p.list && (!readPlyCount(in, p.countType, bigEndian, len) || len < 0))
                        return why = "PLY list count unreadable or negative", false;
                    long double bytes = (long double)len * p.bytes;
                    auto pos = in.tellg();
                    if (pos < 0 || bytes > (long double)std::filesystem::file_size(path, ec) -
                                               (long double)pos)
                        return why = truncated, false;
                    in.seekg(std::streamoff(bytes), std::ios::cur);
                }
            }
    return true;
}

// OpenMesh's OFF reader (OFFReader.cc) reserves the header's vertex and face counts, loops over
// every face the header claims and reads as many indices as a face's count says, without
// checking for the end of the data: a small file could ask for gigabytes or spin for minutes.
// Walk the file the way that reader does (header line, then counts, vertices, faces) and refuse
// counts the data cannot hold, and tokens it would misread (so both walks stay in step).
bool offCountsOk(const std::string& path, std::string& why) {
    std::ifstream in(path, std::ios::binary);
    std::error_code ec;
    const long double size = (long double)std::filesystem::file_size(path, ec);
    std::string head;
    if (ec || !std::getline(in, head)) return true; // OpenMesh refuses it by itself
    // [ST][C][N][4][n]OFF, one character, then BINARY: as OpenMesh's can_u_read.
    std::string h = head.substr(0, 4095);
    size_t p = 0;
    bool tex = false, color = false, normal = false;
    if (h.compare(p, 2, "ST") == 0) tex = true, p += 2;
    if (p < h.size() && h[p] == 'C') color = true, ++p;
    if (p < h.size() && h[p] == 'N') normal = true, ++p;
    if (p < h.size() && (h[p] == '4' || h[p] == 'n')) return true; // OpenMesh refuses these
    if (h.compare(p, 3, "OFF") != 0) return true;
    const bool binary = h.size() >= p + 10 && h.compare(p + 4, 6, "BINARY") == 0;
    const char* truncated = "OFF data ends before the vertices and faces its header declares";
    auto left = [&] {
        auto pos = in.tellg();
        return pos < 0 ? 0.0L : size - (long double)pos;
    };
    if (binary) {
        uint32_t c[3];
        if (!in.read(reinterpret_cast<char*>(c), sizeof c)) return why = truncated, false;
        const long double vbytes = 12 + (normal ? 12 : 0) + (color ? 12 : 0) + (tex ? 8 : 0);
        if ((long double)c[0] * vbytes + (long double)c[1] * 4 > left())
            return why = truncated, false;
        in.seekg(std::streamoff(c[0] * vbytes), std::ios::cur);
        for (uint32_t f = 0; f < c[1]; ++f) {
            uint32_t k;
            if (!in.read(reinterpret_cast<char*>(&k), 4) || (long double)k * 4 > left())
                return why = truncated, false;
            in.seekg(std::streamoff(k) * 4, std::ios::cur);
        }
        return true;
    }
    // Ascii: whitespace-separated tokens, each a whole number (OpenMesh's >> would split "0-1"
    // into 0 and a huge -1); a vertex is 3 coordinates (+3 normal) and the rest of its line.
    auto count = [&](unsigned long long& v, const char* what) {
        std::string tok;
        if (!(in >> tok)) return why = truncated, false;
        if (tok.find_first_not_of("0123456789") != std::string::npos || tok.size() > 12)
            return why = std::string("OFF ") + what + " \"" + tok + "\" is not a count", false;
        v = std::stoull(tok);
        return true;
    };
    unsigned long long nv, nf, ne;
    if (!count(nv, "vertex count") || !count(nf, "face count") || !count(ne, "edge count"))
        return false;
    if ((long double)nv * 6 + (long double)nf * 2 > left()) return why = truncated, false;
    std::string tok, rest;
    for (unsigned long long v = 0; v < nv; ++v) {
        for (int i = 0; i < (normal ? 6 : 3); ++i) {
            if (!(in >> tok)) return why = truncated, false;
            char* end = nullptr;
            std::strtod(tok.c_str(), &end);
            if (*end != '\0')
                return why =
                           "OFF vertex " + std::to_string(v) + ": \"" + tok + "\" is not a number",
                       false;
        }
        std::getline(in, rest);
    }
    for (unsigned long long f = 0; f < nf; ++f) {
        unsigned long long k, idx;
        if (!count(k, "face size")) return false;
        if ((long double)k * 2 > left()) return why = truncated, false;
        for (unsigned long long i = 0; i < k; ++i)
            if (!count(idx, "vertex index")) return false;
    }
    return true;
}

// The OBJ reader silently drops faces with repeated vertices and coordinates it cannot parse;
// find them (with line numbers) before reading.
void scanObj(const std::string& path, std::vector<std::string>& errors) {
    std::ifstream in(path);
    std::string line;
    size_t lineNo = 0, vertices = 0, badFaces = 0, badVerts = 0;
    std::string firstBadFace, firstBadVert;
    while (std::getline(in, line)) {
        ++lineNo;
        std::istringstream ls(line);
        std::string kw;
        ls >> kw;
        if (kw == "v") {
            ++vertices;
            int good = 0;
            std::string tok;
            for (int i = 0; i < 3 && ls >> tok; ++i) {
                char* end = nullptr;
                double d = std::strtod(tok.c_str(), &end);
                if (end == tok.c_str() + tok.size() && std::isfinite(d)) ++good;
            }
            if (good != 3 && badVerts++ == 0) firstBadVert = std::to_string(lineNo);
        } else if (kw == "f") {
            std::vector<long> idx;
            std::string tok;
            bool ok = true;
            while (ls >> tok) {
                long i = std::strtol(tok.c_str(), nullptr, 10);
                if (i < 0) i = long(vertices) + 1 + i; // relative index
                if (i <= 0) ok = false;
                idx.push_back(i);
            }
            std::vector<long> sorted = idx;
            std::sort(sorted.begin(), sorted.end());
            bool repeated = std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end();
            if ((!ok || repeated || idx.size() < 3) && badFaces++ == 0)
                firstBadFace = std::to_string(lineNo);
        }
    }
    if (badVerts)
        errors.push_back(std::to_string(badVerts) +
                         " vertex line(s) without 3 finite coordinates (NaN, Inf or not a number; "
                         "first on line " +
                         firstBadVert + ")");
    if (badFaces)
        errors.push_back(
            std::to_string(badFaces) +
            " face(s) cannot be triangulated (fewer than 3 distinct vertices; first on "
            "line " +
            firstBadFace + ")");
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
    std::string why;
    if (ext == ".ply" && !plyHeaderOk(path, why)) {
        r.errors.push_back("cannot read mesh file: " + why);
        return r;
    }
    if (ext == ".off" && !offCountsOk(path, why)) {
        r.errors.push_back("cannot read mesh file: " + why);
        return r;
    }
    if (ext == ".obj") {
        scanObj(path, r.errors);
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
        read = OpenMesh::IO::read_mesh(om, path, opt);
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
