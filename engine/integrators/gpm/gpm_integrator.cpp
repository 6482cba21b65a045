// The GPM integrator: grouping of the photon pass's maps (cluster, merge, boundaries, group tree)
// plugged into pm's render pass through PhotonLookup; stats for the dissertation's Table 5.1.
#include "engine/integrators/gpm/gpm_integrator.h"

#include "engine/scene/scene.h"

#include <cstdio>
#include <sstream>

namespace gpm {

std::vector<Vec3f> facetNormals(const Scene& scene) {
    std::vector<Vec3d> acc(scene.facetCount(), Vec3d(0, 0, 0));
    for (const SceneObject& o : scene.objects()) {
        if (!o.mesh) continue;
        const MeshData& m = *o.mesh;
        for (size_t t = 0; t < m.triangles.size(); ++t) {
            uint32_t f = o.facetOffset + (t < m.facetIds.size() ? m.facetIds[t] : 0);
            if (f >= acc.size()) continue;
            auto& tri = m.triangles[t];
            Vec3d a(m.positions[tri[0]]), b(m.positions[tri[1]]), c(m.positions[tri[2]]);
            acc[f] += cross(b - a, c - a); // area-weighted, as wound (v0, v1, v2 CCW)
        }
    }
    std::vector<Vec3f> out(acc.size());
    for (size_t i = 0; i < acc.size(); ++i) out[i] = Vec3f(normalize(acc[i]));
    return out;
}

std::vector<MergeMesh> specularMeshes(const Scene& scene) {
    std::vector<MergeMesh> out;
    for (const SceneObject& o : scene.objects()) {
        if (!o.mesh || !scene.materials()[o.materialIndex].isSpecular()) continue;
        MergeMesh mm;
        mm.positions = o.mesh->positions;
        mm.triangles = o.mesh->triangles;
        mm.facets.resize(o.mesh->triangles.size());
        for (size_t t = 0; t < mm.facets.size(); ++t)
            mm.facets[t] = o.facetOffset + (t < o.mesh->facetIds.size() ? o.mesh->facetIds[t] : 0);
        out.push_back(std::move(mm));
    }
    return out;
}

HistorySet receiverSidedHistories(const PhotonMapData& map, const std::vector<Vec3f>& facetN,
                                  std::vector<Vec3f>& orientedNormals) {
    const size_t n = map.photons.size();
    HistorySet h;
    h.reserve(n, map.histories.ids.size());
    orientedNormals.resize(n);
    std::vector<uint32_t> buf;
    for (size_t i = 0; i < n; ++i) {
        const Photon& ph = map.photons[i];
        Vec3f wi = ph.incident();
        Vec3f nf = ph.facet < facetN.size() ? facetN[ph.facet] : Vec3f(0, 0, 0);
        // No facet geometry (should not happen): the photon's own direction keeps the side.
        if (lengthSquared(nf) == 0) nf = wi;
        bool back = dot(wi, nf) < 0;
        orientedNormals[i] = back ? -nf : nf;
        buf.clear();
        if (i < map.histories.size()) buf.assign(map.histories.begin(i), map.histories.end(i));
        if (buf.empty()) buf.push_back(0);
        if (buf.size() < 2) buf.push_back(ph.facet);
        buf.back() = ph.facet * 2u + (back ? 1u : 0u);
        h.add(buf);
    }
    return h;
}

GroupingReport buildGroupedMap(const PhotonMapData& map, const Scene& scene,
                               const GroupingSettings& gs, const RenderControl& control,
                               GroupedPhotonMap& out, uint32_t nearest, BeamMemory* beams) {
    GroupingReport rep;
    rep.photons = map.photons.size();
    std::vector<Vec3f> normals;
    HistorySet hist = receiverSidedHistories(map, facetNormals(scene), normals);
    MergeOptions mo;
    mo.minPhotons = std::max<uint32_t>(1, gs.minPhotons);
    mo.validFraction = gs.validFraction;
    mo.simplifyStep = gs.simplifyStep;
    mo.cancel = control.cancel;
    // A later pass of a progressive render clusters under the first pass's merge, so its beams
    // have the histories (the keys) they had then.
    if (beams && beams->merged) {
        rep.merge = clusterWithLabels(hist, beams->labels, mo);
    } else {
        rep.merge = clusterAndMerge(hist, specularMeshes(scene), scene.facetCount(), mo);
        if (beams) beams->labels = rep.merge.labels, beams->merged = true;
    }
    if (control.canceled()) throw RenderCanceled();
    std::vector<uint64_t> keys;
    if (beams) {
        const Clustering& c = rep.merge.clustering;
        keys.resize(c.groupCount());
        for (uint32_t g = 0; g < c.groupCount(); ++g)
            keys[g] = hashHistory(hist[c.photonsOf(g)[0]]);
    }
    std::vector<float> flux(map.photons.size());
    for (size_t i = 0; i < flux.size(); ++i) {
        Vec3f p = map.photons[i].relativePower();
        flux[i] = (p.x + p.y + p.z) / 3;
    }
    rep.noiseFluxShare = noiseFluxShare(rep.merge.clustering, flux);
    double t0 = nowSeconds();
    GroupMapSettings ms;
    ms.boundaryM = gs.boundaryM;
    ms.sharedMinPhotons = nearest;
    out.build(map.photons, normals, rep.merge.clustering, map.powerScale, ms, keys, beams);
    rep.buildSeconds = nowSeconds() - t0;
    // What the fallback recovered; the rest of the noise flux is dropped.
    double total = 0, absorbed = 0;
    for (float f : flux) total += f;
    for (uint32_t i : out.absorbedNoise()) absorbed += flux[i];
    rep.absorbedPhotons = out.absorbedNoise().size();
    rep.droppedFluxShare = total > 0 ? std::max(0.0, rep.noiseFluxShare - absorbed / total) : 0.0;
    return rep;
}

void reportGrouping(const GroupingReport& r, const GroupedPhotonMap& map, const std::string& p,
                    RenderStats& stats) {
    const Clustering& c = r.merge.clustering;
    stats.set("grouping", p + "_photons", int64_t(r.photons), "photons");
    stats.set("grouping", p + "_groups", int64_t(c.groupCount()), "groups");
    stats.set("grouping", p + "_valid_groups", int64_t(c.validGroupCount()), "groups");
    stats.set("grouping", p + "_valid_photon_share", 100.0 * c.validShare(), "%");
    stats.set("grouping", p + "_noise_flux_share", 100.0 * r.noiseFluxShare, "%");
    stats.set("grouping", p + "_absorbed_noise_photons", int64_t(r.absorbedPhotons), "photons");
    stats.set("grouping", p + "_dropped_flux_share", 100.0 * r.droppedFluxShare, "%");
    stats.set("grouping", p + "_merge_rounds", int64_t(r.merge.rounds), "rounds");
    stats.set("grouping", p + "_reduced_vertex_share",
              r.merge.curve.empty() ? 0.0 : r.merge.curve.back().reducedVertexPct, "%");
    stats.set("grouping", p + "_specular_vertices", int64_t(r.merge.specularVertices), "vertices");
    stats.set("grouping", p + "_reached_valid_fraction", r.merge.reachedTarget);
    if (!r.merge.reachedTarget && r.photons > 0) {
        char msg[200];
        std::snprintf(msg, sizeof msg,
                      "%s map: valid-photon share %.1f%% stays below grouping.valid_fraction after "
                      "%u merge rounds (%.1f%% of the photons' flux dropped with noise groups)",
                      p.c_str(), 100.0 * c.validShare(), r.merge.rounds,
                      100.0 * r.droppedFluxShare);
        stats.warn(msg);
    }
    if (r.merge.rejectedFaces)
        stats.warn(
            std::to_string(r.merge.rejectedFaces) +
            " specular faces could not be simplified (degenerate or non-manifold; labels kept)");
    stats.set("grouping", p + "_hash_collisions", int64_t(c.hashCollisions), "");
    stats.set("grouping", p + "_strip_groups",
              int64_t(map.degenerateGroups(GroupBoundary::Kind::Strip)), "groups");
    stats.set("grouping", p + "_disk_groups",
              int64_t(map.degenerateGroups(GroupBoundary::Kind::Disk)), "groups");
    stats.set("grouping", p + "_max_bounding_radius", double(map.maxRadius()), "");
    stats.set("grouping", p + "_group_build_s", r.buildSeconds, "s");
    stats.set("grouping", p + "_grid_cells", int64_t(map.gridCells()), "cells");
    stats.set("grouping", p + "_grid_entries", int64_t(map.gridEntries()), "entries");
    stats.set("grouping", p + "_grid_inside_share",
              map.gridEntries()
                  ? 100.0 * double(map.gridInsideEntries()) / double(map.gridEntries())
                  : 0.0,
              "%");
    stats.set("grouping", p + "_grid_cell_size", double(maxComponent(map.gridCellSize())), "");
    const std::array<uint32_t, 3> sub = map.gridSubcells();
    stats.set("grouping", p + "_grid_subcells",
              std::to_string(sub[0]) + "x" + std::to_string(sub[1]) + "x" + std::to_string(sub[2]),
              "");
    // The LOD curve (figs. 5.5/5.6): one point per round, and the same as CSV text.
    std::ostringstream csv;
    csv << "round,reduced_vertex_pct,valid_photon_pct,groups,valid_groups\n";
    for (size_t k = 0; k < r.merge.curve.size(); ++k) {
        const MergeRound& m = r.merge.curve[k];
        char key[64];
        std::snprintf(key, sizeof key, "%s_lod_%02zu", p.c_str(), k);
        char val[96];
        std::snprintf(val, sizeof val, "%.2f%% reduced -> %.2f%% valid", m.reducedVertexPct,
                      m.validPhotonPct);
        stats.set("grouping", key, std::string(val));
        csv << k << ',' << m.reducedVertexPct << ',' << m.validPhotonPct << ',' << m.groups << ','
            << m.validGroups << '\n';
    }
    stats.set("grouping", p + "_lod_csv", csv.str());
    stats.set("memory", "grouped_" + p + "_map_bytes", int64_t(map.memoryBytes()), "B");
}

bool GpmIntegrator::wantsHistories(const SceneDesc& desc) const {
    return desc.render.grouping.groupCaustic || desc.render.grouping.groupGlobal;
}

bool GpmIntegrator::supportsAov(Aov a) const {
    return a == Aov::Groups || PhotonMapIntegrator::supportsAov(a);
}

Vec3f GpmIntegrator::extraAov(Aov a, const Hit& hit, const Vec3f& n,
                              QueryContext* causticContext) const {
    if (a != Aov::Groups || !causticContext || m_causticLookup != &m_causticGroups)
        return {0, 0, 0};
    // The caustic group whose boundary holds the point (lowest index), as a hashed colour: the
    // struck groups of the caustic estimate just made here, from its context.
    std::span<const uint32_t> struck;
    m_causticGroups.regionIds(*causticContext, hit.p, n, struck);
    if (struck.empty()) return {0, 0, 0};
    uint64_t h = m_causticGroups.groups()[struck[0]].sourceGroup * 0x9e3779b97f4a7c15ull;
    h ^= h >> 29;
    return {float((h >> 8) & 255) / 255.0f, float((h >> 16) & 255) / 255.0f,
            float((h >> 24) & 255) / 255.0f};
}

void GpmIntegrator::buildLookups(PhotonPassResult& pass, const Scene& scene, const SceneDesc& desc,
                                 const RenderControl& control, RenderStats& stats) {
    const GroupingSettings& gs = desc.render.grouping;
    PhaseMemory memory(stats, "grouping");
    m_causticLookup = m_globalLookup = nullptr;
    double cluster = 0, merge = 0;
    uint32_t rounds = 0;
    auto progress = [&](const char* phase, double f) {
        if (control.onProgress) control.onProgress({phase, f, 0.3});
    };
    if (m_pass.index == 0) m_causticBeams.clear(), m_globalBeams.clear();
    auto group = [&](PhotonMapData& data, const std::string& prefix, GroupedPhotonMap& out,
                     BeamMemory& beams) {
        progress("cluster", 0);
        GroupingReport r =
            buildGroupedMap(data, scene, gs, control, out, desc.render.photons.nearest,
                            gs.carryBeams ? &beams : nullptr);
        cluster += r.merge.clusterSeconds;
        merge += r.merge.seconds;
        rounds += r.merge.rounds;
        reportGrouping(r, out, prefix, stats);
        progress("merge", 1);
    };
    // Caustic map.
    if (!pass.caustic.photons.empty()) {
        if (gs.groupCaustic) {
            group(pass.caustic, "caustic", m_causticGroups, m_causticBeams);
            m_causticLookup = &m_causticGroups;
            stats.effect("grouped_caustic_map", true, "grouping.maps contains caustic");
        } else {
            m_causticTree.build(std::move(pass.caustic.photons));
            m_causticKd = KdTreeLookup(&m_causticTree, pass.caustic.powerScale);
            m_causticLookup = &m_causticKd;
            stats.effect("grouped_caustic_map", false, "grouping.maps has no caustic");
        }
    }
    // Global map: grouped only on request (4.6 uses the standard map for soft indirect light).
    if (!pass.global.photons.empty()) {
        if (gs.groupGlobal) {
            group(pass.global, "global", m_globalGroups, m_globalBeams);
            m_globalLookup = &m_globalGroups;
            stats.effect("grouped_global_map", true, "grouping.maps contains global");
        } else {
            m_globalTree.build(std::move(pass.global.photons));
            m_globalKd = KdTreeLookup(&m_globalTree, pass.global.powerScale);
            m_globalLookup = &m_globalKd;
            stats.effect("grouped_global_map", false,
                         "grouping.maps has no global: standard global map (dissertation 4.6)");
        }
    }
    stats.set("phases", "cluster_s", cluster, "s");
    stats.set("phases", "merge_s", merge, "s");
    stats.set("grouping", "merge_rounds", int64_t(rounds), "rounds");
}

RenderResult GpmIntegrator::render(const Scene& scene, const SceneDesc& desc, const PassInfo& pass,
                                   const RenderControl& control) {
    RenderResult r = PhotonMapIntegrator::render(scene, desc, pass, control);
    // Per-query work of the double-layer trees (after the render pass).
    auto perQuery = [&](const GroupedPhotonMap& m, const std::string& p) {
        const GroupQueryCounters c = m.counters();
        uint64_t q = c.queries;
        if (q == 0 && m.empty()) return;
        auto per = [&](uint64_t v) { return q ? double(v) / double(q) : 0.0; };
        r.stats.set("grouping", p + "_queries", int64_t(q), "queries");
        r.stats.set("grouping", p + "_tree_nodes_per_query", per(c.nodesVisited), "nodes");
        r.stats.set("grouping", p + "_sphere_hits_per_query", per(c.sphereTests), "groups");
        r.stats.set("grouping", p + "_side_rejects_per_query", per(c.sideRejects), "groups");
        r.stats.set("grouping", p + "_boundary_tests_per_query", per(c.boundaryTests), "tests");
        r.stats.set("grouping", p + "_groups_struck_per_query", per(c.groupsStruck), "groups");
        uint64_t cq = c.coverageQueries;
        r.stats.set("grouping", p + "_coverage_normalisation", m.settings().coverageNormalisation);
        r.stats.set("grouping", p + "_mean_coverage",
                    cq ? double(c.coverageMicros) * 1e-6 / double(cq) : 1.0, "");
        r.stats.set("grouping", p + "_coverage_clamped_share",
                    cq ? 100.0 * double(c.coverageClamped) / double(cq) : 0.0, "%");
        if (c.sideGroups > 0)
            r.stats.set("grouping", p + "_side_proven_share",
                        100.0 * double(c.sideProven) / double(c.sideGroups), "%");
    };
    perQuery(m_causticGroups, "caustic");
    perQuery(m_globalGroups, "global");
    return r;
}

std::unique_ptr<Integrator> makeGpmIntegrator() {
    return std::make_unique<GpmIntegrator>();
}

} // namespace gpm
