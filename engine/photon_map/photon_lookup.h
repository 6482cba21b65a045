// The photon search interface (PhotonLookup), the per-thread query state every search is handed
// (QueryContext), the search-radius hint, and pm's lookup over one kd-tree (KdTreeLookup).
// Grouped photon mapping substitutes its grouped maps behind the same interface.
#pragma once

#include "engine/photon_map/kd_tree.h"
#include "scenedesc/scene_desc.h"

#include <memory>
#include <span>
#include <vector>

namespace gpm {

// A gathered photon: the record and its squared distance to the query point.
struct GatheredPhoton {
    const Photon* photon;
    float d2;
    uint32_t source = 0; // the lookup's own tag (a grouped map: the photon's group), in padding
};

// Photons with their own kernel weights (PhotonLookup::gatherWeighted).
struct WeightedGather {
    // Set by the caller: its BSDF is constant (a Lambertian receiver, what the render pass
    // estimates at), so the lookup may sum every photon arriving from the query's side into
    // `summed` itself and leave `photons` empty: one pass over the photons instead of two.
    bool lambertian = false;
    std::vector<GatheredPhoton> photons;
    std::vector<float> weight;
    // Photons the lookup summed itself (Σ relative power × weight, RGB; a grouped map's small
    // groups, and with `lambertian` every photon), evaluated at wi = the surface normal: exact
    // for the Lambertian receivers the render pass estimates at. summedPhotons: how many were
    // found; summedUsed: of those, how many arrived from the query's side.
    Vec3f summed{0, 0, 0};
    uint32_t summedPhotons = 0, summedUsed = 0;
    float radius2 = 0;
    float coverage = 1; // the photons' mean covered share (statistics)
};

class PhotonLookup;

// One thread's query state for one lookup, owned by the caller and passed down every query (as
// pbrt-v4 hands its ScratchBuffer down): the scratch vectors a search and an estimate fill, and
// the search-radius hint. Made by the lookup (PhotonLookup::makeContext), which may keep more
// state in a derived context (a grouped map: its last struck groups and its counters). Used by
// one thread at a time; must not outlive its lookup.
class QueryContext {
public:
    explicit QueryContext(const PhotonLookup& owner) : m_owner(&owner) {}
    virtual ~QueryContext() = default;
    QueryContext(const QueryContext&) = delete;
    QueryContext& operator=(const QueryContext&) = delete;
    const PhotonLookup& owner() const { return *m_owner; }

