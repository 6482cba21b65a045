// GroupGrid's entry loop sixteen entries at a time, where the CPU has AVX-512: a query's cell lists
// about 54 entries on the diamond test, and the scalar loop's sphere and side tests were a
// mispredicted branch each. The same tests in the same IEEE operations (no FMA), so the same
// groups, inner distances and counts as the portable loop (GroupIndex.WideEntryLoop*).
#include "core/cpu_features.h"
#include "engine/grouping/group_index.h"

#include <bit>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace gpm {

#if defined(__x86_64__)

// GCC 12's AVX-512 intrinsics fill unused operands from _mm512_undefined_*() (`__Y = __Y`),
// which its own -Wuninitialized reports once they are inlined here (GCC bug 105593); and its
// avx512f target brings FMA, into which it would contract the products and sums.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#define GPM_WIDE_TARGET __attribute__((target("avx512f"), optimize("fp-contract=off")))
#else
#define GPM_WIDE_TARGET __attribute__((target("avx512f")))
#endif

namespace {
// The sub-cell's bit of sixteen entries' 64-bit masks, as a lane mask.
GPM_WIDE_TARGET inline __mmask16 subCellBits(const uint64_t* a, __mmask16 lanes, __m512i bit) {
    const __m512i lo = _mm512_maskz_loadu_epi64(__mmask8(lanes), a);
    const __m512i hi = _mm512_maskz_loadu_epi64(__mmask8(lanes >> 8), a + 8);
    return __mmask16(_mm512_test_epi64_mask(lo, bit) | unsigned(_mm512_test_epi64_mask(hi, bit))
                                                           << 8);
}

// Float k of the live lanes' group headers (eight floats each, at float offset `at`).
GPM_WIDE_TARGET inline __m512 headerField(const float* hdr, __m512i at, __mmask16 live, int k) {
    return _mm512_mask_i32gather_ps(_mm512_setzero_ps(), live,
                                    _mm512_add_epi32(at, _mm512_set1_epi32(k)), hdr, 4);
}
} // namespace

