// The kd-tree photon lookup used by standard photon mapping.
#include "engine/photon_map/photon_lookup.h"

namespace gpm {

size_t KdTreeLookup::gather(QueryContext& ctx, const Vec3f& p, const Vec3f& n, uint32_t k,
                            float maxDist2, std::vector<GatheredPhoton>& out) const {
    std::vector<PhotonNeighbor>& neighbors = ctx.neighbors;
    out.clear();
    if (!m_tree) return 0;
    nearestWithHint(ctx.searchHint2, k, maxDist2, neighbors,
                    [&](float cap) { return m_tree->nearest(p, k, cap, neighbors); });
    out.reserve(neighbors.size());
    const Photon* base = m_tree->photons().data();
    for (const PhotonNeighbor& nb : neighbors) out.push_back({base + nb.slot, nb.d2});
    return out.size();
}

} // namespace gpm
