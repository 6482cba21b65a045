// Rays through the vertices and along the edges of every gem cut: a closed stone never leaks (hits
// along a ray alternate entering/leaving, first entering, last leaving), hits are finite; photons
// landing exactly on a floor vertex give finite pm/gpm images.
#include "engine/scene/scene.h"
#include "sceneformat/gems/gem.h"
#include "tests/robustness/robustness_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <utility>
#include <vector>

using namespace gpm;
using gpm::test::parseScene;
using gpm::test::renderFinite;

namespace {

SceneDesc gemScene(GemCut cut) {
    SceneDesc s;
    s.name = "gem_rays";
    MaterialDesc m;
    m.name = "glass";
    m.type = MaterialType::Dielectric;
    m.ior.constant = 2.4;
    s.materials.push_back(m);
    ObjectDesc o;
    o.type = ObjectType::Gem;
    o.material = "glass";
    o.gem.cut = cut;
    o.gem.ratio = defaultRatio(cut);
    o.gem.proportions = defaultProportions(cut);
    o.mesh = std::make_shared<const MeshData>(generateGem(o.gem));
    s.objects.push_back(o);
    return s;
}

bool finiteHit(const Hit& h) {
    return std::isfinite(h.t) && std::isfinite(h.p.x) && std::isfinite(h.p.y) &&
           std::isfinite(h.p.z) && std::isfinite(h.ng.x) && std::isfinite(h.ng.y) &&
           std::isfinite(h.ng.z) && std::abs(length(h.ng) - 1.0f) < 1e-3f;
}

struct Tally {
    int rays = 0, leaks = 0, nonFinite = 0, insideMisses = 0;
};

// Traces the whole line from `o` along `d` through the stone (straight, no refraction): the hit
// sequence must be enter, leave, enter, leave, ... and hold at least one pair. `spawn` continues
// from each hit with spawnRay (the renderer's offset origin); otherwise along the same line just
// past the hit (what the mesh and Embree alone decide).
void traceThrough(const Scene& scene, Vec3f o, Vec3f d, Tally& t, bool spawn) {
    ++t.rays;
    Ray ray{o, d, 0.0f, kInfinity};
    std::vector<bool> fronts;
    Hit h;
    for (int i = 0; i < 16 && scene.intersect(ray, h); ++i) {
        if (!finiteHit(h)) {
            ++t.nonFinite;
            return;
        }
        fronts.push_back(h.frontFace);
        if (spawn)
            ray = spawnRay(h, d);
        else
            ray = Ray{o, d, h.t + 1e-5f * std::max(1.0f, h.t), kInfinity};
        h = Hit{};
    }
    bool ok = fronts.size() >= 2 && fronts.size() % 2 == 0;
    for (size_t i = 0; ok && i < fronts.size(); ++i) ok = fronts[i] == (i % 2 == 0);
    if (!ok) {
        ++t.leaks;
        if (std::getenv("GPM_DEBUG_LEAKS")) {
            std::printf("leak o=(%g %g %g) d=(%g %g %g) hits:", o.x, o.y, o.z, d.x, d.y, d.z);
            for (bool f : fronts) std::printf(" %s", f ? "enter" : "leave");
            std::printf("\n");
        }
    }
}

// From a point inside the stone towards `target` on its surface: the first hit leaves the stone.
void traceOut(const Scene& scene, Vec3f inside, Vec3f target, Tally& t) {
    ++t.rays;
    Vec3f d = normalize(target - inside);
    Hit h;
    if (!scene.intersect(Ray{inside, d, 0.0f, kInfinity}, h)) {
        ++t.insideMisses;
        return;
    }
    if (!finiteHit(h))
        ++t.nonFinite;
    else if (h.frontFace)
        ++t.leaks;
}

class GemEdgeRays : public ::testing::TestWithParam<GemCut> {};

void raysThroughVerticesAndEdges(GemCut cut, bool spawn) {
    SceneDesc desc = gemScene(cut);
    Scene scene(desc, SpectralContext{});
    const MeshData& mesh = *desc.objects[0].mesh;
    Vec3f c(0, 0, 0);
    for (auto& p : mesh.positions) c += p;
    c = c / float(mesh.positions.size());
    // Interior targets: the centroid and points around it, well inside a stone of diameter 1.
    std::vector<Vec3f> inner = {c, c + Vec3f(0.08f, 0.02f, 0), c + Vec3f(-0.05f, -0.03f, 0.07f),
                                c + Vec3f(0.01f, 0.05f, -0.09f)};
    std::set<std::pair<uint32_t, uint32_t>> edges;
    for (auto& tri : mesh.triangles)
        for (int k = 0; k < 3; ++k) {
            uint32_t a = tri[size_t(k)], b = tri[size_t((k + 1) % 3)];
            edges.insert({std::min(a, b), std::max(a, b)});
        }
    Tally t;
    auto throughPoint = [&](Vec3f p) {
        for (Vec3f q : inner) {
            Vec3f d = normalize(q - p);
            traceThrough(scene, p - d * 3.0f, d, t,
                         spawn);      // from outside, through p, into the stone
            traceOut(scene, q, p, t); // from inside, out through p
        }
    };
    for (const Vec3f& v : mesh.positions) throughPoint(v);
    int grazing = 0, grazingHits = 0;
    for (auto [a, b] : edges) {
        Vec3f pa = mesh.positions[a], pb = mesh.positions[b];
        throughPoint((pa + pb) * 0.5f);
        throughPoint(pa + (pb - pa) * (1.0f / 3.0f));
        // Exactly along the edge: it lies in the surface, so a hit or a miss are both fine, but a
        // hit must be finite.
        if (length(pb - pa) < 1e-6f) continue;
        Vec3f d = normalize(pb - pa);
        Hit h;
        ++grazing;
        if (scene.intersect(Ray{pa - d * 2.0f, d, 0.0f, kInfinity}, h)) {
            ++grazingHits;
            EXPECT_TRUE(finiteHit(h)) << "edge " << a << "-" << b;
        }
    }
    EXPECT_EQ(t.leaks, 0) << "of " << t.rays << " rays";
    EXPECT_EQ(t.nonFinite, 0) << "of " << t.rays << " rays";
    EXPECT_EQ(t.insideMisses, 0) << "rays from inside that left the stone without a hit";
    EXPECT_GT(t.rays, int(mesh.positions.size() * 8));
    std::printf("[          ] %s: %zu vertices, %zu edges, %d rays, %d/%d grazing edge rays hit\n",
                toString(cut), mesh.positions.size(), edges.size(), t.rays, grazingHits, grazing);
}

TEST_P(GemEdgeRays, RaysThroughEveryVertexAndEdgeNeverLeak) {
    raysThroughVerticesAndEdges(GetParam(), false);
}

INSTANTIATE_TEST_SUITE_P(Cuts, GemEdgeRays, ::testing::ValuesIn(kAllCuts),
                         [](const auto& info) { return std::string(toString(info.param)); });

} // namespace

