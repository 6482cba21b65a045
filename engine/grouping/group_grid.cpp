// The render path's group index: a uniform grid over the groups' accept boxes, each entry
// classified as wholly inside, wholly outside (dropped) or across its group's boundary.
#include "engine/grouping/group_index.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

// A group's outline edges for the grid's classification, with a box over each run of
// kGridEdgeRun consecutive edges: a cell centre skips a run whose box lies provably beyond both
// the nearest edge found so far and the reach, so it finds what a scan of every edge finds.
constexpr uint32_t kGridEdgeRun = 16;
struct GridEdgeRuns {
    // An edge a-b as segmentDistance2 computes with it (the same doubles, made once).
    struct Edge {
        double ax, ay, ex, ey, ee;
    };
    std::vector<Vec2f> loop;
    std::vector<Edge> edges;
    std::vector<float> box;    // per run: x0, y0, x1, y1 over its edges' endpoints
    std::vector<double> diag2; // per run: its box's squared diagonal
    explicit GridEdgeRuns(std::vector<Vec2f> outline) : loop(std::move(outline)) {
        const size_t n = loop.size();
        edges.resize(n);
        for (size_t i = 0; i < n; ++i) {
            const Vec2f a = loop[i], b = loop[i + 1 < n ? i + 1 : 0];
            const double ex = double(b.x) - a.x, ey = double(b.y) - a.y;
            edges[i] = {a.x, a.y, ex, ey, ex * ex + ey * ey};
        }
        for (size_t r0 = 0; r0 < n; r0 += kGridEdgeRun) {
            float x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
            for (size_t i = r0; i < std::min(n, r0 + kGridEdgeRun) + 1; ++i) {
                const Vec2f v = loop[i < n ? i : 0]; // edge i ends at vertex i + 1 (cyclic)
                x0 = std::min(x0, v.x), y0 = std::min(y0, v.y);
                x1 = std::max(x1, v.x), y1 = std::max(y1, v.y);
            }
            box.insert(box.end(), {x0, y0, x1, y1});
            const double dx = double(x1) - x0, dy = double(y1) - y0;
            diag2.push_back(dx * dx + dy * dy);
        }
    }
    size_t runs() const { return diag2.size(); }
    // segmentDistance2(loop[i], loop[i + 1], q), bit for bit.
    double edge2(size_t i, Vec2f q) const {
        const Edge& e = edges[i];
        const double wx = double(q.x) - e.ax, wy = double(q.y) - e.ay;
        const double num = wx * e.ex + wy * e.ey;
        const double t = !(e.ee > 0) || num <= 0 ? 0.0 : num >= e.ee ? 1.0 : num / e.ee;
        const double dx = wx - t * e.ex, dy = wy - t * e.ey;
        return dx * dx + dy * dy;
    }
    // nearest2[k] = min(nearest2[k], edge2(i, {qx[k], qy[k]})) for k < n: edge2's doubles without
    // its branches, the same bits (IEEE operations; there is no FMA to contract them into).
    void foldEdge(size_t i, const double* qx, const double* qy, double* nearest2, size_t n) const {
        const Edge e = edges[i];
        const bool degenerate = !(e.ee > 0);
        size_t k = 0;
#if defined(__SSE2__)
        // Two points at a time with the same IEEE operations (x86-64 always has SSE2).
        if (!degenerate) {
            const __m128d ax = _mm_set1_pd(e.ax), ay = _mm_set1_pd(e.ay);
            const __m128d ex = _mm_set1_pd(e.ex), ey = _mm_set1_pd(e.ey), ee = _mm_set1_pd(e.ee);
            const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0);
            for (; k + 2 <= n; k += 2) {
                const __m128d wx = _mm_sub_pd(_mm_loadu_pd(qx + k), ax);
                const __m128d wy = _mm_sub_pd(_mm_loadu_pd(qy + k), ay);
                const __m128d num = _mm_add_pd(_mm_mul_pd(wx, ex), _mm_mul_pd(wy, ey));
                const __m128d low = _mm_cmple_pd(num, zero);
                const __m128d high = _mm_andnot_pd(low, _mm_cmpge_pd(num, ee));
                __m128d t = _mm_andnot_pd(low, _mm_div_pd(num, ee));
                t = _mm_or_pd(_mm_and_pd(high, one), _mm_andnot_pd(high, t));
                const __m128d dx = _mm_sub_pd(wx, _mm_mul_pd(t, ex));
                const __m128d dy = _mm_sub_pd(wy, _mm_mul_pd(t, ey));
                const __m128d d2 = _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy));
                _mm_storeu_pd(nearest2 + k, _mm_min_pd(d2, _mm_loadu_pd(nearest2 + k)));
            }
        }
