// The nearest facet plane ahead of a ray inside a convex solid, four planes at a time.
#include "engine/scene/plane_exit.h"

#include "engine/scene/convex_solid.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace gpm {

PlaneExit::PlaneExit(const ConvexSolid& solid, const Bounds3f& bounds, std::vector<Facet> facets,
                     float clearance, uint32_t object, const Material* material)
    : m_bounds(bounds), m_facets(std::move(facets)), m_clearance(clearance), m_object(object),
      m_material(material) {
    if (m_facets.size() != solid.planes() || m_facets.size() > kMaxPlanes)
        throw std::invalid_argument("PlaneExit: one facet per plane, at most kMaxPlanes");
    const size_t padded = (m_facets.size() + 3) / 4 * 4; // at most kMaxPadded
    m_nx.assign(padded, 0.0f);
    m_ny.assign(padded, 0.0f);
    m_nz.assign(padded, 0.0f);
    m_offset.assign(padded, 1e30f); // behind by far more than any clearance, never ahead
    for (size_t i = 0; i < m_facets.size(); ++i) {
        m_nx[i] = solid.normals[i].x;
        m_ny[i] = solid.normals[i].y;
        m_nz[i] = solid.normals[i].z;
        m_offset[i] = solid.offsets[i];
    }
}

namespace {

// What a plane pass finds: how far the origin is behind the nearest plane, and the nearest plane
// ahead and its t (UINT32_MAX and infinity when none is ahead).
struct PassMinima {
    float behind, t;
    uint32_t plane;
};

// Per plane: how far o is behind it, and for the planes d runs towards, the t of meeting it. The
// nearest plane ahead is the exit; ties go to the lowest index, as a scalar loop with < picks.
#if defined(__SSE2__)
// Two passes: the t's and both minima (no dependency from block to block but the minima, which
// are exact in any order), then the first plane at the minimum.
PassMinima planePass(const float* nx, const float* ny, const float* nz, const float* off, size_t n,
                     const Vec3f& o, const Vec3f& d) {
    alignas(16) float ts[PlaneExit::kMaxPadded];
    const __m128 ox = _mm_set1_ps(o.x), oy = _mm_set1_ps(o.y), oz = _mm_set1_ps(o.z);
    const __m128 dx = _mm_set1_ps(d.x), dy = _mm_set1_ps(d.y), dz = _mm_set1_ps(d.z);
    const __m128 inf = _mm_set1_ps(kInfinity), zero = _mm_setzero_ps();
    __m128 behindMin = inf, tMin = inf;
    for (size_t i = 0; i < n; i += 4) {
        const __m128 a = _mm_loadu_ps(nx + i), b = _mm_loadu_ps(ny + i), c = _mm_loadu_ps(nz + i);
        const __m128 no =
            _mm_add_ps(_mm_add_ps(_mm_mul_ps(a, ox), _mm_mul_ps(b, oy)), _mm_mul_ps(c, oz));
        const __m128 dn =
            _mm_add_ps(_mm_add_ps(_mm_mul_ps(a, dx), _mm_mul_ps(b, dy)), _mm_mul_ps(c, dz));
        const __m128 behind = _mm_sub_ps(_mm_loadu_ps(off + i), no);
        behindMin = _mm_min_ps(behindMin, behind);
        const __m128 ahead = _mm_cmpgt_ps(dn, zero);
        // Lanes not ahead divide too (by 0 or less) and are masked off: no trap, no branch.
        const __m128 t =
            _mm_or_ps(_mm_and_ps(ahead, _mm_div_ps(behind, dn)), _mm_andnot_ps(ahead, inf));
        tMin = _mm_min_ps(tMin, t);
        _mm_store_ps(ts + i, t);
    }
    alignas(16) float bm[4], tm[4];
    _mm_store_ps(bm, behindMin);
    _mm_store_ps(tm, tMin);
    PassMinima m{std::min(std::min(bm[0], bm[1]), std::min(bm[2], bm[3])),
                 std::min(std::min(tm[0], tm[1]), std::min(tm[2], tm[3])), UINT32_MAX};
    if (m.t < kInfinity) {
        const __m128 target = _mm_set1_ps(m.t);
        for (size_t i = 0; i < n; i += 4)
            if (int k = _mm_movemask_ps(_mm_cmpeq_ps(_mm_load_ps(ts + i), target))) {
                m.plane = uint32_t(i) + uint32_t(__builtin_ctz(unsigned(k)));
                break;
            }
    }
    return m;
}
#else
PassMinima planePass(const float* nx, const float* ny, const float* nz, const float* off, size_t n,
                     const Vec3f& o, const Vec3f& d) {
    PassMinima m{kInfinity, kInfinity, UINT32_MAX};
    for (size_t i = 0; i < n; ++i) {
        const float no = nx[i] * o.x + ny[i] * o.y + nz[i] * o.z;
        const float dn = nx[i] * d.x + ny[i] * d.y + nz[i] * d.z;
        const float behind = off[i] - no;
        m.behind = std::min(m.behind, behind);
        if (dn > 0 && behind / dn < m.t) m.t = behind / dn, m.plane = uint32_t(i);
    }
    return m;
}
#endif

} // namespace

PlaneExit::Answer PlaneExit::exitInside(const Ray& ray, Hit& hit) const {
    const Vec3f& o = ray.o;
    const Vec3f& d = ray.d;
    const PassMinima m =
        planePass(m_nx.data(), m_ny.data(), m_nz.data(), m_offset.data(), m_nx.size(), o, d);
    const float minBehind = m.behind, tExit = m.t;
    const uint32_t exitPlane = m.plane;
    if (!(minBehind >= m_clearance) || exitPlane >= m_facets.size()) return kNotInside;
    if (!(tExit >= ray.tmin && tExit <= ray.tmax)) return kMiss;
    const Facet& pl = m_facets[exitPlane];
    hit.t = tExit;
    hit.p = o + d * tExit;
    hit.ng = Vec3f(m_nx[exitPlane], m_ny[exitPlane], m_nz[exitPlane]);
    hit.frontFace = false; // dot(d, n) > 0: the ray leaves through the plane
    hit.object = m_object;
    hit.facet = pl.facet;
    hit.light = -1;
    hit.material = m_material;
    hit.pError = 1e-5f * std::max(pl.errScale, maxComponent(vabs(hit.p)));
    return kHit;
}

} // namespace gpm
