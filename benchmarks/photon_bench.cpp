// Photon pass throughput on the diamond scene (scenes/brilliant.yaml): photons and rays per second
// beside bare Embree rays into the same scene, and k-NN (N = 50) queries per second on the 1M
// caustic photons it stores. Run: build/benchmarks/photon_bench [--benchmark_filter=...]
#include "benchmarks/bare_embree.h"
#include "core/rng.h"
#include "engine/photon_map/estimate.h"
#include "engine/photon_map/photon_tracer.h"
#include "engine/scene/scene.h"
#include "sceneformat/parser.h"

#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <stdexcept>

using namespace gpm;
using gpm::bench::cpuSeconds;

namespace {

struct Fixture {
    SceneDesc desc;
    std::unique_ptr<Scene> scene;
};

Fixture& diamond() {
    static Fixture f = [] {
        Fixture x;
        SceneParseResult r = parseSceneFile(std::string(GPM_SOURCE_DIR) + "/scenes/brilliant.yaml");
        if (!r.ok()) throw std::runtime_error("cannot parse scenes/brilliant.yaml");
        x.desc = *r.scene;
        SpectralContext sc;
        sc.mode = x.desc.hasDispersiveMaterial() ? ColorMode::Spectral : ColorMode::Rgb;
        x.scene = std::make_unique<Scene>(x.desc, sc);
        return x;
    }();
    return f;
}

// Rays photons actually trace: each emitted photon's path segments, recorded by replaying the
// tracer's distribution cheaply is not possible, so the bare-ray baseline uses two kinds of
// incoherent rays into the same scene: emission rays from the lights, and rays from random
// points on the stone's bounding sphere in random directions (the internal bounces).
std::vector<Ray> bareRays(const Scene& scene, size_t n) {
    std::vector<Ray> rays(n);
    Rng rng(7, 0, 0);
    Vec3f c = scene.boundingCenter();
    float r = 0.5f;
    for (const SceneObject& o : scene.objects())
        if (scene.materials()[o.materialIndex].isSpecular()) {
            Bounds3f b;
            for (auto& p : o.mesh->positions) b.expand(p);
            c = b.center();
            r = 0.5f * length(b.diagonal());
        }
    for (size_t i = 0; i < n; ++i) {
        Ray& ray = rays[i];
        if (i % 2 == 0) {
            float pmf;
            int li = scene.lightSampler().sample(rng.uniform(), pmf);
            SampledWavelengths wl = scene.spectral().sampleWavelengths(rng.uniform());
            Vec2f a = rng.uniform2();
            Vec2f b = rng.uniform2();
            LightEmissionSample es = scene.lights()[size_t(li)].sampleEmission(a, b, wl);
            ray = es.ray;
            ray.o = offsetRayOrigin(ray.o, es.n, ray.d);
        } else {
            ray.o = c + sampleUniformSphere(rng.uniform2()) * (r * rng.uniform());
            ray.d = sampleUniformSphere(rng.uniform2());
        }
    }
    return rays;
}

struct Rate {
    double wall = 0, cpu = 0; // rays per wall second, per CPU second
};

Rate replayRate(const Scene& scene, const std::vector<Ray>& rays) {
    std::atomic<uint64_t> hits{0};
    double t0 = nowSeconds(), c0 = cpuSeconds();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096), [&](auto& range) {
        uint64_t h = 0;
        for (size_t i = range.begin(); i != range.end(); ++i) {
            Hit hit;
            h += scene.intersect(rays[i], hit);
        }
        hits += h;
    });
    Rate r;
    r.wall = double(rays.size()) / (nowSeconds() - t0);
    r.cpu = double(rays.size()) / (cpuSeconds() - c0);
    return r;
}

// Truly bare Embree (bench::BareEmbreeScene) and rtcIntersect1 alone on the given rays.
Rate rawEmbreeRate(const Scene& scene, const std::vector<Ray>& rays) {
    bench::BareEmbreeScene bare(scene);
    RTCScene rs = bare.get();
    std::atomic<uint64_t> hits{0};
    double t0 = nowSeconds(), c0 = cpuSeconds();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096), [&](auto& range) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        uint64_t h = 0;
        for (size_t i = range.begin(); i != range.end(); ++i) {
            RTCRayHit rh;
            bench::BareEmbreeScene::toEmbree(rays[i], rh);
            rtcIntersect1(rs, &ctx, &rh);
            h += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
        hits += h;
    });
    Rate out;
    out.wall = double(rays.size()) / (nowSeconds() - t0);
    out.cpu = double(rays.size()) / (cpuSeconds() - c0);
    return out;
}

void BM_BareEmbreeRays(benchmark::State& state) {
    const Scene& scene = *diamond().scene;
    std::vector<Ray> rays = bareRays(scene, 1000000);
    for (auto _ : state) {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096), [&](auto& range) {
            for (size_t i = range.begin(); i != range.end(); ++i) {
                Hit hit;
                benchmark::DoNotOptimize(scene.intersect(rays[i], hit));
            }
        });
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(rays.size()));
}