#endif
        for (; k < n; ++k) {
            const double wx = qx[k] - e.ax, wy = qy[k] - e.ay;
            const double num = wx * e.ex + wy * e.ey;
            const double ratio = num / e.ee;
            const double t = degenerate || num <= 0 ? 0.0 : num >= e.ee ? 1.0 : ratio;
            const double dx = wx - t * e.ex, dy = wy - t * e.ey;
            const double d2 = dx * dx + dy * dy;
            nearest2[k] = d2 < nearest2[k] ? d2 : nearest2[k];
        }
    }
    // d2[j] = edge2(i, q) for the edges i of run r (j = i - first edge), returning how many:
    // two edges at a time in SSE2 with the branches as masks, the same IEEE operations and bits.
    // Branchless: which clamp an edge takes is data dependent, so edge2's branches mispredict.
    size_t runDistances2(size_t r, Vec2f q, double* d2) const {
        const size_t i0 = r * kGridEdgeRun, i1 = std::min(edges.size(), i0 + kGridEdgeRun);
        const double qx = q.x, qy = q.y;
        size_t i = i0;
#if defined(__SSE2__)
        const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0);
        const __m128d px = _mm_set1_pd(qx), py = _mm_set1_pd(qy);
        for (; i + 2 <= i1; i += 2) {
            const Edge &e0 = edges[i], &e1 = edges[i + 1];
            const __m128d ex = _mm_set_pd(e1.ex, e0.ex), ey = _mm_set_pd(e1.ey, e0.ey);
            const __m128d ee = _mm_set_pd(e1.ee, e0.ee);
            const __m128d wx = _mm_sub_pd(px, _mm_set_pd(e1.ax, e0.ax));
            const __m128d wy = _mm_sub_pd(py, _mm_set_pd(e1.ay, e0.ay));
            const __m128d num = _mm_add_pd(_mm_mul_pd(wx, ex), _mm_mul_pd(wy, ey));
            const __m128d low = _mm_or_pd(_mm_cmpngt_pd(ee, zero), _mm_cmple_pd(num, zero));
            const __m128d high = _mm_andnot_pd(low, _mm_cmpge_pd(num, ee));
            __m128d t = _mm_andnot_pd(low, _mm_div_pd(num, ee));
            t = _mm_or_pd(_mm_and_pd(high, one), _mm_andnot_pd(high, t));
            const __m128d dx = _mm_sub_pd(wx, _mm_mul_pd(t, ex));
            const __m128d dy = _mm_sub_pd(wy, _mm_mul_pd(t, ey));
            _mm_storeu_pd(d2 + (i - i0), _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)));
        }
