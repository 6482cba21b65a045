// Building the grouped photon map and the double-layer kd-tree query.
#include "engine/grouping/group_tree.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cfloat>
#include <limits>

namespace gpm {

namespace {
// Squared distance from q to the segment a-b (double: the grid's margins are tiny).
// Area moments of a closed loop (signed fan of triangles from the origin; exact for any simple
// loop), in the order of PhotonGroup::moments, by Dunavant's 6-point rule (exact to degree 4).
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

double segmentDistance2(Vec2f a, Vec2f b, Vec2f q) {
    double ex = double(b.x) - a.x, ey = double(b.y) - a.y;
    double wx = double(q.x) - a.x, wy = double(q.y) - a.y;
    double ee = ex * ex + ey * ey;
    double t = ee > 0 ? std::clamp((wx * ex + wy * ey) / ee, 0.0, 1.0) : 0.0;
    double dx = wx - t * ex, dy = wy - t * ey;
    return dx * dx + dy * dy;
}
} // namespace

void GroupedPhotonMap::build(std::span<const Photon> photons, std::span<const Vec3f> normals,
                             const Clustering& c, float powerScale,
                             const GroupMapSettings& settings) {
    static std::atomic<uint64_t> builds{0};
    m_generation = ++builds;
    m_settings = settings;
    m_powerScale = powerScale;
    m_groups.clear();
    m_nodes.clear();
    m_shared = PhotonKdTree();
    m_slotGroup.clear();
    m_photonCount = 0;
    m_maxRadius = 0;
    std::vector<uint32_t> valid;
    for (uint32_t g = 0; g < c.groupCount(); ++g)
        if (c.isValid(g)) valid.push_back(g);
    m_groups.resize(valid.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, valid.size(), 16), [&](const auto& r) {
        std::vector<Vec3f> pts;
        std::vector<Photon> recs;
        for (size_t gi = r.begin(); gi != r.end(); ++gi) {
            PhotonGroup& grp = m_groups[gi];
            grp.sourceGroup = valid[gi];
            auto mem = c.photonsOf(valid[gi]);
            pts.clear();
            recs.clear();
            Vec3d sumN{0, 0, 0}, lo{INFINITY, INFINITY, INFINITY},
                hi{-INFINITY, -INFINITY, -INFINITY};
            for (uint32_t i : mem) {
                pts.push_back(photons[i].position);
                recs.push_back(photons[i]);
                if (i < normals.size()) sumN += Vec3d(normals[i]);
                lo = vmin(lo, Vec3d(photons[i].position));
                hi = vmax(hi, Vec3d(photons[i].position));
            }
            // Bounding sphere: the box centre and the farthest photon from it.
            Vec3d ctr = (lo + hi) * 0.5;
            double r2 = 0;
            for (auto& p : pts) r2 = std::max(r2, lengthSquared(Vec3d(p) - ctr));
            grp.center = Vec3f(ctr);
            grp.radius =
                float(std::sqrt(r2)) * (1 + 1e-6f) + 1e-7f * (1 + maxComponent(vabs(grp.center)));
            Vec3f nrm = Vec3f(normalize(sumN));
            grp.boundary = GroupBoundary::build(pts, nrm, settings.boundaryM, settings.window);
            grp.normal = grp.boundary.plane().n;
            const std::vector<Vec2f> loop = grp.boundary.outline();
            loopMoments(loop, grp.moments);
            for (const Vec2f& v : loop)
                grp.outlineReach = std::max(grp.outlineReach, std::sqrt(dot(v, v)));
            if (dot(grp.normal, nrm) < 0) grp.normal = -grp.normal; // fitted normals: any sign
            grp.tree.build(std::move(recs));
            recs = {};
        }
    });
    for (auto& g : m_groups) {
        m_maxRadius = std::max(m_maxRadius, g.radius);
        m_photonCount += g.tree.size();
    }
    m_absorbed.clear();
    m_nodes.resize(m_groups.size());
    for (uint32_t i = 0; i < m_groups.size(); ++i)
        m_nodes[i] = {m_groups[i].center, m_groups[i].radius, m_groups[i].radius, i, 0};
    buildNodes(0, m_nodes.size(), 0);
    buildGrid();
    if (settings.absorbNoise && !m_groups.empty()) absorbNoise(photons, normals, c);
    buildFlux();
    buildShared();
    // One pattern per kernel: K points of equal kernel mass (radius² by the inverse of the
    // kernel's radial mass CDF, golden-angle steps), so the covered share is a count.
    const uint32_t K = std::max<uint32_t>(1, settings.coverageSamples);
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

void GroupedPhotonMap::absorbNoise(std::span<const Photon> photons, std::span<const Vec3f> normals,
                                   const Clustering& c) {
    std::vector<uint32_t> noise;
    for (uint32_t i = 0; i < photons.size(); ++i)
        if (!c.isValid(c.groupOf[i]) && i < normals.size()) noise.push_back(i);
    if (noise.empty()) return;
    std::vector<int64_t> target(noise.size(), -1);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, noise.size(), 256), [&](const auto& r) {
        std::vector<uint32_t> struck;
        for (size_t k = r.begin(); k != r.end(); ++k) {
            uint32_t i = noise[k];
            struck.clear();
            struckGroups(photons[i].position, normals[i], struck);
            if (!struck.empty()) target[k] = struck.front();
        }
    });
    // These were build-time queries: the counters are for the render pass. (Zeroed in place:
    // threads keep pointers to their blocks, localCounters.)
    for (GroupQueryCounters& c : m_counters) c = GroupQueryCounters{};
    std::vector<std::vector<Photon>> extra(m_groups.size());
    for (size_t k = 0; k < noise.size(); ++k)
        if (target[k] >= 0) {
            extra[size_t(target[k])].push_back(photons[noise[k]]);
            m_absorbed.push_back(noise[k]);
        }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, m_groups.size(), 16), [&](const auto& r) {
        for (size_t g = r.begin(); g != r.end(); ++g) {
            if (extra[g].empty()) continue;
            std::vector<Photon> all = m_groups[g].tree.photons();
            all.insert(all.end(), extra[g].begin(), extra[g].end());
            m_groups[g].tree.build(std::move(all));
            m_groupPhotons[g] = uint32_t(m_groups[g].tree.size());
        }
    });
    m_photonCount += m_absorbed.size();
}

