// Where a ray from inside a convex solid leaves it, from the solid's facet planes alone: the
// nearest plane ahead. When no other geometry enters the solid, that is the ray's first hit, so
// Embree need not be asked. Most rays of a gem scene run inside the stone (the diamond test: the
// bounces between its facets), and the plane pass costs a fraction of a traversal. It cannot slip
// through a vertex either: some plane is always ahead of a ray inside a bounded solid.
#pragma once

#include "core/math.h"
#include "core/ray.h"
#include "engine/scene/plane_pass.h"

#include <cstdint>
#include <vector>

namespace gpm {

class Material;
struct ConvexSolid;

class PlaneExit {
public:
    // What a hit on plane i of the solid reports besides the plane.
    struct Facet {
        uint32_t facet = 0; // global facet id of every triangle on the plane
        float errScale = 0; // max |coordinate| of those triangles' vertices
    };

    PlaneExit() = default;
    // The planes of `solid`, one Facet each. `clearance`: origins at least this far behind
    // every plane count as inside; closer ones are left to Embree, whose answer on the surface
    // is as good as any.
    PlaneExit(const ConvexSolid& solid, const Bounds3f& bounds, std::vector<Facet> facets,
              float clearance, uint32_t object, const Material* material);

    enum Answer { kNotInside, kMiss, kHit };
    // kHit with every Hit field filled, or kMiss when the exit lies outside [tmin, tmax], for a
    // ray whose origin is inside; kNotInside otherwise (Embree decides).
    Answer exit(const Ray& ray, Hit& hit) const {
        if (!m_bounds.containsStrictly(ray.o)) return kNotInside;
        return exitInside(ray, hit);
    }

    size_t planes() const { return m_facets.size(); }
    // The most planes a PlaneExit takes. The pass costs under 1 ns a plane here (some 30-50 ns
    // for a brilliant's 73 with AVX, where Embree's traversal takes about 175 ns): past this,
    // little gained.
    static constexpr size_t kMaxPlanes = 128;

private:
    Answer exitInside(const Ray& ray, Hit& hit) const;

    Bounds3f m_bounds;
    std::vector<Facet> m_facets;
    float m_clearance = 0;
    uint32_t m_object = 0;
    const Material* m_material = nullptr;
    PlaneArrays m_planes;
};

} // namespace gpm
