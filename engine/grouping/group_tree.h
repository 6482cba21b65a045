// The grouped photon map: one photon kd-tree, bounding sphere and boundary per valid group, and
// the double-layer kd-tree query of 4.5.2 (group centres -> sphere test -> surface side ->
// point-in-boundary -> N nearest from the struck groups in turn), behind PhotonLookup.
#pragma once

#include "engine/grouping/boundary.h"
#include "engine/grouping/cluster.h"
#include "engine/photon_map/estimate.h"
#include "engine/photon_map/kd_tree.h"

#include <algorithm>
#include <tbb/enumerable_thread_specific.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <span>
#include <vector>

namespace gpm {

struct GroupMapSettings {
    float boundaryM = 1.25f;
    GroupBoundary::Window window = GroupBoundary::Window::Poisson;
    // Surface-side filter: a group serves a query only if its oriented normal is within this
    // angle's cosine of the query's and the query lies on the group's plane (docs/gpm.md).
    float minNormalCos = 0.5f;
    float planeTolerance = 1e-3f; // relative to the group's bounding radius
    // Fallback for noise photons (docs/gpm.md, decision 5): a noise photon that lies inside a
    // valid group's sphere, side and boundary joins that group's kd-tree (the lowest such group);
    // boundaries and spheres are unchanged, so this cannot leak light. The others are dropped.
    bool absorbNoise = true;
    // Coverage normalisation (docs/gpm.md, decision 8): the kernel is normalised by the share of
    // its mass over the estimate disk that lies inside the struck groups' boundaries (a fixed
    // pattern of coverageSamples points), at least minCoverage. Off = the literal eq. 4.1.
    bool coverageNormalisation = true;
    uint32_t coverageSamples = 64;
    float minCoverage = 0.125f;
    // The struck groups of more than N photons share one N-nearest disk; their photons are each
    // normalised by their own group's share of it (true, the default: exact from the outline,
    // GroupBoundary::kernelMass2d; a large group's edge lying inside another group keeps its
    // flux) or by the union of those groups' boundaries' share (false: the pattern test, one per
    // query; the brilliant's floor caustic keeps ~93 % of its flux). Groups of at most N photons
    // are always estimated alone, flat: their flux over their area (docs/gpm.md, decision 8).
    bool perGroupCoverage = true;
    // Groups of at most this many photons are left out of the shared tree that the render
    // path's N-nearest search filters. The GPM integrator sets it to the estimate's N, the size
    // up to which groups are estimated alone, so the render path never asks for them; a search
    // that does (gather() with coverage normalisation off, not reachable from a scene file)
    // searches each struck group's own tree in turn, the same photons more slowly.
    uint32_t sharedMinPhotons = 0;
    // The render path's grid: about this many cells per group. Finer cells hold fewer groups'
    // entries, more of them wholly inside, and prove more kernel disks inside (docs/gpm.md,
    // decision 9; 16 against the former 4 on the brilliant: entries per query 71 -> 62,
    // boundary tests 7.9 -> 6.6, 5 % less memory).
    uint32_t gridCellsPerGroup = 16;
};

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

// The polynomial kernels' radial profiles Q(t) = c0 + c1 t + c2 t² (kernelProfile's box,
// Epanechnikov and Silverman; the cone is none): the table of the exact kernel integrals.
GroupBoundary::RadialPoly radialPolyOf(KernelKind kernel);

// Per-query work, summed over all queries. Each thread counts into its own block (shared atomics
// made the render threads fight over one cache line); counters() adds the blocks up.
struct GroupQueryCounters {
    uint64_t queries = 0, nodesVisited = 0, sphereTests = 0, sideRejects = 0, boundaryTests = 0,
             groupsStruck = 0;
    // Coverage normalisation: estimates corrected, and the sum of their coverage (in 1e-6 units).
    uint64_t coverageQueries = 0, coverageMicros = 0, coverageClamped = 0;
    // Lambertian estimates: large struck groups, and those whose side test was proven for all
    // their photons (no direction decoded, m_minCosIn).
    uint64_t sideGroups = 0, sideProven = 0;
    GroupQueryCounters& operator+=(const GroupQueryCounters& o);
};

class GroupedPhotonMap final : public PhotonLookup {
public:
    GroupedPhotonMap() = default;
    // Not copied: threads keep pointers into its per-thread counters and last query.
    GroupedPhotonMap(const GroupedPhotonMap&) = delete;
    GroupedPhotonMap& operator=(const GroupedPhotonMap&) = delete;
    // photons[i] belongs to clustering.groupOf[i]; normals[i] is its receiving surface's normal
    // turned to the side the photon arrived from. Noise groups are left out (their photons are
    // the dropped share). Builds groups in parallel.
    void build(std::span<const Photon> photons, std::span<const Vec3f> normals,
               const Clustering& clustering, float powerScale, const GroupMapSettings& settings);

