// The groups' shared acceptance test, the dissertation's kd-tree over the group centres, and the
// linear scan (the grid is in group_grid.cpp).
#include "engine/grouping/group_index.h"

#include <algorithm>
#include <cmath>

namespace gpm {

void setAcceptBox(PhotonGroup& g, float planeTolerance) {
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
    float grow =
        planeTolerance * g.radius + 1e-5f * scale + 1e-3f * g.radius + 4 * edgeTol + 1e-6f * scale;
    if (loop.empty()) bmin = bmax = g.center; // never accepts: a point box
    bmin = vmax(bmin - Vec3f(grow), sl - Vec3f(1e-6f * scale));
    bmax = vmin(bmax + Vec3f(grow), sh + Vec3f(1e-6f * scale));
    g.boxMin = bmin, g.boxMax = bmax;
}

GroupQueryCounters& GroupQueryCounters::operator+=(const GroupQueryCounters& o) {
    queries += o.queries, nodesVisited += o.nodesVisited, sphereTests += o.sphereTests;
    sideRejects += o.sideRejects, boundaryTests += o.boundaryTests, groupsStruck += o.groupsStruck;
    coverageQueries += o.coverageQueries, coverageMicros += o.coverageMicros;
    coverageClamped += o.coverageClamped;
    sideGroups += o.sideGroups, sideProven += o.sideProven;
    return *this;
}

void GroupFilter::build(std::span<const PhotonGroup> groups, float planeTolerance,
                        float minNormalCos) {
    m_groups = groups.data();
    m_planeTolerance = planeTolerance, m_minNormalCos = minNormalCos;
    m_hdr.clear();
    m_hdr.resize(groups.size());
    for (size_t i = 0; i < groups.size(); ++i) {
        const PhotonGroup& g = groups[i];
        m_hdr[i] = {g.center, g.radius, g.normal, dot(g.boundary.plane().origin, g.normal)};
    }
}

void GroupFilter::count(GroupQueryCounters* counters, const Tally& t, uint64_t visited,
                        size_t struck) {
    if (!counters) return;
    GroupQueryCounters& c = *counters;
    ++c.queries;
    c.nodesVisited += visited;
    c.sphereTests += t.sphere;
    c.sideRejects += t.side;
    c.boundaryTests += t.boundary;
    c.groupsStruck += struck;
}

void GroupCentreTree::build(std::span<const PhotonGroup> groups) {
    m_nodes.clear();
    m_nodes.resize(groups.size());
    for (uint32_t i = 0; i < groups.size(); ++i)
        m_nodes[i] = {groups[i].center, groups[i].radius, groups[i].radius, i, 0};
    buildNodes(0, m_nodes.size(), 0);
}

float GroupCentreTree::buildNodes(size_t lo, size_t hi, int depth) {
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

void GroupCentreTree::struckGroups(const GroupFilter& filter, const Vec3f& p, const Vec3f& n,
                                   std::vector<uint32_t>& out, GroupQueryCounters* counters) const {
    out.clear();
    uint64_t visited = 0;
    GroupFilter::Tally tally;
    if (m_nodes.empty()) return GroupFilter::count(counters, tally, visited, 0);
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
        if (lengthSquared(p - nd.p) <= nd.radius * nd.radius &&
            filter.acceptsAt(nd.group, p, n, GroupFilter::queryPlaneTolerance(p), tally, false))
            out.push_back(nd.group);
        if (nd.axis == 3) continue;
        float d = p[nd.axis] - nd.p[nd.axis];
        push(rg.lo, mid, std::max(0.0f, d));
        push(mid + 1, rg.hi, std::max(0.0f, -d));
    }
    std::sort(out.begin(), out.end());
    GroupFilter::count(counters, tally, visited, out.size());
}

void GroupScan::struckGroups(const GroupFilter& filter, const Vec3f& p, const Vec3f& n,
                             std::vector<uint32_t>& out, GroupQueryCounters* counters) const {
    out.clear();
    GroupFilter::Tally tally;
    const float pTol = GroupFilter::queryPlaneTolerance(p);
    for (uint32_t g = 0; g < filter.size(); ++g)
        if (filter.acceptsAt(g, p, n, pTol, tally, false)) out.push_back(g);
    GroupFilter::count(counters, tally, filter.size(), out.size());
}

} // namespace gpm
