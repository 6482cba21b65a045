// Light models: one-sided rectangular area lights, point, spot (sharp cone) and an environment
// (constant, or an importance-sampled latitude-longitude map: an image or a studio preset).
// Sampling for next-event estimation (sampleLi) and for photon emission (sampleEmission); one
// non-virtual class switching on the type.
#pragma once

#include "core/math.h"
#include "core/ray.h"
#include "engine/lights/environment_map.h"
#include "engine/spectral/spectrum.h"
#include "scenedesc/scene_desc.h"

#include <memory>
#include <vector>

namespace gpm {

struct LightLiSample {
    Vec3f wi;           // unit direction from the shading point towards the light
    SampledSpectrum Li; // incident radiance (delta lights: intensity / dist²)
    float pdf = 0;      // solid-angle pdf (1 for delta lights); 0 = no contribution
    float dist = 0;     // distance to the light sample (kInfinity for the environment)
    bool delta = false;
    bool valid() const { return pdf > 0; }
};

struct LightEmissionSample {
    Ray ray;               // photon origin and unit direction
    SampledSpectrum power; // flux this one sample carries: Le·|cos|/(pdfPos·pdfDir); its mean
                           // over samples is the light's flux. Divide by the photon count and
                           // the light's selection probability.
    float pdf = 0;         // pdfPos · pdfDir (area measure × solid angle)
    Vec3f n;               // emitting surface normal (area lights), the direction otherwise
};

class Light {
public:
    Light() = default;
    // sceneCenter/sceneRadius: bounding sphere of the scene (environment photon disk). `map`:
    // an environment's radiance map (nullptr: the constant `color · scale`).
    Light(const LightDesc& desc, const SpectralContext& ctx, const Vec3f& sceneCenter,
          float sceneRadius, std::shared_ptr<const EnvironmentMap> map = nullptr);

    LightType type() const { return m_type; }
    bool isDelta() const { return m_type == LightType::Point || m_type == LightType::Spot; }
    bool isArea() const { return m_type == LightType::Area; }
    bool isEnvironment() const { return m_type == LightType::Environment; }

    // Next-event estimation from point p. `n` (may be zero) is the shading normal on the side
    // of interest; the constant environment then samples the cosine hemisphere around it, a
    // map environment its own luminance distribution.
    LightLiSample sampleLi(const Vec3f& p, const Vec3f& n, const Vec2f& u,
                           const SampledWavelengths& wl) const;
    // Solid-angle pdf sampleLi would have for reaching this light from p along wi (area: the
    // point q on the light at distance dist; environment: direction wi). For MIS.
    float pdfLi(const Vec3f& p, const Vec3f& n, const Vec3f& wi, float dist) const;

    // Photon emission: uPos picks the origin, uDir the direction.
    LightEmissionSample sampleEmission(const Vec2f& uPos, const Vec2f& uDir,
                                       const SampledWavelengths& wl) const;

    // Emitted radiance towards a ray of direction rayDir that hit this area light (0 when it
    // hit the back side), or the environment radiance for an escaped ray of direction rayDir.
    SampledSpectrum Le(const Vec3f& rayDir, const SampledWavelengths& wl) const;

    // Total emitted flux as luminance (W), used for power-proportional light selection.
    float power() const { return m_power; }
    // Flux per channel in linear RGB (environment: through its photon disk).
    const Vec3f& fluxRgb() const { return m_fluxRgb; }

    // Area light geometry: corner + edges (the two triangles added to the scene).
    const Vec3f& corner() const { return m_corner; }
    const Vec3f& edgeU() const { return m_edgeU; }
    const Vec3f& edgeV() const { return m_edgeV; }
    const Vec3f& normal() const { return m_normal; }
    float area() const { return m_area; }
    const Vec3f& position() const { return m_position; }
    const EnvironmentMap* environmentMap() const { return m_map.get(); }

private:
    SampledSpectrum emission(const SampledWavelengths& wl) const; // spectral shape × scale
    SampledSpectrum mapEmission(const Vec3f& rgb, const SampledWavelengths& wl) const;

    LightType m_type = LightType::Point;
    SpectralContext m_ctx;
    Vec3f m_colorRgb{1, 1, 1}; // colour (or black body RGB) — shape of the emission
    bool m_blackbody = false;
    float m_kelvin = 6500;
    float m_scale = 1; // radiance (area, env) or intensity (point, spot) per unit colour
    float m_power = 0;
    Vec3f m_fluxRgb{0, 0, 0};
    Vec3f m_position, m_direction{0, -1, 0};
    float m_cosAngle = 1;
    Frame m_frame; // spot/area: around the emitting direction
    Vec3f m_corner, m_edgeU, m_edgeV, m_normal{0, -1, 0};
    float m_area = 0;
    Vec3f m_sceneCenter;
    float m_sceneRadius = 1;
    std::shared_ptr<const EnvironmentMap> m_map;
};

// Chooses a light proportionally to power() (a light with zero power is never chosen).
class LightSampler {
public:
    LightSampler() = default;
    explicit LightSampler(const std::vector<Light>& lights);
    // Index of the chosen light (−1 if there are no lights) and its probability.
    int sample(float u, float& pmf) const;
    float pmf(int index) const {
        return index >= 0 && index < int(m_pmf.size()) ? m_pmf[index] : 0;
    }
    bool empty() const { return m_cdf.empty(); }

private:
    std::vector<float> m_pmf, m_cdf;
};

} // namespace gpm
