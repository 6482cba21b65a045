// Caustic emission aimed at the specular objects' bounding spheres.
#include "engine/photon_map/targeted_emitter.h"

#include "engine/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace gpm {

std::vector<TargetSphere> specularSpheres(const Scene& scene) {
    std::vector<TargetSphere> out;
    for (const SceneObject& o : scene.objects()) {
        if (!scene.materials()[o.materialIndex].isSpecular() || !o.mesh) continue;
        Bounds3f b;
        for (const Vec3f& p : o.mesh->positions) b.expand(p);
        if (b.empty()) continue;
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
            if (sample(lights[l], rng, wl, es)) sum += std::max(0.0f, es.power.average());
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

bool TargetedEmitter::sample(const Light& light, Rng& rng, SampledWavelengths& wl,
                             LightEmissionSample& es) const {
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
        Vec3f d = coneSample(p, m_spheres[j], uT);
        float pdf = conePdf(p, d, j);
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

float TargetedEmitter::conePdf(const Vec3f& p, const Vec3f& d, size_t j) const {
    float pdf = 0;
    for (size_t i = 0; i < m_spheres.size(); ++i) {
        Vec3f axis;
        float cm = cosMax(p, m_spheres[i], axis);
        if (i == j || dot(d, axis) >= cm) pdf += 1.0f / (2.0f * kPi * (1.0f - cm));
    }
    return pdf / float(m_spheres.size());
}

} // namespace gpm
