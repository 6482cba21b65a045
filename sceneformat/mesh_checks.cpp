// Per-format checks before OpenMesh reads a mesh file: PLY by its specification into a canonical
// copy, OFF counts against the data, OBJ material libraries blanked and faces scanned.
#include "sceneformat/mesh_checks.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace gpm::detail {
namespace {

// A PLY scalar type, decoded once from its header name (not per value).
struct PlyType {
    int bytes = 0; // in binary files; 0: not a PLY type name
    bool integral = false, isUnsigned = false;
    std::string name; // as the header spells it (for errors)
};
PlyType plyType(const std::string& t) {
    const bool u = !t.empty() && t[0] == 'u';
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return {1, true, u, t};
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return {2, true, u, t};
    if (t == "int" || t == "uint" || t == "int32" || t == "uint32") return {4, true, u, t};
    if (t == "float" || t == "float32") return {4, false, false, t};
    if (t == "double" || t == "float64") return {8, false, false, t};
    return {0, false, false, t};
}

struct PlyProperty {
    std::string name;
    PlyType type;      // scalar type, or the list's item type
    PlyType countType; // list only
    bool list = false;
};
struct PlyElement {
    std::string name;
    unsigned long long count = 0;
    std::vector<PlyProperty> props;
};

// Reads the values after a PLY header as the spec defines them: whitespace-separated numbers
// (ascii) or packed scalars of the declared types and byte order (binary).
class PlyValueReader {
public:
    PlyValueReader(const std::string& data, size_t pos, bool ascii, bool bigEndian)
        : m_data(data), m_pos(pos), m_ascii(ascii), m_bigEndian(bigEndian) {}

    // The next value of type `type`; false at the end of the data or on a malformed number.
    bool next(const PlyType& type, double& v) {
        if (m_ascii) return nextToken(type.integral, v);
        const int n = type.bytes;
        if (m_data.size() - m_pos < size_t(n)) return false;
        uint64_t u = 0;
        for (int i = 0; i < n; ++i)
            u |= uint64_t(uint8_t(m_data[m_pos + size_t(i)]))
                 << (8 * (m_bigEndian ? n - 1 - i : i));
        m_pos += size_t(n);
        if (!type.integral && n == 4) {
            float f;
            uint32_t w = uint32_t(u);
            std::memcpy(&f, &w, 4);
            v = f;
        } else if (!type.integral) {
            std::memcpy(&v, &u, 8);
        } else if (type.isUnsigned) {
            v = double(u);
        } else {
            v = double(int64_t(u << (64 - 8 * n)) >> (64 - 8 * n)); // sign-extend
        }
        return true;
    }

private:
    bool nextToken(bool integral, double& v) {
        auto space = [](char c) {
            return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
        };
        while (m_pos < m_data.size() && space(m_data[m_pos])) ++m_pos;
        size_t end = m_pos;
        while (end < m_data.size() && !space(m_data[end])) ++end;
        if (end == m_pos) return false;
        const char *first = m_data.data() + m_pos, *last = m_data.data() + end;
        m_pos = end;
        if (integral) {
            long long i = 0;
            auto r = std::from_chars(first, last, i);
            v = double(i);
            return r.ec == std::errc() && r.ptr == last;
        }
        auto r = std::from_chars(first, last, v);
        return r.ec == std::errc() && r.ptr == last;
    }

    const std::string& m_data;
    size_t m_pos;
    bool m_ascii, m_bigEndian;
};

void appendLe32(std::string& out, uint32_t w) {
    for (int i = 0; i < 4; ++i) out.push_back(char((w >> (8 * i)) & 0xff));
}

} // namespace

