// Caustic emission aimed at the specular objects (Jensen's projection maps, made exact): their
// bounding spheres, the light choice by each light's flux towards them, and the sampling of
// emission into them with its restricted pdf. Used by the photon tracer's caustic pass.
#pragma once

#include "core/math.h"
#include "core/ray.h"
#include "core/rng.h"
#include "engine/lights/light.h"
#include "engine/spectral/spectrum.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace gpm {

class Scene;

// A target: a specular object's bounding sphere.
struct TargetSphere {
    Vec3f c;
    float r, r2;
};

// Bounding spheres of the specular objects, for culling photons that cannot make a caustic.
std::vector<TargetSphere> specularSpheres(const Scene& scene);
// Whether the ray (the half-line from its origin) meets any of the spheres.
bool rayMeetsAny(const Ray& ray, const std::vector<TargetSphere>& spheres);

// Emission aimed at the specular objects' bounding spheres: only a photon whose first segment
// meets a specular object can become a caustic photon, so the caustic pass samples just those
// directions (origins, for the environment) and divides by the restricted pdf. Overlapping
// targets are handled by the mixture pdf over all spheres.
class TargetedEmitter {
public:
    // The light choice by each light's flux towards the targets, estimated with the sampler
    // itself (any positive pmf is unbiased; this one keeps caustic photon powers alike).
    TargetedEmitter(const Scene& scene, std::vector<TargetSphere> spheres, uint64_t seed);

    bool usable() const { return m_reference > 0; }
    // Expected power of one targeted photon (the storage scale of caustic photons).
    float reference() const { return m_reference; }

    int chooseLight(float u, float& pmf) const {
        auto it = std::upper_bound(m_cdf.begin(), m_cdf.end(), u);
        int i = int(std::min<ptrdiff_t>(it - m_cdf.begin(), ptrdiff_t(m_cdf.size()) - 1));
        while (i > 0 && m_pmf[size_t(i)] == 0) --i;
        pmf = m_pmf[size_t(i)];
        return i;
    }

    // A targeted emission sample from `light`; es.power already divided by the restricted pdf
    // (not by the light choice). False: the sample carries nothing.
    bool sample(const Light& light, Rng& rng, SampledWavelengths& wl,
                LightEmissionSample& es) const;

private:
    static Vec3f project(const Vec3f& c, const Vec3f& d, const Vec3f& plane);
    static float cosMax(const Vec3f& p, const TargetSphere& s, Vec3f& axis);
    static Vec3f coneSample(const Vec3f& p, const TargetSphere& s, const Vec2f& u);
    // Mixture pdf of coneSample over all targets; target j always counts (it produced d).
    float conePdf(const Vec3f& p, const Vec3f& d, size_t j) const;

    const Scene& m_scene;
    std::vector<TargetSphere> m_spheres;
    std::vector<float> m_pmf, m_cdf;
    float m_reference = 0;
};

} // namespace gpm
