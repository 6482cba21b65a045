// Ray and surface hit records shared by the whole engine.
#pragma once

#include "core/math.h"

#include <cmath>
#include <cstdint>
#include <limits>

namespace gpm {

class Material;

constexpr float kInfinity = std::numeric_limits<float>::infinity();
constexpr uint32_t kInvalidId = 0xffffffffu;

struct Ray {
    Vec3f o, d; // d need not be unit length (t is in units of |d|); engine rays use unit d
    float tmin = 0.0f;
    float tmax = kInfinity;
};

struct Hit {
    float t = kInfinity;
    Vec3f p;                      // hit point, interpolated from the triangle's vertices
    Vec3f ng;                     // unit geometric normal as the triangle winds (v0,v1,v2 CCW)
    bool frontFace = true;        // dot(ray.d, ng) < 0
    uint32_t object = kInvalidId; // index into Scene::objects(); kInvalidId for an area light
    uint32_t facet = kInvalidId;  // GLOBAL facet id: object offset + MeshData::facetIds[prim]
    int32_t light = -1;           // index into Scene::lights() when an area light's quad is hit
    const Material* material = nullptr; // never null on a hit (area light quads: black matte)
    float pError = 0;                   // absolute bound on the error of p (used by ray spawning)
};

namespace detail {
constexpr float kOffsetMinCos = 0.125f;
// The grazing case of offsetRayOrigin, out of line so the common case inlines.
[[gnu::noinline, gnu::cold]] inline Vec3f offsetGrazing(const Vec3f& p, const Vec3f& ng,
                                                        const Vec3f& dir, float d, float c) {
    float len = std::sqrt(dot(dir, dir));
    Vec3f side = c < 0 ? -ng : ng;
    if (!(len > 0)) return p + side * d;
    // w·d of the clearance along the ray, the rest along ±ng: always d clear of the plane.
    float w = std::abs(c) / (kOffsetMinCos * len);
    return p + dir * (d / (kOffsetMinCos * len)) + side * (d * (1.0f - w));
}
} // namespace detail

// Moves p off the surface, to the side `dir` leaves towards, until it is a bound d clear of the
// plane: d is proportional to the magnitude of p (~1e-5 relative, about 170 float ulps) or the
// hit's own error bound, so a spawned ray neither re-hits its own facet nor tunnels through a thin
// part. Scale independent: no fixed epsilon.
// The move is along the ray itself, not along ±ng: at a convex edge sharper than 90° (a pear's
// tip) a step along -ng from a hit on the edge leaves the solid through the neighbouring facet,
// while the ray's own line stays inside it whenever the ray really enters there. Only grazing
// rays (|cos| < 1/8) blend towards ±ng, so the skipped stretch of the ray stays below 8·d.
inline Vec3f offsetRayOrigin(const Vec3f& p, const Vec3f& ng, const Vec3f& dir,
                             float absError = 0.0f) {
    constexpr float kRelative = 1e-5f;
    constexpr float k2 = detail::kOffsetMinCos * detail::kOffsetMinCos;
    float d = std::max(kRelative * maxComponent(vabs(p)), absError);
    // A tiny floor for p at the origin: denormal-safe and far below any geometric feature.
    d = std::max(d, 1e-30f);
    float c = dot(dir, ng); // dir need not be unit
    if (c * c >= k2 * dot(dir, dir) && c != 0) return p + dir * (d / std::abs(c));
    return detail::offsetGrazing(p, ng, dir, d, c);
}
// Preferred form: uses the hit's own error bound (which accounts for the triangle's vertex
// magnitudes, so points near the world origin are safe too).
inline Vec3f offsetRayOrigin(const Hit& h, const Vec3f& dir) {
    return offsetRayOrigin(h.p, h.ng, dir, h.pError);
}
inline Ray spawnRay(const Hit& h, const Vec3f& dir, float tmax = kInfinity) {
    return Ray{offsetRayOrigin(h, dir), dir, 0.0f, tmax};
}

} // namespace gpm
