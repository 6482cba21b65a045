// QEM-driven facet merging with OpenMesh (kept out of headers) and the merge loop.
#include "engine/grouping/merge.h"

#include "core/stats.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <unordered_map>

namespace gpm {

namespace {
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;

// Union-find over global facet ids; unite(a, into) makes `into`'s root the root.
struct UnionFind {
    std::vector<uint32_t> parent;
    explicit UnionFind(uint32_t n) : parent(n) {
        for (uint32_t i = 0; i < n; ++i) parent[i] = i;
    }
    uint32_t find(uint32_t x) {
        while (parent[x] != x) {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        return x;
    }
    void unite(uint32_t a, uint32_t into) {
        uint32_t ra = find(a), rb = find(into);
        if (ra != rb) parent[ra] = rb;
    }
};

// A binary (never vetoing) module that sees each collapse before it happens and relabels faces.
template <class MeshT> class ModFacetTrackT : public OpenMesh::Decimater::ModBaseT<MeshT> {
public:
    DECIMATING_MODULE(ModFacetTrackT, MeshT, FacetTrack);
    explicit ModFacetTrackT(MeshT& mesh) : Base(mesh, true) {}
    float collapse_priority(const CollapseInfo&) override { return Base::LEGAL_COLLAPSE; }
    void preprocess_collapse(const CollapseInfo& ci) override {
        MeshT& m = Base::mesh();
        // The survivor: a face around the removed vertex that the collapse keeps; failing that
        // (valence-2 corner), any face around the kept vertex.
        typename MeshT::FaceHandle survivor;
        for (auto f : m.vf_range(ci.v0))
            if (f != ci.fl && f != ci.fr) {
                survivor = f;
                break;
            }
        if (!survivor.is_valid())
            for (auto f : m.vf_range(ci.v1))
                if (f != ci.fl && f != ci.fr) {
                    survivor = f;
                    break;
                }
        if (!survivor.is_valid()) return;
        uint32_t into = m.property(facetProp, survivor);
        if (rule == RelabelRule::AroundVertex) {
            for (auto f : m.vf_range(ci.v0)) uf->unite(m.property(facetProp, f), into);
        } else {
            if (ci.fl.is_valid()) uf->unite(m.property(facetProp, ci.fl), into);
            if (ci.fr.is_valid()) uf->unite(m.property(facetProp, ci.fr), into);
        }
    }
    OpenMesh::FPropHandleT<uint32_t> facetProp;
    UnionFind* uf = nullptr;
    RelabelRule rule = RelabelRule::AroundVertex;
};

using Decimater = OpenMesh::Decimater::DecimaterT<OmMesh>;
using ModQuadric = OpenMesh::Decimater::ModQuadricT<OmMesh>;
using ModTrack = ModFacetTrackT<OmMesh>;

struct Simplifier {
    OmMesh mesh;
    std::unique_ptr<Decimater> dec;
    ModQuadric::Handle hQuadric;
    ModTrack::Handle hTrack;
    OpenMesh::FPropHandleT<uint32_t> facetProp;
    size_t originalVertices = 0;
    size_t collapses = 0;
};
} // namespace

struct FacetMerger::Impl {
    UnionFind uf;
    std::vector<std::unique_ptr<Simplifier>> parts;
    RelabelRule rule;
    explicit Impl(uint32_t n, RelabelRule r) : uf(n), rule(r) {}
};

FacetMerger::FacetMerger(std::vector<MergeMesh> meshes, uint32_t facetIdLimit, RelabelRule rule)
    : m_impl(std::make_unique<Impl>(facetIdLimit, rule)) {
    for (auto& mm : meshes) {
        auto s = std::make_unique<Simplifier>();
        s->mesh.add_property(s->facetProp);
        // Weld vertices by exact position: flat-shaded meshes repeat a vertex per facet, and
        // QEM needs the connectivity across facet borders.
        std::unordered_map<uint64_t, std::vector<std::pair<Vec3f, OmMesh::VertexHandle>>> weld;
        std::vector<OmMesh::VertexHandle> vmap(mm.positions.size());
        for (size_t i = 0; i < mm.positions.size(); ++i) {
            const Vec3f& p = mm.positions[i];
            uint32_t bx, by, bz;
            std::memcpy(&bx, &p.x, 4), std::memcpy(&by, &p.y, 4), std::memcpy(&bz, &p.z, 4);
            uint64_t key = (uint64_t(bx) * 0x9e3779b97f4a7c15ull) ^ (uint64_t(by) << 21) ^
                           (uint64_t(bz) * 0xc2b2ae3d27d4eb4full);
            auto& bucket = weld[key];
            OmMesh::VertexHandle vh;
            for (auto& [q, h] : bucket)
                if (q == p) vh = h;
            if (!vh.is_valid()) {
                vh = s->mesh.add_vertex(OmMesh::Point(p.x, p.y, p.z));
                bucket.push_back({p, vh});
            }
            vmap[i] = vh;
        }
        for (size_t t = 0; t < mm.triangles.size(); ++t) {
            auto& tri = mm.triangles[t];
            if (tri[0] >= vmap.size() || tri[1] >= vmap.size() || tri[2] >= vmap.size()) {
                ++m_rejectedFaces;
                continue;
            }
            // A face without a valid facet id cannot take part in the union-find.
            const uint32_t facet = t < mm.facets.size() ? mm.facets[t] : facetIdLimit;
            if (facet >= facetIdLimit) {
                ++m_rejectedFaces;
                continue;
            }
            auto a = vmap[tri[0]], b = vmap[tri[1]], c = vmap[tri[2]];
            if (a == b || b == c || a == c) {
                ++m_rejectedFaces;
                continue;
            }
            auto fh = s->mesh.add_face(a, b, c); // invalid for non-manifold input
            if (!fh.is_valid()) {
                ++m_rejectedFaces;
                continue;
            }
            s->mesh.property(s->facetProp, fh) = facet;
        }
        // Isolated vertices (from rejected faces) cannot be collapsed; count only used ones.
        for (auto v : s->mesh.vertices())
            if (!s->mesh.is_isolated(v)) ++s->originalVertices;
        if (s->originalVertices == 0) continue;
        s->dec = std::make_unique<Decimater>(s->mesh);
        s->dec->add(s->hQuadric);
        s->dec->add(s->hTrack);
        ModTrack& track = s->dec->module(s->hTrack);
        track.facetProp = s->facetProp;
        track.uf = &m_impl->uf;
        track.rule = rule;
        s->dec->initialize();
        m_originalVertices += s->originalVertices;
        m_impl->parts.push_back(std::move(s));
    }
    m_labels.resize(facetIdLimit);
    for (uint32_t i = 0; i < facetIdLimit; ++i) m_labels[i] = i;
}

FacetMerger::~FacetMerger() = default;

size_t FacetMerger::meshCount() const {
    return m_impl->parts.size();
}

size_t FacetMerger::simplifyRound(float fraction) {
    size_t done = 0;
    for (auto& s : m_impl->parts) {
        size_t want = size_t(double(fraction) * double(s->originalVertices) + 0.5);
        // Keep a minimal closed shape (a tetrahedron's 4 vertices).
        size_t left = s->originalVertices - s->collapses;
        want = std::min(want, left > 4 ? left - 4 : 0);
        if (want == 0) continue; // decimate(0) would mean "as many as possible"
        size_t n = s->dec->decimate(want);
        s->collapses += n;
        done += n;
    }
    m_collapses += done;
    UnionFind& uf = m_impl->uf;
    for (uint32_t i = 0; i < uint32_t(m_labels.size()); ++i) m_labels[i] = uf.find(i);
    return done;
}

std::vector<uint32_t> FacetMerger::survivingLabels() const {
    std::vector<uint32_t> out;
    for (auto& s : m_impl->parts)
        for (auto f : s->mesh.faces())
            if (!s->mesh.status(f).deleted())
                out.push_back(m_labels[s->mesh.property(s->facetProp, f)]);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

void relabelHistories(HistorySet& histories, std::span<const uint32_t> labels) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, histories.size(), 4096), [&](const auto& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
            auto h = histories.mutableAt(i);
            for (size_t k = 1; k + 1 < h.size(); ++k)
                if (h[k] < labels.size()) h[k] = labels[h[k]];
        }
    });
}

