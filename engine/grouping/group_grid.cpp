// The render path's group index: a uniform grid over the groups' accept boxes, each entry
// classified as wholly inside, wholly outside (dropped) or across its group's boundary.
#include "engine/grouping/grid_edges.h"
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

using grid_edges::GridEdgeRuns;
using grid_edges::segmentDistance2;

namespace {
// v resized to n with every element set to value, in parallel blocks: the array's pages are
// faulted in on every core (a zeroing resize would fault them in on one; tens of MB here).
template <typename T> void parallelAssign(DefaultInitVector<T>& v, size_t n, const T& value) {
    v.clear();
    v.resize(n);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, size_t(1) << 16), [&](const auto& r) {
        std::fill(v.data() + r.begin(), v.data() + r.end(), value);
    });
}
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
    // Touched in parallel first, so the serial fill below does not fault their pages in.
    parallelAssign(m_cellGroups, m_cellStart[cells], 0u);
    // Each group's entries in the order its box's cells are visited (x fastest), so the
    // classification finds a cell's entry without searching the cell's list.
    std::vector<uint32_t> fill(m_cellStart.begin(), m_cellStart.end() - 1);
    DefaultInitVector<uint32_t> entryOf;
    parallelAssign(entryOf, m_cellGroups.size(), 0u);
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
    parallelAssign(m_cellInner, m_cellGroups.size(), -1.0f);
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
    parallelAssign(m_subIn, m_cellGroups.size(), uint64_t(0));
    parallelAssign(m_subOut, m_cellGroups.size(), uint64_t(0));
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
    // Drop the wholly-outside entries (lists stay ascending), into new arrays of the kept size:
    // blocks of cells count their kept entries, then copy them to their place, in parallel.
    constexpr size_t kBlock = 1024;
    const size_t blocks = (cells + kBlock - 1) / kBlock;
    std::vector<size_t> blockStart(blocks + 1, 0);
    tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
        size_t kept = 0;
        for (size_t i = m_cellStart[b * kBlock]; i < m_cellStart[std::min(cells, (b + 1) * kBlock)];
             ++i)
            kept += m_cellInner[i] != kOutside;
        blockStart[b + 1] = kept;
    });
    for (size_t b = 0; b < blocks; ++b) blockStart[b + 1] += blockStart[b];
    const size_t kept = blockStart[blocks];
    DefaultInitVector<uint32_t> groupsOut(kept);
    DefaultInitVector<float> innerOut(kept);
    DefaultInitVector<uint64_t> subInOut(kept), subOutOut(kept);
    std::vector<uint32_t> startOut(cells + 1);
    tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
        size_t w = blockStart[b];
        for (size_t c = b * kBlock; c < std::min(cells, (b + 1) * kBlock); ++c) {
            startOut[c] = uint32_t(w);
            for (size_t i = m_cellStart[c]; i < m_cellStart[c + 1]; ++i)
                if (m_cellInner[i] != kOutside) {
                    groupsOut[w] = m_cellGroups[i], innerOut[w] = m_cellInner[i];
                    subInOut[w] = m_subIn[i], subOutOut[w] = m_subOut[i];
                    ++w;
                }
        }
    });
    startOut[cells] = uint32_t(kept);
    m_cellStart.swap(startOut);
    m_cellGroups.swap(groupsOut), m_cellInner.swap(innerOut);
    m_subIn.swap(subInOut), m_subOut.swap(subOutOut);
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
    // Sub-cell k's centre less its cell's corner, per axis.
    float subOff[3][64];
    for (uint32_t k = 0, sx = 0, sy = 0, sz = 0; k < m_subCount; ++k) {
        if (k > 0 && ++sx == m_sub[0]) // k = sx + m_sub[0] (sy + m_sub[1] sz), no division
            if (sx = 0; ++sy == m_sub[1]) sy = 0, ++sz;
        subOff[0][k] = (float(sx) + 0.5f) * f.subSize.x;
        subOff[1][k] = (float(sy) + 0.5f) * f.subSize.y;
        subOff[2][k] = (float(sz) + 0.5f) * f.subSize.z;
    }
    struct RowState {
        bool far = false, in = false; // the previous cell in the row
        double lb = -INFINITY;        // a lower bound on its centre's true distance to the outline
    };
    // Along a row, the distance to the outline changes by at most the step between two cells'
    // projected centres: after a far outside cell, a cell whose bound from it proves its computed
    // distance above cellHalf + margin is wholly outside too, without being measured.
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
        uint32_t k = 0;
