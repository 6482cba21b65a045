// Embree 3 scene construction and ray queries; per-thread ray counters.
#include "engine/scene/scene.h"

#include "engine/lights/studio.h"
#include "engine/scene/convex_solid.h"
#include "engine/scene/plane_exit.h"

#include "core/stats.h"

#include <embree3/rtcore.h>
#include <spdlog/spdlog.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <stdexcept>
#include <string>

namespace gpm {

namespace {

void embreeError(void*, RTCError code, const char* str) {
    spdlog::error("embree error {}: {}", int(code), str ? str : "");
}

// A closed mesh as the miss check of intersect() sees it. A miss from inside the solid is a ray
// that slipped through a vertex; a miss from outside is ordinary. For a convex solid (every
// gem cut here) the planes of its facets decide which, exactly and cheaply; otherwise the box
// stands in for the solid, and rays leaving its surface pay for a retry they did not need.
struct ClosedSolid {
    Bounds3f bounds;
    ConvexSolid solid;         // convex: its facet planes (also Scene::convexSolid's)
    bool planesDecide = false; // convex, and the plane test resolves outsideAbove
    // Origins farther out than this from any plane are outside. Spawned rays sit at least
    // 1e-5 of their triangle's coordinate scale off the surface (offsetRayOrigin): half of the
    // smallest such clearance separates rays leaving the solid from rays inside it.
    float outsideAbove = 0;