MergeResult clusterAndMerge(HistorySet& histories, std::vector<MergeMesh> meshes,
                            uint32_t facetIdLimit, const MergeOptions& options) {
    MergeResult res;
    double t0 = nowSeconds();
    res.clustering = clusterHistories(histories, options.minPhotons);
    res.clusterSeconds = nowSeconds() - t0;
    auto point = [&](double reduced) {
        MergeRound r;
        r.reducedVertexPct = 100.0 * reduced;
        r.validPhotonPct = 100.0 * res.clustering.validShare();
        r.groups = res.clustering.groupCount();
        r.validGroups = res.clustering.validGroupCount();
        r.seconds = nowSeconds() - t0 - res.clusterSeconds;
        res.curve.push_back(r);
    };
    point(0);
    if (res.clustering.validShare() >= options.validFraction || meshes.empty()) {
        res.reachedTarget = res.clustering.validShare() >= options.validFraction;
        return res;
    }
    double tm = nowSeconds();
    FacetMerger merger(std::move(meshes), facetIdLimit, options.rule);
    res.specularVertices = merger.originalVertices();
    res.rejectedFaces = merger.rejectedFaces();
    while (res.clustering.validShare() < options.validFraction) {
        if (options.cancel && options.cancel->load(std::memory_order_relaxed)) break;
        if (merger.reducedVertexShare() + 1e-9 >= options.maxReduction) break;
        float step = std::min(options.simplifyStep,
                              float(options.maxReduction - merger.reducedVertexShare()));
        if (step <= 0 || merger.simplifyRound(step) == 0) break;
        ++res.rounds;
        relabelHistories(histories, merger.labels());
        res.clustering = clusterHistories(histories, options.minPhotons);
        point(merger.reducedVertexShare());
    }
    res.reachedTarget = res.clustering.validShare() >= options.validFraction;
    res.seconds = nowSeconds() - tm;
    res.labels = merger.labels();
    return res;
}

MergeResult clusterWithLabels(HistorySet& histories, std::span<const uint32_t> labels,
                              const MergeOptions& options) {
    MergeResult res;
    const double t0 = nowSeconds();
    if (!labels.empty()) relabelHistories(histories, labels);
    res.clustering = clusterHistories(histories, options.minPhotons);
    res.clusterSeconds = nowSeconds() - t0;
    MergeRound r;
    r.validPhotonPct = 100.0 * res.clustering.validShare();
    r.groups = res.clustering.groupCount();
    r.validGroups = res.clustering.validGroupCount();
    res.curve.push_back(r);
    res.reachedTarget = res.clustering.validShare() >= options.validFraction;
    res.labels.assign(labels.begin(), labels.end());
    return res;
}

} // namespace gpm
