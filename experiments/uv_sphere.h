// A UV sphere mesh writer: the dissertation's 32,512-face glass sphere (128 x 128 segments) is not
// an icosphere count (20·4^s), so the dissertation scenes load this mesh from a PLY file.
#pragma once

#include <cstdint>
#include <string>

namespace gpm {

// Triangles of a UV sphere: 2·segments·(rings − 1) (fans at the poles, quads split in two).
inline uint64_t uvSphereTriangleCount(uint32_t segments, uint32_t rings) {
    return 2ull * segments * (rings - 1);
}

// Writes a binary little-endian PLY of a unit-`radius` sphere at the origin with outward
// (counter-clockwise) faces. Throws std::runtime_error on bad arguments or I/O failure.
void writeUvSpherePly(const std::string& path, uint32_t segments, uint32_t rings, float radius);

} // namespace gpm
