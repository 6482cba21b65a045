// The plane pass's kernels: the scalar reference, SSE2, AVX and AVX-512, with the same results.
#include "engine/scene/plane_pass.h"

#include "core/cpu_features.h"
#include "core/ray.h"
#include "engine/scene/convex_solid.h"

#include <algorithm>
#include <bit>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace gpm {

PlaneArrays::PlaneArrays(const ConvexSolid& solid) {
    const size_t b = PlaneSoa::kPlaneBlock, padded = (solid.planes() + b - 1) / b * b;
    m_nx.assign(padded, 0.0f);
    m_ny.assign(padded, 0.0f);
    m_nz.assign(padded, 0.0f);
    m_offset.assign(padded, 1e30f); // behind by far more than any clearance, never ahead
    for (size_t i = 0; i < solid.planes(); ++i) {
        m_nx[i] = solid.normals[i].x;
        m_ny[i] = solid.normals[i].y;
        m_nz[i] = solid.normals[i].z;
        m_offset[i] = solid.offsets[i];
    }
}

// Every kernel computes a plane's quantities in this order, ((nx ox + ny oy) + nz oz): the same
// IEEE operations in every lane width (no FMA: x86-64's baseline has none to contract into, the
// AVX kernel's target adds none, and the AVX-512 kernel's contraction is switched off), so the
// same bits. Min is exact in any order, so the lanes may gather the minima in any grouping.
PlanePassResult planePassScalar(const PlaneSoa& s, const Vec3f& o, const Vec3f& d) {
    PlanePassResult m{kInfinity, kInfinity, UINT32_MAX};
    for (size_t i = 0; i < s.n; ++i) {
        const float no = s.nx[i] * o.x + s.ny[i] * o.y + s.nz[i] * o.z;
        const float dn = s.nx[i] * d.x + s.ny[i] * d.y + s.nz[i] * d.z;
        const float behind = s.offset[i] - no;
        m.behind = std::min(m.behind, behind);
        if (dn > 0 && behind / dn < m.t) m.t = behind / dn, m.plane = uint32_t(i);
    }
    return m;
}

#if defined(__x86_64__)

// Both vector kernels run in one pass, without branches: per lane, the smallest t so far and the
// first plane that gave it (a strict < keeps the earlier block on a tie). Then, among the lanes
// at the minimum, the lowest plane: the lowest plane at the minimum, as the reference picks.
// Plane indices ride as floats (exact below 2^24) so they blend like the t's; lanes not ahead
// divide too (by 0 or less) and are masked to +inf: no trap, no branch.

namespace {

inline float hmin4(__m128 m) {
    m = _mm_min_ps(m, _mm_movehl_ps(m, m));
    m = _mm_min_ss(m, _mm_shuffle_ps(m, m, 1));
    return _mm_cvtss_f32(m);
}

__attribute__((target("avx"), always_inline)) inline float hmin8(__m256 v) {
    return hmin4(_mm_min_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1)));
}

} // namespace

