// Matte (Lambert), mirror and dielectric (exact Fresnel, TIR, dispersion, Beer-Lambert).
#include "engine/materials/material.h"

#include <cmath>

namespace gpm {

float fresnelDielectric(float cosThetaI, float eta) {
    cosThetaI = std::clamp(cosThetaI, 0.0f, 1.0f);
    float sin2I = 1.0f - cosThetaI * cosThetaI;
    float sin2T = sin2I / (eta * eta);
    if (sin2T >= 1.0f) return 1.0f; // total internal reflection
    float cosT = std::sqrt(1.0f - sin2T);
    float rParl = (eta * cosThetaI - cosT) / (eta * cosThetaI + cosT);
    float rPerp = (cosThetaI - eta * cosT) / (cosThetaI + eta * cosT);
    return 0.5f * (rParl * rParl + rPerp * rPerp);
}

bool refract(const Vec3f& wi, const Vec3f& n, float eta, Vec3f& wt) {
    float cosI = dot(n, wi);
    float sin2I = std::max(0.0f, 1.0f - cosI * cosI);
    float sin2T = sin2I / (eta * eta);
    if (sin2T >= 1.0f) return false;
    float cosT = std::sqrt(1.0f - sin2T);
    wt = normalize(-wi / eta + n * (cosI / eta - cosT));
    return true;
}

Material::Material(const MaterialDesc& desc, const SpectralContext& ctx)
    : m_type(desc.type), m_name(desc.name), m_color(desc.color), m_absorption(desc.absorption),
      m_ctx(ctx) {
    if (m_type == MaterialType::Dielectric) {
        m_dispersive = desc.ior.dispersive();
        m_hasAbsorption = maxComponent(m_absorption) > 0;
        if (m_dispersive) {
            m_iorTable.resize(size_t(kLambdaMax - kLambdaMin) + 1);
            for (size_t i = 0; i < m_iorTable.size(); ++i)
                m_iorTable[i] = float(desc.ior.eval(double(kLambdaMin) + double(i)));
            m_iorConstant = float(desc.ior.eval(kRgbModeLambda));
        } else {
            m_iorConstant = float(desc.ior.constant);
        }
    }
}

float Material::iorHero(const SampledWavelengths& wl) const {
    if (!m_dispersive || !wl.spectral) return m_iorConstant;
    return ior(wl.lambda[0]);
}

SampledSpectrum Material::albedo(const SampledWavelengths& wl) const {
    return m_ctx.fromRgb(m_color, wl);
}

SampledSpectrum Material::transmittance(float distance, const SampledWavelengths& wl) const {
    if (!m_hasAbsorption) return SampledSpectrum(1.0f);
    SampledSpectrum sigma = m_ctx.fromRgb(m_absorption, wl);
    SampledSpectrum t = exp(sigma * (-distance));
    if (!wl.spectral) t.v[3] = 0;
    return t;
}

BsdfSample Material::sample(const Vec3f& wo, const Vec3f& ng, SampledWavelengths& wl, float uc,
                            const Vec2f& u, TransportMode mode) const {
    BsdfSample bs;
    float cosO = dot(wo, ng);
    switch (m_type) {
    case MaterialType::Matte: {
        if (cosO == 0) return bs;
        Vec3f n = cosO > 0 ? ng : -ng; // two-sided
        Vec3f l = sampleCosineHemisphere(u);
        if (l.z <= 0) return bs;
        bs.wi = Frame(n).toWorld(l);
        bs.pdf = l.z * kInvPi;
        SampledSpectrum a = albedo(wl);
        bs.f = a * kInvPi;
        bs.weight = a; // f·cos/pdf for cosine sampling
        return bs;
    }
    case MaterialType::Mirror: {
        if (cosO == 0) return bs;
        Vec3f n = cosO > 0 ? ng : -ng;
        bs.wi = reflect(wo, n);
        bs.delta = true;
        bs.pdf = 1;
        SampledSpectrum r = albedo(wl);
        bs.f = r / std::abs(cosO);
        bs.weight = r;
        return bs;
    }
    case MaterialType::Dielectric: {
        if (cosO == 0) return bs;
        bool entering = cosO > 0;
        Vec3f n = entering ? ng : -ng;
        float cosI = std::abs(cosO);
        float nHero = iorHero(wl);
        float eta = entering ? nHero : 1.0f / nHero; // n_t / n_i
        float F = fresnelDielectric(cosI, eta);
        bs.delta = true;
        if (uc < F) {
            // Reflection: same direction at every wavelength, so companions survive with their
            // own Fresnel weight F(λ_i)/F(λ_hero).
            bs.wi = reflect(wo, n);
            bs.pdf = F;
            SampledSpectrum fr(F);
            if (m_dispersive && wl.spectral && !wl.secondaryTerminated) {
                for (int i = 1; i < kSpectrumSamples; ++i) {
                    float ni = ior(wl.lambda[i]);
                    fr.v[i] = fresnelDielectric(cosI, entering ? ni : 1.0f / ni);
                }
            }
            if (!wl.spectral) fr.v[3] = 0;
            bs.f = fr / cosI;
            bs.weight = fr / F;
            return bs;
        }
        Vec3f wt;
        if (!refract(wo, n, eta, wt)) return bs; // unreachable: F = 1 under TIR
        if (m_dispersive && wl.spectral) wl.terminateSecondary();
        float T = 1.0f - F;
        bs.wi = wt;
        bs.pdf = T;
        bs.transmission = true;
        SampledSpectrum ft(T);
        if (!wl.spectral) ft.v[3] = 0;
        // The tint colours light once, on the way in.
        if (entering) ft *= albedo(wl);
        if (mode == TransportMode::Radiance) ft *= 1.0f / (eta * eta);
        float cosT = std::abs(dot(wt, ng));
        bs.f = ft / cosT;
        bs.weight = ft / T;
        return bs;
    }
    }
    return bs;
}

SampledSpectrum Material::eval(const Vec3f& wo, const Vec3f& wi, const Vec3f& ng,
                               const SampledWavelengths& wl) const {
    if (m_type != MaterialType::Matte) return {};
    float a = dot(wo, ng), b = dot(wi, ng);
    if (a * b <= 0) return {};
    return albedo(wl) * kInvPi;
}

float Material::pdf(const Vec3f& wo, const Vec3f& wi, const Vec3f& ng) const {
    if (m_type != MaterialType::Matte) return 0;
    float a = dot(wo, ng), b = dot(wi, ng);
    if (a * b <= 0) return 0;
    return std::abs(b) * kInvPi;
}

} // namespace gpm
