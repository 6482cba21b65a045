// The grouped photon map (dissertation 4.5): one photon kd-tree, bounding sphere and boundary per
// valid group, a group index to find the groups whose boundaries hold a query point (the grid on
// the render path; group_index.h), one shared kd-tree over the grouped photons filtered by the
// struck groups, and the coverage-weighted estimate, behind PhotonLookup. The build is in
// grouped_map.cpp, the searches and the estimate in group_estimate.cpp.
#pragma once

#include "engine/grouping/beam_memory.h"
#include "engine/grouping/boundary.h"
#include "engine/grouping/cluster.h"
#include "engine/grouping/group_index.h"
#include "engine/photon_map/estimate.h"
#include "engine/photon_map/kd_tree.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <span>
#include <utility>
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
    // decision 9).
    uint32_t gridCellsPerGroup = 16;
};

// The polynomial kernels' radial profiles Q(t) = c0 + c1 t + c2 t² (kernelProfile's box,
// Epanechnikov and Silverman; the cone is none): the table of the exact kernel integrals.
GroupBoundary::RadialPoly radialPolyOf(KernelKind kernel);
// The area moments of a closed loop in the order of PhotonGroup::moments (exact for any simple
// loop).
void loopMoments(const std::vector<Vec2f>& loop, double m[9]);

class GroupedPhotonMap;

// A grouped map's query context: one thread's scratch for its searches and estimates, and its
// share of the map's counters (added to the map when the context ends). Made by
// GroupedPhotonMap::makeContext; valid for the map's current build (a context used after a
// rebuild starts afresh).
class GroupQueryContext final : public QueryContext {
public:
    explicit GroupQueryContext(const GroupedPhotonMap& map);
    ~GroupQueryContext() override;
    GroupQueryCounters counters;

private:
    friend class GroupedPhotonMap;
    void bind(); // sizes the per-group scratch for the map's current build
    uint64_t m_generation = 0;
    // The struck groups at the last queried point (the estimate, its coverage, its region and
    // pixel reuse all ask at the same point in turn): by the grid, with p's inner distance per
    // group (< 0: not proven), the largest one and the group p is deepest inside.
    Vec3f m_p{NAN, NAN, NAN}, m_n{NAN, NAN, NAN};
    std::vector<uint32_t> m_struck;
    std::vector<float> m_inner;
    float m_maxInner = 0;
    uint32_t m_innerGroup = UINT32_MAX;
    // The shared search's filter: m_mark[g] == m_stamp for a struck group.
    std::vector<uint32_t> m_mark;
    uint32_t m_stamp = 0;
    // gatherWeighted: the large struck groups; the groups whose share was computed (with it);
    // per group 1 / its share once known this query (< 0: not yet; reset after each query);
    // p's inner distance per large struck group; per large struck group whether a Lambertian
    // side test is proven for all its photons; the photons a Lambertian estimate sums and drops.
    std::vector<uint32_t> m_large;
    std::vector<std::pair<uint32_t, float>> m_seen;
    std::vector<float> m_slot, m_innerBy;
    std::vector<uint8_t> m_sideSure;
    std::vector<GatheredPhoton> m_found;
};

class GroupedPhotonMap final : public PhotonLookup {
public:
    GroupedPhotonMap() = default;
    // Not copied or moved: its filter points into its groups, and contexts point to it.
    GroupedPhotonMap(const GroupedPhotonMap&) = delete;
    GroupedPhotonMap& operator=(const GroupedPhotonMap&) = delete;
    // photons[i] belongs to clustering.groupOf[i]; normals[i] is its receiving surface's normal
    // turned to the side the photon arrived from. Noise groups are left out (their photons are
    // the dropped share). Builds groups in parallel.
    // beams (progressive passes, gpm): groupKeys[g] is clustering group g's merged-history hash;
    // a group whose key beams->outlines holds builds its boundary (and bounding sphere) over those
    // points as well as its photons, and afterwards beams->outlines holds every group's outline.
    void build(std::span<const Photon> photons, std::span<const Vec3f> normals,
               const Clustering& clustering, float powerScale, const GroupMapSettings& settings,
               std::span<const uint64_t> groupKeys = {}, BeamMemory* beams = nullptr);

