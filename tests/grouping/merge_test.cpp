// QEM merging: labels stay on surviving faces, shared histories stay shared, the valid share
// only grows, and the dissertation's 32,512-face sphere merges in well under a few seconds.
#include "engine/grouping/merge.h"
#include "engine/integrators/gpm/gpm_integrator.h"
#include "engine/photon_map/photon_tracer.h"
#include "engine/scene/scene.h"
#include "core/stats.h"
#include "sceneformat/parser.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <string>

using namespace gpm;
using namespace gpm::testing;

namespace {
constexpr uint32_t kBase = 100;   // the sphere's facet ids start here (0..99: other objects)
constexpr uint32_t kReceiver = 7; // a floor facet id (non-specular, never relabelled)
} // namespace

TEST(Merge, UvSphereHasTheDissertationFaceCount) {
    MergeMesh m = uvSphere(128, 128, 0.5f, 0);
    EXPECT_EQ(m.triangles.size(), 32512u);
    FacetMerger merger({m}, 32512);
    EXPECT_EQ(merger.originalVertices(), m.positions.size());
    EXPECT_EQ(merger.rejectedFaces(), 0u);
}

TEST(Merge, RoundKeepsLabelsOnSurvivingFacesAndSharedHistories) {
    const uint32_t seg = 32, rings = 32;
    MergeMesh mesh = uvSphere(seg, rings, 0.5f, kBase);
    const uint32_t limit = kBase + uint32_t(mesh.triangles.size());
    HistorySet h = sphereHistories(20000, seg, rings, kBase, kReceiver, 3);
    for (auto rule : {RelabelRule::AroundVertex, RelabelRule::RemovedOnly}) {
        HistorySet hist = h;
        FacetMerger merger({mesh}, limit, rule);
        Clustering before = clusterHistories(hist, 3);
        for (int round = 0; round < 4; ++round) {
            size_t removed = merger.simplifyRound(0.1f);
            EXPECT_GT(removed, 0u);
            relabelHistories(hist, merger.labels());
            auto alive = merger.survivingLabels();
            std::set<uint32_t> aliveSet(alive.begin(), alive.end());
            for (size_t i = 0; i < hist.size(); ++i) {
                auto s = hist[i];
                ASSERT_EQ(s.size(), 4u);
                EXPECT_EQ(s[0], 0u);        // the light index is never relabelled
                EXPECT_EQ(s[3], kReceiver); // nor the receiver
                EXPECT_TRUE(aliveSet.count(s[1]) && aliveSet.count(s[2]))
                    << "photon " << i << " refers to a removed face";
            }
            Clustering after = clusterHistories(hist, 3);
            for (uint32_t g = 0; g < before.groupCount(); ++g) {
                auto mem = before.photonsOf(g);
                for (uint32_t p : mem) ASSERT_EQ(after.groupOf[p], after.groupOf[mem[0]]);
            }
            EXPECT_LE(after.groupCount(), before.groupCount());
            EXPECT_GE(after.validShare(), before.validShare());
            before = std::move(after);
        }
        EXPECT_NEAR(merger.reducedVertexShare(), 0.4, 0.02);
        // Non-specular ids are untouched.
        for (uint32_t f = 0; f < kBase; ++f) EXPECT_EQ(merger.labels()[f], f);
    }
}

TEST(Merge, FlatFacetsMergeInsideFirst) {
    // A flat square of 8x8 quads all in ONE facet next to a second facet: collapsing inside a
    // flat facet has zero quadric cost and changes no label.
    MergeMesh m;
    const int n = 8;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) m.positions.push_back({float(i), 0, float(j)});
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n) + 2,
                     d = a + uint32_t(n) + 1;
            m.triangles.push_back({a, c, b});
            m.triangles.push_back({a, d, c});
            m.facets.push_back(5), m.facets.push_back(5);
        }
    FacetMerger merger({m}, 6);
    merger.simplifyRound(0.1f);
    EXPECT_EQ(merger.labels()[5], 5u);
    EXPECT_EQ(merger.survivingLabels(), std::vector<uint32_t>{5});
}

