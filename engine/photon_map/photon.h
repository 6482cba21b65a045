// The stored photon (32 bytes), its packed fields, and the per-photon intersection histories that
// grouped photon mapping consumes. Header only; no engine dependencies beyond core/math.h.
#pragma once

#include "core/math.h"
#include "engine/photon_map/half.h"

#include <cstdint>
#include <cstring>
#include <vector>

namespace gpm {

// Octahedral unit-vector encoding, 2 x 16-bit snorm (Cigolle et al. 2014); max error ~1e-4 rad.
inline uint32_t encodeOctahedral(const Vec3f& v) {
    float l1 = std::abs(v.x) + std::abs(v.y) + std::abs(v.z);
    if (!(l1 > 0)) return 0x80008000u; // (0,0,1)-ish: never produced for unit input
    float px = v.x / l1, py = v.y / l1;
    if (v.z < 0) {
        float ox = (1 - std::abs(py)) * (px >= 0 ? 1.0f : -1.0f);
        float oy = (1 - std::abs(px)) * (py >= 0 ? 1.0f : -1.0f);
        px = ox;
        py = oy;
    }
    auto q = [](float c) {
        c = std::clamp(c, -1.0f, 1.0f);
        return uint32_t(int32_t(std::lround(c * 32767.0f)) + 32768);
    };
    return q(px) | (q(py) << 16);
}

// The decode before its normalisation: the same direction, of length between 1/√3 and 1. A
// side test (the sign of a dot product) needs no more, a square root and a division cheaper.
inline Vec3f decodeOctahedralUnnormalized(uint32_t e) {
    float px = float(int32_t(e & 0xffffu) - 32768) / 32767.0f;
    float py = float(int32_t(e >> 16) - 32768) / 32767.0f;
    Vec3f v(px, py, 1.0f - std::abs(px) - std::abs(py));
    float t = std::max(-v.z, 0.0f);
    v.x += v.x >= 0 ? -t : t;
    v.y += v.y >= 0 ? -t : t;
    return v;
}

inline Vec3f decodeOctahedral(uint32_t e) {
    return normalize(decodeOctahedralUnnormalized(e));
}

// Path flags of a stored photon.
enum PhotonFlags : uint8_t {
    kPhotonCaustic = 1u << 0,  // path L S+ D: stored in the caustic map
    kPhotonGlobal = 1u << 1,   // stored in the global map (L {S|D}* D, at least one bounce)
    kPhotonSpectral = 1u << 2, // carried one wavelength; power is that wavelength's RGB
    kPhotonDispersed = 1u << 3 // the path crossed a dispersive interface
};

// One stored photon: 32 bytes, two per cache line.
//   position      12 B  float3, world space
//   power          6 B  half RGB, multiply by the map's powerScale for watts
//   flags          1 B  PhotonFlags
//   depthAxis      1 B  bits 0-1: kd-tree split axis (3 = leaf); bits 2-7: bounces before deposit
//   direction      4 B  octahedral 2 x 16 bit: the incident direction wi, pointing back toward
//                       where the photon came from (so dot(wi, n) > 0 on the lit side)
//   facet          4 B  global facet id of the receiving surface (Hit::facet)
//   index          4 B  the photon's index in its map in emission order (stable under the
//                       kd-tree's reordering): the key into PhotonHistories
struct Photon {
    Vec3f position;
    uint16_t power[3];
    uint8_t flags;
    uint8_t depthAxis;
    uint32_t direction;
    uint32_t facet;
    uint32_t index;

    Vec3f incident() const { return decodeOctahedral(direction); }
    // Whether the photon arrived from n's side (dot(wi, n) > 0), without normalising wi.
    bool arrivesFrom(const Vec3f& n) const {
        return dot(decodeOctahedralUnnormalized(direction), n) > 0;
    }
    Vec3f relativePower() const {
        return {halfToFloat(power[0]), halfToFloat(power[1]), halfToFloat(power[2])};
    }
    void setRelativePower(const Vec3f& p) { floatsToHalves3(&p.x, power); }
    int axis() const { return depthAxis & 3; }
    int depth() const { return depthAxis >> 2; }
    void setAxis(int a) { depthAxis = uint8_t((depthAxis & ~3u) | unsigned(a & 3)); }
    void setDepth(int d) {
        depthAxis = uint8_t((depthAxis & 3u) | (unsigned(std::min(d, 63)) << 2));
    }
};
static_assert(sizeof(Photon) == 32, "Photon must stay 32 bytes");

// Intersection histories of a map's photons, in the map's emission order (Photon::index).
// History of photon i: ids[offsets[i] .. offsets[i+1]): first the light index, then the global
// facet id of every surface each path segment hit, in order, up to and INCLUDING the receiving
// facet (the last entry equals Photon::facet). Consumers that want the history without the
// receiver drop the last entry (see docs/photon-mapping.md).
struct PhotonHistories {
    std::vector<uint32_t> ids;
    std::vector<uint64_t> offsets{0}; // size = photons + 1

    size_t size() const { return offsets.size() - 1; }
    size_t length(size_t i) const { return size_t(offsets[i + 1] - offsets[i]); }
    const uint32_t* begin(size_t i) const { return ids.data() + offsets[i]; }
    const uint32_t* end(size_t i) const { return ids.data() + offsets[i + 1]; }
    uint32_t light(size_t i) const { return ids[offsets[i]]; }
    uint32_t receiver(size_t i) const { return ids[offsets[i + 1] - 1]; }
    size_t bytes() const {
        return ids.size() * sizeof(uint32_t) + offsets.size() * sizeof(uint64_t);
    }
    void clear() {
        ids.clear();
        offsets.assign(1, 0);
    }
};

} // namespace gpm