GPM_WIDE_TARGET size_t GroupGrid::struckEntriesWide(const GroupFilter& filter, uint32_t e0,
                                                    uint32_t e1, uint64_t subBit, const Vec3f& p,
                                                    const Vec3f& n, float pTol,
                                                    GroupFilter::Tally& tally, uint32_t* o,
                                                    float* oi, float& inner,
                                                    uint32_t& innerG) const {
    static_assert(sizeof(GroupFilter::Header) == 32 && offsetof(GroupFilter::Header, center) == 0 &&
                  offsetof(GroupFilter::Header, radius) == 12 &&
                  offsetof(GroupFilter::Header, normal) == 16 &&
                  offsetof(GroupFilter::Header, planeD) == 28);
    const float* hdr = reinterpret_cast<const float*>(filter.headers());
    const __m512 px = _mm512_set1_ps(p.x), py = _mm512_set1_ps(p.y), pz = _mm512_set1_ps(p.z);
    const __m512 nx = _mm512_set1_ps(n.x), ny = _mm512_set1_ps(n.y), nz = _mm512_set1_ps(n.z);
    const __m512 planeTol = _mm512_set1_ps(filter.planeTolerance()),
                 queryTol = _mm512_set1_ps(pTol);
    const __m512 minCos = _mm512_set1_ps(filter.minNormalCos()), zero = _mm512_setzero_ps();
    const __m512i bit = _mm512_set1_epi64(int64_t(subBit));
    size_t m = 0;
    for (uint32_t e = e0; e < e1; e += 16) {
        const __mmask16 lanes = __mmask16(e1 - e >= 16 ? 0xffffu : (1u << (e1 - e)) - 1);
        const __m512i gi = _mm512_maskz_loadu_epi32(lanes, m_cellGroups.data() + e);
        const __m512 in = _mm512_maskz_loadu_ps(lanes, m_cellInner.data() + e);
        const __mmask16 notInside = _mm512_cmp_ps_mask(in, zero, _CMP_LT_OQ);
        // entryStruck's first test: an "across" entry whose sub-cell is wholly outside.
        const __mmask16 live = lanes & ~(notInside & subCellBits(m_subOut.data() + e, lanes, bit));
        const __mmask16 known = __mmask16(~notInside | subCellBits(m_subIn.data() + e, lanes, bit));
        // acceptsAt's: 1. the bounding sphere; 2. the side and the plane slab.
        const __m512i at = _mm512_slli_epi32(gi, 3); // eight floats a header
        const __m512 cx = headerField(hdr, at, live, 0), cy = headerField(hdr, at, live, 1),
                     cz = headerField(hdr, at, live, 2), r = headerField(hdr, at, live, 3);
        const __m512 dx = _mm512_sub_ps(px, cx), dy = _mm512_sub_ps(py, cy);
        const __m512 dz = _mm512_sub_ps(pz, cz);
        const __m512 d2 = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)),
                                        _mm512_mul_ps(dz, dz));
        const __mmask16 inSphere =
            _mm512_mask_cmp_ps_mask(live, d2, _mm512_mul_ps(r, r), _CMP_NGT_UQ);
        const __m512 gx = headerField(hdr, at, live, 4), gy = headerField(hdr, at, live, 5),
                     gz = headerField(hdr, at, live, 6), planeD = headerField(hdr, at, live, 7);
        const __m512 cosN = _mm512_add_ps(
            _mm512_add_ps(_mm512_mul_ps(gx, nx), _mm512_mul_ps(gy, ny)), _mm512_mul_ps(gz, nz));
        const __m512 pn = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(px, gx), _mm512_mul_ps(py, gy)),
                                        _mm512_mul_ps(pz, gz));
        const __m512 off = _mm512_abs_ps(_mm512_sub_ps(pn, planeD));
        const __m512 tol = _mm512_add_ps(_mm512_mul_ps(planeTol, r), queryTol);
        const __mmask16 offSide =
            _mm512_cmp_ps_mask(cosN, minCos, _CMP_LT_OQ) | _mm512_cmp_ps_mask(off, tol, _CMP_GT_OQ);
        tally.sphere += unsigned(std::popcount(unsigned(inSphere)));
        tally.side += unsigned(std::popcount(unsigned(inSphere & offSide)));
        __mmask16 struck = inSphere & ~offSide;
        // 3. the boundary, for the entries their classification leaves open, in order.
        for (unsigned test = struck & ~known; test != 0; test &= test - 1) {
            const unsigned l = unsigned(std::countr_zero(test));
            ++tally.boundary;
            if (!filter.group(m_cellGroups[e + l]).boundary.contains(p))
                struck &= __mmask16(~(1u << l));
        }
        if (struck == 0) continue;
        // The loop's deepest group: the first struck entry, then each entry deeper than any
        // before it (inner starts at 0, so only a positive distance moves it).
        if (innerG == UINT32_MAX)
            innerG = m_cellGroups[e + unsigned(std::countr_zero(unsigned(struck)))];
        const float deepest = _mm512_mask_reduce_max_ps(struck, in);
        if (deepest > inner) {
            const __mmask16 atDeepest =
                _mm512_mask_cmp_ps_mask(struck, in, _mm512_set1_ps(deepest), _CMP_EQ_OQ);
            innerG = m_cellGroups[e + unsigned(std::countr_zero(unsigned(atDeepest)))];
            inner = deepest;
        }
        _mm512_mask_compressstoreu_epi32(o + m, struck, gi);
        if (oi) _mm512_mask_compressstoreu_ps(oi + m, struck, in);
        m += size_t(std::popcount(unsigned(struck)));
    }
    return m;
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#undef GPM_WIDE_TARGET

bool GroupGrid::wideEntriesAvailable() {
    return kCpu.avx512f;
}

#else

size_t GroupGrid::struckEntriesWide(const GroupFilter&, uint32_t, uint32_t, uint64_t, const Vec3f&,
                                    const Vec3f&, float, GroupFilter::Tally&, uint32_t*, float*,
                                    float&, uint32_t&) const {
    return 0; // never called: wideEntriesAvailable() is false
}

bool GroupGrid::wideEntriesAvailable() {
    return false;
}

#endif

} // namespace gpm
