// Build and queries of the implicit photon kd-tree (see kd_tree.h for the layout).
#include "engine/photon_map/kd_tree.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <limits>

namespace gpm {

namespace {

inline float coord(const Vec3f& v, int axis) {
    return (&v.x)[axis];
}

// Subtrees above this size are split across TBB tasks; below it the task overhead dominates.
constexpr uint32_t kParallelBuildSize = 1u << 15;

void buildRange(Photon* ph, uint32_t lo, uint32_t hi, uint32_t leafSize) {
    if (hi - lo <= leafSize) {
        for (uint32_t i = lo; i < hi; ++i) ph[i].setAxis(3);
        return;
    }
    Vec3f mn(std::numeric_limits<float>::max()), mx(-std::numeric_limits<float>::max());
    for (uint32_t i = lo; i < hi; ++i) {
        mn = vmin(mn, ph[i].position);
        mx = vmax(mx, ph[i].position);
    }
    Vec3f ext = mx - mn;
    int axis = (ext.x >= ext.y && ext.x >= ext.z) ? 0 : (ext.y >= ext.z ? 1 : 2);
    uint32_t mid = lo + (hi - lo) / 2;
    std::nth_element(ph + lo, ph + mid, ph + hi, [axis](const Photon& a, const Photon& b) {
        return coord(a.position, axis) < coord(b.position, axis);
    });
    ph[mid].setAxis(axis);
    if (hi - lo > kParallelBuildSize) {
        tbb::parallel_invoke([&] { buildRange(ph, lo, mid, leafSize); },
                             [&] { buildRange(ph, mid + 1, hi, leafSize); });
    } else {
        buildRange(ph, lo, mid, leafSize);
        buildRange(ph, mid + 1, hi, leafSize);
    }
}

struct StackEntry {
    uint32_t lo, hi;
    float planeD2;
};

} // namespace

void PhotonKdTree::build(std::vector<Photon> photons, uint32_t leafSize) {
    m_photons = std::move(photons);
    m_leafSize = std::max<uint32_t>(1, leafSize);
    m_min = m_max = Vec3f(0, 0, 0);
    if (m_photons.empty()) return;
    m_min = Vec3f(std::numeric_limits<float>::max());
    m_max = Vec3f(-std::numeric_limits<float>::max());
    for (const Photon& p : m_photons) {
        m_min = vmin(m_min, p.position);
        m_max = vmax(m_max, p.position);
    }
    buildRange(m_photons.data(), 0, uint32_t(m_photons.size()), m_leafSize);
}

[[gnu::flatten]] size_t PhotonKdTree::nearest(const Vec3f& p, uint32_t k, float maxDist2,
                                              std::vector<PhotonNeighbor>& out) const {
    out.clear();
    if (k == 0 || m_photons.empty()) return 0;
    KnnHeap heap{out, k, maxDist2};
    const Photon* ph = m_photons.data();
    StackEntry stack[64];
    int top = 0;
    stack[top++] = {0, uint32_t(m_photons.size()), 0.0f};
    while (top > 0) {
        StackEntry e = stack[--top];
        if (e.planeD2 > heap.bound) continue;
        uint32_t lo = e.lo, hi = e.hi;
        while (hi - lo > m_leafSize) {
            uint32_t mid = lo + (hi - lo) / 2;
            const Photon& s = ph[mid];
            int axis = s.axis();
            float diff = coord(p, axis) - coord(s.position, axis);
            heap.offer(distance2(p, s.position), mid);
            float d2 = diff * diff;
            if (diff < 0) {
                if (d2 <= heap.bound) stack[top++] = {mid + 1, hi, d2};
                hi = mid;
            } else {
                if (d2 <= heap.bound) stack[top++] = {lo, mid, d2};
                lo = mid + 1;
            }
        }
        offerRun(heap, p, ph, lo, hi);
    }
    heap.finish();
    return out.size();
}

size_t PhotonKdTree::withinRadius(const Vec3f& p, float radius2,
                                  std::vector<PhotonNeighbor>& out) const {
    out.clear();
    if (m_photons.empty()) return 0;
    const Photon* ph = m_photons.data();
    StackEntry stack[64];
    int top = 0;
    stack[top++] = {0, uint32_t(m_photons.size()), 0.0f};
    while (top > 0) {
        StackEntry e = stack[--top];
        uint32_t lo = e.lo, hi = e.hi;
        while (hi - lo > m_leafSize) {
            uint32_t mid = lo + (hi - lo) / 2;
            const Photon& s = ph[mid];
            int axis = s.axis();
            float diff = coord(p, axis) - coord(s.position, axis);
            float d2s = distance2(p, s.position);
            if (d2s <= radius2) out.push_back({d2s, mid});
            float d2 = diff * diff;
            if (diff < 0) {
                if (d2 <= radius2) stack[top++] = {mid + 1, hi, d2};
                hi = mid;
            } else {
                if (d2 <= radius2) stack[top++] = {lo, mid, d2};
                lo = mid + 1;
            }
        }
        for (uint32_t i = lo; i < hi; ++i) {
            float d2s = distance2(p, ph[i].position);
            if (d2s <= radius2) out.push_back({d2s, i});
        }
    }
    return out.size();
}

} // namespace gpm
