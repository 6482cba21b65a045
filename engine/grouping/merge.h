// Merging noise groups (dissertation 4.3): QEM simplification of the specular meshes (OpenMesh
// Decimater + ModQuadricT) drives a union-find over global facet ids; histories are rewritten
// through it and re-clustered until the valid-photon share reaches grouping.valid_fraction.
// Only labels change: the rendered geometry is never simplified and photons are never re-traced.
#pragma once

#include "core/math.h"
#include "engine/grouping/cluster.h"

#include <array>
#include <atomic>
#include <memory>
#include <span>
#include <vector>

namespace gpm {

// One specular mesh in world space, each triangle labelled with its GLOBAL facet id.
struct MergeMesh {
    std::vector<Vec3f> positions;
    std::vector<std::array<uint32_t, 3>> triangles;
    std::vector<uint32_t> facets; // per triangle
};

// Which faces a collapse relabels. AroundVertex is the dissertation's rule (4.3 c-d: every face
// around the removed vertex takes the label of one surviving face); RemovedOnly relabels just
// the (at most two) faces the collapse deletes. Both keep every label on a surviving face.
enum class RelabelRule { AroundVertex, RemovedOnly };

class FacetMerger {
public:
    // facetIdLimit: one past the largest global facet id in use (the union-find's size).
    FacetMerger(std::vector<MergeMesh> meshes, uint32_t facetIdLimit,
                RelabelRule rule = RelabelRule::AroundVertex);
    ~FacetMerger();
    FacetMerger(const FacetMerger&) = delete;
    FacetMerger& operator=(const FacetMerger&) = delete;

    // Collapses `fraction` of each mesh's ORIGINAL vertex count (fewer if QEM runs out of legal
    // collapses). Returns the collapses done in this round; refreshes labels().
    size_t simplifyRound(float fraction);

    // labels()[f] = the facet id f now belongs to (identity for non-specular ids).
    const std::vector<uint32_t>& labels() const { return m_labels; }
    size_t originalVertices() const { return m_originalVertices; }
    size_t remainingVertices() const { return m_originalVertices - m_collapses; }
    double reducedVertexShare() const {
        return m_originalVertices ? double(m_collapses) / double(m_originalVertices) : 0.0;
    }
    size_t meshCount() const;
    // The set of labels carried by faces that still exist (for tests).
    std::vector<uint32_t> survivingLabels() const;
    // Faces that could not enter OpenMesh (non-manifold): they keep their own label.
    size_t rejectedFaces() const { return m_rejectedFaces; }

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    std::vector<uint32_t> m_labels;
    size_t m_originalVertices = 0;
    size_t m_collapses = 0;
    size_t m_rejectedFaces = 0;
};

// Rewrites every history entry between the light (first) and the receiver (last) through
// `labels` (entries past labels.size() are left alone). Parallel.
void relabelHistories(HistorySet& histories, std::span<const uint32_t> labels);

// One point of the LOD curve (figs. 5.5 / 5.6).
struct MergeRound {
    double reducedVertexPct = 0;
    double validPhotonPct = 0;
    uint32_t groups = 0;
    uint32_t validGroups = 0;
    double seconds = 0; // cumulative merge time at this point
};

struct MergeResult {
    Clustering clustering;         // the final clustering
    std::vector<MergeRound> curve; // round 0 = before merging
    uint32_t rounds = 0;           // simplification rounds run
    double seconds = 0;
    double clusterSeconds = 0; // the initial clustering alone
    size_t specularVertices = 0;
    size_t rejectedFaces = 0; // non-manifold faces OpenMesh refused (keep their labels)
    bool reachedTarget = false;
    std::vector<uint32_t> labels; // the final facet labels (empty: nothing was merged)
};

struct MergeOptions {
    uint32_t minPhotons = 3;
    float validFraction = 0.9f;
    float simplifyStep = 0.05f;
    float maxReduction = 0.95f; // never contract more than this share of the vertices
    RelabelRule rule = RelabelRule::AroundVertex;
    const std::atomic<bool>* cancel = nullptr;
};

// Clusters `histories`, then merges while the valid share < validFraction and vertices remain.
// `histories` is rewritten in place. No meshes: clustering only.
MergeResult clusterAndMerge(HistorySet& histories, std::vector<MergeMesh> meshes,
                            uint32_t facetIdLimit, const MergeOptions& options);

// Clusters `histories` under a merge made before (an earlier MergeResult's labels): a later
// progressive pass, so that the same beam has the same merged history in every pass. Rewrites
// `histories` in place; no simplification rounds.
MergeResult clusterWithLabels(HistorySet& histories, std::span<const uint32_t> labels,
                              const MergeOptions& options);

} // namespace gpm