    size_t gather(const Vec3f& p, const Vec3f& n, uint32_t k, float maxDist2,
                  std::vector<GatheredPhoton>& out) const override;
    float powerScale() const override { return m_powerScale; }
    bool empty() const override { return m_groups.empty(); }
    float kernelCoverage(const Vec3f& p, const Vec3f& n, float r2,
                         KernelKind kernel) const override;
    // The render path's estimate (docs/gpm.md, decision 8): the struck groups of more than k
    // photons share one k-nearest search, each photon's kernel weight divided by its *own*
    // group's covered share (groupCoverage), not the union's; a struck group of at most k photons
    // is estimated alone over a disk holding its whole boundary, from its moments (O(1)). (The
    // union's share and one disk for all lost small groups lying inside larger ones: 79 % of
    // the flux on the glass-sphere test.)
    bool gatherWeighted(const Vec3f& p, const Vec3f& n, uint32_t k, float maxDist2,
                        KernelKind kernel, WeightedGather& out) const override;
    // The share of the kernel's mass over the disk (p, r2) inside one group's boundary. `inner`:
    // how far p is known to lie inside it (the grid's classification; < 0: not proven, and a
    // struck p may lie in the edge test's tolerance band, just outside the outline's loop).
    // wholeInside: the caller knows the disk holds the whole boundary (a group estimated alone:
    // its outline's vertices are its photons, all within the disk); the share is then exact, from
    // the boundary's moments (box, Epanechnikov and Silverman kernels).
    float groupCoverage(uint32_t group, const Vec3f& p, const Vec3f& n, float r2, KernelKind kernel,
                        float inner = -1, bool wholeInside = false) const;
    bool region(const Vec3f& p, const Vec3f& n, std::vector<RegionEntry>& out) const override;
    bool regionIds(const Vec3f& p, const Vec3f& n, std::span<const uint32_t>& out) const override;
    // Flux per unit boundary area of each group (relative power units), for region().
    const std::vector<float>& groupDensities() const { return m_density; }