    bool contains(const Vec3f& o) const {
        if (!bounds.containsStrictly(o)) return false;
        if (!planesDecide) return true;
        for (size_t i = 0; i < solid.planes(); ++i)
            if (solid.distance(i, o) > outsideAbove) return false;
        return true;
    }
};

// One geometry's data for hit reconstruction: positions, triangles, unit normals, facet ids.
struct GeomInfo {
    const Vec3f* positions = nullptr;
    const std::array<uint32_t, 3>* triangles = nullptr;
    std::vector<Vec3f> normals;  // per triangle, unit, as wound
    std::vector<float> errScale; // per triangle: max |coordinate| of its vertices
    const uint32_t* facetIds = nullptr;
    uint32_t object = kInvalidId;
    int32_t light = -1;
    uint32_t facetOffset = 0;
    const Material* material = nullptr;
    // Area light quads own their geometry.
    std::vector<Vec3f> ownPositions;
    std::vector<std::array<uint32_t, 3>> ownTriangles;
    std::vector<uint32_t> ownFacets;
    Bounds3f bounds;
    size_t vertexCount = 0, triangleCount = 0;
    bool closed = false; // every edge shared by exactly two triangles
    bool planar = false; // every vertex on one plane (planarOf): dot(planeN, x) = planeOffset
    Vec3f planeN;
    float planeOffset = 0;
    ClosedSolid solid; // closed meshes only
};

// Whether every vertex lies on the plane of the first proper triangle, within 1e-6 of the
// coordinate scale: a tenth of a spawned ray's clearance (offsetRayOrigin, 1e-5), so a ray
// spawned off one side of such a mesh moves away from all of it. Sets g's plane when so.
bool planarOf(GeomInfo& g, size_t nv, size_t nt) {
    const float scale = maxComponent(vmax(vabs(g.bounds.lo), vabs(g.bounds.hi)));
    for (size_t t = 0; t < nt; ++t) {
        const Vec3f& a = g.positions[g.triangles[t][0]];
        Vec3f n = cross(g.positions[g.triangles[t][1]] - a, g.positions[g.triangles[t][2]] - a);
        const float len = length(n);
        if (!(len > 0)) continue;
        n = n / len;
        for (size_t i = 0; i < nv; ++i)
            if (!(std::abs(dot(n, g.positions[i] - a)) <= 1e-6f * scale)) return false;
        g.planeN = n, g.planeOffset = dot(n, a);
        return true;
    }
    return false;
}

// The solid of a closed mesh: its facet planes when convex, else the box alone.
ClosedSolid closedSolidOf(const GeomInfo& g, size_t nv, size_t nt) {
    ClosedSolid s;
    s.bounds = g.bounds;
    s.solid = convexSolidOf(g.positions, nv, g.triangles, nt, g.normals.data());
    float minScale = kInfinity;
    for (size_t t = 0; t < nt; ++t) minScale = std::min(minScale, g.errScale[t]);
    const float scale = maxComponent(vmax(vabs(g.bounds.lo), vabs(g.bounds.hi)));
    s.outsideAbove = 0.5e-5f * minScale;
    // The plane test must resolve that clearance: a float dot() is good to a few ulps of the
    // coordinates (2.5e-7 of the scale is four).
    s.planesDecide = s.solid.convex && s.outsideAbove > 4 * 2.5e-7f * scale;
    return s;
}

// Each ray adds one to exactly one of n and planeExits: one locked add per ray, the dearest
// instruction of a plane-answered ray.
struct alignas(64) RayCounter {
    std::atomic<uint64_t> n{0};          // rays cast through Embree
    std::atomic<uint64_t> retries{0};    // rays cast again by the vertex check of intersect()
    std::atomic<uint64_t> planeExits{0}; // rays intersect() answered by a PlaneExit instead
};

// Whether b stays out of convex solid a's interior, shown by a separating plane: one of a's facet
// planes with all of b in front, b's own plane (flat b) or one of its facet planes (convex b)
// with all of a on one side, or an axis between the boxes. Touching counts as out, within the
// solids' float tolerance: a stone may rest on its floor.
bool staysOut(const GeomInfo& a, const GeomInfo& b) {
    for (int k = 0; k < 3; ++k)
        if (a.bounds.hi[k] < b.bounds.lo[k] || b.bounds.hi[k] < a.bounds.lo[k]) return true;
    const ConvexSolid& sa = a.solid.solid;
    const float tol = sa.tolerance;
    auto allInFront = [&](const Vec3f& n, float off, const GeomInfo& g, float sign) {
        for (size_t v = 0; v < g.vertexCount; ++v)
            if (sign * (dot(n, g.positions[v]) - off) < -tol) return false;
        return true;
    };
    for (size_t i = 0; i < sa.planes(); ++i)
        if (allInFront(sa.normals[i], sa.offsets[i], b, 1)) return true;
    if (b.planar)
        return allInFront(b.planeN, b.planeOffset, a, 1) ||
               allInFront(b.planeN, b.planeOffset, a, -1);
    if (b.closed && b.solid.solid.convex) {
        const ConvexSolid& sb = b.solid.solid;
        for (size_t i = 0; i < sb.planes(); ++i)
            if (allInFront(sb.normals[i], sb.offsets[i], a, 1)) return true;
    }
    return false;
}

// The PlaneExit of geometry a, when its facet planes alone can answer rays from inside: a convex
// solid the plane test resolves, with one facet id per plane, few enough planes, and no other
// geometry inside.
bool planeExitOf(const std::vector<GeomInfo>& geoms, size_t a, PlaneExit& out) {
    const GeomInfo& g = geoms[a];
    const ConvexSolid& s = g.solid.solid;
    if (!g.closed || !g.solid.planesDecide || s.planes() > PlaneExit::kMaxPlanes) return false;
    std::vector<PlaneExit::Facet> facets(s.planes());
    std::vector<bool> seen(s.planes(), false);
    for (size_t t = 0; t < g.triangleCount; ++t) {
        const uint32_t p = s.planeOfTriangle[t];
        const uint32_t facet = g.facetOffset + (g.facetIds ? g.facetIds[t] : uint32_t(t));
        if (seen[p] && facets[p].facet != facet) return false; // two facets on one plane
        facets[p].facet = facet;
        facets[p].errScale = std::max(facets[p].errScale, g.errScale[t]);
        seen[p] = true;
    }
    for (size_t b = 0; b < geoms.size(); ++b)
        if (b != a && !staysOut(g, geoms[b])) return false;
    out = PlaneExit(s, g.bounds, std::move(facets), g.solid.outsideAbove, g.object, g.material);
    return true;
}

} // namespace

struct Scene::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<GeomInfo> geoms; // indexed by geomID
    // The closed meshes only (into geoms): the miss check of intersect() walks just these.
    std::vector<const ClosedSolid*> closedSolids;
    // Convex solids no other geometry enters: intersect() answers rays from inside by planes.
    std::vector<PlaneExit> planeExits;
    std::vector<RayCounter> counters;
    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
    RayCounter& slot() const {
        int idx = tbb::this_task_arena::current_thread_index();
        // Power-of-two slot count: a mask, not a division, on every ray.
        size_t i = idx < 0 ? 0 : size_t(idx) & (counters.size() - 1);
        return const_cast<RayCounter&>(counters[i]);
    }
    void count() const { slot().n.fetch_add(1, std::memory_order_relaxed); }
};