void GroupedPhotonMap::buildFlux() {
    m_density.assign(m_groups.size(), 0.0f);
    m_groupFlat.assign(m_groups.size(), GroupFlat{Vec3f(0, 0, 0), 0.0f});
    m_minCosIn.assign(m_groups.size(), -1.0f);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, m_groups.size(), 64), [&](const auto& r) {
        for (size_t gi = r.begin(); gi != r.end(); ++gi) {
            PhotonGroup& g = m_groups[gi];
            g.flux = Vec3d(0, 0, 0);
            float minCos = 1;
            for (const Photon& ph : g.tree.photons()) {
                g.flux += Vec3d(ph.relativePower());
                minCos = std::min(minCos, dot(ph.incident(), g.normal));
            }
            m_minCosIn[gi] = minCos;
            const double area =
                std::max(g.moments[0], 1e-12 * double(g.radius) * double(g.radius) + 1e-30);
            m_density[gi] = float((g.flux.x + g.flux.y + g.flux.z) / (3.0 * area));
            g.flat = g.moments[0] > 0 ? Vec3f(g.flux * (1.0 / g.moments[0])) : Vec3f(0, 0, 0);
            // area > 0 exactly when moments[0] > 0 (a tiny area must not round to none)
            m_groupFlat[gi] = {g.flat,
                               g.moments[0] > 0 ? std::max(float(g.moments[0]), FLT_MIN) : 0.0f};
        }
    });
}

float GroupedPhotonMap::buildNodes(size_t lo, size_t hi, int depth) {
    if (hi <= lo) return 0;
    if (hi - lo == 1) {
        m_nodes[lo].axis = 3;
        m_nodes[lo].subRadius = m_nodes[lo].radius;
        return m_nodes[lo].radius;
    }
    Vec3f mn{INFINITY, INFINITY, INFINITY}, mx{-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = lo; i < hi; ++i) mn = vmin(mn, m_nodes[i].p), mx = vmax(mx, m_nodes[i].p);
    Vec3f ext = mx - mn;
    int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    size_t mid = lo + (hi - lo) / 2;
    std::nth_element(m_nodes.begin() + long(lo), m_nodes.begin() + long(mid),
                     m_nodes.begin() + long(hi), [axis](const Node& a, const Node& b) {
                         return a.p[axis] != b.p[axis] ? a.p[axis] < b.p[axis] : a.group < b.group;
                     });
    m_nodes[mid].axis = uint8_t(axis);
    float r = m_nodes[mid].radius;
    r = std::max(r, buildNodes(lo, mid, depth + 1));
    r = std::max(r, buildNodes(mid + 1, hi, depth + 1));
    m_nodes[mid].subRadius = r;
    return r;
}

// The sphere, side and boundary tests of one group (4.5.2), inlined into the grid's loop.
inline bool GroupedPhotonMap::acceptsAt(uint32_t gi, const Vec3f& p, const Vec3f& n, float pTol,
                                        Tally& tally, bool skipBoundary) const {
    const GroupHeader& h = m_hdr[gi];
    // 1. the bounding sphere
    if (lengthSquared(p - h.center) > h.radius * h.radius) return false;
    ++tally.sphere;
    // 2. the surface side: same orientation and on the group's plane (no leak through a wall);
    // the plane's tolerance is planeTolerance x radius plus the query's float scale
    const float tol = m_settings.planeTolerance * h.radius + pTol;
    if (dot(h.normal, n) < m_settings.minNormalCos || std::abs(dot(p, h.normal) - h.planeD) > tol) {
        ++tally.side;
        return false;
    }
    // 3. the polygonal boundary
    if (skipBoundary) return true;
    ++tally.boundary;
    return m_groups[gi].boundary.contains(p);
}

bool GroupedPhotonMap::accepts(uint32_t gi, const Vec3f& p, const Vec3f& n, Tally* tally,
                               bool skipBoundary) const {
    Tally unused;
    return acceptsAt(gi, p, n, queryPlaneTolerance(p), tally ? *tally : unused, skipBoundary);
}

GroupQueryCounters& GroupedPhotonMap::localCounters() const {
    // The thread's block, found once per map build: local() is a hash lookup by thread id, and
    // two per query showed in the profile.
    thread_local struct {
        const void* map = nullptr;
        uint64_t generation = 0;
        GroupQueryCounters* block = nullptr;
    } cache;
    if (cache.map != this || cache.generation != m_generation)
        cache = {this, m_generation, &m_counters.local()};
    return *cache.block;
}

void GroupedPhotonMap::addTally(const Tally& t, uint64_t visited, size_t struck) const {
    GroupQueryCounters& c = localCounters();
    ++c.queries;
    c.nodesVisited += visited;
    c.sphereTests += t.sphere;
    c.sideRejects += t.side;
    c.boundaryTests += t.boundary;
    c.groupsStruck += struck;
}