    // The groups whose sphere, side and boundary accept (p, n), ascending: by the grid (the
    // render path), by the dissertation's double-layer tree, and by a linear scan over all groups
    // with the same filter (the test reference). All three return the same list.
    // struckGroups may also return, in *maxInner, the largest distance by which p is known to
    // lie inside a struck group's boundary (from the grid's per-cell classification; 0 if none):
    // a kernel disk of smaller radius is then wholly covered.
    void struckGroups(const Vec3f& p, const Vec3f& n, std::vector<uint32_t>& out,
                      float* maxInner = nullptr, uint32_t* innerGroup = nullptr,
                      std::vector<float>* inners = nullptr) const;
    void struckGroupsTree(const Vec3f& p, const Vec3f& n, std::vector<uint32_t>& out) const;
    void struckGroupsLinear(const Vec3f& p, const Vec3f& n, std::vector<uint32_t>& out) const;
    // N nearest among the photons of the given groups: one search in the shared tree of all
    // grouped photons, filtered by group (what gather() uses), and the dissertation's search of
    // each group's own kd-tree in turn with one bounded heap (the reference).
    size_t gatherFrom(std::span<const uint32_t> groups, const Vec3f& p, uint32_t k, float maxDist2,
                      std::vector<GatheredPhoton>& out) const;
    size_t gatherFromGroupTrees(std::span<const uint32_t> groups, const Vec3f& p, uint32_t k,
                                float maxDist2, std::vector<GatheredPhoton>& out) const;
    // The covered kernel share for the given struck groups (what kernelCoverage() computes).
    float coverageOf(std::span<const uint32_t> groups, const Vec3f& p, const Vec3f& n, float r2,
                     KernelKind kernel) const;
    const GroupMapSettings& settings() const { return m_settings; }
    size_t gridCells() const { return m_cellStart.empty() ? 0 : m_cellStart.size() - 1; }
    size_t gridEntries() const { return m_cellGroups.size(); }
    // Entries whose cell lies wholly inside the group's boundary (no boundary test needed).
    size_t gridInsideEntries() const {
        return size_t(
            std::count_if(m_cellInner.begin(), m_cellInner.end(), [](float d) { return d >= 0; }));
    }
    // Sub-cells per cell along x, y, z (for "across" entries' masks).
    std::array<uint32_t, 3> gridSubcells() const { return {m_sub[0], m_sub[1], m_sub[2]}; }
    Vec3f gridCellSize() const {
        return {m_gridInv.x > 0 ? 1 / m_gridInv.x : 0, m_gridInv.y > 0 ? 1 / m_gridInv.y : 0,
                m_gridInv.z > 0 ? 1 / m_gridInv.z : 0};
    }

    const std::vector<PhotonGroup>& groups() const { return m_groups; }
    float maxRadius() const { return m_maxRadius; }
    size_t photonCount() const { return m_photonCount; }
    size_t memoryBytes() const;
    size_t treeNodes() const { return m_nodes.size(); }
    GroupQueryCounters counters() const;
    // Noise photons (indices into build()'s photons) that joined a valid group.
    const std::vector<uint32_t>& absorbedNoise() const { return m_absorbed; }
    uint32_t degenerateGroups(GroupBoundary::Kind kind) const;

private:
    // skipBoundary: the caller knows p's projection is inside the boundary (a fully-inside cell).
    // One query's test counts, summed locally and added to m_counters once per query (atomics per
    // test made the two render threads fight over one cache line).
    struct Tally {
        uint64_t sphere = 0, side = 0, boundary = 0;
    };
    void addTally(const Tally& t, uint64_t visited, size_t struck) const;
    GroupQueryCounters& localCounters() const;
    bool accepts(uint32_t group, const Vec3f& p, const Vec3f& n, Tally* tally,
                 bool skipBoundary = false) const;
    // accepts() with the query's share of the plane tolerance given (computed once per query).
    static float queryPlaneTolerance(const Vec3f& p) { return 1e-5f * (1 + maxComponent(vabs(p))); }
    inline bool acceptsAt(uint32_t group, const Vec3f& p, const Vec3f& n, float pTol, Tally& tally,
                          bool skipBoundary) const;
    // What the hot tests read of a group: half a cache line (PhotonGroup spans six). The box is
    // left out: it only filtered, and every point the tests accept lies in it.
    struct alignas(32) GroupHeader {
        Vec3f center;
        float radius; // bounding sphere
        Vec3f normal;
        float planeD; // dot(plane origin, normal)
    };
    std::vector<GroupHeader> m_hdr;
    // What gatherWeighted reads of every struck group, packed (PhotonGroup spans six cache lines
    // and a query strikes ~30 groups on the brilliant): photons (absorbed noise included), and a
    // small group's flat estimate with its boundary's area (PhotonGroup::flat, moments[0]).
    struct GroupFlat {
        Vec3f flat;
        float area;
    };
    std::vector<uint32_t> m_groupPhotons;
    std::vector<GroupFlat> m_groupFlat;
    std::vector<float> m_density; // grey flux / boundary area per group (region weights)
    // Per group: the least cosine between its photons' incident directions (decoded, as the
    // estimate reads them) and its normal. A group's photons all arrived on one side (decision
    // 1), so where this and the query's normal prove every cosine to the receiver positive, a
    // Lambertian estimate need not decode their directions for its side test.
    std::vector<float> m_minCosIn;
    void buildFlux(); // PhotonGroup::flux, m_density and m_minCosIn, after absorbNoise
    void absorbNoise(std::span<const Photon> photons, std::span<const Vec3f> normals,
                     const Clustering& c);
    std::vector<uint32_t> m_absorbed;