PlanePassResult planePassSse(const PlaneSoa& s, const Vec3f& o, const Vec3f& d, float clearance) {
    const __m128 ox = _mm_set1_ps(o.x), oy = _mm_set1_ps(o.y), oz = _mm_set1_ps(o.z);
    const __m128 dx = _mm_set1_ps(d.x), dy = _mm_set1_ps(d.y), dz = _mm_set1_ps(d.z);
    const __m128 inf = _mm_set1_ps(kInfinity), zero = _mm_setzero_ps(), step = _mm_set1_ps(4);
    __m128 idx = _mm_setr_ps(0, 1, 2, 3), idxMin = _mm_set1_ps(-1), behindMin = inf, tMin = inf;
    for (size_t i = 0; i < s.n; i += 4) {
        const __m128 a = _mm_loadu_ps(s.nx + i), b = _mm_loadu_ps(s.ny + i);
        const __m128 c = _mm_loadu_ps(s.nz + i);
        const __m128 no =
            _mm_add_ps(_mm_add_ps(_mm_mul_ps(a, ox), _mm_mul_ps(b, oy)), _mm_mul_ps(c, oz));
        const __m128 dn =
            _mm_add_ps(_mm_add_ps(_mm_mul_ps(a, dx), _mm_mul_ps(b, dy)), _mm_mul_ps(c, dz));
        const __m128 behind = _mm_sub_ps(_mm_loadu_ps(s.offset + i), no);
        behindMin = _mm_min_ps(behindMin, behind);
        const __m128 ahead = _mm_cmpgt_ps(dn, zero);
        const __m128 t =
            _mm_or_ps(_mm_and_ps(ahead, _mm_div_ps(behind, dn)), _mm_andnot_ps(ahead, inf));
        const __m128 better = _mm_cmplt_ps(t, tMin);
        tMin = _mm_min_ps(tMin, t);
        idxMin = _mm_or_ps(_mm_and_ps(better, idx), _mm_andnot_ps(better, idxMin));
        idx = _mm_add_ps(idx, step);
    }
    PlanePassResult m{hmin4(behindMin), hmin4(tMin), UINT32_MAX};
    if (!(m.behind >= clearance) || !(m.t < kInfinity)) return m;
    const __m128 atMin = _mm_cmpeq_ps(tMin, _mm_set1_ps(m.t));
    m.plane = uint32_t(hmin4(_mm_or_ps(_mm_and_ps(atMin, idxMin), _mm_andnot_ps(atMin, inf))));
    return m;
}

__attribute__((target("avx"))) PlanePassResult planePassAvx(const PlaneSoa& s, const Vec3f& o,
                                                            const Vec3f& d, float clearance) {
    const __m256 ox = _mm256_set1_ps(o.x), oy = _mm256_set1_ps(o.y), oz = _mm256_set1_ps(o.z);
    const __m256 dx = _mm256_set1_ps(d.x), dy = _mm256_set1_ps(d.y), dz = _mm256_set1_ps(d.z);
    const __m256 inf = _mm256_set1_ps(kInfinity), zero = _mm256_setzero_ps();
    const __m256 step = _mm256_set1_ps(8);
    __m256 idx = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7), idxMin = _mm256_set1_ps(-1);
    __m256 behindMin = inf, tMin = inf;
    for (size_t i = 0; i < s.n; i += 8) {
        const __m256 a = _mm256_loadu_ps(s.nx + i), b = _mm256_loadu_ps(s.ny + i);
        const __m256 c = _mm256_loadu_ps(s.nz + i);
        const __m256 no = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(a, ox), _mm256_mul_ps(b, oy)),
                                        _mm256_mul_ps(c, oz));
        const __m256 dn = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(a, dx), _mm256_mul_ps(b, dy)),
                                        _mm256_mul_ps(c, dz));
        const __m256 behind = _mm256_sub_ps(_mm256_loadu_ps(s.offset + i), no);
        behindMin = _mm256_min_ps(behindMin, behind);
        // _mm256_and/or, not blendv: GCC turned the blend of a constant into per-lane branches.
        const __m256 ahead = _mm256_cmp_ps(dn, zero, _CMP_GT_OS);
        const __m256 t = _mm256_or_ps(_mm256_and_ps(ahead, _mm256_div_ps(behind, dn)),
                                      _mm256_andnot_ps(ahead, inf));
        const __m256 better = _mm256_cmp_ps(t, tMin, _CMP_LT_OS);
        tMin = _mm256_min_ps(tMin, t);
        idxMin = _mm256_or_ps(_mm256_and_ps(better, idx), _mm256_andnot_ps(better, idxMin));
        idx = _mm256_add_ps(idx, step);
    }
    PlanePassResult m{hmin8(behindMin), hmin8(tMin), UINT32_MAX};
    if (!(m.behind >= clearance) || !(m.t < kInfinity)) return m;
    const __m256 atMin = _mm256_cmp_ps(tMin, _mm256_set1_ps(m.t), _CMP_EQ_OQ);
    m.plane =
        uint32_t(hmin8(_mm256_or_ps(_mm256_and_ps(atMin, idxMin), _mm256_andnot_ps(atMin, inf))));
    return m;
}

