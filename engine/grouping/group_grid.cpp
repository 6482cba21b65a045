// The render path's group index: a uniform grid over the groups' accept boxes, each entry
// classified as wholly inside, wholly outside (dropped) or across its group's boundary.
#include "engine/grouping/group_index.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace gpm {

namespace {
// Squared distance from q to the segment a-b (double: the grid's margins are tiny).
double segmentDistance2(Vec2f a, Vec2f b, Vec2f q) {
    double ex = double(b.x) - a.x, ey = double(b.y) - a.y;
    double wx = double(q.x) - a.x, wy = double(q.y) - a.y;
    double ee = ex * ex + ey * ey;
    double t = ee > 0 ? std::clamp((wx * ex + wy * ey) / ee, 0.0, 1.0) : 0.0;
    double dx = wx - t * ex, dy = wy - t * ey;
    return dx * dx + dy * dy;
}
} // namespace

void GroupGrid::build(std::span<const PhotonGroup> groups, uint32_t cellsPerGroup) {
    m_cellStart.clear(), m_cellGroups.clear(), m_cellInner.clear();
    m_subIn.clear(), m_subOut.clear();
    if (groups.empty()) return;
    Vec3f lo(INFINITY), hi(-INFINITY);
    for (const PhotonGroup& g : groups) lo = vmin(lo, g.boxMin), hi = vmax(hi, g.boxMax);
    Vec3f ext = hi - lo;
    float big = std::max(maxComponent(ext), 1e-6f);
    // Aim at cellsPerGroup cells per group (at least 4k, at most 2M cells); coarsen while
    // the lists would exceed 64 entries per group on average (huge groups are in every cell of
    // their box).
    const size_t perGroup = std::max<uint32_t>(1, cellsPerGroup);
    size_t target = std::clamp<size_t>(perGroup * groups.size(), 4096, size_t(1) << 21);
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
        for (const PhotonGroup& g : groups) {
            size_t n = 1;
            for (int a = 0; a < 3; ++a) {
                int c0 = std::clamp(int((g.boxMin[a] - lo[a]) * m_gridInv[a]), 0, m_res[a] - 1);
                int c1 = std::clamp(int((g.boxMax[a] - lo[a]) * m_gridInv[a]), 0, m_res[a] - 1);
                n *= size_t(c1 - c0 + 1);
            }
            entries += n;
        }
        if (entries <= 64 * groups.size() + (size_t(1) << 20)) break;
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
    for (const PhotonGroup& g : groups) forCells(g, [&](size_t c) { ++m_cellStart[c + 1]; });
    for (size_t c = 0; c < cells; ++c) m_cellStart[c + 1] += m_cellStart[c];
    m_cellGroups.resize(m_cellStart[cells]);
    std::vector<uint32_t> fill(m_cellStart.begin(), m_cellStart.end() - 1);
    for (uint32_t gi = 0; gi < groups.size(); ++gi)
        forCells(groups[gi], [&](size_t c) { m_cellGroups[fill[c]++] = gi; });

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
    for (const PhotonGroup& g : groups) {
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
        tbb::blocked_range<uint32_t>(0, uint32_t(groups.size()), 8), [&](const auto& r) {
            for (uint32_t gi = r.begin(); gi != r.end(); ++gi) {
                const PhotonGroup& g = groups[gi];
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

bool GroupGrid::cellOf(const Vec3f& p, uint32_t& cell, uint32_t* sub) const {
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

void GroupGrid::struckGroups(const GroupFilter& filter, const Vec3f& p, const Vec3f& n,
                             std::vector<uint32_t>& out, GroupQueryCounters* counters,
                             float* maxInner, uint32_t* innerGroup,
                             std::vector<float>* inners) const {
    out.clear();
    if (inners) inners->clear();
    uint32_t cell;
    uint64_t visited = 0;
    GroupFilter::Tally tally;
    float inner = 0;
    uint32_t innerG = UINT32_MAX; // deepest by the cell's inner distance; else any struck group
    uint32_t sub = 0;
    if (!m_cellStart.empty() && cellOf(p, cell, &sub)) {
        const uint64_t bit = uint64_t(1) << sub;
        const uint32_t e0 = m_cellStart[cell], e1 = m_cellStart[cell + 1];
        visited = e1 - e0;
        // The lists are written through raw pointers into storage sized for the whole cell, and
        // the tests are inlined with the query's share of the plane tolerance computed once (the
        // same floats as accepts()): push_back's checks and calls would be a large share of the
        // loop.
        out.resize(visited);
        if (inners) inners->resize(visited);
        uint32_t* o = out.data();
        float* oi = inners ? inners->data() : nullptr;
        size_t m = 0;
        const float pTol = GroupFilter::queryPlaneTolerance(p);
        for (uint32_t e = e0; e < e1; ++e) {
            // An "across" entry whose sub-cell holding p is wholly outside: never struck here.
            // Tested first, from the entry arrays read in order: the group's header (sphere,
            // plane) is a cache miss, and on the brilliant floor most rejections are these.
            const float in = m_cellInner[e];
            if (in < 0 && (m_subOut[e] & bit)) continue;
            const uint32_t gi = m_cellGroups[e]; // ascending lists
            if (!filter.acceptsAt(gi, p, n, pTol, tally, in >= 0 || (m_subIn[e] & bit))) continue;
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
    GroupFilter::count(counters, tally, visited, out.size());
}

size_t GroupGrid::insideEntries() const {
    return size_t(
        std::count_if(m_cellInner.begin(), m_cellInner.end(), [](float d) { return d >= 0; }));
}

} // namespace gpm