// OpenMesh's PLY reader cannot be trusted with a file as written: it parses the header word by
// word (an obj_info line's text becomes keywords, e.g. a bogus "element vertex 200000000" that
// it then allocates), skips list properties outside faces by one item, reads coordinates of
// integer types as nothing, trusts list counts past the end of the data and reserves whatever
// counts the header claims. So the file is read here, by the spec, with every count checked
// against the data it has; OpenMesh gets only a canonical copy (float x y z, int-indexed face
// lists, binary little-endian) whose walk cannot diverge, and builds the mesh from that.
bool plyToCanonical(const std::string& path, std::string& canonical, std::string& why) {
    std::ifstream file(path, std::ios::binary);
    std::string data((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    size_t pos = 0;
    std::string line;
    int n = 0;
    bool format = false, ascii = false, bigEndian = false, header = false;
    std::vector<PlyElement> elements;
    auto bad = [&](const std::string& what) {
        why = "bad PLY header line " + std::to_string(n) + ": " + what + " (\"" + line + "\")";
        return false;
    };
    while (pos < data.size() && n++ < 10000) {
        size_t eol = data.find('\n', pos);
        if (eol == std::string::npos) eol = data.size();
        line = data.substr(pos, std::min<size_t>(eol - pos, 4096));
        pos = std::min(eol + 1, data.size());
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
            for (const PlyElement& e : elements)
                if (e.name == name) return bad("element \"" + name + "\" declared twice");
            elements.push_back({name, std::stoull(num), {}});
        } else if (word == "property") {
            if (elements.empty()) return bad("property before any element");
            PlyProperty p;
            std::string type, countType, extra;
            ls >> type;
            if (type == "list") {
                p.list = true;
                ls >> countType >> type >> p.name >> extra;
                p.countType = plyType(countType), p.type = plyType(type);
                if (!p.countType.integral || p.type.bytes == 0 || p.name.empty() || !extra.empty())
                    return bad("expected \"property list COUNT_TYPE ITEM_TYPE NAME\" with an "
                               "integer COUNT_TYPE");
            } else {
                ls >> p.name >> extra;
                p.type = plyType(type);
                if (p.type.bytes == 0 || p.name.empty() || !extra.empty())
                    return bad("expected \"property TYPE NAME\"");
            }
            elements.back().props.push_back(p);
        } else if (word != "comment" && word != "obj_info" && !word.empty()) {
            return bad("unknown keyword");
        }
    }
    if (!header) return why = "PLY header has no end_header", false;
    if (!format) return why = "PLY header without a format line", false;

    // Where the vertex coordinates and the face lists are among their elements' properties.
    const PlyElement *vertex = nullptr, *face = nullptr;
    int coord[3] = {-1, -1, -1}, indices = -1;
    for (const PlyElement& e : elements) {
        if (e.name == "vertex") vertex = &e;
        if (e.name == "face") face = &e;
    }
    if (!vertex || !face)
        return why = "PLY header without \"element vertex\" and \"element face\"", false;
    for (size_t i = 0; i < vertex->props.size(); ++i)
        for (int a = 0; a < 3; ++a)
            if (!vertex->props[i].list && vertex->props[i].name == std::string(1, char('x' + a)))
                coord[a] = int(i);
    for (size_t i = 0; i < face->props.size(); ++i)
        if (face->props[i].list &&
            (face->props[i].name == "vertex_indices" || face->props[i].name == "vertex_index"))
            indices = int(i);
    if (coord[0] < 0 || coord[1] < 0 || coord[2] < 0)
        return why = "PLY vertex element without scalar properties x, y and z", false;
    if (indices < 0 || !face->props[size_t(indices)].type.integral)
        return why = "PLY face element without an integer list \"vertex_indices\"", false;

    // Every value takes at least one byte, so no element may claim more values than bytes left:
    // this bounds what is reserved below by the file's size.
    const long double left = (long double)(data.size() - pos);
    long double need = 0;
    for (const PlyElement& e : elements) need += (long double)e.count * (long double)e.props.size();
    if (need > left) return why = "PLY header declares more elements than the file holds", false;

    std::vector<float> xyz(size_t(vertex->count) * 3); // x, y, z per vertex, any header order
    std::vector<uint32_t> faceData;                    // per face: count, then indices
    PlyValueReader values(data, pos, ascii, bigEndian);
    double v = 0;
    for (const PlyElement& e : elements) {
        if (e.props.empty()) continue; // nothing to read, however large its count
        const bool isVertex = &e == vertex, isFace = &e == face;
        const std::string where = "PLY " + e.name + " ";
        for (unsigned long long i = 0; i < e.count; ++i)
            for (size_t k = 0; k < e.props.size(); ++k) {
                const PlyProperty& p = e.props[k];
                auto truncated = [&] {
                    why = where + std::to_string(i) + ": property \"" + p.name +
                          "\" missing or not a " + (p.list ? "list" : p.type.name) + " value";
                    return false;
                };
                if (!p.list) {
                    if (!values.next(p.type, v)) return truncated();
                    if (isVertex)
                        for (int a = 0; a < 3; ++a)
                            if (coord[a] == int(k)) xyz[size_t(i) * 3 + size_t(a)] = float(v);
                    continue;
                }
                if (!values.next(p.countType, v)) return truncated();
                if (v < 0)
                    return why = where + std::to_string(i) + ": list \"" + p.name +
                                 "\" has a negative length",
                           false;
                const auto len = (unsigned long long)v;
                const bool keep = isFace && int(k) == indices;
                if (keep) faceData.push_back(uint32_t(len));
                for (unsigned long long j = 0; j < len; ++j) {
                    if (!values.next(p.type, v)) return truncated();
                    if (keep) {
                        if (v < 0 || v > double(INT32_MAX))
                            return why = where + std::to_string(i) + ": vertex index " +
                                         std::to_string((long long)v) + " out of range",
                                   false;
                        faceData.push_back(uint32_t(v));
                    }
                }
            }
    }

    canonical =
        "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(vertex->count) +
        "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
        std::to_string(face->count) + "\nproperty list int int vertex_indices\nend_header\n";
    canonical.reserve(canonical.size() + xyz.size() * 4 + faceData.size() * 4);
    for (float f : xyz) {
        uint32_t w;
        std::memcpy(&w, &f, 4);
        appendLe32(canonical, w);
    }
    for (uint32_t w : faceData) appendLe32(canonical, w);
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
        // A C-prefixed header (COFF) gives faces a colour too: OpenMesh then takes the rest of
        // each face's line as that colour (OFFReader.cc, read_ascii), so skip it the same way.
        if (color) std::getline(in, rest);
    }
    return true;
}

