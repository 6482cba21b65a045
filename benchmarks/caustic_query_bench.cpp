// Caustic radiance estimates on the diamond test's own caustic map (scenes/brilliant.yaml, 1M
// caustic photons, traced once), at the points the renderer queries: camera rays followed
// through the stone to their first diffuse hit. pm's kd-tree against the grouped map, one
// thread, the same points in the same order, so the ratio isolates the caustic lookup's share of
// issue 5's render-pass bound. BM_BrilliantCausticEstimate: per-sample estimates;
// BM_BrilliantRegion: the grouped map's region alone (what pixel reuse asks at every sample);
// BM_BrilliantPixelReuse: the render pass's caustic lookups with pixel reuse, per sample.
// GPM_BENCH_CAUSTIC overrides the photon count.
#include "engine/integrators/gpm/gpm_integrator.h"
#include "engine/integrators/integrator.h"
#include "engine/photon_map/photon_tracer.h"
#include "engine/photon_map/pixel_reuse.h"
#include "engine/scene/scene.h"
#include "sceneformat/parser.h"
#include "tests/grouping/traced_caustic.h"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <memory>

// Under `valgrind --tool=callgrind --instr-atstart=no --cache-sim=yes`, only the timed loops are
// instrumented, each run of a benchmark dumped to its own file (numbered in run order): their
// instruction and cache-miss counts compare two builds on a machine too noisy to time them.
// (The photon tracing before them runs uninstrumented, ~15 minutes under valgrind.) Needs the
// `valgrind` package at build time for its header; without it the macros do nothing.
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define GPM_MEASURE_BEGIN() CALLGRIND_START_INSTRUMENTATION
#define GPM_MEASURE_END()                                                                          \
    do {                                                                                           \
        CALLGRIND_STOP_INSTRUMENTATION;                                                            \
        CALLGRIND_DUMP_STATS;                                                                      \
    } while (0)
#else
#define GPM_MEASURE_BEGIN()
#define GPM_MEASURE_END()
#endif

using namespace gpm;

namespace {
struct Query {
    Vec3f p, n;
};
// A sample of the pixel-reuse stream: its diffuse hit (or none) and whether it starts a pixel.
struct Sample {
    Vec3f p, n;
    uint32_t facet;
    bool hit, pixelStart, rowStart;
};

struct BrilliantMaps {
    SceneDesc desc;
    std::unique_ptr<Scene> scene;
    std::unique_ptr<PhotonKdTree> tree;
    std::unique_ptr<KdTreeLookup> pm;
    GroupedPhotonMap gm;
    std::vector<Query> queries;
    std::vector<Sample> samples;

