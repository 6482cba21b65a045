// Pixel reuse: a pixel's samples share photon estimates (docs/photon-mapping.md). Its own header
// so the benchmarks can run the render pass's reuse loop alone.
#pragma once

#include "engine/photon_map/estimate.h"

#include <algorithm>
#include <span>
#include <vector>

namespace gpm {

// The samples of one pixel share a photon estimate made on the same facet and side, within
// `reuse` of its radius (grouped maps: with nearly the same struck groups, regionSimilarity). The
// kernel is hundreds of pixel footprints wide, so the estimate barely changes over one pixel; a
// pixel's 16 samples then cost about one k-NN search instead of 16.
class PixelEstimateCache {
public:
    static constexpr int kSlots = 8;
    // Grouped maps: two points share an estimate when their struck groups, weighted by each
    // group's flux per unit area, agree to this share (weighted Jaccard); crossing the edge of a
    // group that brings more than ~5 % of the local flux density never shares.
    static constexpr float kRegionSimilarity = 0.95f;
    void reset() { m_used = 0; }
    // The estimate at (p, n) on `facet` through `lookup` (with this thread's context for it, the
    // one make() estimates with): a cached one or a new one.
    template <typename Make>
    const RadianceEstimate& get(const PhotonLookup& lookup, QueryContext& ctx, float reuse,
                                const Vec3f& p, const Vec3f& n, uint32_t facet, uint64_t& reused,
                                Make&& make) {
        if (!(reuse > 0)) {
            m_scratch = make();
            return m_scratch;
        }
        // A grouped map's struck groups at p: a slot with the very same list shares at once
        // (similarity 1); the weighted lists are built only for a slot whose list differs.
        std::span<const uint32_t> ids;
        const bool grouped = lookup.regionIds(ctx, p, n, ids);
        bool haveRegion = false;
        for (int i = 0; i < m_used; ++i) {
            const Slot& sl = m_slots[i];
            if (sl.facet != facet || dot(sl.n, n) <= 0.999f || lengthSquared(p - sl.p) > sl.reach2)
                continue;
            if (!grouped || std::equal(ids.begin(), ids.end(), sl.ids.begin(), sl.ids.end())) {
                ++reused;
                return sl.estimate;
            }
            if (!haveRegion) lookup.region(ctx, p, n, m_region), haveRegion = true;
            if (regionSimilarity(sl.region, m_region) >= kRegionSimilarity) {
                ++reused;
                return sl.estimate;
            }
        }
        RadianceEstimate e = make();
        if (m_used == kSlots) {
            m_scratch = e;
            return m_scratch;
        }
        Slot& sl = m_slots[m_used++];
        sl.facet = facet, sl.p = p, sl.n = n, sl.reach2 = reuse * reuse * e.radius2;
        sl.estimate = e;
        if (grouped) {
            // After make(), at the same point: the context's last query, no new search.
            lookup.regionIds(ctx, p, n, ids);
            sl.ids.assign(ids.begin(), ids.end());
            if (!haveRegion) lookup.region(ctx, p, n, m_region);
            sl.region.assign(m_region.begin(), m_region.end());
        }
        return sl.estimate;
    }

private:
    struct Slot {
        uint32_t facet;
        Vec3f p, n;
        float reach2;
        RadianceEstimate estimate;
        std::vector<uint32_t> ids;
        std::vector<PhotonLookup::RegionEntry> region;
    };
    Slot m_slots[kSlots];
    std::vector<PhotonLookup::RegionEntry> m_region;
    int m_used = 0;
    RadianceEstimate m_scratch;
};

} // namespace gpm
