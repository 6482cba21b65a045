// The plane pass (engine/scene/plane_pass.h) alone, by kernel: the scalar reference, SSE2, AVX
// and AVX-512, over the planes of a round brilliant (GemDesc's defaults) and rays from random
// points inside it in random directions. Time per ray on one thread; the exits found are summed so
// nothing is optimised away.
// Run: build/benchmarks/plane_pass_bench
#include "core/rng.h"
#include "core/sampling.h"
#include "engine/scene/convex_solid.h"
#include "engine/scene/plane_pass.h"
#include "sceneformat/gems/gem.h"

#include <benchmark/benchmark.h>

#include <vector>

using namespace gpm;

namespace {

struct Fixture {
    ConvexSolid solid;
    PlaneArrays planes;
    std::vector<Vec3f> origins, directions;
};

const Fixture& brilliant() {
    static Fixture f = [] {
        Fixture f;
        MeshData m = generateGem(GemDesc{});
        f.solid = convexSolidOf(m);
        f.planes = PlaneArrays(f.solid);
        Bounds3f b;
        for (const Vec3f& p : m.positions) b.expand(p);
        Rng rng(5, 0);
        while (f.origins.size() < 65536) {
            const Vec3f u = {rng.uniform(), rng.uniform(), rng.uniform()};
            const Vec3f o = b.lo + (b.hi - b.lo) * u;
            bool inside = true;
            for (size_t i = 0; i < f.solid.planes(); ++i) inside &= f.solid.distance(i, o) < -1e-4f;
            if (!inside) continue;
            f.origins.push_back(o);
            f.directions.push_back(sampleUniformSphere(rng.uniform2()));
        }
        return f;
    }();
    return f;
}

// Arg 0: independent rays (throughput). Arg 1: each ray chosen by the previous answer, as a
// photon's next segment starts where the last one ended (latency).
template <typename Kernel> void run(benchmark::State& state, Kernel&& kernel) {
    const Fixture& f = brilliant();
    const PlaneSoa soa = f.planes.soa();
    const bool chained = state.range(0) == 1;
    uint64_t sum = 0;
    size_t i = 0;
    for (auto _ : state) {
        const PlanePassResult r = kernel(soa, f.origins[i], f.directions[i]);
        sum += r.plane;
        i = (i + 1 + (chained ? r.plane & 1 : 0)) & 65535;
    }
    benchmark::DoNotOptimize(sum);
    state.counters["planes"] = double(f.solid.planes());
    state.SetItemsProcessed(int64_t(state.iterations()));
}

void BM_PlanePassScalar(benchmark::State& state) {
    run(state,
        [](const PlaneSoa& s, const Vec3f& o, const Vec3f& d) { return planePassScalar(s, o, d); });
}
#if defined(__x86_64__)
void BM_PlanePassSse(benchmark::State& state) {
    run(state, [](const PlaneSoa& s, const Vec3f& o, const Vec3f& d) {
        return planePassSse(s, o, d, 1e-5f);
    });
}
void BM_PlanePassAvx(benchmark::State& state) {
    if (!planePassHasAvx()) return state.SkipWithError("this CPU has no AVX");
    run(state, [](const PlaneSoa& s, const Vec3f& o, const Vec3f& d) {
        return planePassAvx(s, o, d, 1e-5f);
    });
}
void BM_PlanePassAvx512(benchmark::State& state) {
    if (!planePassHasAvx512()) return state.SkipWithError("this CPU has no AVX-512");
    run(state, [](const PlaneSoa& s, const Vec3f& o, const Vec3f& d) {
        return planePassAvx512(s, o, d, 1e-5f);
    });
}
#endif

} // namespace

BENCHMARK(BM_PlanePassScalar)->Arg(0)->Arg(1);
#if defined(__x86_64__)
BENCHMARK(BM_PlanePassSse)->Arg(0)->Arg(1);
BENCHMARK(BM_PlanePassAvx)->Arg(0)->Arg(1);
BENCHMARK(BM_PlanePassAvx512)->Arg(0)->Arg(1);
#endif
BENCHMARK_MAIN();
