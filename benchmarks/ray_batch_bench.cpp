// The photon pass against bare Embree on the very rays it cast, and which Embree entry point
// traces those rays fastest. Per scene (the brilliant and the glass sphere, each with its own
// photon settings and histories on, as gpm traces them):
//   - PhotonPass: the whole pass (emission, shading, roulette, histories, storage), rays per
//     CPU second;
//   - Replay/<kind>: the rays of every k-th photon, recorded, cast again on a bare Embree scene
//     (benchmarks/bare_embree.h) with rtcIntersect1 in trace order, and in wavefront order
//     (segment k of a batch of photons before segment k+1, the order a batched tracer would
//     cast them) by rtcIntersect1, rtcIntersect4/8/16 packets and rtcIntersect1M streams;
//     and in trace order through gpm::Scene::intersect (the facet planes where they answer,
//     Embree otherwise, hit reconstruction), the pass's own ray casting without its shading.
// ratio_to_bare = photon pass rate / rtcIntersect1 trace-order rate (the 85 % target).
// Run: build/benchmarks/ray_batch_bench [--benchmark_filter=Brilliant]
#include "benchmarks/bare_embree.h"
#include "engine/photon_map/photon_tracer.h"
#include "engine/scene/scene.h"
#include "sceneformat/parser.h"

#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <map>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

using namespace gpm;
using gpm::bench::BareEmbreeScene;
using gpm::bench::cpuSeconds;

namespace {

constexpr size_t kWavefrontPhotons = 4096; // photons per wavefront batch

struct Recorded {
    SceneDesc desc;
    std::unique_ptr<Scene> scene;
    std::unique_ptr<BareEmbreeScene> bare;
    std::vector<Ray> traceOrder, wavefront;
    double passRaysPerCpuS = 0, passRays = 0, passCpuS = 0, stored = 0;
};

PhotonTracerSettings settingsOf(const SceneDesc& desc) {
    PhotonTracerSettings st;
    st.causticTarget = desc.render.photons.caustic;
    st.globalTarget = desc.render.photons.global;
    st.maxDepth = desc.render.maxDepth;
    st.seed = 1;
    st.recordHistories = true;
    return st;
}

// Segment k of every photon of a batch before segment k + 1 (stable within a segment index).
std::vector<Ray> wavefrontOrder(const std::vector<Ray>& rays, const std::vector<uint8_t>& depth) {
    std::vector<size_t> photon(rays.size());
    size_t id = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        if (depth[i] == 0 && i > 0) ++id;
        photon[i] = id;
    }
    std::vector<size_t> order(rays.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        size_t ba = photon[a] / kWavefrontPhotons, bb = photon[b] / kWavefrontPhotons;
        return ba != bb ? ba < bb : depth[a] < depth[b];
    });
    std::vector<Ray> out(rays.size());
    for (size_t i = 0; i < order.size(); ++i) out[i] = rays[order[i]];
    return out;
}

Recorded& recorded(const std::string& name) {
    static std::map<std::string, std::unique_ptr<Recorded>> cache;
    auto& slot = cache[name];
    if (slot) return *slot;
    slot = std::make_unique<Recorded>();
    Recorded& r = *slot;
    SceneParseResult p = parseSceneFile(std::string(GPM_SOURCE_DIR) + "/scenes/" + name + ".yaml");
    if (!p.ok()) throw std::runtime_error("cannot parse scenes/" + name + ".yaml");
    r.desc = *p.scene;
    SpectralContext sc;
    sc.mode = r.desc.hasDispersiveMaterial() ? ColorMode::Spectral : ColorMode::Rgb;
    r.scene = std::make_unique<Scene>(r.desc, sc);
    r.bare = std::make_unique<BareEmbreeScene>(*r.scene);
    PhotonTracerSettings st = settingsOf(r.desc);
    // Best of three whole passes: the machine is shared.
    for (int k = 0; k < 3; ++k) {
        double c0 = cpuSeconds();
        PhotonPassResult pass = tracePhotons(*r.scene, st, RenderControl{});
        double cpu = cpuSeconds() - c0;
        double rate = double(pass.rays) / cpu;
        if (rate > r.passRaysPerCpuS) {
            r.passRaysPerCpuS = rate;
            r.passRays = double(pass.rays);
            r.passCpuS = cpu;
            r.stored = double(pass.caustic.photons.size() + pass.global.photons.size());
        }
    }
    // Every k-th photon of both passes (the pass's own mix of rays), about 2.5M rays.
    st.recordRaysEvery = std::max<uint64_t>(1, uint64_t(r.passRays / 2.5e6));
    PhotonPassResult rec = tracePhotons(*r.scene, st, RenderControl{});
    r.traceOrder = rec.recordedRays;
    r.wavefront = wavefrontOrder(rec.recordedRays, rec.recordedDepths);
    return r;
}

