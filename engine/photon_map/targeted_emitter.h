// Caustic emission aimed at the specular objects (Jensen's projection maps, made exact): their
// bounding spheres, the light choice by each light's flux towards them, and the sampling of
// emission into them with its restricted pdf. Used by the photon tracer's caustic pass.
#pragma once

#include "core/distribution.h"
#include "core/math.h"
#include "core/ray.h"
#include "core/rng.h"
#include "engine/lights/light.h"
#include "engine/spectral/spectrum.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace gpm {

class Scene;
struct ConvexSolid;

// A target: a specular object's bounding sphere.
struct TargetSphere {
    Vec3f c;
    float r, r2;
};

// Bounding spheres of the specular objects, for culling photons that cannot make a caustic.
std::vector<TargetSphere> specularSpheres(const Scene& scene);
// Whether the ray (the half-line from its origin) meets any of the spheres.
bool rayMeetsAny(const Ray& ray, const std::vector<TargetSphere>& spheres);

// Emission aimed at the specular objects: only a photon whose first segment meets a specular
// object can become a caustic photon, so the caustic pass samples just those directions (origins,
// for the environment) and divides by the restricted pdf. From a point or area light a closed
// convex target (every gem cut) is aimed at exactly: a facet facing the light point is chosen,
// then a point on it, so every photon meets the stone (the direction's pdf is that facet's
// alone: a line enters a convex solid through one facet, and facets facing away are never
// kept). Other targets get the cone of their bounding sphere; several targets, the mixture pdf.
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
    bool sample(size_t lightIndex, Rng& rng, SampledWavelengths& wl, LightEmissionSample& es) const;

private:
    // A closed convex target's facets: planes, their areas, and their triangles by plane.
    struct FacetTarget {
        const ConvexSolid* solid = nullptr;
        std::vector<float> planeArea;
        std::vector<std::vector<std::array<Vec3f, 3>>> triangles; // by plane
        std::vector<Distribution1D> triangleChoice;               // by plane: by area
        // Per light: the facet choice over planes; empty (size 0): the light faces no facet (or
        // is no point or area light), the bounding sphere's cone stands in.
        std::vector<Distribution1D> planeChoice;
        bool aims(size_t light) const {
            return planeChoice.size() > light && planeChoice[light].size() > 0;
        }
        // Solid-angle density of a direction through plane `plane` at distance² r2, |cos| cosF.
        float density(size_t light, uint32_t plane, float r2, float cosF) const {
            return planeChoice[light].probability(plane) / planeArea[plane] * r2 / cosF;
        }
    };
    void buildFacetTargets(const Scene& scene);
    bool facetSample(size_t j, size_t light, const Vec3f& p, float uPlane, float uTriangle,
                     const Vec2f& uT, Vec3f& d, float& pdf) const;
    // Target i's solid-angle pdf of direction d from light point p (0: d misses it).
    float targetPdf(size_t i, size_t light, const Vec3f& p, const Vec3f& d) const;
    static Vec3f project(const Vec3f& c, const Vec3f& d, const Vec3f& plane);
    static float cosMax(const Vec3f& p, const TargetSphere& s, Vec3f& axis);
    static Vec3f coneSample(const Vec3f& p, const TargetSphere& s, const Vec2f& u);
    // Mixture pdf over all targets of the direction d target j produced with pdf pdfJ.
    float mixturePdf(size_t light, const Vec3f& p, const Vec3f& d, size_t j, float pdfJ) const;

    const Scene& m_scene;
    std::vector<TargetSphere> m_spheres;
    std::vector<FacetTarget> m_facets; // per target (solid null: the sphere only)
    std::vector<float> m_pmf, m_cdf;
    float m_reference = 0;
};

} // namespace gpm