// The same rays continued the renderer's way, with spawnRay from each hit.
TEST(GemEdgeRaysSpawned, BrilliantAndEmeraldNeverReEnter) {
    raysThroughVerticesAndEdges(GemCut::Brilliant, true);
    raysThroughVerticesAndEdges(GemCut::Emerald, true);
}
// At the pear's tip the girdle facets meet at under 90°: a spawned origin that stepped along -ng
// of the facet hit would lie outside the neighbouring facet and the ray would "enter" twice.
TEST(GemEdgeRaysSpawned, PearTipSpawnedRayDoesNotReEnter) {
    raysThroughVerticesAndEdges(GemCut::Pear, true);
}
// The other points and sharp corners: the marquise's and heart's points, the princess's corners.
TEST(GemEdgeRaysSpawned, FancyPointsAndCornersDoNotReEnter) {
    for (GemCut c : {GemCut::Marquise, GemCut::Heart, GemCut::Princess})
        raysThroughVerticesAndEdges(c, true);
}

namespace {

// A floor of four quads meeting at the origin, a point light straight above that vertex, and a
// glass sphere beside it: photons land exactly on the shared vertex and edges.
std::string vertexFloor(const std::string& integrator) {
    return R"(version: 1
name: vertex_photons
render: {integrator: )" +
           integrator + R"(, width: 32, height: 32, spp: 2, max_depth: 6,
         photons: {caustic: 3000, global: 6000, nearest: 30}}
camera: {from: [0, 2.5, 0.01], to: [0, 0, 0], up: [0, 0, -1], fov: 50}
materials:
  floor: {type: matte, color: 0.8}
  glass: {type: dielectric, ior: 1.5}
lights:
  - {type: point, position: [0, 1, 0], color: 1, power: 20}
  - {type: spot, position: [0.5, 1, 0.5], direction: [-0.5, -1, -0.5], angle: 5, color: 1, power: 5}
objects:
  - {type: quad, material: floor, vertices: [[-1, 0, -1], [-1, 0, 0], [0, 0, 0], [0, 0, -1]]}
  - {type: quad, material: floor, vertices: [[-1, 0, 0], [-1, 0, 1], [0, 0, 1], [0, 0, 0]]}
  - {type: quad, material: floor, vertices: [[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 0]]}
  - {type: quad, material: floor, vertices: [[0, 0, -1], [0, 0, 0], [1, 0, 0], [1, 0, -1]]}
  - {type: sphere, material: glass, center: [0.5, 0.3, 0], radius: 0.2, subdivisions: 2}
)";
}

} // namespace

TEST(PhotonsOnAVertex, PointLightAimedAtAFloorVertexPmIsFinite) {
    auto r = renderFinite(parseScene(vertexFloor("pm")));
    EXPECT_GT(gpm::test::meanValue(r.image), 0.0) << "the lit floor is not black";
}

TEST(PhotonsOnAVertex, PointLightAimedAtAFloorVertexGpmIsFinite) {
    auto r = renderFinite(parseScene(vertexFloor("gpm")));
    EXPECT_GT(gpm::test::meanValue(r.image), 0.0) << "the lit floor is not black";
}