// The photon pass of the diamond test: state.range(0) caustic photons, 100k global.
void BM_PhotonPass(benchmark::State& state) {
    Fixture& f = diamond();
    PhotonTracerSettings st;
    st.causticTarget = uint64_t(state.range(0));
    st.globalTarget = 100000;
    st.maxDepth = f.desc.render.maxDepth;
    st.seed = 1;
    PhotonPassResult last;
    double seconds = 0, cpu = 0;
    for (auto _ : state) {
        double c0 = cpuSeconds();
        last = tracePhotons(*f.scene, st, RenderControl{});
        cpu += cpuSeconds() - c0;
        seconds += last.seconds;
    }
    double it = double(state.iterations());
    double rays = double(last.rays) * it;
    // The bare baselines: the very rays the photon pass cast (every 32nd photon's rays, both
    // passes), replayed through Scene::intersect alone and through raw rtcIntersect1.
    st.recordRaysEvery = 32;
    PhotonPassResult rec = tracePhotons(*f.scene, st, RenderControl{});
    Rate bare = replayRate(*f.scene, rec.recordedRays);
    Rate raw = rawEmbreeRate(*f.scene, rec.recordedRays);
    state.counters["photons_emitted_per_s"] = double(last.emitted) * it / seconds;
    state.counters["photons_stored_per_s"] =
        double(last.caustic.photons.size() + last.global.photons.size()) * it / seconds;
    state.counters["rays_per_s"] = rays / seconds;
    state.counters["rays_per_cpu_s"] = rays / cpu;
    state.counters["bare_rays_per_cpu_s"] = bare.cpu;
    state.counters["replayed_rays"] = double(rec.recordedRays.size());
    state.counters["ratio_to_bare_cpu"] = rays / cpu / bare.cpu;
    // The stricter baseline: rtcIntersect1 alone (Scene::intersect adds hit reconstruction).
    state.counters["raw_embree_rays_per_cpu_s"] = raw.cpu;
    state.counters["ratio_to_raw_embree_cpu"] = rays / cpu / raw.cpu;
    state.counters["emitted"] = double(last.emitted);
    state.counters["caustic_emitted"] = double(last.caustic.emitted);
    state.counters["global_stored"] = double(last.global.photons.size());
    state.counters["pass_s"] = seconds / it;
    state.counters["pass_cpu_s"] = cpu / it;
}

const PhotonKdTree& caustic1M() {
    static PhotonKdTree tree = [] {
        Fixture& f = diamond();
        PhotonTracerSettings st;
        st.causticTarget = 1000000;
        st.maxDepth = f.desc.render.maxDepth;
        PhotonPassResult r = tracePhotons(*f.scene, st, RenderControl{});
        return PhotonKdTree(std::move(r.caustic.photons));
    }();
    return tree;
}

void BM_KdTreeBuild1M(benchmark::State& state) {
    const PhotonKdTree& src = caustic1M();
    for (auto _ : state) {
        PhotonKdTree t(src.photons());
        benchmark::DoNotOptimize(t.photons().data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(src.size()));
}

// Single-thread k-NN at the positions of stored photons (where render queries land).
void BM_Knn50On1MCausticPhotons(benchmark::State& state) {
    const PhotonKdTree& tree = caustic1M();
    std::vector<PhotonNeighbor> out;
    Rng rng(3, 0, 0);
    std::vector<Vec3f> q(4096);
    for (auto& p : q) p = tree[rng.uniformInt(uint32_t(tree.size()))].position;
    size_t i = 0;
    double found = 0;
    for (auto _ : state) {
        found += double(tree.nearest(q[i++ & 4095], 50, kInfinity, out));
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()));
    state.counters["photons"] = double(tree.size());
    state.counters["found"] = found / double(state.iterations());
}

// Photon power over 1M photons. Decoded and summed (what every estimate does per gathered
// photon): Arg 0 as photons read it (Photon::relativePower, the portable conversion inlined), 1
// by F16C, a call per channel (no faster: the portable decode stays). Encoded (the photon pass's
// deposit): Arg 0 as photons write it (Photon::setRelativePower: F16C where the CPU has it, one
// call), 1 the portable conversion.
void BM_PhotonPowerDecode(benchmark::State& state) {
    std::vector<Photon> ph(1u << 20);
    Rng rng(7, 1);
    for (Photon& p : ph)
        p.setRelativePower({4 * rng.uniform(), 4 * rng.uniform(), 4 * rng.uniform()});
    const bool hw = state.range(0) == 1 && kCpuHasF16c;
    for (auto _ : state) {
        Vec3f sum(0, 0, 0);
        if (hw) {
#ifdef GPM_HALF_F16C
            for (const Photon& p : ph)
                sum += Vec3f(halfToFloatF16c(p.power[0]), halfToFloatF16c(p.power[1]),
                             halfToFloatF16c(p.power[2]));
#endif
        } else {
            for (const Photon& p : ph) sum += p.relativePower();
        }
        benchmark::DoNotOptimize(sum);
    }
    state.SetLabel(hw ? "F16C" : "portable");
    state.SetItemsProcessed(int64_t(state.iterations() * ph.size()));
}

void BM_PhotonPowerEncode(benchmark::State& state) {
    std::vector<Photon> ph(1u << 20);
    std::vector<Vec3f> power(ph.size());
    Rng rng(7, 1);
    for (Vec3f& p : power) p = {4 * rng.uniform(), 4 * rng.uniform(), 4 * rng.uniform()};
    const bool portable = state.range(0) == 1;
    for (auto _ : state) {
        if (portable)
            for (size_t i = 0; i < ph.size(); ++i)
                for (int c = 0; c < 3; ++c) ph[i].power[c] = floatToHalfPortable(power[i][c]);
        else
            for (size_t i = 0; i < ph.size(); ++i) ph[i].setRelativePower(power[i]);
        benchmark::DoNotOptimize(ph.data());
    }
    state.SetLabel(portable || !kCpuHasF16c ? "portable" : "F16C");
    state.SetItemsProcessed(int64_t(state.iterations() * ph.size()));
}

} // namespace

BENCHMARK(BM_PhotonPowerDecode)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PhotonPowerEncode)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BareEmbreeRays)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PhotonPass)
    ->Arg(200000)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_KdTreeBuild1M)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Knn50On1MCausticPhotons);

BENCHMARK_MAIN();
