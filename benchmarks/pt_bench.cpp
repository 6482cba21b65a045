// Path tracer ray throughput beside a bare Embree loop casting the same number of incoherent rays
// into the same geometry, reported as counters (and their ratio) in one run.
// Run: build/benchmarks/pt_bench   (scenes: a glass icosphere in a box, a round brilliant)
#include "engine/integrators/path_tracer.h"
#include "engine/render.h"
#include "core/rng.h"
#include "engine/scene/scene.h"
#include "sceneformat/gems/gem.h"
#include "sceneformat/primitives.h"

#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <memory>

using namespace gpm;

namespace {

MaterialDesc material(const std::string& name, MaterialType t, float c, double ior = 1.5) {
    MaterialDesc m;
    m.name = name;
    m.type = t;
    m.color = Vec3f(c);
    m.ior.constant = ior;
    return m;
}

void addObject(SceneDesc& s, MeshData mesh, uint32_t material) {
    ObjectDesc o;
    o.type = ObjectType::Mesh;
    o.materialIndex = material;
    o.material = s.materials[material].name;
    o.mesh = std::make_shared<const MeshData>(std::move(mesh));
    s.objects.push_back(std::move(o));
}

// A glass icosphere (5120 triangles) or a diamond brilliant on a floor, under a small area light
// and a faint environment, like the project's demo scenes.
SceneDesc benchScene(bool gem) {
    SceneDesc s;
    s.name = gem ? "brilliant" : "sphere";
    s.render.integrator = IntegratorKind::Pt;
    s.render.width = 320;
    s.render.height = 240;
    s.render.spp = 16;
    s.render.maxDepth = 16;
    s.render.spectral = SpectralMode::Off;
    s.materials.push_back(material("floor", MaterialType::Matte, 0.8f));
    s.materials.push_back(material("stone", MaterialType::Dielectric, 1.0f, gem ? 2.4173 : 1.5));
    addObject(
        s, makeQuad({Vec3f(-10, 0, -10), Vec3f(-10, 0, 10), Vec3f(10, 0, 10), Vec3f(10, 0, -10)}),
        0);
    if (gem) {
        GemDesc g;
        MeshData m = generateGem(g);
        transformMesh(m, Mat4::translate({0, 0.45, 0}));
        addObject(s, std::move(m), 1);
    } else {
        addObject(s, makeSphere(Vec3f(0, 0.5f, 0), 0.5f, 4), 1);
    }
    LightDesc area;
    area.type = LightType::Area;
    area.center = Vec3f(1.6f, 3.0f, 0.8f);
    area.size = Vec3f(0.3f, 0.3f, 0);
    area.normal = Vec3f(-1.6f, -2.7f, -0.8f);
    area.power = 30;
    s.lights.push_back(area);
    LightDesc env;
    env.type = LightType::Environment;
    env.color = Vec3f(0.03f);
    s.lights.push_back(env);
    s.camera.from = Vec3f(0, 1.9f, 3.1f);
    s.camera.to = Vec3f(0, 0.3f, 0);
    s.camera.fov = 30;
    return s;
}

// The bare loop: its own Embree scene from the same meshes, rtcIntersect1 on rays with origins
// inside the stone's bounding sphere and uniform random directions (incoherent, like bounces).
double bareEmbreeRate(const SceneDesc& s, uint64_t rays, uint64_t& hits) {
    RTCDevice dev = rtcNewDevice(nullptr);
    RTCScene scene = rtcNewScene(dev);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    for (auto& o : s.objects) {
        const MeshData& m = *o.mesh;
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, m.positions.size()));
        auto* ix = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.triangles.size()));
        std::memcpy(v, m.positions.data(), m.positions.size() * 12);
        std::memcpy(ix, m.triangles.data(), m.triangles.size() * 12);
        rtcCommitGeometry(g);
        rtcAttachGeometry(scene, g);
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene);
    std::atomic<uint64_t> hitCount{0};
    const uint64_t chunk = 4096;
    double t0 = nowSeconds();
    tbb::parallel_for(tbb::blocked_range<uint64_t>(0, (rays + chunk - 1) / chunk),
                      [&](const tbb::blocked_range<uint64_t>& r) {
                          uint64_t local = 0;
                          for (uint64_t c = r.begin(); c != r.end(); ++c) {
                              Rng rng(99, c);
                              uint64_t n = std::min(chunk, rays - c * chunk);
                              for (uint64_t i = 0; i < n; ++i) {
                                  Vec3f o =
                                      Vec3f(0, 0.45f, 0) +
                                      sampleUniformSphere(rng.uniform2()) * (0.5f * rng.uniform());
                                  Vec3f d = sampleUniformSphere(rng.uniform2());
                                  RTCIntersectContext ctx;
                                  rtcInitIntersectContext(&ctx);
                                  RTCRayHit rh;
                                  rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
                                  rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
                                  rh.ray.tnear = 0, rh.ray.tfar = kInfinity, rh.ray.time = 0;
                                  rh.ray.mask = 0xffffffffu, rh.ray.id = 0, rh.ray.flags = 0;
                                  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                                  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
                                  rtcIntersect1(scene, &ctx, &rh);
                                  local += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
                              }
                          }
                          hitCount += local;
                      });
    double dt = nowSeconds() - t0;
    hits = hitCount;
    rtcReleaseScene(scene);
    rtcReleaseDevice(dev);
    return double(rays) / dt;
}

void BM_PathTracerVsEmbree(benchmark::State& state) {
    SceneDesc s = benchScene(state.range(0) != 0);
    double ptRate = 0, bareRate = 0, rays = 0, renderS = 0;
    for (auto _ : state) {
        RenderResult r = render(s);
        rays = r.stats.number("counts", "rays");
        renderS = r.stats.number("phases", "render_s");
        ptRate = r.stats.number("counts", "rays_per_s");
        uint64_t hits = 0;
        bareRate = bareEmbreeRate(s, uint64_t(rays), hits);
        benchmark::DoNotOptimize(hits);
    }
    state.SetLabel(s.name);
    state.counters["pt_rays"] = rays;
    state.counters["pt_render_s"] = renderS;
    state.counters["pt_rays_per_s"] = ptRate;
    state.counters["embree_rays_per_s"] = bareRate;
    state.counters["pt_over_embree"] = bareRate > 0 ? ptRate / bareRate : 0;
}

} // namespace

BENCHMARK(BM_PathTracerVsEmbree)
    ->Arg(0)
    ->Arg(1)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

BENCHMARK_MAIN();
