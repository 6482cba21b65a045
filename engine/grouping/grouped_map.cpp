// Building the grouped photon map (groups, boundaries, the group index, the shared tree) and its
// query contexts.
#include "engine/grouping/grouped_map.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cfloat>

namespace gpm {

void GroupedPhotonMap::build(std::span<const Photon> photons, std::span<const Vec3f> normals,
                             const Clustering& c, float powerScale,
                             const GroupMapSettings& settings, std::span<const uint64_t> groupKeys,
                             BeamMemory* beams) {
    static std::atomic<uint64_t> builds{0};
    m_generation = ++builds;
    m_settings = settings;
    m_powerScale = powerScale;
    {
        std::lock_guard<std::mutex> lock(m_countersMutex);
        m_counters = GroupQueryCounters{};
    }
    m_groups.clear();
    m_groupPhotons.clear();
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
            // A group's photons lie anywhere in the map's arrays: each read is a cache miss, so
            // the ones a few steps ahead are fetched while these are copied.
            constexpr size_t kAhead = 8;
            for (size_t j = 0; j < mem.size(); ++j) {
                if (j + kAhead < mem.size()) {
                    const uint32_t a = mem[j + kAhead];
                    __builtin_prefetch(&photons[a]);
                    if (a < normals.size()) __builtin_prefetch(&normals[a]);
                }
                const uint32_t i = mem[j];
                pts.push_back(photons[i].position);
                recs.push_back(photons[i]);
                if (i < normals.size()) sumN += Vec3d(normals[i]);
                lo = vmin(lo, Vec3d(photons[i].position));
                hi = vmax(hi, Vec3d(photons[i].position));
            }
            // The beam's outline from earlier passes: the boundary grows to hold it too.
            if (beams && valid[gi] < groupKeys.size()) {
                auto it = beams->outlines.find(groupKeys[valid[gi]]);
                if (it != beams->outlines.end())
                    for (const Vec3f& p : it->second) {
                        pts.push_back(p);
                        lo = vmin(lo, Vec3d(p));
                        hi = vmax(hi, Vec3d(p));
                    }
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
    if (beams) // every valid group's outline, in world space, for the next pass
        for (const PhotonGroup& g : m_groups) {
            if (g.sourceGroup >= groupKeys.size()) continue;
            const BoundaryPlane& pl = g.boundary.plane();
            std::vector<Vec3f>& out = beams->outlines[groupKeys[g.sourceGroup]];
            out.clear();
            for (const Vec2f& v : g.boundary.outline())
                out.push_back(pl.origin + pl.u * v.x + pl.v * v.y);
        }
    m_absorbed.clear();
    // The group index: the groups' accept boxes and hot test data, the centre tree, the grid.
    tbb::parallel_for(tbb::blocked_range<size_t>(0, m_groups.size(), 64), [&](const auto& r) {
        for (size_t g = r.begin(); g != r.end(); ++g)
            setAcceptBox(m_groups[g], settings.planeTolerance);
    });
    m_filter.build(m_groups, settings.planeTolerance, settings.minNormalCos);
    m_groupPhotons.resize(m_groups.size());
    for (size_t i = 0; i < m_groups.size(); ++i)
        m_groupPhotons[i] = uint32_t(m_groups[i].tree.size());
    m_centreTree.build(m_groups);
    m_grid.build(m_groups, settings.gridCellsPerGroup);
    if (settings.absorbNoise && !m_groups.empty()) absorbNoise(photons, normals, c);
    buildFlux();
    buildShared();
    buildPatterns();
}

void GroupedPhotonMap::absorbNoise(std::span<const Photon> photons, std::span<const Vec3f> normals,
                                   const Clustering& c) {
    std::vector<uint32_t> noise;
    for (uint32_t i = 0; i < photons.size(); ++i)
        if (!c.isValid(c.groupOf[i]) && i < normals.size()) noise.push_back(i);
    if (noise.empty()) return;
    std::vector<int64_t> target(noise.size(), -1);
    // The lowest struck group takes the photon (not counted: build time).
    tbb::parallel_for(tbb::blocked_range<size_t>(0, noise.size(), 256), [&](const auto& r) {
        for (size_t k = r.begin(); k != r.end(); ++k) {
            const uint32_t g =
                m_grid.firstStruck(m_filter, photons[noise[k]].position, normals[noise[k]]);
            if (g != UINT32_MAX) target[k] = g;
        }
    });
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

void GroupedPhotonMap::buildShared() {
    // Tag each photon with its group through the index field during the build, then restore it.
    // Groups of at most sharedMinPhotons photons stay out: the render path estimates them alone
    // (flat) and never searches them, and the filtered search would have to step over their
    // photons near a query.
    // Each group's photons go to the slots after the earlier groups' (a prefix sum), so they
    // are copied in parallel into the order a serial loop would give.
    std::vector<size_t> start(m_groups.size() + 1, 0);
    for (uint32_t g = 0; g < m_groups.size(); ++g)
        start[g + 1] = start[g] + (inShared(g) ? m_groups[g].tree.size() : 0);
    const size_t total = start.back();
    std::vector<Photon> all(total);
    std::vector<uint32_t> index(total), group(total);
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, uint32_t(m_groups.size()), 64),
                      [&](const auto& r) {
                          for (uint32_t g = r.begin(); g != r.end(); ++g) {
                              if (!inShared(g)) continue;
                              size_t s = start[g];
                              for (const Photon& ph : m_groups[g].tree.photons()) {
                                  Photon t = ph;
                                  index[s] = t.index;
                                  group[s] = g;
                                  t.index = uint32_t(s);
                                  all[s++] = t;
                              }
                          }
                      });
    m_shared.build(std::move(all));
    // A leaf's photons by group, so the filtered search steps over a rejected group's run.
    m_shared.sortLeaves(
        [&](const Photon& a, const Photon& b) { return group[a.index] < group[b.index]; });
    std::vector<Photon>& ph = const_cast<std::vector<Photon>&>(m_shared.photons());
    m_slotGroup.resize(ph.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, ph.size(), 4096), [&](const auto& r) {
        for (size_t s = r.begin(); s != r.end(); ++s) {
            const uint32_t id = ph[s].index;
            m_slotGroup[s] = group[id];
            ph[s].index = index[id];
        }
    });
}