    // ---- PhotonLookup (group_estimate.cpp); ctx: a GroupQueryContext from makeContext() ----
    std::unique_ptr<QueryContext> makeContext() const override;
    size_t gather(QueryContext& ctx, const Vec3f& p, const Vec3f& n, uint32_t k, float maxDist2,
                  std::vector<GatheredPhoton>& out) const override;
    float powerScale() const override { return m_powerScale; }
    bool empty() const override { return m_groups.empty(); }
    float kernelCoverage(QueryContext& ctx, const Vec3f& p, const Vec3f& n, float r2,
                         KernelKind kernel) const override;
    // The render path's estimate (docs/gpm.md, decision 8): the struck groups of more than k
    // photons share one k-nearest search, each photon's kernel weight divided by its *own*
    // group's covered share (groupCoverage), not the union's. A struck group of at most k
    // photons is estimated alone and flat: its flux over its boundary's area (PhotonGroup::flat;
    // O(1), no photon read). With a max_radius cap, or a boundary without area, its photons are
    // weighted instead over a disk holding its whole boundary, divided by its share of that disk.
    bool gatherWeighted(QueryContext& ctx, const Vec3f& p, const Vec3f& n, uint32_t k,
                        float maxDist2, KernelKind kernel, float radiusScale2,
                        WeightedGather& out) const override;
    bool region(QueryContext& ctx, const Vec3f& p, const Vec3f& n,
                std::vector<RegionEntry>& out) const override;
    bool regionIds(QueryContext& ctx, const Vec3f& p, const Vec3f& n,
                   std::span<const uint32_t>& out) const override;
    // The share of the kernel's mass over the disk (p, r2) inside one group's boundary. `inner`:
    // how far p is known to lie inside it (the grid's classification; < 0: not proven, and a
    // struck p may lie in the edge test's tolerance band, just outside the outline's loop).
    // wholeInside: the caller knows the disk holds the whole boundary (a group estimated alone:
    // its outline's vertices are its photons, all within the disk); the share is then exact, from
    // the boundary's moments (box, Epanechnikov and Silverman kernels).
    float groupCoverage(uint32_t group, const Vec3f& p, const Vec3f& n, float r2, KernelKind kernel,
                        float inner = -1, bool wholeInside = false) const;
    // The covered kernel share for the given struck groups (what kernelCoverage() computes).
    float coverageOf(std::span<const uint32_t> groups, const Vec3f& p, const Vec3f& n, float r2,
                     KernelKind kernel) const;
    // N nearest among the photons of the given groups: one search in the shared tree of all
    // grouped photons, filtered by group (what gather() uses), and the dissertation's search of
    // each group's own kd-tree in turn with one bounded heap (the reference).
    size_t gatherFrom(QueryContext& ctx, std::span<const uint32_t> groups, const Vec3f& p,
                      uint32_t k, float maxDist2, std::vector<GatheredPhoton>& out) const;
    size_t gatherFromGroupTrees(QueryContext& ctx, std::span<const uint32_t> groups, const Vec3f& p,
                                uint32_t k, float maxDist2, std::vector<GatheredPhoton>& out) const;