enum Kind { kOneTraceOrder, kOneWavefront, kPacket4, kPacket8, kPacket16, kStream, kScene };

template <int N, typename PacketT, typename Fn>
uint64_t castPackets(RTCScene rs, const Ray* rays, size_t n, Fn intersect) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    uint64_t hits = 0;
    alignas(64) PacketT p;
    alignas(64) int valid[N];
    for (size_t i = 0; i < n; i += N) {
        for (int k = 0; k < N; ++k) {
            size_t j = std::min(i + size_t(k), n - 1);
            valid[k] = i + size_t(k) < n ? -1 : 0;
            const Ray& r = rays[j];
            p.ray.org_x[k] = r.o.x, p.ray.org_y[k] = r.o.y, p.ray.org_z[k] = r.o.z;
            p.ray.dir_x[k] = r.d.x, p.ray.dir_y[k] = r.d.y, p.ray.dir_z[k] = r.d.z;
            p.ray.tnear[k] = r.tmin, p.ray.tfar[k] = r.tmax, p.ray.time[k] = 0;
            p.ray.mask[k] = 0xffffffffu, p.ray.id[k] = 0, p.ray.flags[k] = 0;
            p.hit.geomID[k] = p.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        intersect(valid, rs, &ctx, &p);
        for (int k = 0; k < N; ++k) hits += valid[k] && p.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
    }
    return hits;
}

