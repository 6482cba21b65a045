// Caustic emission aimed at the specular objects' bounding spheres.
#include "engine/photon_map/targeted_emitter.h"

#include "core/sampling.h"
#include "engine/scene/convex_solid.h"
#include "engine/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace gpm {

namespace {
// The objects that are caustic targets, in the order of specularSpheres.
std::vector<size_t> specularObjects(const Scene& scene) {
    std::vector<size_t> out;
    for (size_t i = 0; i < scene.objects().size(); ++i) {
        const SceneObject& o = scene.objects()[i];
        if (scene.materials()[o.materialIndex].isSpecular() && o.mesh && !o.mesh->positions.empty())
            out.push_back(i);
    }
    return out;
}
} // namespace

std::vector<TargetSphere> specularSpheres(const Scene& scene) {
    std::vector<TargetSphere> out;
    for (size_t oi : specularObjects(scene)) {
        const SceneObject& o = scene.objects()[oi];
        Bounds3f b;
        for (const Vec3f& p : o.mesh->positions) b.expand(p);
        // The box centre's sphere is loose for a tilted stone (photons aimed into it that miss
        // the stone are wasted): refine the centre by Badoiu-Clarkson steps towards the farthest
        // vertex, keep the smaller sphere. Any centre works: the radius is its farthest vertex.
        const auto& pos = o.mesh->positions;
        auto farthest = [&](const Vec3f& c, float& d2max) {
            size_t k = 0;
            d2max = 0;
            for (size_t i = 0; i < pos.size(); ++i) {
                float d2 = lengthSquared(pos[i] - c);
                if (d2 > d2max) d2max = d2, k = i;
            }
            return k;
        };
        Vec3f c = b.center();
        float r2 = 0;
        farthest(c, r2);
        Vec3f cb = c;
        for (int it = 1; it <= 400; ++it) {
            float d2;
            size_t k = farthest(cb, d2);
            cb = cb + (pos[k] - cb) * (1.0f / float(it + 1));
        }
        float rb2 = 0;
        farthest(cb, rb2);
        if (rb2 < r2) c = cb, r2 = rb2;
        float r = std::sqrt(r2) * 1.001f + 1e-6f * maxComponent(vabs(c)); // conservative
        out.push_back({c, r, r * r});
    }
    return out;
}

bool rayMeetsAny(const Ray& ray, const std::vector<TargetSphere>& spheres) {
    for (const TargetSphere& s : spheres) {
        Vec3f oc = s.c - ray.o;
        float b = dot(oc, ray.d);
        float c2 = lengthSquared(oc);
        if (c2 <= s.r2) return true;         // origin inside
        if (b < 0) continue;                 // sphere behind
        if (c2 - b * b <= s.r2) return true; // closest approach within the radius
    }
    return false;
}

TargetedEmitter::TargetedEmitter(const Scene& scene, std::vector<TargetSphere> spheres,
                                 uint64_t seed)
    : m_scene(scene), m_spheres(std::move(spheres)) {
    buildFacetTargets(scene);
    const auto& lights = scene.lights();
    std::vector<double> w(lights.size(), 0.0);
    double wmax = 0;
    for (size_t l = 0; l < lights.size(); ++l) {
        if (!(lights[l].power() > 0)) continue;
        double sum = 0;
        const int m = 2048;
        for (int k = 0; k < m; ++k) {
            Rng rng(seed ^ 0x9e3779b97f4a7c15ull, l, uint64_t(k));
            SampledWavelengths wl = scene.spectral().deferWavelengths(rng.uniform());
            LightEmissionSample es;
            if (sample(l, rng, wl, es)) sum += std::max(0.0f, es.power.average());
        }
        w[l] = sum / m;
        wmax = std::max(wmax, w[l]);
    }
    // A light no estimate reached keeps a small share: its rare caustics are not lost.
    for (size_t l = 0; l < lights.size(); ++l)
        if (lights[l].power() > 0) w[l] = std::max(w[l], 1e-3 * wmax);
    double total = 0;
    for (double x : w) total += x;
    m_pmf.assign(lights.size(), 0.0f);
    m_cdf.assign(lights.size(), 1.0f);
    if (!(total > 0)) return;
    double acc = 0;
    for (size_t l = 0; l < lights.size(); ++l) {
        m_pmf[l] = float(w[l] / total);
        acc += w[l] / total;
        m_cdf[l] = float(acc);
    }
    m_cdf.back() = 1.0f;
    m_reference = float(wmax > 0 ? total : 0.0);
}