static void addTriangles(RTCDevice device, RTCScene scene, GeomInfo& g, size_t nv, size_t nt,
                         uint32_t expectedId) {
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
    auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), nt));
    if (!vb || !ib) {
        rtcReleaseGeometry(geom);
        throw std::runtime_error("embree: could not allocate geometry buffers");
    }
    for (size_t i = 0; i < nv; ++i) {
        vb[3 * i] = g.positions[i].x;
        vb[3 * i + 1] = g.positions[i].y;
        vb[3 * i + 2] = g.positions[i].z;
    }
    std::memcpy(ib, g.triangles, nt * 3 * sizeof(uint32_t));
    rtcCommitGeometry(geom);
    uint32_t id = rtcAttachGeometry(scene, geom);
    rtcReleaseGeometry(geom);
    if (id != expectedId) throw std::runtime_error("embree: unexpected geometry id");
    g.normals.resize(nt);
    g.errScale.resize(nt);
    g.vertexCount = nv;
    g.triangleCount = nt;
    for (size_t i = 0; i < nv; ++i) g.bounds.expand(g.positions[i]);
    {
        std::vector<uint64_t> edges;
        edges.reserve(nt * 3);
        for (size_t t = 0; t < nt; ++t)
            for (int e = 0; e < 3; ++e) {
                uint64_t a = g.triangles[t][size_t(e)], b = g.triangles[t][size_t((e + 1) % 3)];
                edges.push_back(std::min(a, b) << 32 | std::max(a, b));
            }
        std::sort(edges.begin(), edges.end());
        bool closed = nt >= 4;
        for (size_t i = 0; i < edges.size() && closed;) {
            size_t j = i;
            while (j < edges.size() && edges[j] == edges[i]) ++j;
            if (j - i != 2) closed = false;
            i = j;
        }
        g.closed = closed;
    }
    for (size_t t = 0; t < nt; ++t) {
        const auto& tri = g.triangles[t];
        Vec3f a = g.positions[tri[0]], b = g.positions[tri[1]], c = g.positions[tri[2]];
        g.normals[t] = facetNormal(a, b, c);
        g.errScale[t] =
            std::max(maxComponent(vabs(a)), std::max(maxComponent(vabs(b)), maxComponent(vabs(c))));
    }
    if (g.closed)
        g.solid = closedSolidOf(g, nv, nt);
    else
        g.planar = planarOf(g, nv, nt);
}