    // ---- the group indexes (group_index.h) ----
    // The groups whose sphere, side and boundary accept (p, n), ascending, by the grid (the
    // render path), by the dissertation's double-layer tree, and by a scan over all groups (the
    // reference); counted into *counters when given.
    void struckGroups(const Vec3f& p, const Vec3f& n, std::vector<uint32_t>& out,
                      GroupQueryCounters* counters = nullptr) const {
        m_grid.struckGroups(m_filter, p, n, out, counters);
    }
    void struckGroupsTree(const Vec3f& p, const Vec3f& n, std::vector<uint32_t>& out,
                          GroupQueryCounters* counters = nullptr) const {
        m_centreTree.struckGroups(m_filter, p, n, out, counters);
    }
    void struckGroupsLinear(const Vec3f& p, const Vec3f& n, std::vector<uint32_t>& out) const {
        GroupScan().struckGroups(m_filter, p, n, out, nullptr);
    }
    const GroupFilter& filter() const { return m_filter; }
    const GroupGrid& grid() const { return m_grid; }
    const GroupCentreTree& centreTree() const { return m_centreTree; }
    // The shared tree of the large groups' photons and the group of each of its slots.
    const PhotonKdTree& sharedTree() const { return m_shared; }
    const std::vector<uint32_t>& slotGroups() const { return m_slotGroup; }

    // Flux per unit boundary area of each group (relative power units), for region().
    const std::vector<float>& groupDensities() const { return m_density; }
    const GroupMapSettings& settings() const { return m_settings; }
    size_t gridCells() const { return m_grid.cells(); }
    size_t gridEntries() const { return m_grid.entries(); }
    size_t gridInsideEntries() const { return m_grid.insideEntries(); }
    std::array<uint32_t, 3> gridSubcells() const { return m_grid.subcells(); }
    Vec3f gridCellSize() const { return m_grid.cellSize(); }
    const std::vector<PhotonGroup>& groups() const { return m_groups; }
    float maxRadius() const { return m_maxRadius; }
    size_t photonCount() const { return m_photonCount; }
    size_t memoryBytes() const;
    size_t treeNodes() const { return m_centreTree.nodes(); }
    // The query counts of every context that has ended since the last build.
    GroupQueryCounters counters() const;
    // Noise photons (indices into build()'s photons) that joined a valid group.
    const std::vector<uint32_t>& absorbedNoise() const { return m_absorbed; }
    uint32_t degenerateGroups(GroupBoundary::Kind kind) const;

private:
    friend class GroupQueryContext;
    // ctx as this map's context, rebound if it was made for an earlier build.
    GroupQueryContext& contextOf(QueryContext& ctx) const;
    // The struck groups at (p, n): the context's last query if it was at the same point.
    const GroupQueryContext& queryAt(GroupQueryContext& c, const Vec3f& p, const Vec3f& n) const;
    void addCounters(const GroupQueryCounters& c) const;

    void buildFlux(); // PhotonGroup::flux, m_density and m_minCosIn, after absorbNoise
    void absorbNoise(std::span<const Photon> photons, std::span<const Vec3f> normals,
                     const Clustering& c);
    // The grouped photons of groups of more than sharedMinPhotons photons in one kd-tree;
    // m_slotGroup[slot] is the group of the photon at that slot (the second layer's search,
    // filtered by the struck groups).
    void buildShared();
    bool inShared(uint32_t g) const { return m_groupPhotons[g] > m_settings.sharedMinPhotons; }
    void buildPatterns(); // m_pattern (group_estimate.cpp)

    std::vector<PhotonGroup> m_groups;
    GroupFilter m_filter;
    GroupGrid m_grid;
    GroupCentreTree m_centreTree;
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
    std::vector<uint32_t> m_absorbed;
    PhotonKdTree m_shared;
    std::vector<uint32_t> m_slotGroup;
    // The coverage patterns, one per KernelKind: unit-disk points of equal kernel mass.
    std::vector<Vec2f> m_pattern[4];
    GroupMapSettings m_settings;
    float m_maxRadius = 0;
    float m_powerScale = 0;
    size_t m_photonCount = 0;
    // A process-wide unique id of this build: a context made for an earlier one starts afresh.
    uint64_t m_generation = 0;
    mutable std::mutex m_countersMutex;
    mutable GroupQueryCounters m_counters;
};

} // namespace gpm
