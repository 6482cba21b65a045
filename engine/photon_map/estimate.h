// The photon radiance estimate (Jensen): N nearest photons, a density kernel over the disk of the
// farthest one, BRDF-weighted. The photon search is an interface (PhotonLookup, photon_lookup.h)
// so grouped photon mapping can substitute its grouped maps and keep the kernel and the weighting.
#pragma once

#include "engine/photon_map/photon_lookup.h"

#include <cmath>
#include <limits>
#include <vector>

namespace gpm {

struct EstimateSettings {
    uint32_t nearest = 50;
    float maxRadius = 0; // 0 = no cap
    KernelKind kernel = KernelKind::Silverman;
    // Progressive passes shrink the estimate disk: its squared radius is this share of the
    // k-nearest (or group) disk; only photons inside it count (PassInfo::radiusScale2).
    float radiusScale2 = 1;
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
// radiusScale2 < 1 (a later progressive pass): the disk shrinks to that share, and the photons
// outside it do not count.
template <typename Bsdf>
RadianceEstimate estimateFromPhotons(const std::vector<GatheredPhoton>& photons, uint32_t k,
                                     float maxDist2, float powerScale, const Vec3f& n,
                                     KernelKind kernel, Bsdf&& bsdf, float radiusScale2 = 1,
                                     bool constantBsdf = false) {
    RadianceEstimate est;
    est.found = uint32_t(photons.size());
    if (photons.empty()) return est;
    est.radius2 = estimateRadius2Of(photons, k, maxDist2);
    if (radiusScale2 < 1) est.radius2 *= radiusScale2;
    if (!(est.radius2 > 0)) return est; // all photons exactly at the query point: no area
    // An exhausted search (fewer than k photons and no cap: every photon the lookup can return
    // is here) has no unseen photon beyond the farthest; the farthest is then counted too, at
    // the kernel's mean weight over the disk 1 / (π r²), instead of being dropped (which loses
    // 1/n of a small group's flux; docs/gpm.md, decision 8).
    const bool exhausted = radiusScale2 >= 1 && photons.size() < k &&
                           !(maxDist2 < std::numeric_limits<float>::infinity());
    Vec3f sum(0, 0, 0);
    for (const GatheredPhoton& g : photons) {
        // The side test on the unnormalised direction; wi itself only for a bsdf that reads it.
        const Vec3f v = decodeOctahedralUnnormalized(g.photon->direction);
        if (dot(v, n) <= 0) continue;
        ++est.used;
        float w = kernelWeight(kernel, g.d2, est.radius2);
        if (exhausted && !(g.d2 < est.radius2)) w = 1.0f / (kPi * est.radius2);
        if (w == 0) continue;
        sum += bsdf(constantBsdf ? n : normalize(v)) * g.photon->relativePower() * w;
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
        const Vec3f v = decodeOctahedralUnnormalized(g.photons[i].photon->direction);
        if (dot(v, n) <= 0) continue;
        ++est.used;
        if (g.weight[i] == 0) continue;
        sum += bsdf(g.lambertian ? n : normalize(v)) * g.photons[i].photon->relativePower() *
               g.weight[i];
    }
    est.radiance = sum * powerScale;
    return est;
}

// Gathers through `lookup` and estimates, with the context's scratch (ctx: made by
// lookup.makeContext(), this thread's). constantBsdf: bsdf(wi) is the same for every wi
// (WeightedGather::lambertian).
template <typename Bsdf>
RadianceEstimate estimateRadiance(const PhotonLookup& lookup, QueryContext& ctx, const Vec3f& p,
                                  const Vec3f& n, const EstimateSettings& s, Bsdf&& bsdf,
                                  bool constantBsdf = false) {
    if (lookup.empty() || s.nearest == 0) return {};
    WeightedGather& weighted = ctx.weighted;
    weighted.lambertian = constantBsdf;
    float maxD2 =
        s.maxRadius > 0 ? s.maxRadius * s.maxRadius : std::numeric_limits<float>::infinity();
    if (lookup.gatherWeighted(ctx, p, n, s.nearest, maxD2, s.kernel, s.radiusScale2, weighted))
        return estimateFromWeighted(weighted, lookup.powerScale(), n, std::forward<Bsdf>(bsdf));
    std::vector<GatheredPhoton>& gathered = ctx.gathered;
    lookup.gather(ctx, p, n, s.nearest, maxD2, gathered);
    RadianceEstimate e =
        estimateFromPhotons(gathered, s.nearest, maxD2, lookup.powerScale(), n, s.kernel,
                            std::forward<Bsdf>(bsdf), s.radiusScale2, constantBsdf);
    if (e.used > 0 && e.radius2 > 0) {
        e.coverage = lookup.kernelCoverage(ctx, p, n, e.radius2, s.kernel);
        if (e.coverage > 0 && e.coverage < 1) e.radiance = e.radiance / e.coverage;
    }
    return e;
}

// The common case: a Lambertian receiver of RGB albedo (f = albedo / π).
inline RadianceEstimate estimateRadianceDiffuse(const PhotonLookup& lookup, QueryContext& ctx,
                                                const Vec3f& p, const Vec3f& n, const Vec3f& albedo,
                                                const EstimateSettings& s) {
    Vec3f f = albedo * kInvPi;
    return estimateRadiance(
        lookup, ctx, p, n, s, [&](const Vec3f&) { return f; }, true);
}

} // namespace gpm