GroupQueryCounters& GroupQueryCounters::operator+=(const GroupQueryCounters& o) {
    queries += o.queries, nodesVisited += o.nodesVisited, sphereTests += o.sphereTests;
    sideRejects += o.sideRejects, boundaryTests += o.boundaryTests, groupsStruck += o.groupsStruck;
    coverageQueries += o.coverageQueries, coverageMicros += o.coverageMicros;
    coverageClamped += o.coverageClamped;
    sideGroups += o.sideGroups, sideProven += o.sideProven;
    return *this;
}

GroupQueryCounters GroupedPhotonMap::counters() const {
    GroupQueryCounters sum;
    for (const GroupQueryCounters& c : m_counters) sum += c;
    return sum;
}

void GroupedPhotonMap::struckGroupsTree(const Vec3f& p, const Vec3f& n,
                                        std::vector<uint32_t>& out) const {
    out.clear();
    if (m_nodes.empty()) return;
    uint64_t visited = 0;
    Tally tally;
    // Explicit stack of [lo, hi) ranges (depth <= log2(groups) + 1).
    struct Range {
        uint32_t lo, hi;
    };
    Range stack[128];
    int sp = 0;
    stack[sp++] = {0, uint32_t(m_nodes.size())};
    auto push = [&](uint32_t lo, uint32_t hi, float d) {
        if (lo >= hi) return;
        // The subtree's spheres are at least |d| away along the axis: skip if none can reach.
        const Node& c = m_nodes[lo + (hi - lo) / 2];
        if (d <= c.subRadius) stack[sp++] = {lo, hi};
    };
    while (sp > 0) {
        Range rg = stack[--sp];
        uint32_t mid = rg.lo + (rg.hi - rg.lo) / 2;
        const Node& nd = m_nodes[mid];
        ++visited;
        // The first-layer test (centre within the largest radius) is implied by the sphere test.
        if (lengthSquared(p - nd.p) <= nd.radius * nd.radius && accepts(nd.group, p, n, &tally))
            out.push_back(nd.group);
        if (nd.axis == 3) continue;
        float d = p[nd.axis] - nd.p[nd.axis];
        push(rg.lo, mid, std::max(0.0f, d));
        push(mid + 1, rg.hi, std::max(0.0f, -d));
    }
    std::sort(out.begin(), out.end());
    addTally(tally, visited, out.size());
}

void GroupedPhotonMap::struckGroupsLinear(const Vec3f& p, const Vec3f& n,
                                          std::vector<uint32_t>& out) const {
    out.clear();
    for (uint32_t g = 0; g < m_groups.size(); ++g)
        if (accepts(g, p, n, nullptr)) out.push_back(g);
}