    // The squared radius of this context's previous full k-NN search (0: none yet), see
    // nearestWithHint. The render loop resets it at the start of every tile row.
    float searchHint2 = 0;
    void resetSearchHint() { searchHint2 = 0; }
    // Scratch: a search's neighbours, an estimate's gathered and weighted photons.
    std::vector<PhotonNeighbor> neighbors;
    std::vector<GatheredPhoton> gathered;
    WeightedGather weighted;

private:
    const PhotonLookup* m_owner;
};

// A photon search. Implementations must be thread-safe for concurrent const calls, each thread
// with its own QueryContext from makeContext().
class PhotonLookup {
public:
    virtual ~PhotonLookup() = default;
    // A fresh query context for this lookup (one per thread).
    virtual std::unique_ptr<QueryContext> makeContext() const {
        return std::make_unique<QueryContext>(*this);
    }
    // Fills `out` with up to k photons nearest to p with d² <= maxDist2 (+inf = no cap), in any
    // order. `n` is the query's oriented normal (facing the viewer), for searches that use the
    // side of the surface (grouped maps); the estimator filters by direction itself. Returns
    // out.size().
    virtual size_t gather(QueryContext& ctx, const Vec3f& p, const Vec3f& n, uint32_t k,
                          float maxDist2, std::vector<GatheredPhoton>& out) const = 0;
    // Multiply a photon's relativePower() by this for watts (1 / photons emitted, times the
    // map's reference power).
    virtual float powerScale() const = 0;
    virtual bool empty() const = 0;
    // The share of the kernel's mass over the estimate disk (centre p, radius² r2, in the plane
    // of n) where this lookup can hold photons at all, after a gather() at the same p with the
    // same context; the estimate is divided by it. 1 for a plain map; a grouped map returns the
    // part covered by the struck groups' boundaries (docs/gpm.md, decision 8).
    virtual float kernelCoverage(QueryContext& ctx, const Vec3f& p, const Vec3f& n, float r2,
                                 KernelKind kernel) const {
        (void)ctx, (void)p, (void)n, (void)r2, (void)kernel;
        return 1.0f;
    }
    // A lookup that weights its photons itself, which estimateRadiance prefers (a grouped map,
    // docs/gpm.md decision 8: each group's density over its own disk and boundary). Fills
    // out.photons and out.weight[i], the kernel weight of photons[i] already divided by the
    // covered kernel share where such photons can lie; out.radius2 is the estimate disk (for
    // statistics and pixel reuse). `radiusScale2`: the share of its disks' squared radii the
    // estimate keeps (EstimateSettings::radiusScale2, a later progressive pass's < 1). Returns
    // false when this lookup does not (then gather(), kernelWeight and kernelCoverage make the
    // estimate).
    virtual bool gatherWeighted(QueryContext& ctx, const Vec3f& p, const Vec3f& n, uint32_t k,
                                float maxDist2, KernelKind kernel, float radiusScale2,
                                WeightedGather& out) const {
        (void)ctx, (void)p, (void)n, (void)k, (void)maxDist2, (void)kernel, (void)radiusScale2;
        (void)out;
        return false;
    }
    // Which photons this lookup can return at (p, n), for pixel reuse: a grouped map fills the
    // struck groups, ascending, each with the flux per unit area it brings (its photons' power
    // over its boundary's area) and returns true; a plain map, one region everywhere, returns
    // false.
    struct RegionEntry {
        uint32_t id;
        float weight;
    };
    virtual bool region(QueryContext& ctx, const Vec3f& p, const Vec3f& n,
                        std::vector<RegionEntry>& out) const {
        (void)ctx, (void)p, (void)n;
        out.clear();
        return false;
    }
    // The ids region() would list, without their weights (pixel reuse compares these first: an
    // identical list is similarity 1). Valid until the context's next query at another point.
    virtual bool regionIds(QueryContext& ctx, const Vec3f& p, const Vec3f& n,
                           std::span<const uint32_t>& out) const {
        (void)ctx, (void)p, (void)n;
        out = {};
        return false;
    }
};

// Weighted Jaccard similarity of two ascending region lists: the weight both hold over the weight
// either holds (1 when both are empty). Pixel reuse shares an estimate above 0.95.
inline float regionSimilarity(const std::vector<PhotonLookup::RegionEntry>& a,
                              const std::vector<PhotonLookup::RegionEntry>& b) {
    double both = 0, any = 0;
    size_t i = 0, j = 0;
    while (i < a.size() || j < b.size()) {
        if (j == b.size() || (i < a.size() && a[i].id < b[j].id)) {
            any += a[i++].weight;
        } else if (i == a.size() || b[j].id < a[i].id) {
            any += b[j++].weight;
        } else {
            both += a[i].weight, any += a[i].weight;
            ++i, ++j;
        }
    }
    return any > 0 ? float(both / any) : 1.0f;
}

// The search-radius hint: a search first caps itself at 1.1x the radius of the context's previous
// full k-NN search (kSearchHintWiden2, squared), which prunes from the first photon on; when the
// capped search finds k photons they are exactly the k nearest, otherwise it is repeated with the
// real cap. 1.0x retries too often, 1.2x prunes less (caustic_query_bench). The result never
// depends on the hint, but the heap's order (and so the last bits of an estimate's sum) does: the
// render loop resets the hints at the start of every tile row (QueryContext::resetSearchHint), so
// an image stays bit-identical for any thread count.
constexpr float kSearchHintWiden2 = 1.21f;
// The hinted search: search(cap) fills `out` as a max-heap and returns its size; `hint` is the
// context's QueryContext::searchHint2.
template <typename Search>
size_t nearestWithHint(float& hint, uint32_t k, float maxDist2,
                       const std::vector<PhotonNeighbor>& out, Search&& search) {
    const float guess = hint * kSearchHintWiden2;
    if (hint > 0 && guess < maxDist2) {
        size_t n = search(guess);
        if (n >= k) {
            hint = out.front().d2;
            return n;
        }
    }
    size_t n = search(maxDist2);
    if (n >= k && k > 0) hint = out.front().d2;
    return n;
}

// PM's lookup: one kd-tree over a whole map.
class KdTreeLookup final : public PhotonLookup {
public:
    KdTreeLookup() = default;
    KdTreeLookup(const PhotonKdTree* tree, float powerScale) : m_tree(tree), m_scale(powerScale) {}
    size_t gather(QueryContext& ctx, const Vec3f& p, const Vec3f& n, uint32_t k, float maxDist2,
                  std::vector<GatheredPhoton>& out) const override;
    float powerScale() const override { return m_scale; }
    bool empty() const override { return !m_tree || m_tree->empty(); }

private:
    const PhotonKdTree* m_tree = nullptr;
    float m_scale = 0;
};

} // namespace gpm