// GCC 12's AVX-512 intrinsics fill unused operands from _mm512_undefined_ps() (`__Y = __Y`),
// which its own -Wuninitialized reports once they are inlined here (GCC bug 105593).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// The AVX kernel sixteen lanes wide, with mask registers for the compares: a brilliant's 57-73
// planes take four or five steps instead of eight to ten. The same operations per lane, so the
// same bits; lanes not ahead are not divided at all (a masked division leaves them +inf).
// GCC's avx512f target brings FMA, into which it would contract the products and sums (other
// bits than the reference's): contraction is off for this kernel. Clang contracts only within
// one source expression, so not across the intrinsics' calls (its object code has no FMA here).
#if defined(__clang__)
__attribute__((target("avx512f")))
#else
__attribute__((target("avx512f"), optimize("fp-contract=off")))
#endif
PlanePassResult
planePassAvx512(const PlaneSoa& s, const Vec3f& o, const Vec3f& d, float clearance) {
    const __m512 ox = _mm512_set1_ps(o.x), oy = _mm512_set1_ps(o.y), oz = _mm512_set1_ps(o.z);
    const __m512 dx = _mm512_set1_ps(d.x), dy = _mm512_set1_ps(d.y), dz = _mm512_set1_ps(d.z);
    const __m512 inf = _mm512_set1_ps(kInfinity), zero = _mm512_setzero_ps();
    const __m512 step = _mm512_set1_ps(16);
    __m512 idx = _mm512_setr_ps(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    __m512 idxMin = _mm512_set1_ps(-1), behindMin = inf, tMin = inf;
    for (size_t i = 0; i < s.n; i += 16) {
        const __m512 a = _mm512_loadu_ps(s.nx + i), b = _mm512_loadu_ps(s.ny + i);
        const __m512 c = _mm512_loadu_ps(s.nz + i);
        const __m512 no = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(a, ox), _mm512_mul_ps(b, oy)),
                                        _mm512_mul_ps(c, oz));
        const __m512 dn = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(a, dx), _mm512_mul_ps(b, dy)),
                                        _mm512_mul_ps(c, dz));
        const __m512 behind = _mm512_sub_ps(_mm512_loadu_ps(s.offset + i), no);
        behindMin = _mm512_min_ps(behindMin, behind);
        const __mmask16 ahead = _mm512_cmp_ps_mask(dn, zero, _CMP_GT_OS);
        const __m512 t = _mm512_mask_div_ps(inf, ahead, behind, dn);
        const __mmask16 better = _mm512_cmp_ps_mask(t, tMin, _CMP_LT_OS);
        tMin = _mm512_min_ps(tMin, t);
        idxMin = _mm512_mask_mov_ps(idxMin, better, idx);
        idx = _mm512_add_ps(idx, step);
    }
    PlanePassResult m{_mm512_reduce_min_ps(behindMin), _mm512_reduce_min_ps(tMin), UINT32_MAX};
    if (!(m.behind >= clearance) || !(m.t < kInfinity)) return m;
    const __mmask16 atMin = _mm512_cmp_ps_mask(tMin, _mm512_set1_ps(m.t), _CMP_EQ_OQ);
    if ((atMin & (atMin - 1)) == 0) { // one lane at the minimum (all but ties): its plane
        alignas(64) float lanes[16];
        _mm512_store_ps(lanes, idxMin);
        m.plane = uint32_t(lanes[std::countr_zero(unsigned(atMin))]);
        return m;
    }
    m.plane = uint32_t(_mm512_reduce_min_ps(_mm512_mask_mov_ps(inf, atMin, idxMin)));
    return m;
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

bool planePassHasAvx() {
    return kCpu.avx;
}

bool planePassHasAvx512() {
    return kCpu.avx512f;
}

PlanePassResult planePass(const PlaneSoa& s, const Vec3f& o, const Vec3f& d, float clearance) {
    if (kCpu.avx512f) return planePassAvx512(s, o, d, clearance);
    if (kCpu.avx) return planePassAvx(s, o, d, clearance);
    return planePassSse(s, o, d, clearance);
}

#else

bool planePassHasAvx() {
    return false;
}

bool planePassHasAvx512() {
    return false;
}

PlanePassResult planePass(const PlaneSoa& s, const Vec3f& o, const Vec3f& d, float) {
    return planePassScalar(s, o, d);
}

#endif

} // namespace gpm