#endif
        for (; i < i1; ++i) d2[i - i0] = edge2(i, q);
        return i1 - i0;
    }
    // The squared distance from q to the outline, and in `near` (ascending) the edges within
    // reach2 of q. A run is skipped only when its box's distance, less a bound far above the
    // double rounding of segmentDistance2 (relative 1e-9, plus 1e-9 of the box's diagonal), still
    // exceeds both the nearest edge found and reach2: none of its edges could change either.
    double nearest(Vec2f q, double reach2, std::vector<uint32_t>& near, std::vector<double>& lb,
                   bool exhaustive) const {
        near.clear();
        double best2 = INFINITY;
        const size_t n = loop.size(), runCount = runs();
        auto scan = [&](size_t r, bool record) {
            if (exhaustive) {
                for (size_t i = r * kGridEdgeRun; i < std::min(n, (r + 1) * kGridEdgeRun); ++i) {
                    const double d2 = segmentDistance2(loop[i], loop[(i + 1) % n], q);
                    best2 = std::min(best2, d2);
                    if (record && d2 <= reach2) near.push_back(uint32_t(i));
                }
                return;
            }
            double d2[kGridEdgeRun];
            const size_t m = runDistances2(r, q, d2);
            for (size_t j = 0; j < m; ++j) {
                best2 = std::min(best2, d2[j]);
                if (record && d2[j] <= reach2) near.push_back(uint32_t(r * kGridEdgeRun + j));
            }
        };
        if (exhaustive || runCount < 3) {
            for (size_t r = 0; r < runCount; ++r) scan(r, true);
            return best2;
        }
        lb.resize(runCount);
        size_t first = 0;
        for (size_t r = 0; r < runCount; ++r) {
            const float* b = &box[4 * r];
            const double dx = std::max({0.0, double(b[0]) - q.x, double(q.x) - b[2]});
            const double dy = std::max({0.0, double(b[1]) - q.y, double(q.y) - b[3]});
            lb[r] = dx * dx + dy * dy;
            if (lb[r] < lb[first]) first = r;
        }
        scan(first, false); // the likeliest nearest run first: a tight bound for the others
        for (size_t r = 0; r < runCount; ++r) {
            const double bound = std::max(best2, reach2);
            if (lb[r] * (1 - 1e-9) - 1e-9 * diag2[r] > bound) continue;
            scan(r, true);
        }
        return best2;
    }
};
} // namespace

