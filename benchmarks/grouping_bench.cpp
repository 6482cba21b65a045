// Grouping benchmarks: clustering 1M photon histories (target: well under 0.2 s), merging, group
// queries and estimates, and the diamond's group build on one thread against all of them.
#include "engine/grouping/cluster.h"
#include "engine/grouping/grouped_map.h"
#include "engine/grouping/merge.h"
#include "engine/integrators/gpm/gpm_integrator.h"
#include "sceneformat/parser.h"
#include "tests/grouping/test_meshes.h"
#include "tests/grouping/traced_caustic.h"

#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>

using namespace gpm;

namespace {
// Caustic-like histories: light, 1-4 specular facets out of `facets`, a receiver id.
HistorySet makeHistories(size_t n, uint32_t facets, uint64_t seed) {
    std::mt19937_64 rng(seed);
    HistorySet h;
    h.reserve(n, n * 5);
    std::vector<uint32_t> buf;
    for (size_t i = 0; i < n; ++i) {
        buf.clear();
        buf.push_back(uint32_t(rng() % 2));
        uint32_t depth = 1 + uint32_t(rng() % 4);
        for (uint32_t k = 0; k < depth; ++k) buf.push_back(uint32_t(rng() % facets));
        buf.push_back(0x80000000u | uint32_t(rng() % 8));
        h.add(buf);
    }
    return h;
}
} // namespace

static void BM_Cluster(benchmark::State& state) {
    HistorySet h = makeHistories(size_t(state.range(0)), uint32_t(state.range(1)), 42);
    double share = 0;
    for (auto _ : state) {
        Clustering c = clusterHistories(h, 3);
        share = c.validShare();
        benchmark::DoNotOptimize(c.members.data());
    }
    state.counters["valid_share"] = share;
    state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Cluster)
    ->Args({100000, 40})
    ->Args({1000000, 40})
    ->Args({1000000, 2000})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime() // CPU over all threads: robust to the shared machine's load
    ->UseRealTime();

// The dissertation's glass sphere (32,512 faces, UV 128 x 128) with 100k synthetic coherent
// caustic histories: cluster + QEM merge rounds to a 90% valid share (dissertation: 138 s + 302 s).
static void BM_MergeGlassSphere(benchmark::State& state) {
    MergeMesh mesh = gpm::testing::uvSphere(128, 128, 0.5f, 100);
    HistorySet base = gpm::testing::sphereHistories(size_t(state.range(0)), 128, 128, 100, 7, 5);
    MergeResult r;
    for (auto _ : state) {
        HistorySet h = base;
        r = clusterAndMerge(h, {mesh}, 100 + 32512, MergeOptions{});
        benchmark::DoNotOptimize(r.clustering.members.data());
    }
    state.counters["rounds"] = r.rounds;
    state.counters["reduced_pct"] = r.curve.back().reducedVertexPct;
    state.counters["valid_pct"] = r.curve.back().validPhotonPct;
    state.counters["cluster_s"] = r.clusterSeconds;
    state.counters["merge_s"] = r.seconds;
}
BENCHMARK(BM_MergeGlassSphere)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Photons of disk-shaped beams on the floor y = 0, each beam its own history.
struct FloorBeams {
    std::vector<Photon> photons;
    std::vector<Vec3f> normals;
    HistorySet h;
    template <typename Rng>
    void add(Rng& rng, uint32_t g, float cx, float cz, float rad, int count) {
        std::uniform_real_distribution<float> u(0, 1);
        for (int i = 0; i < count; ++i) {
            float r = rad * std::sqrt(u(rng)), t = 6.2831853f * u(rng);
            Photon p{};
            p.position = {cx + r * std::cos(t), 0, cz + r * std::sin(t)};
            p.setRelativePower({1, 1, 1});
            p.direction = encodeOctahedral({0, 1, 0});
            p.index = uint32_t(photons.size());
            photons.push_back(p);
            normals.push_back({0, 1, 0});
            h.add({0, g, 0});
        }
    }
};

// Grouped-map gathers (the grid, N = 50) over 2,000 beams of 50 photons on a floor.
static void BM_GroupQuery(benchmark::State& state) {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<float> u(0, 1);
    FloorBeams beams;
    for (uint32_t g = 0; g < 2000; ++g) {
        float cx = 10 * u(rng), cz = 10 * u(rng), rad = 0.05f + 0.2f * u(rng);
        beams.add(rng, g, cx, cz, rad, 50);
    }
    auto& [photons, normals, h] = beams;
    Clustering c = clusterHistories(h, 3);
    GroupedPhotonMap map;
    map.build(photons, normals, c, 1.0f, GroupMapSettings{});
    std::vector<GatheredPhoton> out;
    size_t found = 0;
    {
        GroupQueryContext ctx(map); // adds its counts to the map when it ends
        for (auto _ : state) {
            Vec3f q(10 * u(rng), 0, 10 * u(rng));
            found += map.gather(ctx, q, {0, 1, 0}, 50, INFINITY, out);
        }
    }
    const GroupQueryCounters k = map.counters();
    double nq = double(k.queries);
    state.counters["nodes_per_query"] = double(k.nodesVisited) / nq;
    state.counters["boundary_tests_per_query"] = double(k.boundaryTests) / nq;
    state.counters["photons_per_query"] = double(found) / double(state.iterations());
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GroupQuery)->Unit(benchmark::kMicrosecond);