#if defined(__SSE2__)
        // Four sub-cells at a time: the scalar loop's float operations in its order, so the
        // same bits (x86-64 evaluates float in single precision either way).
        {
            const __m128 lx = _mm_set1_ps(cmin.x), ly = _mm_set1_ps(cmin.y),
                         lz = _mm_set1_ps(cmin.z);
            const __m128 gx = _mm_set1_ps(pl.origin.x), gy = _mm_set1_ps(pl.origin.y),
                         gz = _mm_set1_ps(pl.origin.z);
            const __m128 ux = _mm_set1_ps(pl.u.x), uy = _mm_set1_ps(pl.u.y),
                         uz = _mm_set1_ps(pl.u.z);
            const __m128 vx = _mm_set1_ps(pl.v.x), vy = _mm_set1_ps(pl.v.y),
                         vz = _mm_set1_ps(pl.v.z);
            for (; k + 4 <= m_subCount; k += 4) {
                const __m128 dx = _mm_sub_ps(_mm_add_ps(lx, _mm_loadu_ps(subOff[0] + k)), gx);
                const __m128 dy = _mm_sub_ps(_mm_add_ps(ly, _mm_loadu_ps(subOff[1] + k)), gy);
                const __m128 dz = _mm_sub_ps(_mm_add_ps(lz, _mm_loadu_ps(subOff[2] + k)), gz);
                const __m128 pu = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, ux), _mm_mul_ps(dy, uy)),
                                             _mm_mul_ps(dz, uz));
                const __m128 pv = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, vx), _mm_mul_ps(dy, vy)),
                                             _mm_mul_ps(dz, vz));
                _mm_storeu_pd(qx + k, _mm_cvtps_pd(pu));
                _mm_storeu_pd(qx + k + 2, _mm_cvtps_pd(_mm_movehl_ps(pu, pu)));
                _mm_storeu_pd(qy + k, _mm_cvtps_pd(pv));
                _mm_storeu_pd(qy + k + 2, _mm_cvtps_pd(_mm_movehl_ps(pv, pv)));
            }
        }
#endif
        for (; k < m_subCount; ++k) {
            const Vec2f qs = pl.project(cmin + Vec3f(subOff[0][k], subOff[1][k], subOff[2][k]));
            qx[k] = qs.x, qy[k] = qs.y;
        }
        std::fill(nearest2, nearest2 + m_subCount, INFINITY);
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

bool GroupGrid::cellEntries(const Vec3f& p, uint32_t& e0, uint32_t& e1, uint64_t& subBit) const {
    uint32_t cell, sub = 0;
    if (m_cellStart.empty() || !cellOf(p, cell, &sub)) return false;
    e0 = m_cellStart[cell], e1 = m_cellStart[cell + 1];
    subBit = uint64_t(1) << sub;
    return true;
}

inline bool GroupGrid::entryStruck(const GroupFilter& filter, uint32_t e, uint64_t subBit,
                                   const Vec3f& p, const Vec3f& n, float pTol,
                                   GroupFilter::Tally& tally) const {
    // An "across" entry whose sub-cell holding p is wholly outside: never struck here. Tested
    // first, from the entry arrays read in order: the group's header (sphere, plane) is a cache
    // miss, and on the brilliant floor most rejections are these.
    const float in = m_cellInner[e];
    if (in < 0 && (m_subOut[e] & subBit)) return false;
    return filter.acceptsAt(m_cellGroups[e], p, n, pTol, tally, in >= 0 || (m_subIn[e] & subBit));
}

void GroupGrid::struckGroups(const GroupFilter& filter, const Vec3f& p, const Vec3f& n,
                             std::vector<uint32_t>& out, GroupQueryCounters* counters,
                             float* maxInner, uint32_t* innerGroup,
                             std::vector<float>* inners) const {
    out.clear();
    if (inners) inners->clear();
    uint32_t e0 = 0, e1 = 0;
    uint64_t bit = 0;
    GroupFilter::Tally tally;
    float inner = 0;
    uint32_t innerG = UINT32_MAX; // deepest by the cell's inner distance; else any struck group
    if (cellEntries(p, e0, e1, bit)) {
        // The lists are written through raw pointers into storage sized for the whole cell, and
        // the tests are inlined with the query's share of the plane tolerance computed once (the
        // same floats as accepts()): push_back's checks and calls would be a large share of the
        // loop.
        out.resize(e1 - e0);
        if (inners) inners->resize(e1 - e0);
        uint32_t* o = out.data();
        float* oi = inners ? inners->data() : nullptr;
        size_t m = 0;
        const float pTol = GroupFilter::queryPlaneTolerance(p);
        for (uint32_t e = e0; e < e1; ++e) {
            if (!entryStruck(filter, e, bit, p, n, pTol, tally)) continue;
            const uint32_t gi = m_cellGroups[e]; // ascending lists
            const float in = m_cellInner[e];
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
    GroupFilter::count(counters, tally, e1 - e0, out.size());
}

uint32_t GroupGrid::firstStruck(const GroupFilter& filter, const Vec3f& p, const Vec3f& n) const {
    uint32_t e0 = 0, e1 = 0;
    uint64_t bit = 0;
    if (!cellEntries(p, e0, e1, bit)) return UINT32_MAX;
    const float pTol = GroupFilter::queryPlaneTolerance(p);
    GroupFilter::Tally unused;
    for (uint32_t e = e0; e < e1; ++e)
        if (entryStruck(filter, e, bit, p, n, pTol, unused)) return m_cellGroups[e];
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
