// UV sphere PLY writer (binary little endian: float xyz, uchar count + int indices).
#include "experiments/uv_sphere.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace gpm {

void writeUvSpherePly(const std::string& path, uint32_t segments, uint32_t rings, float radius) {
    if (segments < 3 || rings < 2 || !(radius > 0))
        throw std::runtime_error("uv sphere needs segments >= 3, rings >= 2, radius > 0");
    std::vector<std::array<float, 3>> v;
    v.push_back({0, radius, 0}); // north pole
    const double pi = 3.14159265358979323846;
    for (uint32_t r = 1; r < rings; ++r) {
        double theta = pi * r / rings;
        for (uint32_t s = 0; s < segments; ++s) {
            double phi = 2 * pi * s / segments;
            v.push_back({float(radius * std::sin(theta) * std::cos(phi)),
                         float(radius * std::cos(theta)),
                         float(radius * std::sin(theta) * std::sin(phi))});
        }
    }
    v.push_back({0, -radius, 0}); // south pole
    const int32_t south = int32_t(v.size() - 1);
    auto ring = [segments](uint32_t r, uint32_t s) {
        return int32_t(1 + (r - 1) * segments + s % segments);
    };
    std::vector<std::array<int32_t, 3>> f;
    // Winding: seen from outside counter-clockwise (phi grows towards -z seen from above here,
    // so the order below is chosen to give outward normals; checked in the tests).
    for (uint32_t s = 0; s < segments; ++s) f.push_back({0, ring(1, s + 1), ring(1, s)});
    for (uint32_t r = 1; r + 1 < rings; ++r)
        for (uint32_t s = 0; s < segments; ++s) {
            int32_t a = ring(r, s), b = ring(r, s + 1), c = ring(r + 1, s), d = ring(r + 1, s + 1);
            f.push_back({a, b, d});
            f.push_back({a, d, c});
        }
    for (uint32_t s = 0; s < segments; ++s)
        f.push_back({south, ring(rings - 1, s), ring(rings - 1, s + 1)});
    std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary);
        if (!out) throw std::runtime_error("cannot write " + path);
        out << "ply\nformat binary_little_endian 1.0\ncomment UV sphere " << segments << "x"
            << rings << " (gpm experiments/uv_sphere.cpp)\nelement vertex " << v.size()
            << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << f.size()
            << "\nproperty list uchar int vertex_indices\nend_header\n";
        for (auto& p : v) out.write(reinterpret_cast<const char*>(p.data()), 12);
        for (auto& t : f) {
            const unsigned char three = 3;
            out.write(reinterpret_cast<const char*>(&three), 1);
            out.write(reinterpret_cast<const char*>(t.data()), 12);
        }
        if (!out) throw std::runtime_error("cannot write " + path);
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
        throw std::runtime_error("cannot rename " + tmp + " to " + path);
}

} // namespace gpm