TEST(Merge, LoopReachesTheTargetAndRecordsTheCurve) {
    const uint32_t seg = 64, rings = 64;
    MergeMesh mesh = uvSphere(seg, rings, 0.5f, kBase);
    HistorySet h = sphereHistories(30000, seg, rings, kBase, kReceiver, 4);
    MergeOptions o;
    o.validFraction = 0.9f;
    o.simplifyStep = 0.05f;
    MergeResult r = clusterAndMerge(h, {mesh}, kBase + uint32_t(mesh.triangles.size()), o);
    ASSERT_GE(r.curve.size(), 2u);
    EXPECT_LT(r.curve.front().validPhotonPct, 90.0); // it needed merging
    EXPECT_EQ(r.curve.front().reducedVertexPct, 0.0);
    for (size_t i = 1; i < r.curve.size(); ++i) {
        EXPECT_GT(r.curve[i].reducedVertexPct, r.curve[i - 1].reducedVertexPct);
        EXPECT_GE(r.curve[i].validPhotonPct, r.curve[i - 1].validPhotonPct);
    }
    EXPECT_TRUE(r.reachedTarget);
    EXPECT_GE(r.clustering.validShare(), 0.9);
    EXPECT_EQ(r.rounds + 1, r.curve.size());
    // Stops once reached: the previous round was still below the target.
    EXPECT_LT(r.curve[r.curve.size() - 2].validPhotonPct, 90.0);
}

TEST(Merge, NoSpecularMeshOrAlreadyValidMeansNoRounds) {
    HistorySet h;
    for (int i = 0; i < 10; ++i) h.add({0, 3, 9});
    MergeResult r = clusterAndMerge(h, {}, 10, MergeOptions{});
    EXPECT_EQ(r.rounds, 0u);
    EXPECT_TRUE(r.reachedTarget);
    EXPECT_EQ(r.curve.size(), 1u);
}

TEST(Merge, DissertationSphereMergesInSeconds) {
    MergeMesh mesh = uvSphere(128, 128, 0.5f, kBase);
    HistorySet h = sphereHistories(100000, 128, 128, kBase, kReceiver, 5);
    MergeOptions o;
    double t0 = nowSeconds();
    MergeResult r = clusterAndMerge(h, {mesh}, kBase + 32512, o);
    double dt = nowSeconds() - t0;
    std::printf("32,512-face sphere, 100k photons: %u rounds, %.1f%% reduced, %.1f%% valid, "
                "%.3f s (dissertation: 302.77 s)\n",
                r.rounds, r.curve.back().reducedVertexPct, r.curve.back().validPhotonPct, dt);
    EXPECT_GT(r.rounds, 0u);
    EXPECT_GE(r.clustering.validShare(),
              0.9); // time is printed, not asserted (bench: grouping_bench)
}

// ---- The LOD curve on traced photons (figs. 5.5 / 5.6), manual: what moves where it converges.
// build/tests/grouping_tests --gtest_also_run_disabled_tests --gtest_filter='LodExperiments.*'
namespace {
struct TracedScene {
    std::string name;
    std::unique_ptr<Scene> scene;
    HistorySet histories;         // receiver-sided, as the gpm integrator clusters them
    size_t meshVertices = 0;      // the specular meshes' vertex count as loaded (before welding)
    std::vector<Vec3f> positions; // where each photon was stored
    Vec3f lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f}; // the specular meshes' bounds
};

// reverseMeshes: every `type: mesh` object with its triangles' winding reversed. scenes/data/
// bunny.ply is wound outward (reversed in the file: it had signed volume < 0); reversing it here
// gives the inward bunny back, which the engine, taking the winding normal as outward, renders as
// a bunny-shaped bubble of air in glass.
TracedScene traceScene(const std::string& file, uint64_t causticPhotons, bool reverseMeshes = false,
                       uint64_t seed = 1) {
    TracedScene t;
    t.name = std::string(file) + (reverseMeshes ? " (reversed)" : "");
    ParseOptions po;
    po.allowedPaths = {std::string(GPM_SOURCE_DIR) + "/scenes/data"};
    SceneParseResult r = parseSceneFile(std::string(GPM_SOURCE_DIR) + "/scenes/" + file, po);
    if (!r.ok()) return t;
    if (reverseMeshes)
        for (ObjectDesc& o : r.scene->objects)
            if (o.type == ObjectType::Mesh && o.mesh) {
                auto m = std::make_shared<MeshData>(*o.mesh);
                for (auto& tri : m->triangles) std::swap(tri[1], tri[2]);
                o.mesh = m;
            }
    t.scene = std::make_unique<Scene>(*r.scene, SpectralContext{});
    PhotonTracerSettings st;
    st.causticTarget = causticPhotons;
    st.maxDepth = r.scene->render.maxDepth;
    st.seed = seed;
    st.recordHistories = true;
    PhotonPassResult pass = tracePhotons(*t.scene, st, RenderControl{});
    std::vector<Vec3f> normals;
    t.histories = receiverSidedHistories(pass.caustic, facetNormals(*t.scene), normals);
    for (auto& m : specularMeshes(*t.scene)) {
        t.meshVertices += m.positions.size();
        for (auto& p : m.positions) t.lo = vmin(t.lo, p), t.hi = vmax(t.hi, p);
    }
    for (auto& ph : pass.caustic.photons) t.positions.push_back(ph.position);
    return t;
}

