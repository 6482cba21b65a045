// The nearest facet plane ahead of a ray inside a convex solid, four planes at a time.
#include "engine/scene/plane_exit.h"

#include <algorithm>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace gpm {

PlaneExit::PlaneExit(const Bounds3f& bounds, std::vector<Plane> planes, float clearance,
                     uint32_t object, const Material* material)
    : m_bounds(bounds), m_planes(std::move(planes)), m_clearance(clearance), m_object(object),
      m_material(material) {
    const size_t padded = (m_planes.size() + 3) / 4 * 4;
    m_nx.assign(padded, 0.0f);
    m_ny.assign(padded, 0.0f);
    m_nz.assign(padded, 0.0f);
    m_offset.assign(padded, 1e30f); // behind by far more than any clearance, never ahead
    for (size_t i = 0; i < m_planes.size(); ++i) {
        m_nx[i] = m_planes[i].n.x;
        m_ny[i] = m_planes[i].n.y;
        m_nz[i] = m_planes[i].n.z;
        m_offset[i] = m_planes[i].offset;
    }
}

PlaneExit::Answer PlaneExit::exitInside(const Ray& ray, Hit& hit) const {
    const Vec3f& o = ray.o;
    const Vec3f& d = ray.d;
    // Per plane: how far o is behind it, and for the planes d runs towards, the t of meeting it.
    // The nearest such plane is the exit (ties: the lowest index, as a scalar loop with < would
    // pick).
    float minBehind, tExit;
    uint32_t exitPlane;
#if defined(__SSE2__)
    {
        const __m128 ox = _mm_set1_ps(o.x), oy = _mm_set1_ps(o.y), oz = _mm_set1_ps(o.z);
        const __m128 dx = _mm_set1_ps(d.x), dy = _mm_set1_ps(d.y), dz = _mm_set1_ps(d.z);
        const __m128 inf = _mm_set1_ps(kInfinity), zero = _mm_setzero_ps();
        __m128 behindMin = inf, bestT = inf;
        __m128i bestI = _mm_set1_epi32(-1), index = _mm_setr_epi32(0, 1, 2, 3);
        const __m128i four = _mm_set1_epi32(4);
        for (size_t i = 0; i < m_nx.size(); i += 4) {
            const __m128 nx = _mm_loadu_ps(&m_nx[i]), ny = _mm_loadu_ps(&m_ny[i]),
                         nz = _mm_loadu_ps(&m_nz[i]);
            const __m128 no =
                _mm_add_ps(_mm_add_ps(_mm_mul_ps(nx, ox), _mm_mul_ps(ny, oy)), _mm_mul_ps(nz, oz));
            const __m128 dn =
                _mm_add_ps(_mm_add_ps(_mm_mul_ps(nx, dx), _mm_mul_ps(ny, dy)), _mm_mul_ps(nz, dz));
            const __m128 behind = _mm_sub_ps(_mm_loadu_ps(&m_offset[i]), no);
            behindMin = _mm_min_ps(behindMin, behind);
            const __m128 ahead = _mm_cmpgt_ps(dn, zero);
            // Lanes not ahead divide too (by 0 or less) and are masked off: no trap, no branch.
            const __m128 t =
                _mm_or_ps(_mm_and_ps(ahead, _mm_div_ps(behind, dn)), _mm_andnot_ps(ahead, inf));
            const __m128 better = _mm_cmplt_ps(t, bestT);
            bestT = _mm_or_ps(_mm_and_ps(better, t), _mm_andnot_ps(better, bestT));
            const __m128i b = _mm_castps_si128(better);
            bestI = _mm_or_si128(_mm_and_si128(b, index), _mm_andnot_si128(b, bestI));
            index = _mm_add_epi32(index, four);
        }
        alignas(16) float ts[4], mins[4];
        alignas(16) int32_t is[4];
        _mm_store_ps(ts, bestT);
        _mm_store_ps(mins, behindMin);
        _mm_store_si128(reinterpret_cast<__m128i*>(is), bestI);
        minBehind = std::min(std::min(mins[0], mins[1]), std::min(mins[2], mins[3]));
        tExit = kInfinity;
        int32_t best = -1;
        for (int k = 0; k < 4; ++k)
            if (is[k] >= 0 && (ts[k] < tExit || (ts[k] == tExit && is[k] < best)))
                tExit = ts[k], best = is[k];
        exitPlane = uint32_t(best);
    }
#else
    minBehind = kInfinity, tExit = kInfinity, exitPlane = UINT32_MAX;
    for (size_t i = 0; i < m_nx.size(); ++i) {
        const float no = m_nx[i] * o.x + m_ny[i] * o.y + m_nz[i] * o.z;
        const float dn = m_nx[i] * d.x + m_ny[i] * d.y + m_nz[i] * d.z;
        const float behind = m_offset[i] - no;
        minBehind = std::min(minBehind, behind);
        if (dn > 0 && behind / dn < tExit) tExit = behind / dn, exitPlane = uint32_t(i);
    }
#endif
    if (!(minBehind >= m_clearance) || exitPlane >= m_planes.size()) return kNotInside;
    if (!(tExit >= ray.tmin && tExit <= ray.tmax)) return kMiss;
    const Plane& pl = m_planes[exitPlane];
    hit.t = tExit;
    hit.p = o + d * tExit;
    hit.ng = pl.n;
    hit.frontFace = false; // dot(d, n) > 0: the ray leaves through the plane
    hit.object = m_object;
    hit.facet = pl.facet;
    hit.light = -1;
    hit.material = m_material;
    hit.pError = 1e-5f * std::max(pl.errScale, maxComponent(vabs(hit.p)));
    return kHit;
}

} // namespace gpm
