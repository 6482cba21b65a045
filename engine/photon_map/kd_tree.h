// The photon kd-tree: photons stored in tree order in one flat array (an implicit, median-split
// tree with small leaf buckets), k-nearest and radius queries. Read-only after build: thread-safe.
#pragma once

#include "engine/photon_map/photon.h"

#include <tbb/parallel_for.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace gpm {

// A query result: squared distance and the photon's slot in PhotonKdTree::photons().
struct PhotonNeighbor {
    float d2;
    uint32_t slot;
    bool operator<(const PhotonNeighbor& o) const { return d2 < o.d2; } // max-heap on d2
};

// Implicit tree over photons[0, n): a range [lo, hi) with more than leafSize photons is an inner
// node whose split photon sits at mid = lo + (hi - lo) / 2 (its axis in Photon::depthAxis); the
// children are [lo, mid) and [mid + 1, hi). No pointers, no node array: 0 bytes beyond the photons.
class PhotonKdTree {
public:
    static constexpr uint32_t kDefaultLeafSize = 16;

    PhotonKdTree() = default;
    // Takes the photons and reorders them into tree order (deterministic for a given input order;
    // large subtrees are built in parallel).
    explicit PhotonKdTree(std::vector<Photon> photons, uint32_t leafSize = kDefaultLeafSize) {
        build(std::move(photons), leafSize);
    }
    void build(std::vector<Photon> photons, uint32_t leafSize = kDefaultLeafSize);

    // Up to k nearest photons with d² <= maxDist2 (pass +inf for no cap), written to `out` as a
    // max-heap on d2 (out[0] is the farthest); returns the number found. Ties at the k-th distance
    // are broken by traversal order (deterministic).
    size_t nearest(const Vec3f& p, uint32_t k, float maxDist2,
                   std::vector<PhotonNeighbor>& out) const;
    // The same search over only the photons whose key passes keep(keys[slot]) (GPM: photons of
    // the struck groups in one shared tree, keyed by group); equals nearest() on the kept subset.
    // A leaf is read four keys at a time; a block of four rejected keys is stepped over without
    // reading its photons, which is common with one key's photons consecutive (sortLeaves).
    template <typename Keep>
    size_t nearestByKey(const Vec3f& p, uint32_t k, float maxDist2,
                        std::vector<PhotonNeighbor>& out, const uint32_t* keys, Keep&& keep) const;
    // Reorders the photons within every leaf bucket by less (stable; the tree stays valid, since
    // a leaf's photons are unordered): e.g. by group, for nearestByKey.
    template <typename Less> void sortLeaves(Less&& less);
    // All photons with d² <= radius2, unordered.
    size_t withinRadius(const Vec3f& p, float radius2, std::vector<PhotonNeighbor>& out) const;

    const std::vector<Photon>& photons() const { return m_photons; }
    const Photon& operator[](uint32_t slot) const { return m_photons[slot]; }
    size_t size() const { return m_photons.size(); }
    bool empty() const { return m_photons.empty(); }
    size_t bytes() const { return m_photons.size() * sizeof(Photon); }
    Vec3f boundsMin() const { return m_min; }
    Vec3f boundsMax() const { return m_max; }

private:
    std::vector<Photon> m_photons;
    uint32_t m_leafSize = kDefaultLeafSize;
    Vec3f m_min{0, 0, 0}, m_max{0, 0, 0};
};

// Bounded max-heap of the k best candidates in the caller's vector: filled unordered until k are
// held (then heapified once), then the farthest is replaced in one sift-down. This is about half
// the work of pop_heap + push_heap per accepted photon, the hot loop of every photon estimate.
struct KnnHeap {
    std::vector<PhotonNeighbor>& out;
    uint32_t k;
    float bound; // current acceptance radius²: the cap until full, then the farthest kept
    void offer(float d2, uint32_t slot) {
        if (d2 > bound) return;
        if (out.size() < k) {
            out.push_back({d2, slot});
            if (out.size() == k) {
                std::make_heap(out.begin(), out.end());
                bound = out.front().d2;
            }
            return;
        }
        if (!(d2 < out.front().d2)) return;
        // Sift the new candidate down from the root.
        PhotonNeighbor* a = out.data();
        const size_t n = out.size();
        size_t i = 0;
        for (;;) {
            size_t c = 2 * i + 1;
            if (c >= n) break;
            if (c + 1 < n && a[c].d2 < a[c + 1].d2) ++c;
            if (!(d2 < a[c].d2)) break;
            a[i] = a[c];
            i = c;
        }
        a[i] = {d2, slot};
        bound = a[0].d2;
    }
    // Keeps the max-heap contract when fewer than k were found.
    void finish() {
        if (out.size() < k) std::make_heap(out.begin(), out.end());
    }
};

// Squared distance in the order the searches sum it (dx² + dy² + dz²). Not lengthSquared(p - x):
// the same floats, but GCC compiles pm's nearest() with it to more instructions.
inline float distance2(const Vec3f& p, const Vec3f& x) {
    const float dx = p.x - x.x, dy = p.y - x.y, dz = p.z - x.z;
    return dx * dx + dy * dy + dz * dz;
}

