// Which groups' boundaries hold a point: one valid group's record (PhotonGroup), the acceptance
// test of 4.5.2 every index shares (GroupFilter: bounding sphere, surface side, boundary), the
// GroupIndex concept, and its three implementations: the render path's grid (GroupGrid,
// group_grid.cpp), the dissertation's kd-tree over the group centres (GroupCentreTree) and a scan
// over every group (GroupScan, the reference; group_index.cpp). All three return the same groups
// (tests/grouping/group_index_test.cpp). A compile-time interface: the render path calls the grid
// directly, with no virtual call in its hot loop.
#pragma once

#include "core/default_init.h"
#include "engine/grouping/boundary.h"
#include "engine/photon_map/kd_tree.h"

#include <array>
#include <concepts>
#include <cstdint>
#include <span>
#include <vector>

namespace gpm {

// One valid group.
struct PhotonGroup {
    Vec3f center{0, 0, 0}; // bounding sphere
    float radius = 0;
    Vec3f normal{0, 0, 1};    // the photons' average oriented normal (lit side)
    uint32_t sourceGroup = 0; // index in the Clustering
    GroupBoundary boundary;
    PhotonKdTree tree;
    // A box holding every point the group accepts (sphere, plane slab and boundary), for the grid.
    Vec3f boxMin{0, 0, 0}, boxMax{0, 0, 0};
    // The boundary's area moments in its plane's coordinates (about C), for the exact kernel
    // share of a disk holding the whole boundary: ∫1, ∫x, ∫y, ∫x², ∫xy, ∫y², ∫|y|²x, ∫|y|²y,
    // ∫|y|⁴; and the largest distance of an outline vertex from C.
    double moments[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    float outlineReach = 0;
    // Its photons' relative power summed (RGB; absorbed noise included), and a small group's
    // flat estimate flux / moments[0] (0 without an area), made once at build.
    Vec3d flux{0, 0, 0};
    Vec3f flat{0, 0, 0};
};

// Sets g.boxMin/boxMax: the boundary's outline lifted to 3-D, grown by the plane tolerance and by
// a margin covering the boundary test's own tolerances, then clipped to the sphere's box.
void setAcceptBox(PhotonGroup& g, float planeTolerance);

// Per-query work, summed over queries: each query context counts into its own block and adds it
// to its map when it ends (GroupedPhotonMap::counters).
struct GroupQueryCounters {
    uint64_t queries = 0, nodesVisited = 0, sphereTests = 0, sideRejects = 0, boundaryTests = 0,
             groupsStruck = 0;
    // Coverage normalisation: estimates corrected, and the sum of their coverage (in 1e-6 units).
    uint64_t coverageQueries = 0, coverageMicros = 0, coverageClamped = 0;
    // Lambertian estimates: large struck groups, and those whose side test was proven for all
    // their photons (no direction decoded, GroupedPhotonMap's m_minCosIn).
    uint64_t sideGroups = 0, sideProven = 0;
    GroupQueryCounters& operator+=(const GroupQueryCounters& o);
};

// The sphere, side and boundary tests of 4.5.2 for every group, over what the hot tests read.
class GroupFilter {
public:
    // The groups must outlive the filter and stay where they are (it keeps a pointer to them).
    // minNormalCos, planeTolerance: GroupMapSettings'.
    void build(std::span<const PhotonGroup> groups, float planeTolerance, float minNormalCos);
    // One query's test counts (summed locally, added to the counters once per query).
    struct Tally {
        uint64_t sphere = 0, side = 0, boundary = 0;
    };
    // The query's share of the plane tolerance (computed once per query).
    static float queryPlaneTolerance(const Vec3f& p) { return 1e-5f * (1 + maxComponent(vabs(p))); }
    // Whether group g accepts (p, n). skipBoundary: the caller knows p's projection is inside the
    // boundary (a fully-inside grid cell).
    inline bool acceptsAt(uint32_t g, const Vec3f& p, const Vec3f& n, float pTol, Tally& tally,
                          bool skipBoundary) const;
    bool accepts(uint32_t g, const Vec3f& p, const Vec3f& n) const {
        Tally unused;
        return acceptsAt(g, p, n, queryPlaneTolerance(p), unused, false);
    }
    // Adds one query (its tests, the index entries it visited, the groups it struck) to counters.
    static void count(GroupQueryCounters* counters, const Tally& t, uint64_t visited,
                      size_t struck);