bool TargetedEmitter::sample(size_t lightIndex, Rng& rng, SampledWavelengths& wl,
                             LightEmissionSample& es) const {
    const Light& light = m_scene.lights()[lightIndex];
    Vec2f uPos = rng.uniform2(), uDir = rng.uniform2();
    Vec2f uT = rng.uniform2();
    float uPick = rng.uniform();
    es = light.sampleEmission(uPos, uDir, wl);
    if (!(es.pdf > 0)) return false;
    const size_t k = m_spheres.size();
    size_t j = std::min(k - 1, size_t(uPick * float(k)));
    switch (light.type()) {
    case LightType::Point:
    case LightType::Area: {
        Vec3f p = es.ray.o;
        Vec3f d;
        float pdfJ = 0;
        if (m_facets[j].aims(lightIndex)) {
            // The rest of uPick past the target choice picks the facet.
            float uSub = std::min(uPick * float(k) - float(j), 0x1.fffffep-1f);
            if (!facetSample(j, lightIndex, p, uSub, rng.uniform(), uT, d, pdfJ)) return false;
        } else {
            d = coneSample(p, m_spheres[j], uT);
            Vec3f axis;
            pdfJ = 1.0f / (2.0f * kPi * (1.0f - cosMax(p, m_spheres[j], axis)));
        }
        float pdf = mixturePdf(lightIndex, p, d, j, pdfJ);
        if (!(pdf > 0)) return false;
        if (light.type() == LightType::Point) {
            es.power *= 1.0f / (4.0f * kPi * pdf); // isotropic: power was Φ
        } else {
            float c = dot(d, es.n);
            if (c <= 0) return false;
            es.power *= c / (kPi * pdf); // power was Le·A·π (cosine-weighted)
        }
        es.ray.d = d;
        return true;
    }
    case LightType::Environment: {
        // Same direction; the origin moves from the scene-sized disk into a target's shadow.
        Vec3f d = es.ray.d;
        Vec3f c0 = m_scene.boundingCenter();
        float R = std::max(m_scene.boundingRadius(), 1e-6f);
        Vec3f plane = c0 - d * (R * 1.01f);
        Frame f(d);
        Vec2f disk = sampleConcentricDisk(uT);
        const TargetSphere& sj = m_spheres[j];
        Vec3f o = project(sj.c, d, plane) + (f.s * disk.x + f.t * disk.y) * sj.r;
        if (lengthSquared(o - plane) > R * R) return false; // outside the original disk
        float pdf = 0;
        for (size_t i = 0; i < k; ++i)
            if (i == j || lengthSquared(o - project(m_spheres[i].c, d, plane)) <= m_spheres[i].r2)
                pdf += 1.0f / (kPi * m_spheres[i].r2);
        pdf /= float(k);
        es.power *= 1.0f / (kPi * R * R * pdf);
        es.ray.o = o;
        return true;
    }
    case LightType::Spot:
    default:
        // A cone-limited light: keep its own sampling, drop what misses every target.
        return rayMeetsAny(es.ray, m_spheres);
    }
}

Vec3f TargetedEmitter::project(const Vec3f& c, const Vec3f& d, const Vec3f& plane) {
    return c - d * dot(c - plane, d);
}

float TargetedEmitter::cosMax(const Vec3f& p, const TargetSphere& s, Vec3f& axis) {
    Vec3f v = s.c - p;
    float d2 = lengthSquared(v);
    if (d2 <= s.r2) {
        axis = Vec3f(0, 0, 1);
        return -1.0f; // inside: the whole sphere of directions
    }
    axis = v / std::sqrt(d2);
    return std::sqrt(std::max(0.0f, 1.0f - s.r2 / d2));
}

Vec3f TargetedEmitter::coneSample(const Vec3f& p, const TargetSphere& s, const Vec2f& u) {
    Vec3f axis;
    float cm = cosMax(p, s, axis);
    return normalize(Frame(axis).toWorld(sampleUniformCone(u, cm)));
}

float TargetedEmitter::mixturePdf(size_t light, const Vec3f& p, const Vec3f& d, size_t j,
                                  float pdfJ) const {
    const size_t k = m_spheres.size();
    if (k == 1) return pdfJ;
    float pdf = pdfJ; // target j produced d: it counts whatever the float tests below say
    for (size_t i = 0; i < k; ++i)
        if (i != j) pdf += targetPdf(i, light, p, d);
    return pdf / float(k);
}

float TargetedEmitter::targetPdf(size_t i, size_t light, const Vec3f& p, const Vec3f& d) const {
    const FacetTarget& ft = m_facets[i];
    if (!ft.aims(light)) {
        // The sphere's cone, with the whole sphere of directions from inside it.
        Vec3f axis;
        float cm = cosMax(p, m_spheres[i], axis);
        return cm <= -1.0f || dot(d, axis) >= cm ? 1.0f / (2.0f * kPi * (1.0f - cm)) : 0.0f;
    }
    float tIn, tOut;
    uint32_t in, out;
    if (!ft.solid->slab(p, d, tIn, in, tOut, out) || !(tIn > 0)) return 0.0f;
    float cosF = -dot(d, ft.solid->normals[in]);
    return cosF > 0 ? ft.density(light, in, tIn * tIn, cosF) : 0.0f;
}