#if defined(__SSE2__)
// Offers the lanes of `lanes` (bit l: photon i + l) among photons i..i+3 to the heap in order.
// The four distances are computed at once, each as distance2 sums it (the same IEEE products
// and sums, so the same bits), and only those within the bound at the block's start go on to
// offer(), which tests them against the bound as it shrinks. The offers and their order are the
// scalar loop's, so the heap ends the same; what goes is a distance test's mispredicted branch
// per photon.
inline void offerBlock(KnnHeap& heap, const Vec3f& p, const Photon* ph, uint32_t i,
                       unsigned lanes) {
    static_assert(sizeof(Photon) >= 16 && offsetof(Photon, position) == 0);
    // Each load takes a photon's x, y, z and 4 bytes of its power (discarded).
    __m128 x = _mm_loadu_ps(&ph[i].position.x), y = _mm_loadu_ps(&ph[i + 1].position.x);
    __m128 z = _mm_loadu_ps(&ph[i + 2].position.x), w = _mm_loadu_ps(&ph[i + 3].position.x);
    _MM_TRANSPOSE4_PS(x, y, z, w);
    const __m128 dx = _mm_sub_ps(_mm_set1_ps(p.x), x), dy = _mm_sub_ps(_mm_set1_ps(p.y), y);
    const __m128 dz = _mm_sub_ps(_mm_set1_ps(p.z), z);
    const __m128 d2 =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
    // !(d2 > bound), offer()'s own test.
    unsigned m = lanes & unsigned(_mm_movemask_ps(_mm_cmpngt_ps(d2, _mm_set1_ps(heap.bound))));
    if (m == 0) return;
    alignas(16) float v[4];
    _mm_store_ps(v, d2);
    do {
        const unsigned j = unsigned(__builtin_ctz(m));
        heap.offer(v[j], i + j);
        m &= m - 1;
    } while (m != 0);
}
#endif

// Offers photons [lo, hi) to the heap in order: four at a time where SSE2 is (offerBlock).
inline void offerRun(KnnHeap& heap, const Vec3f& p, const Photon* ph, uint32_t lo, uint32_t hi) {
    uint32_t i = lo;
#if defined(__SSE2__)
    for (; i + 4 <= hi; i += 4) offerBlock(heap, p, ph, i, 0xfu);
#endif
    for (; i < hi; ++i) heap.offer(distance2(p, ph[i].position), i);
}

template <typename Keep>
[[gnu::flatten]] size_t PhotonKdTree::nearestByKey(const Vec3f& p, uint32_t k, float maxDist2,
                                                   std::vector<PhotonNeighbor>& out,
                                                   const uint32_t* keys, Keep&& keep) const {
    out.clear();
    if (k == 0 || m_photons.empty()) return 0;
    KnnHeap heap{out, k, maxDist2};
    const float& bound = heap.bound;
    // The filter is written out where it is used (the split photon, the leaf), not wrapped in a
    // lambda, and the search is flattened (offerBlock and KnnHeap::offer inlined): GCC's inlining
    // of such a lambda and of offer into it flips with unrelated edits nearby, a call per photon
    // visited or kept. nearest() is flattened for the same reason.
    const Photon* ph = m_photons.data();
    struct Entry {
        uint32_t lo, hi;
        float planeD2;
    };
    Entry stack[64];
    int top = 0;
    stack[top++] = {0, uint32_t(m_photons.size()), 0.0f};
    while (top > 0) {
        Entry e = stack[--top];
        if (e.planeD2 > bound) continue;
        uint32_t lo = e.lo, hi = e.hi;
        while (hi - lo > m_leafSize) {
            uint32_t mid = lo + (hi - lo) / 2;
            const Photon& s = ph[mid];
            int axis = s.axis();
            float diff = (&p.x)[axis] - (&s.position.x)[axis];
            const float sd2 = distance2(p, s.position);
            if (!(sd2 > bound) && keep(keys[mid])) heap.offer(sd2, mid);
            float d2 = diff * diff;
            if (diff < 0) {
                if (d2 <= bound) stack[top++] = {mid + 1, hi, d2};
                hi = mid;
            } else {
                if (d2 <= bound) stack[top++] = {lo, mid, d2};
                lo = mid + 1;
            }
        }
        // The leaf four photons at a time: the kept lanes from the keys (read in order, 4 bytes
        // a photon; the runs of one key, sortLeaves, average under three photons here, too
        // short to step over), the photons (32 bytes) only for a block with a kept lane.
        uint32_t i = lo;
#if defined(__SSE2__)
        for (; i + 4 <= hi; i += 4) {
            const unsigned lanes = unsigned(keep(keys[i])) | unsigned(keep(keys[i + 1])) << 1 |
                                   unsigned(keep(keys[i + 2])) << 2 |
                                   unsigned(keep(keys[i + 3])) << 3;
            if (lanes != 0) offerBlock(heap, p, ph, i, lanes);
        }
#endif
        for (; i < hi; ++i)
            if (keep(keys[i])) heap.offer(distance2(p, ph[i].position), i);
    }
    heap.finish();
    return out.size();
}

template <typename Less> void PhotonKdTree::sortLeaves(Less&& less) {
    struct Range {
        uint32_t lo, hi;
    };
    // The implicit tree's ranges, walked depth first; its leaves are the ranges of at most
    // m_leafSize photons. Leaves are disjoint, so they are sorted in parallel (the same order
    // for any thread count).
    std::vector<Range> leaves, pending{{0, uint32_t(m_photons.size())}};
    while (!pending.empty()) {
        const Range r = pending.back();
        pending.pop_back();
        if (r.hi - r.lo <= m_leafSize) {
            leaves.push_back(r);
            continue;
        }
        const uint32_t mid = r.lo + (r.hi - r.lo) / 2;
        pending.push_back({r.lo, mid}), pending.push_back({mid + 1, r.hi});
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 256), [&](const auto& b) {
        for (size_t i = b.begin(); i != b.end(); ++i)
            std::stable_sort(m_photons.begin() + leaves[i].lo, m_photons.begin() + leaves[i].hi,
                             less);
    });
}

} // namespace gpm
