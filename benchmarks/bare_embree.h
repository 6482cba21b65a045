// Bare Embree for the benchmarks' baselines: its own RTCScene with the same meshes and light quads
// and the same flags as gpm::Scene (robust, high-quality build), and nothing else: no hit
// reconstruction, no leak check, no ray counters.
#pragma once

#include "engine/scene/scene.h"

#include <embree3/rtcore.h>

#include <array>
#include <cstring>
#include <ctime>

namespace gpm::bench {

// Process CPU seconds (all threads): rates per CPU-second stay comparable on a shared machine.
inline double cpuSeconds() {
    return double(std::clock()) / CLOCKS_PER_SEC;
}

class BareEmbreeScene {
public:
    explicit BareEmbreeScene(const Scene& scene) {
        m_device = rtcNewDevice(nullptr);
        m_scene = rtcNewScene(m_device);
        rtcSetSceneFlags(m_scene, RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(m_scene, RTC_BUILD_QUALITY_HIGH);
        for (const SceneObject& o : scene.objects())
            add(o.mesh->positions.data(), o.mesh->positions.size(), o.mesh->triangles.data(),
                o.mesh->triangles.size());
        for (const Light& l : scene.lights()) {
            if (!l.isArea()) continue;
            Vec3f c = l.corner();
            Vec3f q[4] = {c, c + l.edgeU(), c + l.edgeU() + l.edgeV(), c + l.edgeV()};
            std::array<uint32_t, 3> t[2] = {{0, 1, 2}, {0, 2, 3}};
            add(q, 4, t, 2);
        }
        rtcCommitScene(m_scene);
    }
    ~BareEmbreeScene() {
        rtcReleaseScene(m_scene);
        rtcReleaseDevice(m_device);
    }
    BareEmbreeScene(const BareEmbreeScene&) = delete;
    BareEmbreeScene& operator=(const BareEmbreeScene&) = delete;

    RTCScene get() const { return m_scene; }
    RTCDevice device() const { return m_device; }

    static void toEmbree(const Ray& r, RTCRayHit& rh) {
        rh.ray.org_x = r.o.x, rh.ray.org_y = r.o.y, rh.ray.org_z = r.o.z;
        rh.ray.dir_x = r.d.x, rh.ray.dir_y = r.d.y, rh.ray.dir_z = r.d.z;
        rh.ray.tnear = r.tmin, rh.ray.tfar = r.tmax, rh.ray.time = 0;
        rh.ray.mask = 0xffffffffu, rh.ray.id = 0, rh.ray.flags = 0;
        rh.hit.geomID = rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    }

private:
    void add(const Vec3f* p, size_t nv, const std::array<uint32_t, 3>* t, size_t nt) {
        RTCGeometry g = rtcNewGeometry(m_device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(
            rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, nv));
        auto* ix = static_cast<uint32_t*>(
            rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, nt));
        for (size_t i = 0; i < nv; ++i)
            v[3 * i] = p[i].x, v[3 * i + 1] = p[i].y, v[3 * i + 2] = p[i].z;
        std::memcpy(ix, t, nt * 12);
        rtcCommitGeometry(g);
        rtcAttachGeometry(m_scene, g);
        rtcReleaseGeometry(g);
    }

    RTCDevice m_device = nullptr;
    RTCScene m_scene = nullptr;
};

} // namespace gpm::bench