void GroupGrid::build(std::span<const PhotonGroup> groups, uint32_t cellsPerGroup,
                      bool exhaustiveEdges) {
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
    // Each group's entries in the order its box's cells are visited (x fastest), so the
    // classification finds a cell's entry without searching the cell's list.
    std::vector<uint32_t> fill(m_cellStart.begin(), m_cellStart.end() - 1);
    std::vector<uint32_t> entryOf(m_cellGroups.size());
    std::vector<size_t> firstEntry(groups.size() + 1, 0);
    for (uint32_t gi = 0, k = 0; gi < groups.size(); ++gi) {
        forCells(groups[gi], [&](size_t c) {
            entryOf[k++] = fill[c];
            m_cellGroups[fill[c]++] = gi;
        });
        firstEntry[gi + 1] = k;
    }

    // Classify every entry by the cell's projection onto the group's plane (a disk of the cell's
    // half diagonal around the projected centre): wholly inside the boundary (kept, with how far
    // inside: no boundary test needed), wholly outside (dropped: the group can never be struck
    // in this cell), or across it (kept, tested). The margins exceed the boundary test's own
    // tolerances, so a dropped or "inside" entry gives the same answer the test would.
    m_cellInner.assign(m_cellGroups.size(), -1.0f);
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
    // Each entry is a function of its group and cell alone, written to its own slot: the same
    // grid for any thread count. Parallel over groups, and over a large group's rows of cells (a
    // floor-wide beam spans thousands of cells; it would otherwise run on one thread).
    CellFrame frame{lo, cellSize, halfDiag, subSize, subHalfDiag, m_sub[0], m_sub[0] * m_sub[1],
                    0,  0,        0,        0};
    for (uint32_t k = 0; k < m_subCount; ++k) {
        const uint32_t sx = k % m_sub[0], sy = (k / m_sub[0]) % m_sub[1];
        const uint64_t bit = uint64_t(1) << k;
        if (sx == 0) frame.firstX |= bit;
        if (sx + 1 == m_sub[0]) frame.lastX |= bit;
        if (sy == 0) frame.firstY |= bit;
        if (sy + 1 == m_sub[1]) frame.lastY |= bit;
    }
    tbb::parallel_for(
        tbb::blocked_range<uint32_t>(0, uint32_t(groups.size()), 1), [&](const auto& r) {
            for (uint32_t gi = r.begin(); gi != r.end(); ++gi)
                classifyGroup(groups[gi], &entryOf[firstEntry[gi]], frame, exhaustiveEdges);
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

uint64_t GroupGrid::subComponent(uint64_t seed, uint64_t decided, const CellFrame& f) const {
    uint64_t comp = seed;
    for (;;) {
        uint64_t grown = comp | ((comp & ~f.lastX) << 1) | ((comp & ~f.firstX) >> 1);
        if (m_sub[1] > 1)
            grown |= ((comp & ~f.lastY) << f.strideY) | ((comp & ~f.firstY) >> f.strideY);
        if (m_sub[2] > 1) grown |= (comp << f.strideZ) | (comp >> f.strideZ);
        grown &= decided;
        if (grown == comp) return comp;
        comp = grown;
    }
}

void GroupGrid::classifyGroup(const PhotonGroup& g, const uint32_t* entryOf, const CellFrame& f,
                              bool exhaustiveEdges) {
    if (g.boundary.kind() == GroupBoundary::Kind::Empty) return;
    const GridEdgeRuns edges(g.boundary.outline());
    const std::vector<Vec2f>& loop = edges.loop;
    if (loop.size() < 3) return;
    const BoundaryPlane& pl = g.boundary.plane();
    const float eps = g.boundary.tolerance();
    const float edgeTol = g.boundary.edgeTolerance();
    float reach = 0;
    for (size_t i = 0; i < loop.size(); ++i)
        reach = std::max(reach, std::sqrt(dot(loop[i], loop[i])));
    const float margin = 4 * std::max(edgeTol, 1e-5f * reach + eps) + 1e-5f * (f.halfDiag + reach);
    // How far a cell's (sub-cell's) points project from its centre's projection onto the group's
    // plane: the largest projected corner offset (a floor's cells project to their x-z square,
    // whatever their height).
    auto projectedHalf = [&](const Vec3f& size) {
        float m2 = 0;
        for (int k = 0; k < 8; ++k) {
            const Vec3f d((k & 1 ? 0.5f : -0.5f) * size.x, (k & 2 ? 0.5f : -0.5f) * size.y,
                          (k & 4 ? 0.5f : -0.5f) * size.z);
            const float dn = dot(d, pl.n);
            m2 = std::max(m2, dot(d, d) - dn * dn);
        }
        return std::sqrt(std::max(m2, 0.0f)) * (1 + 1e-5f);
    };
    const float cellHalf = std::min(f.halfDiag, projectedHalf(f.cellSize));
    const float subHalf = std::min(f.subHalfDiag, projectedHalf(f.subSize));
    const double reach2 = double(cellHalf + margin) * double(cellHalf + margin);
    int c0[3], c1[3];
    for (int a = 0; a < 3; ++a) {
        c0[a] = std::clamp(int((g.boxMin[a] - f.lo[a]) * m_gridInv[a]), 0, m_res[a] - 1);
        c1[a] = std::clamp(int((g.boxMax[a] - f.lo[a]) * m_gridInv[a]), 0, m_res[a] - 1);
    }
    const size_t nx = size_t(c1[0] - c0[0] + 1), ny = size_t(c1[1] - c0[1] + 1);
    const size_t rows = ny * size_t(c1[2] - c0[2] + 1);
    // Containment is constant along a segment that stays farther than the boundary test's
    // tolerances from the outline. Two neighbouring cells (sub-cells) whose centres lie farther
    // than their projected half diagonal plus the margin from every edge are joined by such a
    // segment (its points are within that half diagonal of one end), so the boundary test is
    // made once per run of such cells along a row and once per joined set of such sub-cells;
    // the scan of every edge tests each one, as the reference. Not for a disk, whose test is the
    // circle and whose outline the inscribed 16-gon.
    const bool join = !exhaustiveEdges && g.boundary.kind() != GroupBoundary::Kind::Disk;
    struct RowState {
        bool far = false, in = false; // the previous cell in the row
        double lb = -INFINITY;        // a lower bound on its centre's true distance to the outline
    };
    // Outside the outline, the distance changes by at most the step between two cells' projected
    // centres: along a row, a cell whose bound from the previous cell proves its computed distance
    // above cellHalf + margin is wholly outside (as the previous one was) without being measured.
    // The bounds allow 1e-5 relative for the distance's rounding and for the centres' float
    // coordinates, orders of magnitude beyond both.
    const double farCut = double(cellHalf + margin) * (1 + 2e-5);
    const double step = double(f.cellSize.x) * (1 + 1e-5);
    const double cellScale = 2.0 * double(maxComponent(f.cellSize));
    auto cell = [&](int x, int y, int z, size_t entry, std::vector<uint32_t>& near,
                    std::vector<double>& lb, RowState& row) {
        const Vec3f cmin =
            f.lo + Vec3f(float(x) * f.cellSize.x, float(y) * f.cellSize.y, float(z) * f.cellSize.z);
        if (join && row.far && !row.in) {
            const double slack = 1e-5 * (1.0 + maxComponent(vabs(cmin)) + cellScale);
            const double bound = row.lb - step - slack;
            if (bound > farCut) {
                m_cellInner[entry] = kOutside;
                row.lb = bound;
                return;
            }
        }
        const Vec2f q = pl.project(cmin + f.cellSize * 0.5f);
        // Distance to the outline, and the edges that come near the cell's disk.
        const float dist = float(std::sqrt(edges.nearest(q, reach2, near, lb, exhaustiveEdges)));
        row.lb = double(dist) * (1 - 1e-5);
        const bool far = dist > cellHalf + margin;
        const bool in = far && row.far && join ? row.in : g.boundary.contains2d(q);
        row.far = far, row.in = in;
        float cls = -1.0f;
        if (in && dist - cellHalf - margin >= 0)
            cls = dist - cellHalf - margin;
        else if (!in && dist > cellHalf + margin)
            cls = kOutside;
        m_cellInner[entry] = cls;
        if (cls != -1.0f) return;
        // Across: classify the sub-cells the same way, against the near edges only (an edge
        // farther than the cell's disk is farther than any sub-cell's). Both tests are monotone
        // in the distance, so the nearest edge passes one exactly when every edge does: an edge
        // failing both decides "across" without the boundary test. Away from the tests' common
        // threshold (relative 1e-4, far beyond float rounding) the squared distance alone
        // decides them; near it the distance is rounded as the tests round it.
        double qx[64], qy[64], nearest2[64]; // the sub-cells' projected centres (floats)
        auto centre = [&](uint32_t k) { return Vec2f(float(qx[k]), float(qy[k])); };
        for (uint32_t k = 0, sx = 0, sy = 0, sz = 0; k < m_subCount; ++k) {
            if (k > 0 && ++sx == m_sub[0]) // k = sx + m_sub[0] (sy + m_sub[1] sz), no division
                if (sx = 0; ++sy == m_sub[1]) sy = 0, ++sz;
            const Vec3f sc =
                cmin + Vec3f((float(sx) + 0.5f) * f.subSize.x, (float(sy) + 0.5f) * f.subSize.y,
                             (float(sz) + 0.5f) * f.subSize.z);
            const Vec2f qs = pl.project(sc);
            qx[k] = qs.x, qy[k] = qs.y, nearest2[k] = INFINITY;
        }
        if (exhaustiveEdges) // the reference: each point against each near edge, one at a time
            for (uint32_t k = 0; k < m_subCount; ++k)
                for (uint32_t i : near)
                    nearest2[k] =
                        std::min(nearest2[k],
                                 segmentDistance2(loop[i], loop[(i + 1) % loop.size()], centre(k)));
        else
            for (uint32_t i : near) edges.foldEdge(i, qx, qy, nearest2, m_subCount);
        uint64_t allInMask = 0, allOutMask = 0;
        const double tt = double(subHalf + margin) * double(subHalf + margin);
        const double passAll = tt * (1 + 1e-4), failAll = tt * (1 - 1e-4);
        for (uint32_t k = 0; k < m_subCount; ++k) {
            const double d2 = nearest2[k];
            bool allIn = true, allOut = true;
            if (d2 < failAll) {
                allIn = allOut = false;
            } else if (d2 <= passAll) {
                const float ds = float(std::sqrt(d2));
                allIn = ds - subHalf - margin >= 0;
                allOut = ds > subHalf + margin;
            }
            if (allIn) allInMask |= uint64_t(1) << k;
            if (allOut) allOutMask |= uint64_t(1) << k;
        }
        // One boundary test per joined set of decided sub-cells: the lowest sub-cell not yet
        // tested, at the centre of its set, decides the whole set.
        const uint64_t decided = allInMask | allOutMask;
        uint64_t inside = 0, untested = decided;
        while (untested != 0) {
            const int first = std::countr_zero(untested);
            const uint64_t seed = uint64_t(1) << first;
            const uint64_t joined = join ? subComponent(seed, decided, f) : seed;
            if (g.boundary.contains2d(centre(uint32_t(first)))) inside |= joined;
            untested &= ~joined;
        }
        m_subIn[entry] = inside & allInMask, m_subOut[entry] = ~inside & allOutMask;
    };
    auto rowRange = [&](size_t r0, size_t r1) {
        std::vector<uint32_t> near;
        std::vector<double> lb;
        for (size_t row = r0; row < r1; ++row) {
            const int y = c0[1] + int(row % ny), z = c0[2] + int(row / ny);
            RowState state;
            for (int x = c0[0]; x <= c1[0]; ++x)
                cell(x, y, z, entryOf[row * nx + size_t(x - c0[0])], near, lb, state);
        }
    };
    if (nx * rows >= 512 && rows > 1)
        tbb::parallel_for(tbb::blocked_range<size_t>(0, rows, 1),
                          [&](const auto& r) { rowRange(r.begin(), r.end()); });
    else
        rowRange(0, rows);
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

uint32_t GroupGrid::firstStruck(const GroupFilter& filter, const Vec3f& p, const Vec3f& n) const {
    uint32_t cell, sub = 0;
    if (m_cellStart.empty() || !cellOf(p, cell, &sub)) return UINT32_MAX;
    const uint64_t bit = uint64_t(1) << sub;
    const float pTol = GroupFilter::queryPlaneTolerance(p);
    GroupFilter::Tally unused;
    for (uint32_t e = m_cellStart[cell]; e < m_cellStart[cell + 1]; ++e) {
        const float in = m_cellInner[e];
        if (in < 0 && (m_subOut[e] & bit)) continue;
        const uint32_t gi = m_cellGroups[e];
        if (filter.acceptsAt(gi, p, n, pTol, unused, in >= 0 || (m_subIn[e] & bit))) return gi;
    }
    return UINT32_MAX;
}

bool GroupGrid::sameAs(const GroupGrid& o) const {
    auto same = [](const auto& a, const auto& b) {
        return a.size() == b.size() &&
               (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
    };
    return std::memcmp(&m_gridMin, &o.m_gridMin, sizeof m_gridMin) == 0 &&
           std::memcmp(&m_gridInv, &o.m_gridInv, sizeof m_gridInv) == 0 &&
           std::memcmp(m_res, o.m_res, sizeof m_res) == 0 &&
           std::memcmp(m_sub, o.m_sub, sizeof m_sub) == 0 && m_subCount == o.m_subCount &&
           same(m_cellStart, o.m_cellStart) && same(m_cellGroups, o.m_cellGroups) &&
           same(m_cellInner, o.m_cellInner) && same(m_subIn, o.m_subIn) &&
           same(m_subOut, o.m_subOut);
}

size_t GroupGrid::insideEntries() const {
    return size_t(
        std::count_if(m_cellInner.begin(), m_cellInner.end(), [](float d) { return d >= 0; }));
}

} // namespace gpm