GroupQueryContext::GroupQueryContext(const GroupedPhotonMap& map) : QueryContext(map) {
    bind();
}

GroupQueryContext::~GroupQueryContext() {
    const auto& map = static_cast<const GroupedPhotonMap&>(owner());
    if (m_generation == map.m_generation) map.addCounters(counters);
}

void GroupQueryContext::bind() {
    const auto& map = static_cast<const GroupedPhotonMap&>(owner());
    const size_t groups = map.m_groups.size();
    m_generation = map.m_generation;
    counters = GroupQueryCounters{};
    searchHint2 = 0;
    m_p = m_n = Vec3f(NAN, NAN, NAN);
    m_struck.clear(), m_inner.clear();
    m_maxInner = 0, m_innerGroup = UINT32_MAX;
    m_mark.assign(groups, 0);
    m_stamp = 0;
    m_slot.assign(groups, -1.0f);
    m_innerBy.assign(groups, -1.0f);
    m_sideSure.assign(groups, 0);
}

std::unique_ptr<QueryContext> GroupedPhotonMap::makeContext() const {
    return std::make_unique<GroupQueryContext>(*this);
}

GroupQueryContext& GroupedPhotonMap::contextOf(QueryContext& ctx) const {
    assert(&ctx.owner() == this && "a query context made by another lookup");
    auto& c = static_cast<GroupQueryContext&>(ctx);
    if (c.m_generation != m_generation) c.bind();
    return c;
}

const GroupQueryContext& GroupedPhotonMap::queryAt(GroupQueryContext& c, const Vec3f& p,
                                                   const Vec3f& n) const {
    if (!(c.m_p == p && c.m_n == n)) {
        m_grid.struckGroups(m_filter, p, n, c.m_struck, &c.counters, &c.m_maxInner, &c.m_innerGroup,
                            &c.m_inner);
        c.m_p = p, c.m_n = n;
    }
    return c;
}

bool GroupedPhotonMap::region(QueryContext& ctx, const Vec3f& p, const Vec3f& n,
                              std::vector<RegionEntry>& out) const {
    const std::vector<uint32_t>& struck = queryAt(contextOf(ctx), p, n).m_struck;
    out.resize(struck.size());
    for (size_t i = 0; i < struck.size(); ++i) out[i] = {struck[i], m_density[struck[i]]};
    return true;
}

bool GroupedPhotonMap::regionIds(QueryContext& ctx, const Vec3f& p, const Vec3f& n,
                                 std::span<const uint32_t>& out) const {
    out = queryAt(contextOf(ctx), p, n).m_struck;
    return true;
}

void GroupedPhotonMap::addCounters(const GroupQueryCounters& c) const {
    std::lock_guard<std::mutex> lock(m_countersMutex);
    m_counters += c;
}

GroupQueryCounters GroupedPhotonMap::counters() const {
    std::lock_guard<std::mutex> lock(m_countersMutex);
    return m_counters;
}

size_t GroupedPhotonMap::memoryBytes() const {
    size_t b = m_centreTree.memoryBytes() + m_groups.capacity() * sizeof(PhotonGroup) +
               m_shared.bytes() + m_slotGroup.capacity() * 4 + m_filter.memoryBytes() +
               m_groupPhotons.capacity() * 4 + m_groupFlat.capacity() * sizeof(GroupFlat) +
               (m_density.capacity() + m_minCosIn.capacity()) * sizeof(float) +
               m_grid.memoryBytes();
    for (auto& g : m_groups) b += g.tree.bytes() + g.boundary.memoryBytes();
    return b;
}

uint32_t GroupedPhotonMap::degenerateGroups(GroupBoundary::Kind kind) const {
    uint32_t n = 0;
    for (auto& g : m_groups) n += g.boundary.kind() == kind;
    return n;
}

} // namespace gpm