Scene::Scene(const SceneDesc& desc, const SpectralContext& spectral)
    : m_impl(std::make_unique<Impl>()), m_desc(desc), m_spectral(spectral) {
    double t0 = nowSeconds();
    Impl& im = *m_impl;
    size_t slots = 8;
    while (slots < size_t(std::max(1, tbb::this_task_arena::max_concurrency())) + 4) slots *= 2;
    im.counters = std::vector<RayCounter>(slots);
    im.device = rtcNewDevice(nullptr);
    if (!im.device) throw std::runtime_error("embree: cannot create device");
    rtcSetDeviceErrorFunction(im.device, embreeError, nullptr);
    im.scene = rtcNewScene(im.device);
    rtcSetSceneFlags(im.scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(im.scene, RTC_BUILD_QUALITY_HIGH);

    m_materials.reserve(desc.materials.size() + 1);
    for (auto& m : desc.materials) m_materials.emplace_back(m, spectral);
    MaterialDesc black;
    black.name = "(area light)";
    black.type = MaterialType::Matte;
    black.color = Vec3f(0, 0, 0);
    m_materials.emplace_back(black, spectral);
    const Material* lightMaterial = &m_materials.back();

    // Objects first (bounds are needed by the environment light).
    uint32_t facetOffset = 0;
    for (size_t i = 0; i < desc.objects.size(); ++i) {
        const ObjectDesc& od = desc.objects[i];
        if (!od.mesh || od.mesh->triangles.empty()) continue;
        if (od.materialIndex >= desc.materials.size())
            throw std::runtime_error("object " + std::to_string(i) + " (" + od.id +
                                     ") has an invalid material index");
        const MeshData& mesh = *od.mesh;
        SceneObject so;
        so.desc = &od;
        so.mesh = od.mesh;
        so.materialIndex = od.materialIndex;
        so.facetOffset = facetOffset;
        uint32_t fc = mesh.facetCount;
        if (mesh.facetIds.size() == mesh.triangles.size()) {
            for (uint32_t f : mesh.facetIds) fc = std::max(fc, f + 1);
        } else {
            fc = uint32_t(mesh.triangles.size());
        }
        so.facetCount = fc;
        for (auto& p : mesh.positions) m_bounds.expand(p);
        GeomInfo g;
        g.positions = mesh.positions.data();
        g.triangles = mesh.triangles.data();
        if (mesh.facetIds.size() == mesh.triangles.size()) g.facetIds = mesh.facetIds.data();
        g.object = uint32_t(m_objects.size());
        g.facetOffset = facetOffset;
        g.material = &m_materials[od.materialIndex];
        for (auto& t : mesh.triangles)
            for (uint32_t v : t)
                if (v >= mesh.positions.size())
                    throw std::runtime_error("object " + std::to_string(i) +
                                             ": triangle index out of range");
        im.geoms.push_back(std::move(g));
        addTriangles(im.device, im.scene, im.geoms.back(), mesh.positions.size(),
                     mesh.triangles.size(), uint32_t(im.geoms.size() - 1));
        m_triangleCount += mesh.triangles.size();
        m_objects.push_back(so);
        facetOffset += fc;
    }
    for (auto& l : desc.lights)
        if (l.type == LightType::Area) {
            // Area light corners belong in the bounds.
            Light tmp(l, spectral, Vec3f(0, 0, 0), 1);
            m_bounds.expand(tmp.corner());
            m_bounds.expand(tmp.corner() + tmp.edgeU());
            m_bounds.expand(tmp.corner() + tmp.edgeV());
            m_bounds.expand(tmp.corner() + tmp.edgeU() + tmp.edgeV());
        }
    if (m_bounds.empty()) {
        m_bounds.expand(Vec3f(-1, -1, -1));
        m_bounds.expand(Vec3f(1, 1, 1));
    }
    Vec3f center = m_bounds.center();
    float radius = boundingRadius();
    for (size_t i = 0; i < desc.lights.size(); ++i) {
        const LightDesc& ld = desc.lights[i];
        std::shared_ptr<const EnvironmentMap> map;
        if (ld.type == LightType::Environment && m_environment < 0) {
            map = environmentMapFor(ld, desc.camera.from - desc.camera.to);
            if (map && map->repairedTexels() > 0)
                spdlog::warn("environment map {}: {} texels were negative, NaN or infinite and "
                             "now emit nothing",
                             ld.file, map->repairedTexels());
        }
        m_lights.emplace_back(ld, spectral, center, radius, std::move(map));
        if (ld.type == LightType::Environment) {
            if (m_environment < 0)
                m_environment = int(i);
            else
                spdlog::warn("more than one environment light: only the first is used");
        }
    }
    // Area light quads: two triangles wound so their normal is the emitting direction.
    for (size_t i = 0; i < m_lights.size(); ++i) {
        const Light& l = m_lights[i];
        if (!l.isArea()) continue;
        GeomInfo g;
        Vec3f c = l.corner();
        g.ownPositions = {c, c + l.edgeU(), c + l.edgeU() + l.edgeV(), c + l.edgeV()};
        g.ownTriangles = {{0, 1, 2}, {0, 2, 3}};
        g.ownFacets = {0, 0};
        g.positions = g.ownPositions.data();
        g.triangles = g.ownTriangles.data();
        g.facetIds = g.ownFacets.data();
        g.light = int32_t(i);
        g.facetOffset = facetOffset;
        g.material = lightMaterial;
        im.geoms.push_back(std::move(g));
        GeomInfo& gb = im.geoms.back();
        gb.positions = gb.ownPositions.data();
        gb.triangles = gb.ownTriangles.data();
        gb.facetIds = gb.ownFacets.data();
        addTriangles(im.device, im.scene, gb, 4, 2, uint32_t(im.geoms.size() - 1));
        facetOffset += 1;
    }
    m_facetCount = facetOffset;
    for (const GeomInfo& g : im.geoms)
        if (g.closed) im.closedSolids.push_back(&g.solid); // geoms is complete: stable
    for (size_t a = 0; a < im.geoms.size(); ++a) {
        PlaneExit e;
        if (planeExitOf(im.geoms, a, e)) im.planeExits.push_back(std::move(e));
    }
    // Disabled environment light with no power stays in the list but never gets sampled.
    m_lightSampler = LightSampler(m_lights);
    rtcCommitScene(im.scene);
    RTCError err = rtcGetDeviceError(im.device);
    if (err != RTC_ERROR_NONE)
        throw std::runtime_error("embree: scene build failed (error " + std::to_string(int(err)) +
                                 ")");
    m_camera = Camera(desc.camera, int(desc.render.width), int(desc.render.height));
    m_photonEscape = EscapeTest(*this, false);
    m_radianceEscape = EscapeTest(*this, true);
    m_buildSeconds = nowSeconds() - t0;
}

Scene::~Scene() = default;

float Scene::boundingRadius() const {
    return std::max(0.5f * length(m_bounds.diagonal()), 1e-6f);
}

namespace {
inline bool castRay(RTCScene scene, const Ray& ray, const Vec3f& d, RTCRayHit& rh) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rh.ray.org_x = ray.o.x;
    rh.ray.org_y = ray.o.y;
    rh.ray.org_z = ray.o.z;
    rh.ray.tnear = ray.tmin;
    rh.ray.dir_x = d.x;
    rh.ray.dir_y = d.y;
    rh.ray.dir_z = d.z;
    rh.ray.time = 0;
    rh.ray.tfar = ray.tmax;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx, &rh);
    return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
}
} // namespace