// Keeps the light, the first and the last specular entry and the receiver (paths with inner
// reflections then share a history with the direct entry-exit path through the same faces).
HistorySet entryExitOnly(const HistorySet& h) {
    HistorySet out;
    std::vector<uint32_t> b;
    for (size_t i = 0; i < h.size(); ++i) {
        auto s = h[i];
        b.assign(s.begin(), s.end());
        if (b.size() > 4) b = {b[0], b[1], b[b.size() - 2], b.back()};
        out.add(b);
    }
    return out;
}

// The curve to 80 % reduced vertices, and where it first reaches 90 % valid photons.
void printCurve(const char* label, const TracedScene& t, HistorySet h, MergeOptions o) {
    o.validFraction = 0.97f;
    o.maxReduction = 0.8f;
    MergeResult r = clusterAndMerge(h, specularMeshes(*t.scene), t.scene->facetCount(), o);
    double at90 = -1;
    std::string pts;
    for (auto& p : r.curve) {
        if (at90 < 0 && p.validPhotonPct >= 90) at90 = p.reducedVertexPct;
        char buf[32];
        std::snprintf(buf, sizeof buf, " %.1f", p.validPhotonPct);
        pts += buf;
    }
    std::printf("%-28s %-34s groups %6u, 90%% valid at %5.1f%% reduced (of %zu welded, %zu "
                "loaded vertices) | valid%% per 5%%:%s\n",
                t.name.c_str(), label, r.curve.front().groups, at90, r.specularVertices,
                t.meshVertices, pts.c_str());
}
// The default loop by hand, per round: noise groups' share of all groups (fig. 5.1: 95 %), and
// the valid share of each path class by its specular entries (1: reflected off the outside,
// 2: straight through, 3+: inner reflections) with that class's share of the photons.
void printClasses(const TracedScene& t) {
    HistorySet h = t.histories;
    std::vector<int> cls(h.size());
    size_t count[3] = {0, 0, 0};
    for (size_t i = 0; i < h.size(); ++i) {
        cls[i] = std::clamp(int(h[i].size()) - 3, 0, 2);
        ++count[cls[i]];
    }
    // One specular entry but stored on the floor under the object: out through an open hole.
    size_t under = 0;
    for (size_t i = 0; i < h.size(); ++i) {
        const Vec3f& p = t.positions[i];
        under += cls[i] == 0 && p.y < 1e-3f && p.x > t.lo.x && p.x < t.hi.x && p.z > t.lo.z &&
                 p.z < t.hi.z;
    }
    std::printf("  classes: %.1f%% one specular entry (%.1f%% of all on the floor under the "
                "object), %.1f%% two, %.1f%% three or more\n",
                100.0 * count[0] / h.size(), 100.0 * under / h.size(), 100.0 * count[1] / h.size(),
                100.0 * count[2] / h.size());
    FacetMerger merger(specularMeshes(*t.scene), t.scene->facetCount());
    for (int round = 0; round <= 12; ++round) {
        if (round > 0) {
            merger.simplifyRound(0.05f);
            relabelHistories(h, merger.labels());
        }
        Clustering c = clusterHistories(h, 3);
        size_t valid[3] = {0, 0, 0};
        for (size_t i = 0; i < h.size(); ++i) valid[cls[i]] += c.isValid(c.groupOf[i]) ? 1 : 0;
        std::printf("  %4.1f%% reduced: %5.1f%% valid, noise groups %5.1f%% of %6u; valid by "
                    "class %5.1f %5.1f %5.1f\n",
                    100 * merger.reducedVertexShare(), 100 * c.validShare(),
                    100.0 * (c.groupCount() - c.validGroupCount()) / c.groupCount(), c.groupCount(),
                    100.0 * valid[0] / std::max<size_t>(1, count[0]),
                    100.0 * valid[1] / std::max<size_t>(1, count[1]),
                    100.0 * valid[2] / std::max<size_t>(1, count[2]));
    }
}
} // namespace

