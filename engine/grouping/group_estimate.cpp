// The grouped map's searches and its coverage-weighted estimate: the N nearest among the struck
// groups' photons (the shared filtered tree, or each group's own tree), the kernel share the
// struck groups' boundaries cover (coverage normalisation, docs/gpm.md decision 8), and the
// weighted gather the render path estimates from.
#include "engine/grouping/grouped_map.h"

#include <algorithm>
#include <cmath>

namespace gpm {

// The area moments by a signed fan of triangles from the origin (exact for any simple loop),
// each by Dunavant's 6-point rule (exact to degree 4).
void loopMoments(const std::vector<Vec2f>& loop, double m[9]) {
    static const double kW[2] = {0.223381589678011, 0.109951743655322};
    static const double kA[2] = {0.445948490915965, 0.091576213509771}; // the two equal weights
    for (int i = 0; i < 9; ++i) m[i] = 0;
    for (size_t i = 0; i < loop.size(); ++i) {
        const Vec2f a = loop[i], b = loop[(i + 1) % loop.size()];
        const double area = 0.5 * (double(a.x) * b.y - double(a.y) * b.x);
        if (area == 0) continue;
        for (int r = 0; r < 2; ++r) {
            const double e = kA[r], o = 1 - 2 * e; // barycentrics (o, e, e) and permutations
            const double bary[3][2] = {{e, e}, {o, e}, {e, o}}; // weights of a and b
            for (const auto& l : bary) {
                const double x = l[0] * a.x + l[1] * b.x, y = l[0] * a.y + l[1] * b.y;
                const double w = kW[r] * area, q = x * x + y * y;
                m[0] += w, m[1] += w * x, m[2] += w * y, m[3] += w * x * x, m[4] += w * x * y;
                m[5] += w * y * y, m[6] += w * q * x, m[7] += w * q * y, m[8] += w * q * q;
            }
        }
    }
}

namespace {
// ∫ K(|y - q|, r) dμ(y) for the area moments m of μ (PhotonGroup::moments order), over a disk
// holding all of μ: K = Q(|y - q|² / r²) / (π r²) with Q the kernel's polynomial profile, so the
// integral is (c0 ∫1 + c1 ∫|y - q|² / r² + c2 ∫|y - q|⁴ / r⁴) / (π r²).
double kernelIntegral(const double* m, Vec2f q, float r2, const GroupBoundary::RadialPoly& k) {
    const double qx = q.x, qy = q.y, qq = qx * qx + qy * qy;
    const double A = m[0], qS1 = m[1] * qx + m[2] * qy, S2 = m[3] + m[5];
    const double I2 = S2 - qS1 * 2.0 + A * qq;
    const double qMq = m[3] * (qx * qx) + m[4] * (2 * qx * qy) + m[5] * (qy * qy);
    const double I4 = m[8] + qMq * 4.0 + A * (qq * qq) - (m[6] * qx + m[7] * qy) * 4.0 +
                      S2 * (2 * qq) - qS1 * (4 * qq);
    const double R2 = r2;
    return (k.c0 * A + k.c1 * I2 / R2 + k.c2 * I4 / (R2 * R2)) / (double(kPi) * R2);
}

} // namespace

void GroupedPhotonMap::buildPatterns() {
    // One pattern per kernel: K points of equal kernel mass (radius² by the inverse of the
    // kernel's radial mass CDF, golden-angle steps), so the covered share is a count.
    const uint32_t K = std::max<uint32_t>(1, m_settings.coverageSamples);
    for (int kind = 0; kind < 4; ++kind) {
        std::vector<Vec2f>& pat = m_pattern[kind];
        pat.clear();
        for (uint32_t j = 0; j < K; ++j) {
            double u = (double(j) + 0.5) / double(K), t = u;
            switch (KernelKind(kind)) {
            case KernelKind::Box:
                t = u;
                break;
            case KernelKind::Epanechnikov:
                t = 1 - std::sqrt(1 - u);
                break;
            case KernelKind::Cone: { // F(t) ∝ t - (2/3) t^1.5 / k, by bisection
                auto F = [](double x) { return x - 2.0 / 3.0 * std::pow(x, 1.5) / kConeFilterK; };
                double lo = 0, hi = 1, tot = F(1);
                for (int it = 0; it < 50; ++it) {
                    double m = 0.5 * (lo + hi);
                    (F(m) / tot < u ? lo : hi) = m;
                }
                t = 0.5 * (lo + hi);
                break;
            }
            default:
                t = 1 - std::cbrt(1 - u);
                break; // silverman (1 - t)²
            }
            double a = double(j) * 2.399963229728653;
            pat.push_back({float(std::sqrt(t) * std::cos(a)), float(std::sqrt(t) * std::sin(a))});
        }
    }
}

size_t GroupedPhotonMap::gatherFrom(QueryContext& ctx, std::span<const uint32_t> groups,
                                    const Vec3f& p, uint32_t k, float maxDist2,
                                    std::vector<GatheredPhoton>& out) const {
    GroupQueryContext& c = contextOf(ctx);
    std::vector<PhotonNeighbor>& nb = c.neighbors;
    // `out` is not cleared here: the shared search resizes it from its last size (a context's
    // scratch vector, usually k already), which spares value-initialising it on every query.
    if (k == 0 || groups.empty() || m_shared.empty()) return out.clear(), 0;
    // Few photons in the struck groups: their own trees are cheaper (the filtered search would
    // not fill its heap and could not prune).
    size_t held = 0;
    // Every struck photon lies within this of p (sphere bound): a safe cap. (a + b)² <= 2a² + 2b²
    // spares two square roots per group; the cap only bounds a search that finds fewer than k.
    float reach2 = 0;
    bool shared = true; // every struck group is in the shared tree
    for (uint32_t g : groups) {
        held += m_groupPhotons[g];
        shared &= inShared(g);
        const GroupFilter::Header& h = m_filter.header(g);
        reach2 = std::max(reach2, lengthSquared(p - h.center) + h.radius * h.radius);
    }
    reach2 *= 2 * (1 + 1e-5f);
    if (groups.size() == 1 && held > 4 * size_t(k)) {
        // One large group (common once the small groups are estimated apart): its own tree,
        // with the search-radius hint like the shared search.
        const PhotonKdTree& tree = m_groups[groups[0]].tree;
        nearestWithHint(c.searchHint2, k, maxDist2, nb,
                        [&](float cap) { return tree.nearest(p, k, cap, nb); });
        const Photon* base = tree.photons().data();
        out.clear();
        out.reserve(nb.size());
        for (const PhotonNeighbor& x : nb) out.push_back({base + x.slot, x.d2, groups[0]});
        return out.size();
    }
    if (held <= 4 * size_t(k) || groups.size() == 1 || !shared)
        return gatherFromGroupTrees(c, groups, p, k, maxDist2, out);
    std::vector<uint32_t>& mark = c.m_mark;
    if (++c.m_stamp == 0) std::fill(mark.begin(), mark.end(), 0), c.m_stamp = 1;
    for (uint32_t g : groups) mark[g] = c.m_stamp;
    const uint32_t* slotGroup = m_slotGroup.data();
    const uint32_t* mk = mark.data();
    const uint32_t st = c.m_stamp;
    nearestWithHint(c.searchHint2, k, std::min(maxDist2, reach2), nb, [&](float cap) {
        return m_shared.nearestByKey(p, k, cap, nb, slotGroup,
                                     [&](uint32_t g) { return mk[g] == st; });
    });
    const Photon* base = m_shared.photons().data();
    out.resize(nb.size()); // written in place: push_back's checks showed in the profile
    GatheredPhoton* o = out.data();
    for (size_t i = 0; i < nb.size(); ++i)
        o[i] = {base + nb[i].slot, nb[i].d2, slotGroup[nb[i].slot]};
    return out.size();
}

size_t GroupedPhotonMap::gatherFromGroupTrees(QueryContext& ctx, std::span<const uint32_t> groups,
                                              const Vec3f& p, uint32_t k, float maxDist2,
                                              std::vector<GatheredPhoton>& out) const {
    std::vector<PhotonNeighbor>& nb = ctx.neighbors;
    out.clear();
    if (k == 0) return 0;
    // A max-heap on d2 over all struck groups: each group is searched in turn, bounded by the
    // current k-th distance once k photons are held.
    auto cmp = [](const GatheredPhoton& a, const GatheredPhoton& b) { return a.d2 < b.d2; };
    for (uint32_t gi : groups) {
        const PhotonKdTree& tree = m_groups[gi].tree;
        float bound = out.size() >= k ? out.front().d2 : maxDist2;
        tree.nearest(p, k, bound, nb);
        const Photon* base = tree.photons().data();
        for (const PhotonNeighbor& x : nb) {
            if (out.size() < k) {
                out.push_back({base + x.slot, x.d2, gi});
                std::push_heap(out.begin(), out.end(), cmp);
            } else if (x.d2 < out.front().d2) {
                std::pop_heap(out.begin(), out.end(), cmp);
                out.back() = {base + x.slot, x.d2, gi};
                std::push_heap(out.begin(), out.end(), cmp);
            }
        }
    }
    return out.size();
}

size_t GroupedPhotonMap::gather(QueryContext& ctx, const Vec3f& p, const Vec3f& n, uint32_t k,
                                float maxDist2, std::vector<GatheredPhoton>& out) const {
    GroupQueryContext& c = contextOf(ctx);
    return gatherFrom(c, queryAt(c, p, n).m_struck, p, k, maxDist2, out);
}

float GroupedPhotonMap::kernelCoverage(QueryContext& ctx, const Vec3f& p, const Vec3f& n, float r2,
                                       KernelKind kernel) const {
    if (!m_settings.coverageNormalisation) return 1.0f;
    GroupQueryContext& ctr = contextOf(ctx);
    const GroupQueryContext& q = queryAt(ctr, p, n);
    // The disk lies wholly inside a struck group (fully-inside cell): every pattern point would
    // be inside, coverage 1.
    // Or, tested exactly, inside the group p is deepest in by the grid's estimate (one pass over
    // its outline, far cheaper than the pattern test).
    bool whole = q.m_maxInner > 0 && q.m_maxInner * q.m_maxInner >= r2;
    if (!whole && q.m_innerGroup != UINT32_MAX && r2 > 0) {
        const GroupBoundary& b = m_groups[q.m_innerGroup].boundary;
        whole = b.containsDisk2d(b.plane().project(p), std::sqrt(r2));
    }
    float c = whole ? 1.0f : coverageOf(q.m_struck, p, n, r2, kernel);
    GroupQueryCounters& k = ctr.counters;
    ++k.coverageQueries;
    k.coverageMicros += uint64_t(c * 1e6f);
    if (c <= m_settings.minCoverage) ++k.coverageClamped;
    return c;
}

float GroupedPhotonMap::coverageOf(std::span<const uint32_t> groups, const Vec3f& p, const Vec3f& n,
                                   float r2, KernelKind kernel) const {
    const std::vector<Vec2f>& pat = m_pattern[std::min<size_t>(size_t(kernel), 3)];
    if (groups.empty() || pat.empty() || !(r2 > 0)) return 1.0f;
    Frame f(n);
    const float r = std::sqrt(r2);
    uint32_t in = 0;
    size_t hit = 0; // the group that held the previous sample is tried first
    for (const Vec2f& s : pat) {
        Vec3f x = p + f.s * (r * s.x) + f.t * (r * s.y);
        bool inside = m_groups[groups[hit]].boundary.contains(x);
        for (size_t j = 0; !inside && j < groups.size(); ++j)
            if (j != hit && m_groups[groups[j]].boundary.contains(x)) inside = true, hit = j;
        in += inside;
    }
    double wIn = in, wAll = double(pat.size());
    float c = wAll > 0 ? float(wIn / wAll) : 1.0f;
    return std::clamp(c, m_settings.minCoverage, 1.0f);
}

GroupBoundary::RadialPoly radialPolyOf(KernelKind kernel) {
    switch (kernel) {
    case KernelKind::Box:
        return {1, 0, 0};
    case KernelKind::Epanechnikov:
        return {2, -2, 0};
    default:
        return {3, -6, 3};
    }
}

float GroupedPhotonMap::groupCoverage(uint32_t gi, const Vec3f& p, const Vec3f& n, float r2,
                                      KernelKind kernel, float inner, bool wholeInside) const {
    if (!(r2 > 0) || (inner >= 0 && inner * inner >= r2)) return 1.0f;
    const PhotonGroup& g = m_groups[gi];
    const GroupBoundary& b = g.boundary;
    const Vec2f q = b.plane().project(p);
    const float r = std::sqrt(r2);
    const double qq = double(q.x) * q.x + double(q.y) * q.y;
    if (kernel != KernelKind::Cone && g.moments[0] > 0 &&
        (wholeInside || std::sqrt(qq) + g.outlineReach <= r)) {
        // The disk holds the whole boundary: the kernel's integral over it, exactly, from its
        // moments (the kernels are polynomials in |y - q|²). A small group far inside a large
        // disk gets its true share, however small (the 64-point pattern would see 0 or 1 point).
        return float(std::clamp(kernelIntegral(g.moments, q, r2, radialPolyOf(kernel)), 1e-6, 1.0));
    }
    if (kernel != KernelKind::Cone) { // exact, from the outline (the cone is no polynomial)
        const double m = b.kernelMass2d(q, r, radialPolyOf(kernel), inner >= 0);
        return std::clamp(float(m), m_settings.minCoverage, 1.0f);
    }
    if (b.containsDisk2d(q, r)) return 1.0f;
    const uint32_t one[1] = {gi};
    return coverageOf(one, p, n, r2, kernel);
}

bool GroupedPhotonMap::gatherWeighted(QueryContext& ctx, const Vec3f& p, const Vec3f& n, uint32_t k,
                                      float maxDist2, KernelKind kernel, float radiusScale2,
                                      WeightedGather& out) const {
    if (!m_settings.coverageNormalisation) return false;
    GroupQueryContext& qc = contextOf(ctx);
    const GroupQueryContext& q = queryAt(qc, p, n);
    const std::vector<uint32_t>& struck = q.m_struck;
    std::vector<uint32_t>& large = qc.m_large;
    std::vector<std::pair<uint32_t, float>>& seen = qc.m_seen; // group, its coverage
    // Each group's share once per query: a slot per group (reset below), not a search of seen.
    std::vector<float>& slot = qc.m_slot;
    // p's inner distance per large struck group (set for those below: only their photons come
    // from the shared search). Not written for the small ones: a cache line each, for nothing.
    std::vector<float>& innerBy = qc.m_innerBy;
    // Per large struck group, for a Lambertian estimate: every photon's cosine to n is proven
    // positive (m_minCosIn), so its side test needs no decoded direction.
    std::vector<uint8_t>& sideSure = qc.m_sideSure;
    large.clear(), seen.clear();
    out.photons.clear(), out.weight.clear();
    out.summed = Vec3f(0, 0, 0), out.summedPhotons = 0, out.summedUsed = 0;
    out.radius2 = 0, out.coverage = 1;
    // How far p lies inside struck group struck[idx] by the grid's classification (< 0: not
    // proven; p may then lie in the edge test's tolerance band, outside the outline's loop).
    const std::vector<float>& inner = q.m_inner;
    auto innerOf = [&](size_t idx) { return idx < inner.size() ? inner[idx] : -1.0f; };
    const float nLen = std::sqrt(dot(n, n));
    uint32_t proven = 0;
    for (size_t si = 0; si < struck.size(); ++si) {
        const uint32_t g = struck[si];
        if (m_groupPhotons[g] <= k) continue;
        large.push_back(g), innerBy[g] = innerOf(si);
        if (out.lambertian) {
            // The angle from n to any photon's direction is at most the angle from n to the
            // group's normal plus the group's widest one: cos(a + b) = cos a cos b - sin a sin b.
            // Proven above 1e-3, far beyond the float dot products' rounding (~1e-6), the
            // per-photon test `dot(incident, n) > 0` holds for every photon: same sums.
            const float cn = nLen > 0 ? dot(m_filter.header(g).normal, n) / nLen : -1.0f;
            const float m = m_minCosIn[g];
            const float cosSum = m * cn - std::sqrt(std::max(0.0f, (1 - m * m) * (1 - cn * cn)));
            sideSure[g] = m > 0 && cn > 0 && cosSum > 1e-3f;
            proven += sideSure[g];
        }
    }
    if (out.lambertian && !large.empty()) {
        GroupQueryCounters& lc = qc.counters;
        lc.sideGroups += large.size(), lc.sideProven += proven;
    }
    double covSum = 0;
    bool clamped = false;
    auto note = [&](float c, bool exact = false) { // exact shares are never clamped
        clamped |= !exact && c <= m_settings.minCoverage;
        covSum += c;
    };
    // The large groups: one k-nearest search over all of them, one disk.
    if (!large.empty()) {
        // A Lambertian estimate sums its photons here and returns none: they go to a scratch
        // vector that keeps its size between queries (gatherFrom then resizes it for free).
        std::vector<GatheredPhoton>& found = out.lambertian ? qc.m_found : out.photons;
        gatherFrom(qc, large, p, k, maxDist2, found);
        if (!found.empty()) {
            const float scale2 = radiusScale2;
            const float r2 = estimateRadius2Of(found, k, maxDist2) * (scale2 < 1 ? scale2 : 1.0f);
            const bool exhausted = scale2 >= 1 && found.size() < k && !(maxDist2 < INFINITY);
            out.radius2 = r2;
            // A Lambertian receiver's photons are summed below and dropped: no weights to keep.
            const bool keepWeights = !out.lambertian;
            if (keepWeights) out.weight.resize(found.size(), 0.0f);
            float cu = 1; // the union's share (perGroupCoverage off)
            if (!m_settings.perGroupCoverage && r2 > 0) {
                // As kernelCoverage: the disk inside the large group p is deepest in (the grid's
                // inner distance, else one exact pass), else the pattern over the union.
                float best = -1;
                uint32_t deepest = UINT32_MAX;
                for (size_t si = 0; si < struck.size(); ++si)
                    if (m_groupPhotons[struck[si]] > k && innerOf(si) >= best)
                        best = innerOf(si), deepest = struck[si];
                bool whole = best > 0 && best * best >= r2;
                if (!whole && deepest != UINT32_MAX) {
                    const GroupBoundary& b = m_groups[deepest].boundary;
                    whole = b.containsDisk2d(b.plane().project(p), std::sqrt(r2));
                }
                cu = whole ? 1.0f : coverageOf(large, p, n, r2, kernel);
                seen.push_back({UINT32_MAX, cu});
                note(cu);
            }
            // Per photon: its kernel weight over its group's share, both as products (the slot
            // holds 1 / share once the group's share is known).
            const float invR2 = r2 > 0 ? 1.0f / r2 : 0.0f, invArea = invR2 * kInvPi;
            const float invCu = 1.0f / cu;
            // The Lambertian side test, made only for a group not proven (sideSure).
            auto onLitSide = [&](const GatheredPhoton& x) {
                return sideSure[x.source] || x.photon->arrivesFrom(n);
            };
            Vec3f summed(0, 0, 0);
            uint32_t used = 0;
            for (size_t i = 0; r2 > 0 && i < found.size(); ++i) {
                const GatheredPhoton& x = found[i];
                float w = x.d2 < r2 ? kernelProfile(kernel, x.d2 * invR2) * invArea : 0.0f;
                if (exhausted && !(x.d2 < r2)) w = invArea;
                if (w == 0) { // the farthest photon (it sets r): no share needed for it
                    if (keepWeights) out.weight[i] = 0;
                    if (out.lambertian) used += onLitSide(x);
                    continue;
                }
                float ic = m_settings.perGroupCoverage ? slot[x.source] : invCu;
                if (ic < 0) {
                    const float c = groupCoverage(x.source, p, n, r2, kernel, innerBy[x.source]);
                    seen.push_back({x.source, c});
                    ic = slot[x.source] = 1.0f / c;
                    note(c);
                }
                const float wc = w * ic;
                if (keepWeights) out.weight[i] = wc;
                if (out.lambertian && onLitSide(x)) {
                    summed += x.photon->relativePower() * wc;
                    ++used;
                }
            }
            if (out.lambertian) { // summed here: estimateFromWeighted has no photon left to read
                out.summed += summed;
                out.summedPhotons += uint32_t(found.size());
                out.summedUsed += used;
                out.weight.clear();
            }
        }
    }
    // The small groups, each alone over a disk holding its whole boundary (and so all its
    // photons), with the box kernel (its flux over its area), from the moments: O(1) per group,
    // no photon read. With a max_radius cap its photons go through the weights instead.
    // A later progressive pass (radiusScale2 < 1) reads a small group through a disk shrunk
    // from the one holding the whole group, like the large groups' k-nearest disks: its estimate
    // becomes local and its bias (the flat density over a beam that is not flat) vanishes as the
    // passes go on (docs/progressive.md).
    const bool capped = maxDist2 < INFINITY;
    const float smallScale2 = radiusScale2 < 1 ? radiusScale2 : 1.0f;
    for (size_t si = 0; si < struck.size(); ++si) {
        const uint32_t g = struck[si];
        if (m_groupPhotons[g] > k) continue;
        const GroupFlat& gf = m_groupFlat[g];
        const bool flat = !capped && gf.area > 0 && smallScale2 >= 1;
        // The disk holding the whole group: the weights' disk, and the estimate's radius (stats,
        // pixel reuse) when no large group set one.
        float r2 = 0;
        if (!flat || large.empty()) {
            const PhotonGroup& grp = m_groups[g];
            const Vec2f qp = grp.boundary.plane().project(p);
            const float reach = std::sqrt(dot(qp, qp)) + grp.outlineReach;
            r2 = reach * reach * (1 + 1e-4f);
            if (smallScale2 < 1) r2 *= smallScale2;
        }
        if (flat) {
            // The group's flux over its area (the box kernel over that disk). A smooth kernel
            // would weigh the hull's corner photons least (they lie farthest from every q
            // inside) and lose part of the group's flux (docs/gpm.md, decision 8).
            note(1.0f, true);
            out.summed += gf.flat;
            out.summedPhotons += m_groupPhotons[g];
            out.summedUsed += m_groupPhotons[g];
        } else if (r2 > 0) {
            const PhotonGroup& grp = m_groups[g];
            const float c = groupCoverage(g, p, n, r2, kernel, innerOf(si));
            note(c);
            for (const Photon& ph : grp.tree.photons()) {
                float d2 = lengthSquared(ph.position - p);
                if (d2 > maxDist2) continue;
                out.photons.push_back({&ph, d2, g});
                out.weight.push_back(kernelWeight(kernel, d2, r2) / c);
            }
        }
        if (large.empty()) out.radius2 = std::max(out.radius2, r2);
    }
    for (const auto& [g, c] : seen)
        if (g != UINT32_MAX) slot[g] = -1.0f;
    const size_t groupsSeen = seen.size() + (struck.size() - large.size());
    if (groupsSeen > 0 && (!out.photons.empty() || out.summedPhotons > 0)) {
        out.coverage = float(covSum / double(groupsSeen));
        GroupQueryCounters& ctr = qc.counters;
        ++ctr.coverageQueries;
        ctr.coverageMicros += uint64_t(double(out.coverage) * 1e6);
        ctr.coverageClamped += clamped;
    }
    return true;
}

} // namespace gpm