bool Scene::intersect(const Ray& ray, Hit& hit) const {
    const Impl& im = *m_impl;
    for (const PlaneExit& e : im.planeExits) {
        const PlaneExit::Answer a = e.exit(ray, hit);
        if (a == PlaneExit::kNotInside) continue;
        im.slot().planeExits.fetch_add(1, std::memory_order_relaxed);
        return a == PlaneExit::kHit;
    }
    im.count();
    RTCRayHit rh;
    bool found = castRay(im.scene, ray, ray.d, rh);
    // Embree's robust mode is watertight across edges, but a ray exactly through a shared vertex
    // can slip between the triangles of the fan. For a closed mesh that shows as either a miss
    // from inside its box, or a back face hit first from outside its box (impossible for a
    // closed, outward-facing mesh). Only then retry with the direction tilted by ~1e-6 rad.
    bool suspicious = false;
    if (!found) {
        for (const ClosedSolid* solid : im.closedSolids)
            if (solid->contains(ray.o)) {
                suspicious = true;
                break;
            }
    } else {
        const GeomInfo& g = im.geoms[rh.hit.geomID];
        if (g.closed && !g.bounds.containsStrictly(ray.o)) {
            const Vec3f& n = g.normals[rh.hit.primID];
            suspicious = dot(ray.d, n) > 0;
        }
    }
    if (suspicious) {
        Frame f(normalize(ray.d));
        float len = length(ray.d);
        for (const Vec3f& tilt : {f.s, f.t, -f.s}) {
            RTCRayHit r2;
            Vec3f d = ray.d + tilt * (2e-6f * len);
            im.slot().retries.fetch_add(1, std::memory_order_relaxed);
            if (!castRay(im.scene, ray, d, r2)) continue;
            const GeomInfo& g2 = im.geoms[r2.hit.geomID];
            bool ok = !(g2.closed && !g2.bounds.containsStrictly(ray.o) &&
                        dot(ray.d, g2.normals[r2.hit.primID]) > 0);
            if (ok || !found) {
                rh = r2;
                found = true;
            }
            if (ok) break;
        }
    }
    if (!found) return false;
    const GeomInfo& g = im.geoms[rh.hit.geomID];
    uint32_t prim = rh.hit.primID;
    const auto& tri = g.triangles[prim];
    Vec3f a = g.positions[tri[0]], b = g.positions[tri[1]], c = g.positions[tri[2]];
    float u = rh.hit.u, v = rh.hit.v;
    hit.t = rh.ray.tfar;
    hit.p = a * (1.0f - u - v) + b * u + c * v;
    hit.ng = g.normals[prim];
    hit.frontFace = dot(ray.d, hit.ng) < 0;
    hit.object = g.object;
    hit.facet = g.facetOffset + (g.facetIds ? g.facetIds[prim] : prim);
    hit.light = g.light;
    hit.material = g.material;
    // Barycentric interpolation error is a few ulps of the largest vertex coordinate; 1e-5
    // relative leaves ample margin for Embree's own plane-distance error.
    hit.pError = 1e-5f * std::max(g.errScale[prim], maxComponent(vabs(hit.p)));
    return true;
}

