// The photon radiance estimate (Jensen): N nearest photons, a density kernel over the disk of the
// farthest one, BRDF-weighted. The photon search is an interface (PhotonLookup) so grouped photon
// mapping can substitute its grouped maps and keep the kernel and the weighting.
#pragma once

#include "engine/photon_map/kd_tree.h"
#include "scenedesc/scene_desc.h"

#include <cmath>
#include <limits>
#include <span>
#include <vector>

namespace gpm {

// A gathered photon: the record and its squared distance to the query point.
struct GatheredPhoton {
    const Photon* photon;
    float d2;
    uint32_t source = 0; // the lookup's own tag (a grouped map: the photon's group), in padding
};

struct WeightedGather;

// A photon search. Implementations must be thread-safe for concurrent const calls.
class PhotonLookup {
public:
    virtual ~PhotonLookup() = default;
    // Fills `out` with up to k photons nearest to p with d² <= maxDist2 (+inf = no cap), in any
    // order. `n` is the query's oriented normal (facing the viewer), for searches that use the
    // side of the surface (grouped maps); the estimator filters by direction itself. Returns
    // out.size().
    virtual size_t gather(const Vec3f& p, const Vec3f& n, uint32_t k, float maxDist2,
                          std::vector<GatheredPhoton>& out) const = 0;
    // Multiply a photon's relativePower() by this for watts (1 / photons emitted, times the
    // map's reference power).
    virtual float powerScale() const = 0;
    virtual bool empty() const = 0;
    // The share of the kernel's mass over the estimate disk (centre p, radius² r2, in the plane
    // of n) where this lookup can hold photons at all, after a gather() at the same p on the
    // same thread; the estimate is divided by it. 1 for a plain map; a grouped map returns the
    // part covered by the struck groups' boundaries (docs/gpm.md, decision 8).
    virtual float kernelCoverage(const Vec3f& p, const Vec3f& n, float r2,
                                 KernelKind kernel) const {
        (void)p, (void)n, (void)r2, (void)kernel;
        return 1.0f;
    }
    // A lookup that weights its photons itself, which estimateRadiance prefers (a grouped map,
    // docs/gpm.md decision 8: each group's density over its own disk and boundary). Fills
    // out.photons and out.weight[i], the kernel weight of photons[i] already divided by the
    // covered kernel share where such photons can lie; out.radius2 is the estimate disk (for
    // statistics and pixel reuse). Returns false when this lookup does not (then gather(),
    // kernelWeight and kernelCoverage make the estimate).
    virtual bool gatherWeighted(const Vec3f& p, const Vec3f& n, uint32_t k, float maxDist2,
                                KernelKind kernel, WeightedGather& out) const {
        (void)p, (void)n, (void)k, (void)maxDist2, (void)kernel, (void)out;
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
    virtual bool region(const Vec3f& p, const Vec3f& n, std::vector<RegionEntry>& out) const {
        (void)p, (void)n;
        out.clear();
        return false;
    }
    // The ids region() would list, without their weights (pixel reuse compares these first: an
    // identical list is similarity 1). Valid until this thread's next query at another point.
    virtual bool regionIds(const Vec3f& p, const Vec3f& n, std::span<const uint32_t>& out) const {
        (void)p, (void)n;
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

// Search-radius hints: the squared radius of this thread's previous full k-NN search per lookup.
// A search first caps itself at 1.1x that radius (kSearchHintWiden2, squared), which prunes
// from the first photon on; when the capped search finds k photons they are exactly the k
// nearest, otherwise it is repeated with the real cap. (On the brilliant's caustic map, 1.1x
// against the former 1.5x: pm's estimate 2.65 -> 2.08 us, gpm's 5.34 -> 4.96; 1.0x retries too
// often, 1.2x prunes less: caustic_query_bench.) The result never depends on the hint, but the
// heap's order (and so the last bits of an estimate's sum) does: the render loop resets the hints
// at the start of every tile row (resetSearchHints), so an image stays bit-identical for any thread
// count.
constexpr float kSearchHintWiden2 = 1.21f;
struct SearchHints {
    static constexpr int kSlots = 4;
    const void* owner[kSlots] = {nullptr, nullptr, nullptr, nullptr};
    float r2[kSlots] = {0, 0, 0, 0};
    int next = 0;
    float& of(const void* o) {
        for (int i = 0; i < kSlots; ++i)
            if (owner[i] == o) return r2[i];
        int i = next++ % kSlots;
        owner[i] = o, r2[i] = 0;
        return r2[i];
    }
};
inline SearchHints& searchHints() {
    thread_local SearchHints h;
    return h;
}
inline void resetSearchHints() {
    searchHints() = SearchHints();
}
// The hinted search: search(cap) fills `out` as a max-heap and returns its size.
template <typename Search>
size_t nearestWithHint(const void* owner, uint32_t k, float maxDist2,
                       const std::vector<PhotonNeighbor>& out, Search&& search) {
    float& hint = searchHints().of(owner);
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

// PM's lookup: one kd-tree over a whole map.
class KdTreeLookup final : public PhotonLookup {
public:
    KdTreeLookup() = default;
    KdTreeLookup(const PhotonKdTree* tree, float powerScale) : m_tree(tree), m_scale(powerScale) {}
    size_t gather(const Vec3f& p, const Vec3f& n, uint32_t k, float maxDist2,
                  std::vector<GatheredPhoton>& out) const override;
    float powerScale() const override { return m_scale; }
    bool empty() const override { return !m_tree || m_tree->empty(); }

private:
    const PhotonKdTree* m_tree = nullptr;
    float m_scale = 0;
};

struct EstimateSettings {
    uint32_t nearest = 50;
    float maxRadius = 0; // 0 = no cap
    KernelKind kernel = KernelKind::Silverman;
};

struct RadianceEstimate {
    Vec3f radiance{0, 0, 0};
    uint32_t found = 0; // photons gathered
    uint32_t used = 0;  // of those, arriving from the query's side (dot(wi, n) > 0)
    float radius2 = 0;  // squared radius of the estimate disk
    float coverage = 1; // kernel mass share the estimate was divided by (PhotonLookup)
};

// Jensen's cone filter constant k (the cone would reach zero at k·r).
constexpr float kConeFilterK = 1.1f;

// Kernel weight K(d) over the disk of radius² r2, normalised so that ∫disk K dA = 1:
//   box          1 / (π r²)
//   cone         (1 - d/(k r)) / ((1 - 2/(3k)) π r²),  k = 1.1
//   epanechnikov 2 (1 - d²/r²) / (π r²)
//   silverman    3 (1 - d²/r²)² / (π r²)       (the dissertation's eq. 4.1)
// all for d < r only: the farthest photon, which defines r, is never counted, which makes the
// N-nearest estimate unbiased for a uniform density (E[(N-1)/(π r²)] = ρ).
// The radial profile Q(t), t = d²/r² < 1: kernelWeight = Q(t) / (π r²).
inline float kernelProfile(KernelKind kind, float t) {
    switch (kind) {
    case KernelKind::Box:
        return 1.0f;
    case KernelKind::Cone:
        return (1.0f - std::sqrt(t) / kConeFilterK) / (1.0f - 2.0f / (3.0f * kConeFilterK));
    case KernelKind::Epanechnikov:
        return 2.0f * (1.0f - t);
    case KernelKind::Silverman:
    default:
        return 3.0f * (1.0f - t) * (1.0f - t);
    }
}
inline float kernelWeight(KernelKind kind, float d2, float r2) {
    if (!(d2 < r2)) return 0.0f;
    return kernelProfile(kind, d2 / r2) / (kPi * r2);
}

// The estimate disk for `found` photons whose farthest is at farthestD2, searched with cap
// maxDist2 for k photons: the farthest photon's disk when the search was full (found == k) or
// uncapped; the cap's disk when the cap cut the search short (fewer photons than k within it).
inline float estimateRadius2(size_t found, uint32_t k, float farthestD2, float maxDist2) {
    if (found >= k || !(maxDist2 < std::numeric_limits<float>::infinity())) return farthestD2;
    return maxDist2;
}

// The estimate from already gathered photons: L = scale Σ f(wi) Φ K(d), over photons with
// dot(wi, n) > 0. `bsdf(wi)` returns the RGB BSDF value f(wi, wo) (wo fixed by the caller).
inline float estimateRadius2Of(const std::vector<GatheredPhoton>& photons, uint32_t k,
                               float maxDist2) {
    float far2 = 0;
    for (const GatheredPhoton& g : photons) far2 = std::max(far2, g.d2);
    return estimateRadius2(photons.size(), k, far2, maxDist2);
}
template <typename Bsdf>
RadianceEstimate estimateFromPhotons(const std::vector<GatheredPhoton>& photons, uint32_t k,
                                     float maxDist2, float powerScale, const Vec3f& n,
                                     KernelKind kernel, Bsdf&& bsdf) {
    RadianceEstimate est;
    est.found = uint32_t(photons.size());
    if (photons.empty()) return est;
    est.radius2 = estimateRadius2Of(photons, k, maxDist2);
    if (!(est.radius2 > 0)) return est; // all photons exactly at the query point: no area
    // An exhausted search (fewer than k photons and no cap: every photon the lookup can return
    // is here) has no unseen photon beyond the farthest; the farthest is then counted too, at
    // the kernel's mean weight over the disk 1 / (π r²), instead of being dropped (which loses
    // 1/n of a small group's flux; docs/gpm.md, decision 8).
    const bool exhausted =
        photons.size() < k && !(maxDist2 < std::numeric_limits<float>::infinity());
    Vec3f sum(0, 0, 0);
    for (const GatheredPhoton& g : photons) {
        Vec3f wi = g.photon->incident();
        if (dot(wi, n) <= 0) continue;
        ++est.used;
        float w = kernelWeight(kernel, g.d2, est.radius2);
        if (exhausted && !(g.d2 < est.radius2)) w = 1.0f / (kPi * est.radius2);
        if (w == 0) continue;
        sum += bsdf(wi) * g.photon->relativePower() * w;
    }
    est.radiance = sum * powerScale;
    return est;
}

// The estimate from photons the lookup weighted itself (PhotonLookup::gatherWeighted).
template <typename Bsdf>
RadianceEstimate estimateFromWeighted(const WeightedGather& g, float powerScale, const Vec3f& n,
                                      Bsdf&& bsdf) {
    RadianceEstimate est;
    est.found = uint32_t(g.photons.size()) + g.summedPhotons;
    est.used = g.summedUsed;
    est.radius2 = g.radius2;
    est.coverage = g.coverage;
    Vec3f sum(0, 0, 0);
    if (g.summedPhotons > 0) sum = bsdf(n) * g.summed;
    for (size_t i = 0; i < g.photons.size(); ++i) {
        Vec3f wi = g.photons[i].photon->incident();
        if (dot(wi, n) <= 0) continue;
        ++est.used;
        if (g.weight[i] == 0) continue;
        sum += bsdf(wi) * g.photons[i].photon->relativePower() * g.weight[i];
    }
    est.radiance = sum * powerScale;
    return est;
}

// Gathers through `lookup` and estimates (thread-local scratch; safe to call from any thread).
// constantBsdf: bsdf(wi) is the same for every wi (WeightedGather::lambertian).
template <typename Bsdf>
RadianceEstimate estimateRadiance(const PhotonLookup& lookup, const Vec3f& p, const Vec3f& n,
                                  const EstimateSettings& s, Bsdf&& bsdf,
                                  bool constantBsdf = false) {
    thread_local std::vector<GatheredPhoton> scratch;
    thread_local WeightedGather weighted;
    if (lookup.empty() || s.nearest == 0) return {};
    weighted.lambertian = constantBsdf;
    float maxD2 =
        s.maxRadius > 0 ? s.maxRadius * s.maxRadius : std::numeric_limits<float>::infinity();
    if (lookup.gatherWeighted(p, n, s.nearest, maxD2, s.kernel, weighted))
        return estimateFromWeighted(weighted, lookup.powerScale(), n, std::forward<Bsdf>(bsdf));
    lookup.gather(p, n, s.nearest, maxD2, scratch);
    RadianceEstimate e = estimateFromPhotons(scratch, s.nearest, maxD2, lookup.powerScale(), n,
                                             s.kernel, std::forward<Bsdf>(bsdf));
    if (e.used > 0 && e.radius2 > 0) {
        e.coverage = lookup.kernelCoverage(p, n, e.radius2, s.kernel);
        if (e.coverage > 0 && e.coverage < 1) e.radiance = e.radiance / e.coverage;
    }
    return e;
}

// The common case: a Lambertian receiver of RGB albedo (f = albedo / π).
inline RadianceEstimate estimateRadianceDiffuse(const PhotonLookup& lookup, const Vec3f& p,
                                                const Vec3f& n, const Vec3f& albedo,
                                                const EstimateSettings& s) {
    Vec3f f = albedo * kInvPi;
    return estimateRadiance(
        lookup, p, n, s, [&](const Vec3f&) { return f; }, true);
}

} // namespace gpm
