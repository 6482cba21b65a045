// Light sampling for next-event estimation and photon emission, and the power-based sampler.
#include "engine/lights/light.h"

#include "engine/materials/material.h"

#include <cmath>

namespace gpm {

Light::Light(const LightDesc& d, const SpectralContext& ctx, const Vec3f& sceneCenter,
             float sceneRadius, std::shared_ptr<const EnvironmentMap> map)
    : m_type(d.type), m_ctx(ctx), m_colorRgb(d.color), m_sceneCenter(sceneCenter),
      m_sceneRadius(std::max(sceneRadius, 1e-6f)), m_map(std::move(map)) {
    if (m_type != LightType::Environment) m_map.reset();
    if (d.temperature) {
        m_blackbody = true;
        m_kelvin = *d.temperature;
        m_colorRgb = blackbodyRgb(m_kelvin); // luminance 1
    }
    float power = std::max(0.0f, d.power);
    switch (m_type) {
    case LightType::Area: {
        m_normal = normalize(d.normal);
        if (lengthSquared(m_normal) == 0) m_normal = Vec3f(0, -1, 0);
        // Width runs along world x projected onto the light's plane (world z if the normal is
        // close to x); height = normal × width, so (width, height, normal) is right-handed.
        Vec3f ref = std::abs(m_normal.x) > 0.9f ? Vec3f(0, 0, 1) : Vec3f(1, 0, 0);
        Vec3f u = normalize(ref - m_normal * dot(ref, m_normal));
        Vec3f v = cross(m_normal, u);
        m_edgeU = u * d.size.x;
        m_edgeV = v * d.size.y;
        m_corner = d.center - m_edgeU * 0.5f - m_edgeV * 0.5f;
        m_area = std::max(d.size.x * d.size.y, 1e-12f);
        m_scale = power / (m_area * kPi);
        m_fluxRgb = m_colorRgb * power;
        m_frame = Frame(m_normal);
        m_position = d.center;
        break;
    }
    case LightType::Point:
        m_position = d.position;
        m_scale = power / (4.0f * kPi);
        m_fluxRgb = m_colorRgb * power;
        break;
    case LightType::Spot: {
        m_position = d.position;
        m_direction = normalize(d.direction);
        if (lengthSquared(m_direction) == 0) m_direction = Vec3f(0, -1, 0);
        float angle = std::clamp(d.angle, 0.01f, 180.0f) * kPi / 180.0f;
        m_cosAngle = std::cos(angle);
        m_scale = power / (2.0f * kPi * (1.0f - m_cosAngle));
        m_fluxRgb = m_colorRgb * power;
        m_frame = Frame(m_direction);
        break;
    }
    case LightType::Environment: {
        // color · scale is the radiance (times the map's); the flux is what crosses the photon
        // disk of the scene's bounding radius: ∫L dω · πR².
        m_scale = std::max(0.0f, d.scale);
        const float disk = kPi * m_sceneRadius * m_sceneRadius;
        Vec3f integral = m_map ? m_map->integral() : Vec3f(4 * kPi, 4 * kPi, 4 * kPi);
        m_fluxRgb = m_colorRgb * integral * (m_scale * disk);
        break;
    }
    }
    m_power = std::max(0.0f, luminance(m_fluxRgb));
}

SampledSpectrum Light::emission(const SampledWavelengths& wl) const {
    SampledSpectrum s;
    if (m_blackbody && wl.spectral) {
        for (int i = 0; i < kSpectrumSamples; ++i)
            s.v[i] = blackbodyNormalized(wl.lambda[i], m_kelvin);
    } else {
        s = m_ctx.fromRgb(m_colorRgb, wl);
    }
    return s * m_scale;
}

SampledSpectrum Light::mapEmission(const Vec3f& rgb, const SampledWavelengths& wl) const {
    return m_ctx.fromRgb(rgb * m_colorRgb, wl) * m_scale;
}

LightLiSample Light::sampleLi(const Vec3f& p, const Vec3f& n, const Vec2f& u,
                              const SampledWavelengths& wl) const {
    LightLiSample ls;
    switch (m_type) {
    case LightType::Area: {
        Vec3f q = m_corner + m_edgeU * u.x + m_edgeV * u.y;
        Vec3f w = q - p;
        float d2 = lengthSquared(w);
        if (d2 <= 0) return ls;
        float d = std::sqrt(d2);
        w = w / d;
        float cosL = -dot(w, m_normal);
        if (cosL <= 0) return ls;
        ls.wi = w;
        ls.dist = d;
        ls.pdf = d2 / (m_area * cosL);
        ls.Li = emission(wl);
        return ls;
    }
    case LightType::Point:
    case LightType::Spot: {
        Vec3f w = m_position - p;
        float d2 = lengthSquared(w);
        if (d2 <= 0) return ls;
        float d = std::sqrt(d2);
        w = w / d;
        if (m_type == LightType::Spot && dot(-w, m_direction) < m_cosAngle) return ls;
        ls.wi = w;
        ls.dist = d;
        ls.pdf = 1;
        ls.delta = true;
        ls.Li = emission(wl) / d2;
        return ls;
    }
    case LightType::Environment: {
        if (m_map) {
            // Half the samples from the map (bright spots), half from the cosine hemisphere
            // around n (broad, even light such as a light box, where map samples below the
            // surface would be wasted); the pdf is the mixture's, so either way is unbiased.
            const bool hemisphere = lengthSquared(n) > 0;
            float mapPdf = 0;
            Vec3f rgb;
            if (hemisphere && u.x < 0.5f) {
                Vec3f l = sampleCosineHemisphere(Vec2f(2.0f * u.x, u.y));
                if (l.z <= 0) return ls;
                ls.wi = Frame(n).toWorld(l);
                rgb = m_map->lookup(ls.wi, mapPdf);
            } else {
                Vec2f um = hemisphere ? Vec2f(2.0f * u.x - 1.0f, u.y) : u;
                ls.wi = m_map->sample(Vec2f(std::min(um.x, 0.99999994f), um.y), mapPdf, rgb);
                if (!(mapPdf > 0)) return ls;
            }
            // The mixture's pdf, as pdfLi gives it (computed here from the one lookup).
            ls.pdf = hemisphere ? 0.5f * (mapPdf + std::max(0.0f, dot(ls.wi, n)) * kInvPi) : mapPdf;
            if (!(ls.pdf > 0)) return ls;
            ls.dist = kInfinity;
            ls.Li = mapEmission(rgb, wl);
            return ls;
        }
        if (lengthSquared(n) > 0) {
            Vec3f l = sampleCosineHemisphere(u);
            if (l.z <= 0) return ls;
            ls.wi = Frame(n).toWorld(l);
            ls.pdf = l.z * kInvPi;
        } else {
            ls.wi = sampleUniformSphere(u);
            ls.pdf = 1.0f / (4.0f * kPi);
        }
        ls.dist = kInfinity;
        ls.Li = emission(wl);
        return ls;
    }
    }
    return ls;
}

float Light::pdfLi(const Vec3f& p, const Vec3f& n, const Vec3f& wi, float dist) const {
    switch (m_type) {
    case LightType::Area: {
        float cosL = -dot(wi, m_normal);
        if (cosL <= 0) return 0;
        return dist * dist / (m_area * cosL);
    }
    case LightType::Environment:
        if (m_map)
            return lengthSquared(n) > 0
                       ? 0.5f * (m_map->pdf(wi) + std::max(0.0f, dot(wi, n)) * kInvPi)
                       : m_map->pdf(wi);
        if (lengthSquared(n) > 0) return std::max(0.0f, dot(wi, n)) * kInvPi;
        return 1.0f / (4.0f * kPi);
    default:
        return 0; // delta lights are never hit
    }
}

LightEmissionSample Light::sampleEmission(const Vec2f& uPos, const Vec2f& uDir,
                                          const SampledWavelengths& wl) const {
    LightEmissionSample es;
    switch (m_type) {
    case LightType::Area: {
        Vec3f l = sampleCosineHemisphere(uDir);
        if (l.z <= 0) return es;
        es.ray.o = m_corner + m_edgeU * uPos.x + m_edgeV * uPos.y;
        es.ray.d = m_frame.toWorld(l);
        es.pdf = (1.0f / m_area) * (l.z * kInvPi);
        es.power = emission(wl) * (m_area * kPi); // Le·cos/(pdfPos·pdfDir)
        es.n = m_normal;
        return es;
    }
    case LightType::Point:
        es.ray.o = m_position;
        es.ray.d = sampleUniformSphere(uDir);
        es.pdf = 1.0f / (4.0f * kPi);
        es.power = emission(wl) * (4.0f * kPi);
        es.n = es.ray.d;
        return es;
    case LightType::Spot:
        es.ray.o = m_position;
        es.ray.d = m_frame.toWorld(sampleUniformCone(uDir, m_cosAngle));
        es.pdf = 1.0f / (2.0f * kPi * (1.0f - m_cosAngle));
        es.power = emission(wl) * (2.0f * kPi * (1.0f - m_cosAngle));
        es.n = es.ray.d;
        return es;
    case LightType::Environment: {
        // Direction uniform on the sphere (a map: from its distribution, arriving from the
        // sampled direction); origin on a disk of the scene's bounding radius, perpendicular
        // to it, just outside the bounding sphere.
        float pdfDir = 1.0f / (4.0f * kPi);
        Vec3f rgb;
        Vec3f d = m_map ? -m_map->sample(uDir, pdfDir, rgb) : sampleUniformSphere(uDir);
        if (!(pdfDir > 0)) return es;
        Frame f(d);
        Vec2f disk = sampleConcentricDisk(uPos);
        float r = m_sceneRadius;
        es.ray.o = m_sceneCenter - d * (r * 1.01f) + (f.s * disk.x + f.t * disk.y) * r;
        es.ray.d = d;
        float area = kPi * r * r;
        es.pdf = (1.0f / area) * pdfDir;
        es.power = (m_map ? mapEmission(rgb, wl) : emission(wl)) * (area / pdfDir);
        es.n = d;
        return es;
    }
    }
    return es;
}

SampledSpectrum Light::Le(const Vec3f& rayDir, const SampledWavelengths& wl) const {
    if (m_type == LightType::Environment)
        return m_map ? mapEmission(m_map->radiance(rayDir), wl) : emission(wl);
    if (m_type == LightType::Area && dot(rayDir, m_normal) < 0) return emission(wl);
    return {};
}

LightSampler::LightSampler(const std::vector<Light>& lights) {
    double total = 0;
    for (auto& l : lights) total += l.power();
    m_pmf.resize(lights.size(), 0.0f);
    if (total <= 0) return;
    m_cdf.resize(lights.size());
    double acc = 0;
    for (size_t i = 0; i < lights.size(); ++i) {
        m_pmf[i] = float(lights[i].power() / total);
        acc += lights[i].power() / total;
        m_cdf[i] = float(acc);
    }
    m_cdf.back() = 1.0f;
}

int LightSampler::sample(float u, float& pmf) const {
    if (m_cdf.empty()) {
        pmf = 0;
        return -1;
    }
    auto it = std::upper_bound(m_cdf.begin(), m_cdf.end(), u);
    int i = int(std::min<ptrdiff_t>(it - m_cdf.begin(), ptrdiff_t(m_cdf.size()) - 1));
    while (i > 0 && m_pmf[i] == 0) --i; // never return a zero-power light
    pmf = m_pmf[i];
    return i;
}

} // namespace gpm