    // First layer: an implicit kd-tree over the group centres (median split; node i at
    // m_nodes[i], children of [lo, hi) at [lo, mid) and [mid+1, hi)). The dissertation queries it
    // with the largest bounding radius everywhere; each node also keeps its subtree's largest
    // radius, so a subtree of small groups is skipped even when one group elsewhere is huge
    // (same result, fewer nodes).
    struct Node {
        Vec3f p;
        float radius;    // this group's bounding radius
        float subRadius; // the largest bounding radius in this node's subtree (pruning)
        uint32_t group;
        uint8_t axis;
    };
    float buildNodes(size_t lo, size_t hi, int depth);
    std::vector<Node> m_nodes;

    // The render path's first layer: a uniform grid over the groups' boxes; cell c lists (in
    // ascending order) the groups whose box overlaps it, m_cellGroups[m_cellStart[c] ..
    // m_cellStart[c+1]). An empty cell answers "no group" at once.
    void buildGrid();
    // The cell holding p and (optionally) p's sub-cell index within it.
    bool cellOf(const Vec3f& p, uint32_t& cell, uint32_t* sub = nullptr) const;
    Vec3f m_gridMin{0, 0, 0}, m_gridInv{0, 0, 0};
    int m_res[3] = {0, 0, 0};
    std::vector<uint32_t> m_cellStart, m_cellGroups;
    // Per entry: how far inside its group's boundary every point of the cell projects (the
    // distance from the projected cell centre to the outline minus the cell's projected half
    // diagonal),
    // or -1 where the cell is not wholly inside. A point in a cell with inner >= 0 needs no
    // boundary test, and a kernel disk of radius <= inner needs no coverage test.
    std::vector<float> m_cellInner;
    // For "across" entries, the sub-cells (m_sub per axis) wholly inside / wholly outside the
    // boundary, one bit each: a point in such a sub-cell needs no boundary test either.
    std::vector<uint64_t> m_subIn, m_subOut;
    uint32_t m_sub[3] = {1, 1, 1}, m_subCount = 1;

    // The grouped photons of groups of more than sharedMinPhotons photons in one kd-tree;
    // m_slotGroup[slot] is the group of the photon at that slot (the second layer's search,
    // filtered by the struck groups).
    void buildShared();
    bool inShared(uint32_t g) const { return m_groupPhotons[g] > m_settings.sharedMinPhotons; }
    PhotonKdTree m_shared;
    std::vector<uint32_t> m_slotGroup;
    // The coverage patterns, one per KernelKind: unit-disk points of equal kernel mass.
    std::vector<Vec2f> m_pattern[4];
    std::vector<PhotonGroup> m_groups;
    GroupMapSettings m_settings;
    float m_maxRadius = 0;
    float m_powerScale = 0;
    size_t m_photonCount = 0;
    mutable tbb::enumerable_thread_specific<GroupQueryCounters> m_counters;

public:
    // A process-wide unique id of this build, so a thread's cached last query never outlives it.
    uint64_t generation() const { return m_generation; }

private:
    uint64_t m_generation = 0;
};

} // namespace gpm