bool Scene::occluded(const Ray& ray, float tmax) const {
    const Impl& im = *m_impl;
    im.count();
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r;
    r.org_x = ray.o.x;
    r.org_y = ray.o.y;
    r.org_z = ray.o.z;
    r.tnear = ray.tmin;
    r.dir_x = ray.d.x;
    r.dir_y = ray.d.y;
    r.dir_z = ray.d.z;
    r.time = 0;
    r.tfar = tmax;
    r.mask = 0xffffffffu;
    r.id = 0;
    r.flags = 0;
    rtcOccluded1(im.scene, &ctx, &r);
    return r.tfar < 0; // Embree sets tfar to −∞ on a hit
}

uint32_t Scene::facetObject(uint32_t facet) const {
    for (auto& o : m_objects)
        if (facet >= o.facetOffset && facet < o.facetOffset + o.facetCount)
            return uint32_t(&o - m_objects.data());
    return kInvalidId;
}

bool Scene::hasSpecular() const {
    for (auto& o : m_objects)
        if (m_materials[o.materialIndex].isDelta()) return true;
    return false;
}

bool Scene::hasDeltaLight() const {
    for (auto& l : m_lights)
        if (l.isDelta() && l.power() > 0) return true;
    return false;
}

uint64_t Scene::rayCount() const {
    uint64_t n = 0;
    for (auto& c : m_impl->counters)
        n += c.n.load(std::memory_order_relaxed) + c.planeExits.load(std::memory_order_relaxed);
    return n;
}

const Bounds3f& Scene::objectBounds(size_t objectIndex) const {
    return m_impl->geoms[objectIndex].bounds; // objects are geometries 0 .. n-1
}

bool Scene::isPlanar(size_t objectIndex) const {
    return objectIndex < m_objects.size() && m_impl->geoms[objectIndex].planar;
}

const ConvexSolid* Scene::convexSolid(size_t objectIndex) const {
    if (objectIndex >= m_objects.size()) return nullptr;
    const GeomInfo& g = m_impl->geoms[objectIndex]; // objects are geometries 0 .. n-1
    return g.closed && g.solid.solid.convex ? &g.solid.solid : nullptr;
}

uint64_t Scene::planeExitCount() const {
    uint64_t n = 0;
    for (auto& c : m_impl->counters) n += c.planeExits.load(std::memory_order_relaxed);
    return n;
}

uint64_t Scene::retryCount() const {
    uint64_t n = 0;
    for (auto& c : m_impl->counters) n += c.retries.load(std::memory_order_relaxed);
    return n;
}

void Scene::resetRayCount() {
    for (auto& c : m_impl->counters) {
        c.n.store(0, std::memory_order_relaxed);
        c.retries.store(0, std::memory_order_relaxed);
        c.planeExits.store(0, std::memory_order_relaxed);
    }
}

} // namespace gpm
