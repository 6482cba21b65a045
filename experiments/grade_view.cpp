#include "experiments/grade_view.h"

#include "core/files.h"
#include "core/math.h"
#include "engine/camera/camera.h"
#include "engine/lights/studio.h"
#include "sceneformat/gems/gem.h"
#include "sceneformat/gems/gemcad.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <stdexcept>

namespace gpm {

namespace {

constexpr double kSodiumD = 587.56; // nm: the index quoted for a gem

Mat4 tiltRotation(double degrees) {
    return Mat4::rotate(Vec3d(1, 0, 0), degrees);
}

MeshData stoneFrameMesh(const GemDesc& gem) {
    if (gem.design.empty()) return generateGem(gem);
    const std::string& path = gem.resolvedDesign.empty() ? gem.design : gem.resolvedDesign;
    std::string text;
    if (!readFile(path, text)) throw std::invalid_argument("cannot read design " + gem.design);
    DesignParseResult r = parseGemCad(text);
    MeshData mesh;
    if (r.ok()) r.errors = buildDesign(*r.design, gem.diameter, mesh);
    if (!r.errors.empty())
        throw std::invalid_argument(gem.design + ": " + r.errors.front().message);
    return mesh;
}

// One outward plane per facet (its largest triangle: the best-conditioned normal).
struct FacetPlane {
    Vec3d n;
    double d = 0; // n·x = d on the plane, n·x < d inside
};
std::vector<FacetPlane> facetPlanes(const MeshData& mesh) {
    std::vector<FacetPlane> planes(mesh.facetCount);
    std::vector<double> best(mesh.facetCount, 0);
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& tri = mesh.triangles[t];
        const Vec3d a(mesh.positions[tri[0]]), b(mesh.positions[tri[1]]), c(mesh.positions[tri[2]]);
        const Vec3d n = cross(b - a, c - a);
        const double area = length(n);
        const uint32_t f = t < mesh.facetIds.size() ? mesh.facetIds[t] : uint32_t(t);
        if (f >= planes.size()) {
            planes.resize(f + 1), best.resize(f + 1, 0);
        }
        if (area <= best[f]) continue;
        best[f] = area;
        planes[f].n = n / area;
        planes[f].d = dot(planes[f].n, a);
    }
    std::vector<FacetPlane> out;
    for (size_t f = 0; f < planes.size(); ++f)
        if (best[f] > 0) out.push_back(planes[f]);
    return out;
}

bool hitsConvex(const std::vector<FacetPlane>& planes, const Vec3d& o, const Vec3d& dir) {
    double t0 = 0, t1 = INFINITY;
    for (const FacetPlane& p : planes) {
        const double denom = dot(p.n, dir), dist = p.d - dot(p.n, o);
        if (std::abs(denom) < 1e-15) {
            if (dist < 0) return false;
            continue;
        }
        const double t = dist / denom;
        if (denom < 0)
            t0 = std::max(t0, t);
        else
            t1 = std::min(t1, t);
        if (t0 > t1) return false;
    }
    return true;
}

const LightDesc& studioOf(const SceneDesc& s) {
    for (const LightDesc& l : s.lights)
        if (l.studio != StudioPreset::None) return l;
    throw std::invalid_argument("not a grade scene: it has no studio");
}

} // namespace

void setStoneMesh(GradedStone& stone, MeshData mesh) {
    double lo = INFINITY, hi = -INFINITY, lz = INFINITY, hz = -INFINITY;
    for (const Vec3f& p : mesh.positions) {
        lo = std::min(lo, double(p.x)), hi = std::max(hi, double(p.x));
        lz = std::min(lz, double(p.z)), hz = std::max(hz, double(p.z));
    }
    const double width = std::max(hi - lo, hz - lz);
    if (!(width > 0)) throw std::invalid_argument("gem " + stone.id + " has no extent");
    stone.mesh = std::move(mesh);
    stone.width = width;
}

GradedStone gradedStoneOf(const SceneDesc& scene, const std::string& objectId) {
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const ObjectDesc& ob = scene.objects[i];
        const std::string id = ob.id.empty() ? "objects[" + std::to_string(i) + "]" : ob.id;
        if (!objectId.empty() && ob.id != objectId) continue;
        if (ob.type != ObjectType::Gem) {
            if (objectId.empty()) continue;
            throw std::invalid_argument("object \"" + objectId + "\" is a " + toString(ob.type) +
                                        ", not a gem: only gems are graded");
        }
        if (ob.materialIndex >= scene.materials.size())
            throw std::invalid_argument("object " + id + " has no material");
        GradedStone g;
        g.id = id;
        g.name = scene.name;
        g.gem = ob.gem;
        g.material = scene.materials[ob.materialIndex];
        if (g.material.type != MaterialType::Dielectric)
            throw std::invalid_argument("gem " + id + " is " + toString(g.material.type) +
                                        ", not a dielectric: only transparent stones are graded");
        setStoneMesh(g, stoneFrameMesh(ob.gem));
        return g;
    }
    throw std::invalid_argument(objectId.empty()
                                    ? "the scene has no gem object to grade"
                                    : "the scene has no object with id \"" + objectId + "\"");
}

