// The nearest facet plane ahead of a ray inside a convex solid, by the plane pass (plane_pass.h).
#include "engine/scene/plane_exit.h"

#include "engine/scene/convex_solid.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace gpm {

PlaneExit::PlaneExit(const ConvexSolid& solid, const Bounds3f& bounds, std::vector<Facet> facets,
                     float clearance, uint32_t object, const Material* material)
    : m_bounds(bounds), m_facets(std::move(facets)), m_clearance(clearance), m_object(object),
      m_material(material), m_planes(solid) {
    if (m_facets.size() != solid.planes() || m_facets.size() > kMaxPlanes)
        throw std::invalid_argument("PlaneExit: one facet per plane, at most kMaxPlanes");
}

PlaneExit::Answer PlaneExit::exitInside(const Ray& ray, Hit& hit) const {
    const Vec3f& o = ray.o;
    const Vec3f& d = ray.d;
    const PlanePassResult m = planePass(m_planes.soa(), o, d, m_clearance);
    const float minBehind = m.behind, tExit = m.t;
    const uint32_t exitPlane = m.plane;
    if (!(minBehind >= m_clearance) || exitPlane >= m_facets.size()) return kNotInside;
    if (!(tExit >= ray.tmin && tExit <= ray.tmax)) return kMiss;
    const Facet& pl = m_facets[exitPlane];
    hit.t = tExit;
    hit.p = o + d * tExit;
    hit.ng = m_planes.normal(exitPlane);
    hit.frontFace = false; // dot(d, n) > 0: the ray leaves through the plane
    hit.object = m_object;
    hit.facet = pl.facet;
    hit.light = -1;
    hit.material = m_material;
    hit.pError = 1e-5f * std::max(pl.errScale, maxComponent(vabs(hit.p)));
    return kHit;
}

} // namespace gpm