size_t GroupedPhotonMap::gatherFromGroupTrees(std::span<const uint32_t> groups, const Vec3f& p,
                                              uint32_t k, float maxDist2,
                                              std::vector<GatheredPhoton>& out) const {
    thread_local std::vector<PhotonNeighbor> nb;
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

namespace {
// The struck groups of this thread's last gather(), for kernelCoverage() at the same point.
struct LastQuery {
    const void* map = nullptr;
    uint64_t generation = 0;
    Vec3f p{NAN, NAN, NAN}, n{NAN, NAN, NAN};
    std::vector<uint32_t> struck;
    std::vector<float> inner; // per struck group: how far p lies inside it by the grid (or < 0)
    float maxInner = 0;
    uint32_t innerGroup = UINT32_MAX; // the struck group p is deepest inside (grid estimate)
    bool matches(const GroupedPhotonMap& m, const Vec3f& q, const Vec3f& qn) const {
        return map == &m && generation == m.generation() && p == q && n == qn;
    }
};
thread_local LastQuery t_last;

// The struck groups at (p, n) on this thread: the last query's if it was the same point.
const LastQuery& queryAt(const GroupedPhotonMap& map, const Vec3f& p, const Vec3f& n) {
    LastQuery& last = t_last;
    if (!last.matches(map, p, n)) {
        map.struckGroups(p, n, last.struck, &last.maxInner, &last.innerGroup, &last.inner);
        last.map = &map, last.generation = map.generation(), last.p = p, last.n = n;
    }
    return last;
}
const std::vector<uint32_t>& struckAt(const GroupedPhotonMap& map, const Vec3f& p, const Vec3f& n) {
    return queryAt(map, p, n).struck;
}
} // namespace

size_t GroupedPhotonMap::gather(const Vec3f& p, const Vec3f& n, uint32_t k, float maxDist2,
                                std::vector<GatheredPhoton>& out) const {
    return gatherFrom(struckAt(*this, p, n), p, k, maxDist2, out);
}

bool GroupedPhotonMap::region(const Vec3f& p, const Vec3f& n, std::vector<RegionEntry>& out) const {
    const std::vector<uint32_t>& struck = queryAt(*this, p, n).struck;
    out.resize(struck.size());
    for (size_t i = 0; i < struck.size(); ++i) out[i] = {struck[i], m_density[struck[i]]};
    return true;
}

bool GroupedPhotonMap::regionIds(const Vec3f& p, const Vec3f& n,
                                 std::span<const uint32_t>& out) const {
    out = queryAt(*this, p, n).struck;
    return true;
}

size_t GroupedPhotonMap::gatherFrom(std::span<const uint32_t> groups, const Vec3f& p, uint32_t k,
                                    float maxDist2, std::vector<GatheredPhoton>& out) const {
    thread_local std::vector<PhotonNeighbor> nb;
    thread_local std::vector<uint32_t> mark; // mark[g] == stamp: g is struck
    thread_local uint32_t stamp = 0;
    // `out` is not cleared here: the shared search resizes it from its last size (a thread's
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
        reach2 = std::max(reach2,
                          lengthSquared(p - m_hdr[g].center) + m_hdr[g].radius * m_hdr[g].radius);
    }
    reach2 *= 2 * (1 + 1e-5f);
    if (groups.size() == 1 && held > 4 * size_t(k)) {
        // One large group (common once the small groups are estimated apart): its own tree,
        // with the search-radius hint like the shared search.
        const PhotonKdTree& tree = m_groups[groups[0]].tree;
        nearestWithHint(this, k, maxDist2, nb,
                        [&](float cap) { return tree.nearest(p, k, cap, nb); });
        const Photon* base = tree.photons().data();
        out.clear();
        out.reserve(nb.size());
        for (const PhotonNeighbor& x : nb) out.push_back({base + x.slot, x.d2, groups[0]});
        return out.size();
    }
    if (held <= 4 * size_t(k) || groups.size() == 1 || !shared)
        return gatherFromGroupTrees(groups, p, k, maxDist2, out);
    if (mark.size() < m_groups.size()) mark.assign(m_groups.size(), 0);
    if (++stamp == 0) std::fill(mark.begin(), mark.end(), 0), stamp = 1;
    for (uint32_t g : groups) mark[g] = stamp;
    const uint32_t* slotGroup = m_slotGroup.data();
    const uint32_t* mk = mark.data();
    const uint32_t st = stamp;
    nearestWithHint(this, k, std::min(maxDist2, reach2), nb, [&](float cap) {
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

void GroupedPhotonMap::buildShared() {
    // Tag each photon with its group through the index field during the build, then restore it.
    // Groups of at most sharedMinPhotons photons stay out: the render path estimates them alone
    // (flat) and never searches them, and on the brilliant their photons were 30 % of what the
    // filtered search had to step over near a query.
    size_t total = 0;
    for (uint32_t g = 0; g < m_groups.size(); ++g)
        if (inShared(g)) total += m_groups[g].tree.size();
    std::vector<Photon> all;
    std::vector<uint32_t> index, group;
    all.reserve(total), index.reserve(total), group.reserve(total);
    for (uint32_t g = 0; g < m_groups.size(); ++g) {
        if (!inShared(g)) continue;
        for (const Photon& ph : m_groups[g].tree.photons()) {
            Photon t = ph;
            index.push_back(t.index);
            group.push_back(g);
            t.index = uint32_t(all.size());
            all.push_back(t);
        }
    }
    m_shared.build(std::move(all));
    // A leaf's photons by group, so the filtered search steps over a rejected group's run.
    m_shared.sortLeaves(
        [&](const Photon& a, const Photon& b) { return group[a.index] < group[b.index]; });
    std::vector<Photon>& ph = const_cast<std::vector<Photon>&>(m_shared.photons());
    m_slotGroup.resize(ph.size());
    for (size_t s = 0; s < ph.size(); ++s) {
        uint32_t id = ph[s].index;
        m_slotGroup[s] = group[id];
        ph[s].index = index[id];
    }
}

bool GroupedPhotonMap::cellOf(const Vec3f& p, uint32_t& cell, uint32_t* sub) const {
    int c[3], sc[3] = {0, 0, 0};
    for (int a = 0; a < 3; ++a) {
        float f = (p[a] - m_gridMin[a]) * m_gridInv[a];
        if (!(f >= 0) || f >= float(m_res[a])) {
            // On the far face (rounding): the last cell; otherwise outside every box.
            if (f >= float(m_res[a]) && f <= float(m_res[a]) * (1 + 1e-6f))
                f = float(m_res[a] - 1);
            else
                return false;
        }
        c[a] = std::min(int(f), m_res[a] - 1);
        if (sub) sc[a] = std::clamp(int((f - float(c[a])) * float(m_sub[a])), 0, int(m_sub[a]) - 1);
    }
    cell = uint32_t((c[2] * m_res[1] + c[1]) * m_res[0] + c[0]);
    if (sub) *sub = uint32_t(sc[0]) + m_sub[0] * (uint32_t(sc[1]) + m_sub[1] * uint32_t(sc[2]));
    return true;
}

void GroupedPhotonMap::buildGrid() {
    m_cellStart.clear(), m_cellGroups.clear(), m_cellInner.clear(), m_hdr.clear();
    m_groupPhotons.clear();
    m_subIn.clear(), m_subOut.clear(), m_density.clear();
    if (m_groups.empty()) return;
    // Each group's box: its boundary outline lifted to 3-D, grown by the plane tolerance and
    // by a margin covering the boundary test's own tolerances, then clipped to the sphere's box.
    Vec3f lo(INFINITY), hi(-INFINITY);
    for (PhotonGroup& g : m_groups) {
        const BoundaryPlane& pl = g.boundary.plane();
        std::vector<Vec2f> loop = g.boundary.outline();
        Vec3f bmin(INFINITY), bmax(-INFINITY);
        const float edgeTol = g.boundary.edgeTolerance();
        for (size_t i = 0; i < loop.size(); ++i) {
            Vec3f x = pl.origin + pl.u * loop[i].x + pl.v * loop[i].y;
            bmin = vmin(bmin, x), bmax = vmax(bmax, x);
        }
        Vec3f sl = g.center - Vec3f(g.radius), sh = g.center + Vec3f(g.radius);
        float scale = 1 + std::max(maxComponent(vabs(sl)), maxComponent(vabs(sh)));
        float grow = m_settings.planeTolerance * g.radius + 1e-5f * scale + 1e-3f * g.radius +
                     4 * edgeTol + 1e-6f * scale;
        if (loop.empty()) bmin = bmax = g.center; // never accepts: a point box
        bmin = vmax(bmin - Vec3f(grow), sl - Vec3f(1e-6f * scale));
        bmax = vmin(bmax + Vec3f(grow), sh + Vec3f(1e-6f * scale));
        g.boxMin = bmin, g.boxMax = bmax;
        lo = vmin(lo, bmin), hi = vmax(hi, bmax);
    }
    m_hdr.resize(m_groups.size()), m_groupPhotons.resize(m_groups.size());
    for (size_t i = 0; i < m_groups.size(); ++i) {
        m_groupPhotons[i] = uint32_t(m_groups[i].tree.size());
        const PhotonGroup& g = m_groups[i];
        m_hdr[i] = {g.center, g.radius, g.normal, dot(g.boundary.plane().origin, g.normal)};
    }
    Vec3f ext = hi - lo;
    float big = std::max(maxComponent(ext), 1e-6f);
    // Aim at gridCellsPerGroup cells per group (at least 4k, at most 2M cells); coarsen while
    // the lists would exceed 64 entries per group on average (huge groups are in every cell of
    // their box).
    const size_t perGroup = std::max<uint32_t>(1, m_settings.gridCellsPerGroup);
    size_t target = std::clamp<size_t>(perGroup * m_groups.size(), 4096, size_t(1) << 21);
    float cell = big / std::cbrt(float(target));
    for (int it = 0; it < 40; ++it) {
        size_t cells = 1;
        for (int a = 0; a < 3; ++a)
            cells *= size_t(std::clamp(int(std::ceil(ext[a] / cell)), 1, 1024));
        if (cells >= target / 2) break;
        cell *= 0.8f;
    }
    for (int it = 0; it < 60; ++it) {
        for (int a = 0; a < 3; ++a) {
            m_res[a] = std::clamp(int(std::ceil(ext[a] / cell)), 1, 1024);
            m_gridInv[a] = ext[a] > 0 ? float(m_res[a]) / ext[a] : 0.0f;
        }
        size_t entries = 0;
        for (const PhotonGroup& g : m_groups) {
            size_t n = 1;
            for (int a = 0; a < 3; ++a) {
                int c0 = std::clamp(int((g.boxMin[a] - lo[a]) * m_gridInv[a]), 0, m_res[a] - 1);
                int c1 = std::clamp(int((g.boxMax[a] - lo[a]) * m_gridInv[a]), 0, m_res[a] - 1);
                n *= size_t(c1 - c0 + 1);
            }
            entries += n;
        }
        if (entries <= 64 * m_groups.size() + (size_t(1) << 20)) break;
        cell *= 1.25f;
    }
    m_gridMin = lo;
    const size_t cells = size_t(m_res[0]) * size_t(m_res[1]) * size_t(m_res[2]);
    m_cellStart.assign(cells + 1, 0);
    auto forCells = [&](const PhotonGroup& g, auto&& f) {
        int c0[3], c1[3];
        for (int a = 0; a < 3; ++a) {
            c0[a] = std::clamp(int((g.boxMin[a] - lo[a]) * m_gridInv[a]), 0, m_res[a] - 1);
            c1[a] = std::clamp(int((g.boxMax[a] - lo[a]) * m_gridInv[a]), 0, m_res[a] - 1);
        }
        for (int z = c0[2]; z <= c1[2]; ++z)
            for (int y = c0[1]; y <= c1[1]; ++y)
                for (int x = c0[0]; x <= c1[0]; ++x) f(size_t((z * m_res[1] + y) * m_res[0] + x));
    };
    for (const PhotonGroup& g : m_groups) forCells(g, [&](size_t c) { ++m_cellStart[c + 1]; });
    for (size_t c = 0; c < cells; ++c) m_cellStart[c + 1] += m_cellStart[c];
    m_cellGroups.resize(m_cellStart[cells]);
    std::vector<uint32_t> fill(m_cellStart.begin(), m_cellStart.end() - 1);
    for (uint32_t gi = 0; gi < m_groups.size(); ++gi)
        forCells(m_groups[gi], [&](size_t c) { m_cellGroups[fill[c]++] = gi; });

    // Classify every entry by the cell's projection onto the group's plane (a disk of the cell's
    // half diagonal around the projected centre): wholly inside the boundary (kept, with how far
    // inside: no boundary test needed), wholly outside (dropped: the group can never be struck
    // in this cell), or across it (kept, tested). The margins exceed the boundary test's own
    // tolerances, so a dropped or "inside" entry gives the same answer the test would.
    m_cellInner.assign(m_cellGroups.size(), -1.0f);
    constexpr float kOutside = -2.0f;
    Vec3f cellSize;
    for (int a = 0; a < 3; ++a) cellSize[a] = m_gridInv[a] > 0 ? 1.0f / m_gridInv[a] : 0.0f;
    const float halfDiag = 0.5f * length(cellSize);
    // Sub-cells of an "across" entry along the axes of the cell's larger extents that the
    // groups' planes do not face: 4 per axis over three axes, 8 over two (floor caustics: 8 x 8),
    // 64 over one; one bit each in two 64-bit masks.
    const float maxCell = maxComponent(cellSize);
    // An axis the groups' planes nearly all face (a floor's y) separates nothing: no sub-cells
    // along it (mean |normal| component over the photons > 0.9).
    Vec3d facing(0, 0, 0);
    double weight = 0;
    for (const PhotonGroup& g : m_groups) {
        const double w = double(g.tree.size());
        facing += Vec3d(std::abs(g.normal.x), std::abs(g.normal.y), std::abs(g.normal.z)) * w;
        weight += w;
    }
    bool wide[3];
    int wideCount = 0;
    for (int a = 0; a < 3; ++a) {
        wide[a] = cellSize[a] >= 0.25f * maxCell && maxCell > 0 &&
                  !(weight > 0 && facing[a] > 0.9 * weight);
        wideCount += wide[a];
    }
    const uint32_t per = wideCount == 3 ? 4 : wideCount == 2 ? 8 : 64; // 64 bits in all
    for (int a = 0; a < 3; ++a) m_sub[a] = wide[a] ? per : 1;
    m_subCount = m_sub[0] * m_sub[1] * m_sub[2];
    const Vec3f subSize(cellSize.x / float(m_sub[0]), cellSize.y / float(m_sub[1]),
                        cellSize.z / float(m_sub[2]));
    const float subHalfDiag = 0.5f * length(subSize);
    m_subIn.assign(m_cellGroups.size(), 0), m_subOut.assign(m_cellGroups.size(), 0);
    tbb::parallel_for(
        tbb::blocked_range<uint32_t>(0, uint32_t(m_groups.size()), 8), [&](const auto& r) {
            for (uint32_t gi = r.begin(); gi != r.end(); ++gi) {
                const PhotonGroup& g = m_groups[gi];
                if (g.boundary.kind() == GroupBoundary::Kind::Empty) continue;
                const std::vector<Vec2f> loop = g.boundary.outline();
                if (loop.size() < 3) continue;
                const BoundaryPlane& pl = g.boundary.plane();
                const float eps = g.boundary.tolerance();
                const float edgeTol = g.boundary.edgeTolerance();
                float reach = 0;
                for (size_t i = 0; i < loop.size(); ++i)
                    reach = std::max(reach, std::sqrt(dot(loop[i], loop[i])));
                const float margin =
                    4 * std::max(edgeTol, 1e-5f * reach + eps) + 1e-5f * (halfDiag + reach);
                // How far a cell's (sub-cell's) points project from its centre's projection onto
                // the group's plane: the largest projected corner offset (a floor's cells project
                // to their x-z square, whatever their height).
                auto projectedHalf = [&](const Vec3f& size) {
                    float m2 = 0;
                    for (int k = 0; k < 8; ++k) {
                        const Vec3f d((k & 1 ? 0.5f : -0.5f) * size.x,
                                      (k & 2 ? 0.5f : -0.5f) * size.y,
                                      (k & 4 ? 0.5f : -0.5f) * size.z);
                        const float dn = dot(d, pl.n);
                        m2 = std::max(m2, dot(d, d) - dn * dn);
                    }
                    return std::sqrt(std::max(m2, 0.0f)) * (1 + 1e-5f);
                };
                const float cellHalf = std::min(halfDiag, projectedHalf(cellSize));
                const float subHalf = std::min(subHalfDiag, projectedHalf(subSize));
                std::vector<uint32_t> near;
                forCells(g, [&](size_t c) {
                    uint32_t x = uint32_t(c % size_t(m_res[0]));
                    uint32_t y = uint32_t((c / size_t(m_res[0])) % size_t(m_res[1]));
                    uint32_t z = uint32_t(c / (size_t(m_res[0]) * size_t(m_res[1])));
                    Vec3f cmin = lo + Vec3f(float(x) * cellSize.x, float(y) * cellSize.y,
                                            float(z) * cellSize.z);
                    Vec2f q = pl.project(cmin + cellSize * 0.5f);
                    // Distance to the outline, and the edges that come near the cell's disk.
                    near.clear();
                    double best2 = INFINITY;
                    const double reach2 = double(cellHalf + margin) * double(cellHalf + margin);
                    for (uint32_t i = 0; i < loop.size(); ++i) {
                        double d2 = segmentDistance2(loop[i], loop[(i + 1) % loop.size()], q);
                        best2 = std::min(best2, d2);
                        if (d2 <= reach2) near.push_back(i);
                    }
                    float dist = float(std::sqrt(best2));
                    bool in = g.boundary.contains2d(q);
                    float cls = -1.0f;
                    if (in && dist - cellHalf - margin >= 0)
                        cls = dist - cellHalf - margin;
                    else if (!in && dist > cellHalf + margin)
                        cls = kOutside;
                    auto first = m_cellGroups.begin() + m_cellStart[c];
                    auto last = m_cellGroups.begin() + m_cellStart[c + 1];
                    auto it = std::lower_bound(first, last, gi);
                    if (it == last || *it != gi) return;
                    const size_t entry = size_t(it - m_cellGroups.begin());
                    m_cellInner[entry] = cls;
                    if (cls != -1.0f) return;
                    // Across: classify the sub-cells the same way, against the near edges only (an
                    // edge farther than the cell's disk is farther than any sub-cell's).
                    uint64_t subIn = 0, subOut = 0;
                    for (uint32_t k = 0; k < m_subCount; ++k) {
                        uint32_t sx = k % m_sub[0], sy = (k / m_sub[0]) % m_sub[1],
                                 sz = k / (m_sub[0] * m_sub[1]);
                        Vec3f sc = cmin + Vec3f((float(sx) + 0.5f) * subSize.x,
                                                (float(sy) + 0.5f) * subSize.y,
                                                (float(sz) + 0.5f) * subSize.z);
                        Vec2f qs = pl.project(sc);
                        double b2 = INFINITY;
                        for (uint32_t i : near)
                            b2 = std::min(
                                b2, segmentDistance2(loop[i], loop[(i + 1) % loop.size()], qs));
                        float ds = float(std::sqrt(b2));
                        bool ins = g.boundary.contains2d(qs);
                        if (ins && ds - subHalf - margin >= 0)
                            subIn |= uint64_t(1) << k;
                        else if (!ins && ds > subHalf + margin)
                            subOut |= uint64_t(1) << k;
                    }
                    m_subIn[entry] = subIn, m_subOut[entry] = subOut;
                });
            }
        });
    // Drop the wholly-outside entries (lists stay ascending).
    size_t w = 0;
    for (size_t c = 0; c < cells; ++c) {
        size_t b = m_cellStart[c], e = m_cellStart[c + 1];
        m_cellStart[c] = uint32_t(w);
        for (size_t i = b; i < e; ++i)
            if (m_cellInner[i] != kOutside) {
                m_cellGroups[w] = m_cellGroups[i];
                m_subIn[w] = m_subIn[i], m_subOut[w] = m_subOut[i];
                m_cellInner[w++] = m_cellInner[i];
            }
    }
    m_cellStart[cells] = uint32_t(w);
    m_cellGroups.resize(w), m_cellGroups.shrink_to_fit();
    m_cellInner.resize(w), m_cellInner.shrink_to_fit();
    m_subIn.resize(w), m_subIn.shrink_to_fit();
    m_subOut.resize(w), m_subOut.shrink_to_fit();
}

void GroupedPhotonMap::struckGroups(const Vec3f& p, const Vec3f& n, std::vector<uint32_t>& out,
                                    float* maxInner, uint32_t* innerGroup,
                                    std::vector<float>* inners) const {
    out.clear();
    if (inners) inners->clear();
    uint32_t cell;
    uint64_t visited = 0;
    Tally tally;
    float inner = 0;
    uint32_t innerG = UINT32_MAX; // deepest by the cell's inner distance; else any struck group
    uint32_t sub = 0;
    if (!m_cellStart.empty() && cellOf(p, cell, &sub)) {
        const uint64_t bit = uint64_t(1) << sub;
        const uint32_t e0 = m_cellStart[cell], e1 = m_cellStart[cell + 1];
        visited = e1 - e0;
        // The lists are written through raw pointers into storage sized for the whole cell, and
        // the tests are inlined with the query's share of the plane tolerance computed once (the
        // same floats as accepts()): push_back's checks and the calls were a fifth of the loop.
        out.resize(visited);
        if (inners) inners->resize(visited);
        uint32_t* o = out.data();
        float* oi = inners ? inners->data() : nullptr;
        size_t m = 0;
        const float pTol = queryPlaneTolerance(p);
        for (uint32_t e = e0; e < e1; ++e) {
            // An "across" entry whose sub-cell holding p is wholly outside: never struck here.
            // Tested first, from the entry arrays read in order: the group's header (sphere,
            // plane) is a cache miss, and on the brilliant floor most rejections are these.
            const float in = m_cellInner[e];
            if (in < 0 && (m_subOut[e] & bit)) continue;
            const uint32_t gi = m_cellGroups[e]; // ascending lists
            if (!acceptsAt(gi, p, n, pTol, tally, in >= 0 || (m_subIn[e] & bit))) continue;
            o[m] = gi;
            if (oi) oi[m] = in;
            ++m;
            if (in > inner || innerG == UINT32_MAX) inner = std::max(inner, in), innerG = gi;
        }
        out.resize(m);
        if (inners) inners->resize(m);
    }
    if (maxInner) *maxInner = inner;
    if (innerGroup) *innerGroup = innerG;
    addTally(tally, visited, out.size());
}

float GroupedPhotonMap::kernelCoverage(const Vec3f& p, const Vec3f& n, float r2,
                                       KernelKind kernel) const {
    if (!m_settings.coverageNormalisation) return 1.0f;
    const LastQuery& q = queryAt(*this, p, n);
    // The disk lies wholly inside a struck group (fully-inside cell): every pattern point would
    // be inside, coverage 1.
    // Or, tested exactly, inside the group p is deepest in by the grid's estimate (one pass over
    // its outline, far cheaper than the pattern test).
    bool whole = q.maxInner > 0 && q.maxInner * q.maxInner >= r2;
    if (!whole && q.innerGroup != UINT32_MAX && r2 > 0) {
        const GroupBoundary& b = m_groups[q.innerGroup].boundary;
        whole = b.containsDisk2d(b.plane().project(p), std::sqrt(r2));
    }
    float c = whole ? 1.0f : coverageOf(q.struck, p, n, r2, kernel);
    GroupQueryCounters& k = localCounters();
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

bool GroupedPhotonMap::gatherWeighted(const Vec3f& p, const Vec3f& n, uint32_t k, float maxDist2,
                                      KernelKind kernel, WeightedGather& out) const {
    if (!m_settings.coverageNormalisation) return false;
    const LastQuery& q = queryAt(*this, p, n);
    thread_local std::vector<uint32_t> large;
    thread_local std::vector<std::pair<uint32_t, float>> seen; // group, its coverage
    // Each group's share once per query: a slot per group (reset below), not a search of seen.
    thread_local std::vector<float> slot;
    // p's inner distance per large struck group (set for those below: only their photons come
    // from the shared search). Not written for the small ones: a cache line each, for nothing.
    thread_local std::vector<float> innerBy;
    // Per large struck group, for a Lambertian estimate: every photon's cosine to n is proven
    // positive (m_minCosIn), so its side test needs no decoded direction.
    thread_local std::vector<uint8_t> sideSure;
    if (slot.size() < m_groups.size()) slot.resize(m_groups.size(), -1.0f);
    if (innerBy.size() < m_groups.size()) innerBy.resize(m_groups.size(), -1.0f);
    if (sideSure.size() < m_groups.size()) sideSure.resize(m_groups.size(), 0);
    large.clear(), seen.clear();
    out.photons.clear(), out.weight.clear();
    out.summed = Vec3f(0, 0, 0), out.summedPhotons = 0, out.summedUsed = 0;
    out.radius2 = 0, out.coverage = 1;
    // How far p lies inside struck group q.struck[idx] by the grid's classification (< 0: not
    // proven; p may then lie in the edge test's tolerance band, outside the outline's loop).
    auto innerOf = [&](size_t idx) { return idx < q.inner.size() ? q.inner[idx] : -1.0f; };
    const float nLen = std::sqrt(dot(n, n));
    uint32_t proven = 0;
    for (size_t si = 0; si < q.struck.size(); ++si) {
        const uint32_t g = q.struck[si];
        if (m_groupPhotons[g] <= k) continue;
        large.push_back(g), innerBy[g] = innerOf(si);
        if (out.lambertian) {
            // The angle from n to any photon's direction is at most the angle from n to the
            // group's normal plus the group's widest one: cos(a + b) = cos a cos b - sin a sin b.
            // Proven above 1e-3, far beyond the float dot products' rounding (~1e-6), the
            // per-photon test `dot(incident, n) > 0` holds for every photon: same sums.
            const float c = nLen > 0 ? dot(m_hdr[g].normal, n) / nLen : -1.0f;
            const float m = m_minCosIn[g];
            const float cosSum = m * c - std::sqrt(std::max(0.0f, (1 - m * m) * (1 - c * c)));
            sideSure[g] = m > 0 && c > 0 && cosSum > 1e-3f;
            proven += sideSure[g];
        }
    }
    if (out.lambertian && !large.empty()) {
        GroupQueryCounters& lc = localCounters();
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
        thread_local std::vector<GatheredPhoton> scratch;
        std::vector<GatheredPhoton>& found = out.lambertian ? scratch : out.photons;
        gatherFrom(large, p, k, maxDist2, found);
        if (!found.empty()) {
            const float r2 = estimateRadius2Of(found, k, maxDist2);
            const bool exhausted = found.size() < k && !(maxDist2 < INFINITY);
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
                for (size_t si = 0; si < q.struck.size(); ++si)
                    if (m_groupPhotons[q.struck[si]] > k && innerOf(si) >= best)
                        best = innerOf(si), deepest = q.struck[si];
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
                return sideSure[x.source] || dot(x.photon->incident(), n) > 0;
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
    const bool capped = maxDist2 < INFINITY;
    for (size_t si = 0; si < q.struck.size(); ++si) {
        const uint32_t g = q.struck[si];
        if (m_groupPhotons[g] > k) continue;
        const GroupFlat& gf = m_groupFlat[g];
        const bool flat = !capped && gf.area > 0;
        // The disk holding the whole group: the weights' disk, and the estimate's radius (stats,
        // pixel reuse) when no large group set one.
        float r2 = 0;
        if (!flat || large.empty()) {
            const PhotonGroup& grp = m_groups[g];
            const Vec2f qp = grp.boundary.plane().project(p);
            const float reach = std::sqrt(dot(qp, qp)) + grp.outlineReach;
            r2 = reach * reach * (1 + 1e-4f);
        }
        if (flat) {
            // The group's flux over its area (the box kernel over that disk). A smooth kernel
            // weighs the hull's corner photons least (they lie farthest from every q inside),
            // and the group kept only 75-87 % of its flux (docs/gpm.md, 8).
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
    const size_t groupsSeen = seen.size() + (q.struck.size() - large.size());
    if (groupsSeen > 0 && (!out.photons.empty() || out.summedPhotons > 0)) {
        out.coverage = float(covSum / double(groupsSeen));
        GroupQueryCounters& ctr = localCounters();
        ++ctr.coverageQueries;
        ctr.coverageMicros += uint64_t(double(out.coverage) * 1e6);
        ctr.coverageClamped += clamped;
    }
    return true;
}

size_t GroupedPhotonMap::memoryBytes() const {
    size_t b = m_nodes.capacity() * sizeof(Node) + m_groups.capacity() * sizeof(PhotonGroup) +
               m_shared.bytes() + m_slotGroup.capacity() * 4 +
               m_hdr.capacity() * sizeof(GroupHeader) + m_groupPhotons.capacity() * 4 +
               m_groupFlat.capacity() * sizeof(GroupFlat) +
               (m_density.capacity() + m_minCosIn.capacity()) * sizeof(float) +
               (m_cellStart.capacity() + m_cellGroups.capacity() + m_cellInner.capacity()) * 4 +
               (m_subIn.capacity() + m_subOut.capacity()) * 8;
    for (auto& g : m_groups) b += g.tree.bytes() + g.boundary.memoryBytes();
    return b;
}

uint32_t GroupedPhotonMap::degenerateGroups(GroupBoundary::Kind kind) const {
    uint32_t n = 0;
    for (auto& g : m_groups) n += g.boundary.kind() == kind;
    return n;
}

} // namespace gpm