    // What the hot tests read of a group: half a cache line (PhotonGroup spans six). The box is
    // left out: it only filtered, and every point the tests accept lies in it.
    struct alignas(32) Header {
        Vec3f center;
        float radius; // bounding sphere
        Vec3f normal;
        float planeD; // dot(plane origin, normal)
    };
    const Header& header(uint32_t g) const { return m_hdr[g]; }
    const PhotonGroup& group(uint32_t g) const { return m_groups[g]; }
    size_t size() const { return m_hdr.size(); }
    size_t memoryBytes() const { return m_hdr.capacity() * sizeof(Header); }

private:
    std::vector<Header> m_hdr;
    const PhotonGroup* m_groups = nullptr;
    float m_planeTolerance = 0, m_minNormalCos = 0;
};

// A group index: fills `out` with the groups whose sphere, side and boundary accept (p, n), in
// ascending order, and counts the query into *counters when counters is not null.
template <typename Index>
concept GroupIndex = requires(const Index& index, const GroupFilter& filter, const Vec3f& p,
                              std::vector<uint32_t>& out, GroupQueryCounters* counters) {
    { index.struckGroups(filter, p, p, out, counters) } -> std::same_as<void>;
};

// The render path's index: a uniform grid over the groups' accept boxes; cell c lists (in
// ascending order) the groups whose box overlaps it. An empty cell answers "no group" at once,
// and each entry knows whether its cell lies wholly inside the group's boundary.
class GroupGrid {
public:
    // About cellsPerGroup cells per group (finer cells hold fewer groups' entries, more of them
    // wholly inside). Reads the groups' boxes (setAcceptBox), boundaries and photon counts.
    // Parallel, the same grid for any thread count. exhaustiveEdges: classify each entry against
    // every outline edge instead of skipping runs of far edges (the reference; the same grid).
    void build(std::span<const PhotonGroup> groups, uint32_t cellsPerGroup,
               bool exhaustiveEdges = false);
    // Bit for bit the same cells, entries, classifications and sub-cell masks.
    bool sameAs(const GroupGrid& o) const;
    // The GroupIndex query. It may also return, in *maxInner, the largest distance by which p is
    // known to lie inside a struck group's boundary (from the per-cell classification; 0 if none;
    // a kernel disk of smaller radius is then wholly covered), in *innerGroup the group p lies
    // deepest inside by that classification (else any struck group), and per struck group in
    // *inners how far p lies inside it (< 0: not proven).
    void struckGroups(const GroupFilter& filter, const Vec3f& p, const Vec3f& n,
                      std::vector<uint32_t>& out, GroupQueryCounters* counters,
                      float* maxInner = nullptr, uint32_t* innerGroup = nullptr,
                      std::vector<float>* inners = nullptr) const;
    // The lowest group struckGroups would return, or UINT32_MAX: the lists are ascending, so
    // the scan stops at the first group that accepts (absorbing a noise photon needs no more).
    uint32_t firstStruck(const GroupFilter& filter, const Vec3f& p, const Vec3f& n) const;