SceneDesc gradeScene(const GradedStone& stone, const ViewRequest& request, const GradeView& view) {
    SceneDesc s;
    s.name = stone.name + "-" + toString(request.light);
    RenderSettings& r = s.render;
    r.integrator = IntegratorKind::Pt; // no diffuse surface in view: no photon map has work
    r.width = r.height = uint32_t(std::max(8, view.size));
    r.spp = std::max<uint32_t>(1, request.spp                ? request.spp
                                  : request.tiltDegrees == 0 ? view.spp
                                                             : view.tiltSpp);
    r.passes = std::max<uint32_t>(1, view.passes);
    r.maxDepth = view.maxDepth;
    r.seed = view.seed;
    r.threads = view.threads;
    r.adaptive = false;
    r.spectral = request.spectral ? SpectralMode::Auto : SpectralMode::Off;
    // One hero wavelength per sample: fire's threshold and noise debias were set that way
    // (docs/appearance.md); splitting makes colours less noisy and so reads less fire.
    r.dispersionSplits = 1;

    const double dist = view.distance * stone.width;
    s.camera.from = Vec3f(0, float(dist), 0);
    s.camera.to = Vec3f(0, 0, 0);
    s.camera.up = Vec3f(0, 0, -1);
    // A tilted stone's outline, crown and pavilion reach at most about 0.6 widths from its axis.
    s.camera.fov = float(2 * std::atan(0.62 * stone.width / dist) * 180 / kPi);

    MaterialDesc m = stone.material;
    if (!request.spectral && m.ior.dispersive()) {
        const double n = m.ior.eval(kSodiumD);
        m.ior = IorDesc{};
        m.ior.constant = n;
    }
    s.materials = {m};

    const Mat4 tilt = tiltRotation(request.tiltDegrees);
    LightDesc l;
    l.type = LightType::Environment;
    l.studio = request.light;
    l.headDegrees = float(view.headDegrees);
    l.tray = Vec3f(tilt.vector(Vec3d(0, 1, 0)));
    s.lights = {l};

    ObjectDesc ob;
    ob.id = stone.id;
    ob.type = ObjectType::Gem;
    ob.gem = stone.gem;
    ob.material = m.name;
    ob.materialIndex = 0;
    ob.transform = tilt;
    char text[96];
    std::snprintf(text, sizeof text, "{rotate: {axis: [1, 0, 0], degrees: %g}}",
                  request.tiltDegrees);
    if (request.tiltDegrees != 0) ob.transformText = {text};
    auto mesh = std::make_shared<MeshData>(stone.mesh);
    for (Vec3f& p : mesh->positions) p = Vec3f(tilt.point(Vec3d(p)));
    ob.mesh = std::move(mesh);
    s.objects = {ob};
    return s;
}

StoneMask stoneMaskOf(const SceneDesc& s) {
    if (s.objects.empty() || !s.objects[0].mesh) throw std::invalid_argument("no stone in view");
    const int W = int(s.render.width), H = int(s.render.height);
    const Camera cam(s.camera, W, H);
    const std::vector<FacetPlane> planes = facetPlanes(*s.objects[0].mesh);
    StoneMask m;
    m.width = W, m.height = H;
    m.coverage.assign(size_t(W) * size_t(H), 0.0f);
    constexpr int kSub = 4;
    tbb::parallel_for(0, H, [&](int y) {
        for (int x = 0; x < W; ++x) {
            int hits = 0;
            for (int j = 0; j < kSub; ++j)
                for (int i = 0; i < kSub; ++i) {
                    const Ray ray =
                        cam.generateRay(float(x) + (float(i) + 0.5f) / kSub,
                                        float(y) + (float(j) + 0.5f) / kSub, Vec2f(0.5f, 0.5f));
                    hits += hitsConvex(planes, Vec3d(ray.o), Vec3d(ray.d));
                }
            m.coverage[size_t(y) * size_t(W) + size_t(x)] = float(hits) / float(kSub * kSub);
        }
    });
    return m;
}

double diffuserLuminanceOf(const SceneDesc& s, double tiltDegrees) {
    const LightDesc& l = studioOf(s);
    // The map the render of this view uses (environmentMapFor keeps it for the render).
    const std::shared_ptr<const EnvironmentMap> shared =
        environmentMapFor(l, s.camera.from - s.camera.to);
    const EnvironmentMap& map = *shared;
    const Vec3d n = tiltRotation(tiltDegrees).vector(Vec3d(0, 1, 0));
    const int W = map.width(), H = map.height();
    double sum = 0;
    for (int y = 0; y < H; ++y) {
        const double theta = kPi * (y + 0.5) / H;
        const double dOmega = (2 * kPi / W) * (kPi / H) * std::sin(theta);
        for (int x = 0; x < W; ++x) {
            const Vec3f dir = EnvironmentMap::uvToDirection(
                Vec2f((float(x) + 0.5f) / float(W), (float(y) + 0.5f) / float(H)));
            const double c = dot(n, Vec3d(dir));
            if (c > 0) sum += luminance(map.radiance(dir)) * c * dOmega;
        }
    }
    return sum / kPi * double(l.scale);
}

} // namespace gpm