uint64_t castRange(Kind kind, const Recorded& r, const Ray* rays, size_t n, size_t streamSize) {
    RTCScene rs = r.bare->get();
    switch (kind) {
    case kScene: {
        uint64_t hits = 0;
        for (size_t i = 0; i < n; ++i) {
            Hit h;
            hits += r.scene->intersect(rays[i], h);
        }
        return hits;
    }
    case kPacket4:
        return castPackets<4, RTCRayHit4>(rs, rays, n, [](auto... a) { rtcIntersect4(a...); });
    case kPacket8:
        return castPackets<8, RTCRayHit8>(rs, rays, n, [](auto... a) { rtcIntersect8(a...); });
    case kPacket16:
        return castPackets<16, RTCRayHit16>(rs, rays, n, [](auto... a) { rtcIntersect16(a...); });
    case kStream: {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
        std::vector<RTCRayHit> rh(streamSize);
        uint64_t hits = 0;
        for (size_t i = 0; i < n; i += streamSize) {
            size_t m = std::min(streamSize, n - i);
            for (size_t k = 0; k < m; ++k) BareEmbreeScene::toEmbree(rays[i + k], rh[k]);
            rtcIntersect1M(rs, &ctx, rh.data(), unsigned(m), sizeof(RTCRayHit));
            for (size_t k = 0; k < m; ++k) hits += rh[k].hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
        return hits;
    }
    default: {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        uint64_t hits = 0;
        for (size_t i = 0; i < n; ++i) {
            RTCRayHit rh;
            BareEmbreeScene::toEmbree(rays[i], rh);
            rtcIntersect1(rs, &ctx, &rh);
            hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
        return hits;
    }
    }
}

// Rays per CPU second of one replay (best of three), over both cores as the photon pass runs.
double replayRate(const Recorded& r, Kind kind, size_t streamSize, uint64_t& hitsOut) {
    const std::vector<Ray>& rays =
        kind == kOneWavefront || (kind >= kPacket4 && kind <= kStream) ? r.wavefront : r.traceOrder;
    const size_t grain = 16384; // a multiple of every packet and stream size
    double best = 0;
    for (int k = 0; k < 3; ++k) {
        std::atomic<uint64_t> hits{0};
        double c0 = cpuSeconds();
        tbb::parallel_for(tbb::blocked_range<size_t>(0, (rays.size() + grain - 1) / grain),
                          [&](const auto& range) {
                              for (size_t b = range.begin(); b != range.end(); ++b) {
                                  size_t lo = b * grain, hi = std::min(rays.size(), lo + grain);
                                  hits += castRange(kind, r, rays.data() + lo, hi - lo, streamSize);
                              }
                          });
        best = std::max(best, double(rays.size()) / (cpuSeconds() - c0));
        hitsOut = hits;
    }
    return best;
}

void BM_PhotonPass(benchmark::State& state, const std::string& scene) {
    Recorded* r = nullptr;
    for (auto _ : state) r = &recorded(scene);
    state.counters["rays_per_cpu_s"] = r->passRaysPerCpuS;
    state.counters["rays"] = r->passRays;
    state.counters["stored_photons"] = r->stored;
    state.counters["rays_per_stored_photon"] = r->passRays / std::max(1.0, r->stored);
    state.counters["pass_cpu_s"] = r->passCpuS;
}

void BM_Replay(benchmark::State& state, const std::string& scene, Kind kind) {
    Recorded& r = recorded(scene);
    if (kind == kPacket8 &&
        !rtcGetDeviceProperty(r.bare->device(), RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED))
        state.SetLabel("ray8 emulated");
    const size_t streamSize = kind == kStream ? size_t(state.range(0)) : 1;
    double rate = 0;
    uint64_t hits = 0;
    for (auto _ : state) rate = replayRate(r, kind, streamSize, hits);
    double base = kind == kOneTraceOrder ? rate : replayRate(r, kOneTraceOrder, 1, hits);
    state.counters["rays_per_cpu_s"] = rate;
    state.counters["rays"] = double(r.traceOrder.size());
    state.counters["vs_rtcIntersect1"] = rate / base;
    state.counters["pass_ratio"] = r.passRaysPerCpuS / rate;
}

} // namespace

int main(int argc, char** argv) {
    const std::pair<const char*, const char*> scenes[] = {{"Brilliant", "brilliant"},
                                                          {"GlassSphere", "glass_sphere"}};
    const std::pair<const char*, Kind> kinds[] = {{"1_trace_order", kOneTraceOrder},
                                                  {"1_wavefront", kOneWavefront},
                                                  {"4", kPacket4},
                                                  {"8", kPacket8},
                                                  {"16", kPacket16},
                                                  {"1M", kStream},
                                                  {"scene_intersect", kScene}};
    for (auto [label, file] : scenes) {
        std::string scene = file;
        benchmark::RegisterBenchmark((std::string("BM_PhotonPass/") + label).c_str(),
                                     [scene](benchmark::State& st) { BM_PhotonPass(st, scene); })
            ->Iterations(1)
            ->Unit(benchmark::kMillisecond);
        for (auto [suffix, kind] : kinds) {
            auto* b = benchmark::RegisterBenchmark(
                (std::string("BM_Replay/") + label + "_" + suffix).c_str(),
                [scene, kind = kind](benchmark::State& st) { BM_Replay(st, scene, kind); });
            b->Iterations(1)->Unit(benchmark::kMillisecond);
            if (kind == kStream) b->Arg(64)->Arg(1024);
        }
    }
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