void TargetedEmitter::buildFacetTargets(const Scene& scene) {
    const std::vector<size_t> objects = specularObjects(scene);
    m_facets.assign(m_spheres.size(), FacetTarget{});
    if (objects.size() != m_spheres.size()) return; // spheres from elsewhere: cones only
    const auto& lights = scene.lights();
    for (size_t j = 0; j < objects.size(); ++j) {
        const ConvexSolid* solid = scene.convexSolid(objects[j]);
        const MeshData& mesh = *scene.objects()[objects[j]].mesh;
        if (!solid || solid->planeOfTriangle.size() != mesh.triangles.size()) continue;
        FacetTarget& ft = m_facets[j];
        const size_t np = solid->planes();
        ft.solid = solid;
        ft.planeArea.assign(np, 0.0f);
        ft.triangles.assign(np, {});
        std::vector<std::vector<float>> areas(np);
        std::vector<Vec3f> centroid(np, Vec3f(0, 0, 0));
        for (size_t t = 0; t < mesh.triangles.size(); ++t) {
            const auto& tri = mesh.triangles[t];
            std::array<Vec3f, 3> v = {mesh.positions[tri[0]], mesh.positions[tri[1]],
                                      mesh.positions[tri[2]]};
            uint32_t pl = solid->planeOfTriangle[t];
            float a = 0.5f * length(cross(v[1] - v[0], v[2] - v[0]));
            ft.triangles[pl].push_back(v);
            areas[pl].push_back(a);
            ft.planeArea[pl] += a;
            centroid[pl] += (v[0] + v[1] + v[2]) * (a / 3.0f);
        }
        ft.triangleChoice.reserve(np);
        for (size_t i = 0; i < np; ++i) {
            ft.triangleChoice.emplace_back(areas[i].data(), areas[i].size());
            if (ft.planeArea[i] > 0) centroid[i] = centroid[i] / ft.planeArea[i];
        }
        ft.planeChoice.assign(lights.size(), Distribution1D{});
        for (size_t l = 0; l < lights.size(); ++l) {
            const Light& L = lights[l];
            std::vector<Vec3f> corners;
            if (L.type() == LightType::Point) {
                corners = {L.position()};
            } else if (L.type() == LightType::Area) {
                // The stone must lie wholly in front of the light's plane: a quad cutting
                // through it could emit from inside, where no facet faces the light point.
                const TargetSphere& sp = m_spheres[j];
                if (!(dot(sp.c - L.corner(), L.normal()) > sp.r)) continue;
                Vec3f c = L.corner();
                corners = {c, c + L.edgeU(), c + L.edgeU() + L.edgeV(), c + L.edgeV()};
            } else {
                continue;
            }
            // A facet is chosen by roughly its solid angle from the light's corners. Any weight
            // works if every facet that faces some point of the light gets one: facing is
            // affine in the light point, so such a facet faces one of the corners.
            std::vector<float> w(np, 0.0f);
            double total = 0;
            bool inside = false;
            for (const Vec3f& c : corners) {
                float outMost = -kInfinity;
                for (size_t i = 0; i < np; ++i) outMost = std::max(outMost, solid->distance(i, c));
                inside |= !(outMost > 0);
            }
            if (inside) continue; // a light point inside the stone: the sphere's cone
            for (size_t i = 0; i < np; ++i) {
                double sum = 0;
                for (const Vec3f& c : corners) {
                    float h = solid->distance(i, c);
                    if (!(h > 0)) continue;
                    double r = std::max(double(length(c - centroid[i])), 1e-12);
                    sum += double(h) / (r * r * r);
                }
                if (sum > 0 && ft.planeArea[i] > 0)
                    w[i] = float(double(ft.planeArea[i]) * sum), total += double(w[i]);
            }
            if (!(total > 0)) continue;
            // Every facing facet keeps a floor share: a tiny weight would make a huge power.
            const float floor = float(1e-3 * total / double(np));
            for (float& x : w)
                if (x > 0) x = std::max(x, floor);
            ft.planeChoice[l] = Distribution1D(w.data(), np);
        }
    }
}

bool TargetedEmitter::facetSample(size_t j, size_t light, const Vec3f& p, float uPlane,
                                  float uTriangle, const Vec2f& uT, Vec3f& d, float& pdf) const {
    const FacetTarget& ft = m_facets[j];
    float unused;
    size_t f = 0, t = 0;
    ft.planeChoice[light].sample(uPlane, unused, f);
    // A facet facing away from this light point: the line through it entered elsewhere, and
    // only the entry facet's density is counted, so the sample is dropped (it carries nothing).
    if (!(ft.solid->distance(f, p) > 0)) return false;
    ft.triangleChoice[f].sample(uTriangle, unused, t);
    const std::array<Vec3f, 3>& v = ft.triangles[f][t];
    Vec2f b = sampleUniformTriangle(uT);
    Vec3f x = v[0] * (1 - b.x - b.y) + v[1] * b.x + v[2] * b.y;
    Vec3f to = x - p;
    float r2 = lengthSquared(to);
    if (!(r2 > 0)) return false;
    d = to / std::sqrt(r2);
    float cosF = -dot(d, ft.solid->normals[f]);
    if (!(cosF > 0)) return false;
    pdf = ft.density(light, uint32_t(f), r2, cosF);
    return std::isfinite(pdf) && pdf > 0;
}

} // namespace gpm