const std::vector<std::pair<const char*, bool>> kLodScenes = {
    {"dissertation/fig5_1_glass_sphere.yaml", false}, // the dissertation's UV sphere
    {"glass_sphere.yaml", false},                     // a 20,480-face icosphere
    {"dissertation/fig5_6_bunny.yaml", false},        // the file as shipped, wound outward: glass
    {"dissertation/fig5_6_bunny.yaml", true}}; // reversed, inward: the air bubble it used to be

TEST(LodExperiments, DISABLED_PathClasses) {
    for (auto [file, reverse] : kLodScenes) {
        TracedScene t = traceScene(file, 100000, reverse);
        ASSERT_TRUE(t.scene) << file;
        std::printf("%s\n", t.name.c_str());
        printClasses(t);
    }
}

TEST(LodExperiments, DISABLED_WhereTheCurveConverges) {
    for (auto [file, reverse] : kLodScenes) {
        TracedScene t = traceScene(file, 100000, reverse);
        ASSERT_TRUE(t.scene) << file;
        std::printf("%s: %zu caustic photons\n", t.name.c_str(), t.histories.size());
        MergeOptions base;
        printCurve("AroundVertex, min 3 (default)", t, t.histories, base);
        MergeOptions ro = base;
        ro.rule = RelabelRule::RemovedOnly;
        printCurve("RemovedOnly", t, t.histories, ro);
        MergeOptions m2 = base;
        m2.minPhotons = 2;
        printCurve("min_photons 2", t, t.histories, m2);
        printCurve("entry/exit faces only", t, entryExitOnly(t.histories), base);
        for (uint64_t n : {50000ull, 200000ull}) {
            TracedScene u = traceScene(file, n, reverse);
            printCurve(("photons " + std::to_string(n)).c_str(), u, u.histories, base);
        }
    }
}

// Why the dissertation's UV sphere converges early (docs/gpm.md decision 7): QEM takes its polar
// caps first (tiny, nearly coplanar triangles), the caps the overhead light's beam crosses, and
// leaves the band around the equator whole. Faces per surviving label, per 30-degree band.
TEST(Merge, UvSphereLosesItsPolarCapsFirst) {
    MergeMesh m = uvSphere(128, 128, 0.45f, 0);
    std::vector<int> band(m.triangles.size());
    for (size_t t = 0; t < m.triangles.size(); ++t) {
        auto& tri = m.triangles[t];
        float y = (m.positions[tri[0]].y + m.positions[tri[1]].y + m.positions[tri[2]].y) / 3;
        float polar = std::acos(std::clamp(y / 0.45f, -1.0f, 1.0f)) * 180 / kPi;
        band[t] = std::min(5, int(polar / 30)); // 0-30, 30-60, ..., 150-180 degrees
    }
    FacetMerger merger({m}, uint32_t(m.triangles.size()));
    std::array<double, 6> perLabel{};
    for (int round = 0; round <= 5; ++round) {
        if (round) merger.simplifyRound(0.05f);
        std::set<uint32_t> labels[6];
        size_t faces[6] = {};
        for (size_t t = 0; t < band.size(); ++t) {
            labels[band[t]].insert(merger.labels()[m.facets[t]]);
            ++faces[band[t]];
        }
        std::printf("%4.1f%% reduced, faces per label by polar band:",
                    100 * merger.reducedVertexShare());
        for (int b = 0; b < 6; ++b) {
            perLabel[b] = double(faces[b]) / double(labels[b].size());
            std::printf(" %6.2f", perLabel[b]);
        }
        std::printf("\n");
    }
    EXPECT_NEAR(merger.reducedVertexShare(), 0.25, 1e-3);
    // Measured 374.9 and 328.0 for the caps, 1.00 for 60-120 degrees.
    EXPECT_GT(perLabel[0], 100.0);
    EXPECT_GT(perLabel[5], 100.0);
    EXPECT_LT(perLabel[2], 1.01);
    EXPECT_LT(perLabel[3], 1.01);
}