    size_t cells() const { return m_cellStart.empty() ? 0 : m_cellStart.size() - 1; }
    size_t entries() const { return m_cellGroups.size(); }
    // Entries whose cell lies wholly inside the group's boundary (no boundary test needed).
    size_t insideEntries() const;
    // Sub-cells per cell along x, y, z (for "across" entries' masks).
    std::array<uint32_t, 3> subcells() const { return {m_sub[0], m_sub[1], m_sub[2]}; }
    Vec3f cellSize() const {
        return {m_gridInv.x > 0 ? 1 / m_gridInv.x : 0, m_gridInv.y > 0 ? 1 / m_gridInv.y : 0,
                m_gridInv.z > 0 ? 1 / m_gridInv.z : 0};
    }
    size_t memoryBytes() const {
        return (m_cellStart.capacity() + m_cellGroups.capacity() + m_cellInner.capacity()) * 4 +
               (m_subIn.capacity() + m_subOut.capacity()) * 8;
    }

private:
    // The cell holding p and (optionally) p's sub-cell index within it.
    bool cellOf(const Vec3f& p, uint32_t& cell, uint32_t* sub = nullptr) const;
    // The entries [e0, e1) of p's cell and the bit of p's sub-cell; false outside the grid.
    bool cellEntries(const Vec3f& p, uint32_t& e0, uint32_t& e1, uint64_t& subBit) const;
    // Whether entry e's group accepts (p, n), skipping the boundary test where the entry's
    // classification decides it (the queries' shared test; pTol: queryPlaneTolerance(p)).
    bool entryStruck(const GroupFilter& filter, uint32_t e, uint64_t subBit, const Vec3f& p,
                     const Vec3f& n, float pTol, GroupFilter::Tally& tally) const;
    // The grid's origin and cell sizes, as build() classifies with them.
    struct CellFrame {
        Vec3f lo, cellSize;
        float halfDiag;
        Vec3f subSize;
        float subHalfDiag;
        // The sub-cells' neighbour steps as bit shifts, and the bits of the first and last
        // sub-cell along x and y (no neighbour beyond them).
        uint32_t strideY, strideZ;
        uint64_t firstX, lastX, firstY, lastY;
    };
    // The decided sub-cells (bits of `decided`) joined to `seed` through face neighbours.
    uint64_t subComponent(uint64_t seed, uint64_t decided, const CellFrame& f) const;
    // Classifies a group's entries (m_cellInner, m_subIn, m_subOut), given in entryOf in its
    // box's cell order (x fastest, then y, then z); parallel over its rows of cells when it
    // spans many.
    void classifyGroup(const PhotonGroup& g, const uint32_t* entryOf, const CellFrame& f,
                       bool exhaustiveEdges);
    static constexpr float kOutside = -2.0f; // an entry's class while building: wholly outside
    Vec3f m_gridMin{0, 0, 0}, m_gridInv{0, 0, 0};
    int m_res[3] = {0, 0, 0};
    // Cell c's entries: m_cellGroups[m_cellStart[c] .. m_cellStart[c+1]).
    // The large per-entry arrays are filled in parallel (DefaultInitVector: their pages are first
    // touched there, not by a zeroing resize on one thread).
    std::vector<uint32_t> m_cellStart;
    DefaultInitVector<uint32_t> m_cellGroups;
    // Per entry: how far inside its group's boundary every point of the cell projects (the
    // distance from the projected cell centre to the outline minus the cell's projected half
    // diagonal), or -1 where the cell is not wholly inside. A point in a cell with inner >= 0
    // needs no boundary test, and a kernel disk of radius <= inner needs no coverage test.
    DefaultInitVector<float> m_cellInner;
    // For "across" entries, the sub-cells (m_sub per axis) wholly inside / wholly outside the
    // boundary, one bit each: a point in such a sub-cell needs no boundary test either.
    DefaultInitVector<uint64_t> m_subIn, m_subOut;
    uint32_t m_sub[3] = {1, 1, 1}, m_subCount = 1;
};

// The dissertation's first layer (4.5.2): an implicit kd-tree over the group centres (median
// split; node i at m_nodes[i], children of [lo, hi) at [lo, mid) and [mid+1, hi)). The
// dissertation queries it with the largest bounding radius everywhere; each node also keeps its
// subtree's largest radius, so a subtree of small groups is skipped even when one group elsewhere
// is huge (same result, fewer nodes).
class GroupCentreTree {
public:
    void build(std::span<const PhotonGroup> groups);
    void struckGroups(const GroupFilter& filter, const Vec3f& p, const Vec3f& n,
                      std::vector<uint32_t>& out, GroupQueryCounters* counters) const;
    size_t nodes() const { return m_nodes.size(); }
    size_t memoryBytes() const { return m_nodes.capacity() * sizeof(Node); }

private:
    struct Node {
        Vec3f p;
        float radius;    // this group's bounding radius
        float subRadius; // the largest bounding radius in this node's subtree (pruning)
        uint32_t group;
        uint8_t axis;
    };
    float buildNodes(size_t lo, size_t hi, int depth);
    std::vector<Node> m_nodes;
};

// Every group tested in turn with the same filter: the reference the other two are checked
// against.
class GroupScan {
public:
    void struckGroups(const GroupFilter& filter, const Vec3f& p, const Vec3f& n,
                      std::vector<uint32_t>& out, GroupQueryCounters* counters) const;
};

static_assert(GroupIndex<GroupGrid> && GroupIndex<GroupCentreTree> && GroupIndex<GroupScan>);

// The sphere, side and boundary tests of one group (4.5.2), inlined into the indexes' loops.
inline bool GroupFilter::acceptsAt(uint32_t gi, const Vec3f& p, const Vec3f& n, float pTol,
                                   Tally& tally, bool skipBoundary) const {
    const Header& h = m_hdr[gi];
    // 1. the bounding sphere
    if (lengthSquared(p - h.center) > h.radius * h.radius) return false;
    ++tally.sphere;
    // 2. the surface side: same orientation and on the group's plane (no leak through a wall);
    // the plane's tolerance is planeTolerance x radius plus the query's float scale
    const float tol = m_planeTolerance * h.radius + pTol;
    if (dot(h.normal, n) < m_minNormalCos || std::abs(dot(p, h.normal) - h.planeD) > tol) {
        ++tally.side;
        return false;
    }
    // 3. the polygonal boundary
    if (skipBoundary) return true;
    ++tally.boundary;
    return m_groups[gi].boundary.contains(p);
}

} // namespace gpm
