// The three surface materials (matte, mirror, dielectric) behind one non-virtual class: a switch
// on the type keeps inner loops free of virtual calls. Directions are world space, unit length;
// `ng` is the unit geometric normal as the triangle winds (either side may face wo).
#pragma once

#include "core/math.h"
#include "core/sampling.h"
#include "engine/spectral/spectrum.h"
#include "scenedesc/scene_desc.h"

#include <algorithm>
#include <cstddef>
#include <vector>

namespace gpm {

// Radiance: camera paths (refraction scales radiance by 1/η²). Importance: photon paths (no
// scaling; photons carry flux).
enum class TransportMode { Radiance, Importance };

struct BsdfSample {
    Vec3f wi;               // sampled incident direction (towards the next vertex)
    SampledSpectrum f;      // BSDF value; for delta lobes F/|cos θi| (pbrt convention)
    float pdf = 0;          // solid-angle pdf; for delta lobes the discrete lobe probability
    SampledSpectrum weight; // f·|cos θi|/pdf, the throughput factor (what integrators multiply by)
    bool delta = false;
    bool transmission = false;
    bool valid() const { return pdf > 0; }
};

// Fresnel reflectance of a dielectric interface for unpolarised light, exact form.
// cosThetaI: cosine of the incident angle on the side the light comes from (>= 0);
// eta = n_transmitted / n_incident. Returns 1 under total internal reflection.
float fresnelDielectric(float cosThetaI, float eta);
// Refracts wi (pointing away from the surface, on n's side) through the interface with relative
// IOR eta = n_t/n_i; false under total internal reflection.
bool refract(const Vec3f& wi, const Vec3f& n, float eta, Vec3f& wt);
inline Vec3f reflect(const Vec3f& wo, const Vec3f& n) {
    return n * (2.0f * dot(wo, n)) - wo;
}

class Material {
public:
    Material() = default;
    // `ctx` fixes whether colours become spectra or stay RGB; the IOR is tabulated per nm.
    Material(const MaterialDesc& desc, const SpectralContext& ctx);

    MaterialType type() const { return m_type; }
    const std::string& name() const { return m_name; }
    bool isDelta() const { return m_type != MaterialType::Matte; } // mirror, dielectric
    bool isSpecular() const { return isDelta(); }
    bool isDiffuse() const { return m_type == MaterialType::Matte; }
    // True when the IOR depends on wavelength (a refraction then terminates the companions).
    bool isDispersive() const { return m_dispersive; }
    bool hasAbsorption() const { return m_hasAbsorption; }
    const Vec3f& color() const { return m_color; }
    const Vec3f& absorptionRgb() const { return m_absorption; }

    // Index of refraction at a wavelength in nm (tabulated from IorDesc::eval; RGB mode callers
    // pass kRgbModeLambda). Inline: a dispersive sample reads it once per wavelength.
    float ior(float lambda) const {
        if (m_iorTable.empty()) return m_iorConstant;
        float x = std::clamp(lambda - kLambdaMin, 0.0f, float(m_iorTable.size() - 1));
        size_t i = std::min(size_t(x), m_iorTable.size() - 2);
        float f = x - float(i);
        return m_iorTable[i] * (1 - f) + m_iorTable[i + 1] * f;
    }
    // IOR for the hero wavelength of `wl` (or the RGB-mode wavelength).
    float iorHero(const SampledWavelengths& wl) const;

    // Colour as a spectrum at wl (albedo / reflectance / tint).
    SampledSpectrum albedo(const SampledWavelengths& wl) const;
    // Beer-Lambert transmittance exp(−σ d) over a distance d travelled inside (1 without
    // absorption). Integrators apply it on every segment that runs inside the dielectric.
    SampledSpectrum transmittance(float distance, const SampledWavelengths& wl) const;

    // Samples wi given wo. uc picks the lobe (dielectric reflect/refract), u the direction.
    // Dielectric: entering when dot(wo, ng) > 0. May call wl.terminateSecondary() (a dispersive
    // refraction). An invalid sample (pdf 0) means the path ends.
    BsdfSample sample(const Vec3f& wo, const Vec3f& ng, SampledWavelengths& wl, float uc,
                      const Vec2f& u, TransportMode mode = TransportMode::Radiance) const;
    // BSDF value for a given pair (0 for delta materials).
    SampledSpectrum eval(const Vec3f& wo, const Vec3f& wi, const Vec3f& ng,
                         const SampledWavelengths& wl) const;
    // Solid-angle pdf of sample() producing wi (0 for delta materials).
    float pdf(const Vec3f& wo, const Vec3f& wi, const Vec3f& ng) const;

private:
    MaterialType m_type = MaterialType::Matte;
    std::string m_name;
    Vec3f m_color{0.5f, 0.5f, 0.5f};
    Vec3f m_absorption{0, 0, 0};
    bool m_dispersive = false;
    bool m_hasAbsorption = false;
    SpectralContext m_ctx;
    float m_iorConstant = 1.5f;
    std::vector<float> m_iorTable; // n at 360..830 nm, 1 nm steps (dispersive only)
};

} // namespace gpm