    BrilliantMaps() {
        SceneParseResult r = parseSceneFile(std::string(GPM_SOURCE_DIR) + "/scenes/brilliant.yaml");
        if (!r.ok()) {
            std::fprintf(stderr, "caustic_query_bench: scenes/brilliant.yaml does not parse\n");
            std::exit(1);
        }
        desc = *r.scene;
        const char* env = std::getenv("GPM_BENCH_CAUSTIC");
        if (env) desc.render.photons.caustic = uint32_t(std::atol(env));
        SpectralContext sc;
        sc.mode = ColorMode::Spectral; // what `spectral: auto` picks for the dispersive diamond
        scene = std::make_unique<Scene>(desc, sc);
        PhotonPassResult pass = gpm::testing::traceCausticWithHistories(*scene, desc);
        buildGroupedMap(pass.caustic, *scene, desc.render.grouping, RenderControl{}, gm,
                        desc.render.photons.nearest);
        tree = std::make_unique<PhotonKdTree>(std::move(pass.caustic.photons));
        pm = std::make_unique<KdTreeLookup>(tree.get(), pass.caustic.powerScale);
        // As the render pass makes them: a pixel's samples one after another (4 of its 16, on
        // every other pixel of every other row, to keep an iteration near a second).
        const int w = desc.render.width, h = desc.render.height;
        for (int y = 0; y < h; y += 2)
            for (int x = 0; x < w; x += 2)
                for (uint32_t s = 0; s < 4; ++s) {
                    Rng rng = pixelRng(desc.render.seed, w, x, y, s);
                    SampledWavelengths wl = sc.sampleWavelengths(rng.uniform());
                    SpecularChain c =
                        followSpecularChain(*scene, generateCameraRay(*scene, x, y, rng), wl, rng,
                                            desc.render.maxDepth);
                    if (!c.diffuseHit) continue;
                    const Vec3f n = dot(c.wo, c.hit.ng) >= 0 ? c.hit.ng : -c.hit.ng;
                    queries.push_back({c.hit.p, n});
                }
        // Every sample of every pixel of every 8th row, as the render pass makes them (16 per
        // pixel, the scene's setting), for the pixel-reuse loop.
        const uint32_t spp = desc.render.spp;
        for (int y = 0; y < h; y += 8)
            for (int x = 0; x < w; ++x)
                for (uint32_t s = 0; s < spp; ++s) {
                    Rng rng = pixelRng(desc.render.seed, w, x, y, s);
                    SampledWavelengths wl = sc.sampleWavelengths(rng.uniform());
                    SpecularChain c =
                        followSpecularChain(*scene, generateCameraRay(*scene, x, y, rng), wl, rng,
                                            desc.render.maxDepth);
                    Sample q{};
                    q.pixelStart = s == 0, q.rowStart = s == 0 && x == 0;
                    q.hit = c.diffuseHit && c.depth < desc.render.maxDepth;
                    if (q.hit) {
                        q.p = c.hit.p, q.facet = c.hit.facet;
                        q.n = dot(c.wo, c.hit.ng) >= 0 ? c.hit.ng : -c.hit.ng;
                    }
                    samples.push_back(q);
                }
    }
};

BrilliantMaps& maps() {
    static BrilliantMaps m;
    return m;
}

// Arg 0: pm's kd-tree; 1: the grouped map as rendered.
const PhotonLookup& lookupFor(const BrilliantMaps& m, int64_t arg) {
    return arg == 0 ? static_cast<const PhotonLookup&>(*m.pm) : m.gm;
}
EstimateSettings estimateSettings(const BrilliantMaps& m) {
    EstimateSettings es;
    es.nearest = m.desc.render.photons.nearest;
    return es;
}
// Microseconds per item, `items` items per iteration.
benchmark::Counter microsecondsEach(const benchmark::State& state, size_t items) {
    return benchmark::Counter(double(state.iterations() * items) * 1e-6,
                              benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_BrilliantCausticEstimate(benchmark::State& state) {
    BrilliantMaps& m = maps();
    const PhotonLookup& lookup = lookupFor(m, state.range(0));
    const EstimateSettings es = estimateSettings(m);
    const GroupQueryCounters before = m.gm.counters();
    double sum = 0;
    {
        std::unique_ptr<QueryContext> ctx = lookup.makeContext(); // counts into the map at its end
        GPM_MEASURE_BEGIN();
        for (auto _ : state) // one iteration: every pixel's query, in image order
            for (const Query& q : m.queries)
                sum += estimateRadianceDiffuse(lookup, *ctx, q.p, q.n, Vec3f(0.8f), es).radiance.x;
        GPM_MEASURE_END();
    }
    benchmark::DoNotOptimize(sum);
    state.counters["queries"] = double(m.queries.size());
    state.counters["groups"] = double(m.gm.groups().size());
    if (state.range(0) == 1) { // the grid's size and its work per query
        const GroupQueryCounters after = m.gm.counters();
        const double nq = double(std::max<uint64_t>(1, after.queries - before.queries));
        state.counters["grid_cells"] = double(m.gm.gridCells());
        state.counters["grid_entries"] = double(m.gm.gridEntries());
        state.counters["entries_per_query"] = double(after.nodesVisited - before.nodesVisited) / nq;
        state.counters["boundary_per_query"] =
            double(after.boundaryTests - before.boundaryTests) / nq;
        state.counters["sphere_per_query"] = double(after.sphereTests - before.sphereTests) / nq;
    }
    state.counters["us_per_query"] = microsecondsEach(state, m.queries.size());
}
BENCHMARK(BM_BrilliantCausticEstimate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// What pixel reuse asks of the grouped map at every sample: its region (the struck groups with
// their flux densities), alone, at the same points in the same order.
void BM_BrilliantRegion(benchmark::State& state) {
    BrilliantMaps& m = maps();
    std::vector<PhotonLookup::RegionEntry> region;
    const GroupQueryCounters before = m.gm.counters();
    size_t total = 0;
    {
        GroupQueryContext ctx(m.gm); // counts into the map at its end
        GPM_MEASURE_BEGIN();
        for (auto _ : state)
            for (const Query& q : m.queries) {
                m.gm.region(ctx, q.p, q.n, region);
                total += region.size();
            }
        GPM_MEASURE_END();
    }
    benchmark::DoNotOptimize(total);
    const GroupQueryCounters after = m.gm.counters();
    const double nq = double(std::max<uint64_t>(1, after.queries - before.queries));
    state.counters["entries_per_query"] = double(after.nodesVisited - before.nodesVisited) / nq;
    state.counters["struck_per_query"] = double(after.groupsStruck - before.groupsStruck) / nq;
    state.counters["us_per_query"] = microsecondsEach(state, m.queries.size());
}
BENCHMARK(BM_BrilliantRegion)->Unit(benchmark::kMillisecond);

// The render pass's caustic lookups with pixel reuse (the scene's default, 0.1 of the radius):
// every sample of every 8th row, each pixel's cache reset at its first sample and the search
// hints at each row's, as renderPixels does. Arg 0: pm; 1: gpm. Per sample, reused or not.
void BM_BrilliantPixelReuse(benchmark::State& state) {
    BrilliantMaps& m = maps();
    const PhotonLookup& lookup = lookupFor(m, state.range(0));
    const EstimateSettings es = estimateSettings(m);
    const float reuse = m.desc.render.photons.pixelReuse;
    PixelEstimateCache cache;
    std::unique_ptr<QueryContext> ctx = lookup.makeContext();
    uint64_t reused = 0, made = 0;
    double sum = 0;
    GPM_MEASURE_BEGIN();
    for (auto _ : state)
        for (const Sample& q : m.samples) {
            if (q.rowStart) ctx->resetSearchHint();
            if (q.pixelStart) cache.reset();
            if (!q.hit) continue;
            sum += cache
                       .get(lookup, *ctx, reuse, q.p, q.n, q.facet, reused,
                            [&] {
                                ++made;
                                return estimateRadianceDiffuse(lookup, *ctx, q.p, q.n, Vec3f(0.8f),
                                                               es);
                            })
                       .radiance.x;
        }
    GPM_MEASURE_END();
    benchmark::DoNotOptimize(sum);
    const double it = double(state.iterations());
    state.counters["samples"] = double(m.samples.size());
    state.counters["estimates"] = double(made) / it;
    state.counters["reused"] = double(reused) / it;
    state.counters["us_per_sample"] = microsecondsEach(state, m.samples.size());
}
BENCHMARK(BM_BrilliantPixelReuse)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
} // namespace

BENCHMARK_MAIN();