// Radiance estimates (N = 50) per second on the same photons: 12 huge overlapping groups spanning
// a 10 x 10 floor (4k photons each, like the diamond's floor-wide patterns) and 2,000 small beams.
// Arg 0: the plain kd-tree (pm); 1: the grouped map as rendered (grid, shared filtered tree,
// coverage normalisation); 2: the same without coverage (literal eq. 4.1); 3: the dissertation's
// double-layer tree with a search of each struck group's own kd-tree.
static void BM_EstimateGroupedVsPlain(benchmark::State& state) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<float> u(0, 1);
    FloorBeams beams;
    auto add = [&](uint32_t g, float cx, float cz, float rad, int count) {
        beams.add(rng, g, cx, cz, rad, count);
    };
    auto& [photons, normals, h] = beams;
    for (uint32_t g = 0; g < 12; ++g) add(g, 2 + 6 * u(rng), 2 + 6 * u(rng), 3 + u(rng), 4000);
    for (uint32_t g = 12; g < 2012; ++g)
        add(g, 10 * u(rng), 10 * u(rng), 0.05f + 0.2f * u(rng), 50);
    Clustering c = clusterHistories(h, 3);
    const int mode = int(state.range(0));
    GroupMapSettings gs;
    gs.coverageNormalisation = mode != 2;
    GroupedPhotonMap map;
    map.build(photons, normals, c, 1.0f, gs);
    PhotonKdTree tree(photons);
    KdTreeLookup plain(&tree, 1.0f);
    EstimateSettings es;
    std::vector<uint32_t> struck;
    std::vector<GatheredPhoton> out;
    double sum = 0;
    {
        QueryContext plainCtx(plain);
        GroupQueryContext ctx(map); // adds its counts to the map when it ends
        for (auto _ : state) {
            Vec3f q(10 * u(rng), 0, 10 * u(rng)), n(0, 1, 0);
            if (mode == 0) {
                sum += estimateRadianceDiffuse(plain, plainCtx, q, n, Vec3f(1), es).radiance.x;
            } else if (mode == 3) {
                map.struckGroupsTree(q, n, struck, &ctx.counters);
                map.gatherFromGroupTrees(ctx, struck, q, 50, INFINITY, out);
                sum += estimateFromPhotons(out, 50, INFINITY, 1.0f, n, es.kernel, [](const Vec3f&) {
                           return Vec3f(1);
                       }).radiance.x;
            } else {
                sum += estimateRadianceDiffuse(map, ctx, q, n, Vec3f(1), es).radiance.x;
            }
        }
    }
    benchmark::DoNotOptimize(sum);
    const GroupQueryCounters k = map.counters();
    double nq = std::max(1.0, double(k.queries));
    state.counters["candidates_per_query"] = double(k.nodesVisited) / nq;
    state.counters["struck_per_query"] = double(k.groupsStruck) / nq;
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EstimateGroupedVsPlain)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMicrosecond);

// The diamond test's caustic map (scenes/brilliant.yaml, 1M photons; GPM_BENCH_CAUSTIC overrides
// the count), traced and clustered once: GroupedPhotonMap::build (the render's
// grouping.caustic_group_build_s) in an arena of Arg threads (0: every core), the same photons
// for each, so one run prints the serial and the parallel build side by side.
namespace {
struct BrilliantCaustic {
    std::unique_ptr<Scene> scene;
    SceneDesc desc;
    PhotonPassResult pass;
    HistorySet histories;
    std::vector<Vec3f> normals;
    MergeResult merge;
    BrilliantCaustic() {
        SceneParseResult r = parseSceneFile(std::string(GPM_SOURCE_DIR) + "/scenes/brilliant.yaml");
        if (!r.ok()) {
            std::fprintf(stderr, "grouping_bench: scenes/brilliant.yaml does not parse\n");
            std::exit(1);
        }
        desc = *r.scene;
        if (const char* env = std::getenv("GPM_BENCH_CAUSTIC"))
            desc.render.photons.caustic = uint32_t(std::atol(env));
        SpectralContext sc;
        sc.mode = ColorMode::Spectral; // what `spectral: auto` picks for the dispersive diamond
        scene = std::make_unique<Scene>(desc, sc);
        pass = gpm::testing::traceCausticWithHistories(*scene, desc);
        histories = receiverSidedHistories(pass.caustic, facetNormals(*scene), normals);
        MergeOptions mo;
        const GroupingSettings& gs = desc.render.grouping;
        mo.minPhotons = std::max<uint32_t>(1, gs.minPhotons);
        mo.validFraction = gs.validFraction;
        mo.simplifyStep = gs.simplifyStep;
        merge = clusterAndMerge(histories, specularMeshes(*scene), scene->facetCount(), mo);
    }
    static const BrilliantCaustic& get() {
        static const BrilliantCaustic c;
        return c;
    }
};
} // namespace

static void BM_BrilliantGroupBuild(benchmark::State& state) {
    const BrilliantCaustic& b = BrilliantCaustic::get();
    const int threads =
        state.range(0) > 0 ? int(state.range(0)) : tbb::this_task_arena::max_concurrency();
    tbb::task_arena arena(threads);
    GroupMapSettings ms;
    ms.boundaryM = b.desc.render.grouping.boundaryM;
    ms.sharedMinPhotons = b.desc.render.photons.nearest;
    size_t groups = 0;
    for (auto _ : state) {
        GroupedPhotonMap map;
        arena.execute([&] {
            map.build(b.pass.caustic.photons, b.normals, b.merge.clustering,
                      b.pass.caustic.powerScale, ms);
        });
        groups = map.groups().size();
        benchmark::DoNotOptimize(groups);
    }
    state.counters["threads"] = threads;
    state.counters["photons"] = double(b.pass.caustic.photons.size());
    state.counters["valid_groups"] = double(groups);
}
BENCHMARK(BM_BrilliantGroupBuild)
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime() // CPU over all threads beside the wall time
    ->UseRealTime()
    ->Iterations(5);

BENCHMARK_MAIN();