// OpenMesh's OBJ reader opens every `mtllib` file relative to the OBJ's folder and reads it whole,
// line by line: `mtllib ../../../../dev/zero` in an uploaded mesh exhausts memory, a FIFO blocks
// the worker, and any file on the host is opened. The scene gives the materials, never the mesh
// file, so OpenMesh reads a copy whose mtllib lines are blanked (the line count stays the same).
void blankMaterialLibraries(std::string& data) {
    for (size_t pos = 0; pos < data.size();) {
        size_t eol = data.find('\n', pos);
        if (eol == std::string::npos) eol = data.size();
        size_t k = pos;
        while (k < eol && (data[k] == ' ' || data[k] == '\t' || data[k] == '\r')) ++k;
        // The keyword as OpenMesh reads it: the first whitespace-delimited word of the line.
        size_t end = k;
        while (end < eol && !std::isspace((unsigned char)data[end])) ++end;
        if (data.compare(k, end - k, "mtllib") == 0)
            std::fill(data.begin() + long(pos), data.begin() + long(eol), ' ');
        pos = eol + 1;
    }
}

// The OBJ reader silently drops faces with repeated vertices and coordinates it cannot parse;
// find them (with line numbers) before reading.
void scanObj(const std::string& text, std::vector<std::string>& errors) {
    std::istringstream in(text);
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

} // namespace gpm::detail
