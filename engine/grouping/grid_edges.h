// A group outline's edges for the grid's classification (GroupGrid::build): the distance from a
// point to the outline, the edges near it, and the distances of many points to one edge, each in
// the same bits as the plain segment distance (the exhaustive reference).
#pragma once

#include "core/math.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace gpm::grid_edges {

// Squared distance from q to the segment a-b (double: the grid's margins are tiny).
inline double segmentDistance2(Vec2f a, Vec2f b, Vec2f q) {
    double ex = double(b.x) - a.x, ey = double(b.y) - a.y;
    double wx = double(q.x) - a.x, wy = double(q.y) - a.y;
    double ee = ex * ex + ey * ey;
    double t = ee > 0 ? std::clamp((wx * ex + wy * ey) / ee, 0.0, 1.0) : 0.0;
    double dx = wx - t * ex, dy = wy - t * ey;
    return dx * dx + dy * dy;
}

#if defined(__SSE2__)
// Two of segmentDistance2's squared distances at once, from w = q - a and the edge e = b - a with
// ee = |e|²: the segment's clamps as masks (a degenerate edge, ee not > 0, clamps to t = 0), the
// same IEEE operations as the scalar form and so the same bits (x86-64 always has SSE2, and
// there is no FMA to contract them into).
inline __m128d segmentDistance2x2(__m128d wx, __m128d wy, __m128d ex, __m128d ey, __m128d ee) {
    const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0);
    const __m128d num = _mm_add_pd(_mm_mul_pd(wx, ex), _mm_mul_pd(wy, ey));
    const __m128d low = _mm_or_pd(_mm_cmpngt_pd(ee, zero), _mm_cmple_pd(num, zero));
    const __m128d high = _mm_andnot_pd(low, _mm_cmpge_pd(num, ee));
    __m128d t = _mm_andnot_pd(low, _mm_div_pd(num, ee));
    t = _mm_or_pd(_mm_and_pd(high, one), _mm_andnot_pd(high, t));
    const __m128d dx = _mm_sub_pd(wx, _mm_mul_pd(t, ex));
    const __m128d dy = _mm_sub_pd(wy, _mm_mul_pd(t, ey));
    return _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy));
}
#endif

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
    // nearest2[k] = min(nearest2[k], edge2(i, {qx[k], qy[k]})) for k < n: two points at a time.
    void foldEdge(size_t i, const double* qx, const double* qy, double* nearest2, size_t n) const {
        const Edge e = edges[i];
        size_t k = 0;
#if defined(__SSE2__)
        const __m128d ax = _mm_set1_pd(e.ax), ay = _mm_set1_pd(e.ay);
        const __m128d ex = _mm_set1_pd(e.ex), ey = _mm_set1_pd(e.ey), ee = _mm_set1_pd(e.ee);
        for (; k + 2 <= n; k += 2) {
            const __m128d d2 = segmentDistance2x2(_mm_sub_pd(_mm_loadu_pd(qx + k), ax),
                                                  _mm_sub_pd(_mm_loadu_pd(qy + k), ay), ex, ey, ee);
            _mm_storeu_pd(nearest2 + k, _mm_min_pd(d2, _mm_loadu_pd(nearest2 + k)));
        }
#endif
        for (; k < n; ++k) {
            const double d2 = edge2(i, Vec2f(float(qx[k]), float(qy[k])));
            nearest2[k] = d2 < nearest2[k] ? d2 : nearest2[k];
        }
    }
    // d2[j] = edge2(i, q) for the edges i of run r (j = i - first edge), returning how many: two
    // edges at a time. Branchless: which clamp an edge takes is data dependent, so edge2's
    // branches mispredict.
    size_t runDistances2(size_t r, Vec2f q, double* d2) const {
        const size_t i0 = r * kGridEdgeRun, i1 = std::min(edges.size(), i0 + kGridEdgeRun);
        size_t i = i0;
#if defined(__SSE2__)
        const __m128d px = _mm_set1_pd(q.x), py = _mm_set1_pd(q.y);
        for (; i + 2 <= i1; i += 2) {
            const Edge &e0 = edges[i], &e1 = edges[i + 1];
            _mm_storeu_pd(d2 + (i - i0),
                          segmentDistance2x2(_mm_sub_pd(px, _mm_set_pd(e1.ax, e0.ax)),
                                             _mm_sub_pd(py, _mm_set_pd(e1.ay, e0.ay)),
                                             _mm_set_pd(e1.ex, e0.ex), _mm_set_pd(e1.ey, e0.ey),
                                             _mm_set_pd(e1.ee, e0.ee)));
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

} // namespace gpm::grid_edges
