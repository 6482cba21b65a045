// The polygonal boundary of one photon group (dissertation 4.4) and the point-in-boundary test
// (4.5.1 a-f): photons projected onto the plane at the pivot C, an extended Graham scan around C.
#pragma once

#include "core/math.h"

#include <cstdint>
#include <span>
#include <vector>

namespace gpm {

// The local uv plane at the pivot C: n is the group's oriented normal (see docs/gpm.md).
struct BoundaryPlane {
    Vec3f origin{0, 0, 0}, u{1, 0, 0}, v{0, 1, 0}, n{0, 0, 1};
    Vec2f project(const Vec3f& p) const {
        Vec3f d = p - origin;
        return {dot(d, u), dot(d, v)};
    }
    float height(const Vec3f& p) const { return dot(p - origin, n); }
};

class GroupBoundary {
public:
    // Polygon: star-shaped around C (vertices in increasing polar angle, C inserted at gaps).
    // Strip: all photons (nearly) collinear: a segment with a half-width.
    // Disk: all photons (nearly) coincident: a disk of tiny radius around C.
    enum class Kind : uint8_t { Empty, Polygon, Strip, Disk };

    GroupBoundary() = default;
    // points: the group's photon positions; normal: the group's oriented normal (averaged by the
    // caller; if it is not a unit vector a normal is fitted from the points); m: boundary_m.
    // window: Literal uses the dissertation's Δφ = 2πm/(N-1) as is; Poisson (the default) widens
    // it by ln(N-1), the largest angular gap expected among N-1 uniformly random photons, so
    // random (not perfectly spaced) photons do not open false concave gaps (docs/gpm.md).
    enum class Window : uint8_t { Poisson, Literal };
    static GroupBoundary build(std::span<const Vec3f> points, const Vec3f& normal, float m,
                               Window window = Window::Poisson);
    // The angular window the scan used (radians), for stats and tests.
    float window() const { return m_window; }

    bool contains(const Vec3f& x) const { return contains2d(m_plane.project(x)); }
    bool contains2d(Vec2f q) const;
    // True when the disk of radius r around q lies wholly inside (q inside, every outline edge at
    // least r away): a kernel disk needing no coverage test.
    bool containsDisk2d(Vec2f q, float r) const;

    // The mass of a radial kernel over the part of the disk of radius r around q inside the
    // boundary, exactly (no sampling). The kernel is (1/π r²) Q(|y - q|² / r²) on the disk with
    // Q(x) = c0 + c1 x + c2 x², ∫_0^1 Q = 1 so the whole disk has mass 1 (box: 1; Epanechnikov:
    // 2 - 2x; Silverman: 3(1 - x)² = 3 - 6x + 3x²). One pass over the outline: the disk is cut into
    // the signed triangles (q, a, b) of the edges; an edge clear of the disk adds only its angle,
    // which the winding number supplies, so only the edges crossing the disk are integrated
    // (docs/gpm.md).
    struct RadialPoly {
        double c0 = 1, c1 = 0, c2 = 0;
    };
    // qInside: the caller knows q lies inside the outline's loop (not merely within contains2d's
    // tolerance of it): the winding number is then 1 and no edge needs the crossing test.
    double kernelMass2d(Vec2f q, float r, const RadialPoly& k, bool qInside = false) const;

    Kind kind() const { return m_kind; }
    const BoundaryPlane& plane() const { return m_plane; }
    uint32_t pivot() const { return m_pivot; } // index into the build's points
    // The boundary as a closed 2-D loop (C included where the scan went back to it); for tests,
    // the `groups` AOV and debugging. Strip and Disk return their outline as a polygon.
    std::vector<Vec2f> outline() const;
    size_t vertexCount() const { return m_v.size(); }
    float tolerance() const { return m_eps; } // the test's position tolerance (2-D units)
    // contains2d's band around an outer edge: points within this distance of the edge count as
    // inside. The edge test's cross product is rounded at ~1e-7 of the coordinates' scale times
    // the edge's length; m_eps is 1e-6 of that scale, so twice it covers any edge, however short.
    float edgeTolerance() const { return 2 * m_eps; }
    uint32_t concaveGaps() const;
    // Bit for bit the same boundary (plane, vertices, sector bins, tolerances).
    bool sameAs(const GroupBoundary& o) const;
    size_t memoryBytes() const {
        return m_v.capacity() * sizeof(Vert) + m_bins.capacity() * sizeof(uint32_t);
    }

private:
    // Polygon: the vertex i whose sector [V_i, V_i+1) holds the direction of q from C.
    size_t sectorOf(Vec2f q) const;

    Kind m_kind = Kind::Empty;
    BoundaryPlane m_plane;
    uint32_t m_pivot = 0;
    // Polygon: vertex i at (x, y), its polar angle relative to V1 as a pseudo-angle in [0, 4) (a
    // monotone stand-in for the angle that needs no atan2; ascending from 0); edge: an edge joins
    // vertex i to vertex i+1 (cyclic), otherwise the loop goes via C. One array: a test reads
    // one or two neighbouring entries.
    struct Vert {
        float angle, x, y;
        uint32_t edge;
        Vec2f p() const { return {x, y}; }
    };
    std::vector<Vert> m_v;
    // Sector lookup: bin b of [0, 4) (m_bins.size() bins) holds the last vertex whose angle is at
    // most the bin's start; a query walks forward from there (about one step). Loops of at most
    // kDirectSectors vertices have no bins: the walk starts at the vertex a uniform spread of
    // angles would put there.
    static constexpr size_t kDirectSectors = 32;
    std::vector<uint32_t> m_bins;
    float m_angle0 = 0;           // absolute polar angle of V1
    float m_cos0 = 1, m_sin0 = 0; // its cosine and sine: rotating by -angle0 puts V1 at angle 0
    float m_window = 0;           // the angular window of the scan
    float m_eps = 0;              // position tolerance
    // Strip: segment a-b, half-width; Disk: radius in m_halfWidth.
    Vec2f m_a, m_b;
    float m_halfWidth = 0;
};

// Winding-number point-in-polygon for a closed loop (the brute-force reference in tests).
bool pointInPolygonWinding(std::span<const Vec2f> loop, Vec2f q);

} // namespace gpm
