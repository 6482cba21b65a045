// Colour science for spectral transport: CIE 1931 CMF fit, XYZ/Rec.709, RGB→spectrum basis,
// black bodies, wavelength sampling and the SpectralContext conversions.
#include "engine/spectral/spectrum.h"

#include <array>
#include <cmath>

namespace gpm {

namespace {

constexpr int kTableSize = int(kLambdaMax - kLambdaMin) + 1; // 1 nm steps, 360..830 inclusive

float lobe(float l, float mu, float s1, float s2) {
    float t = (l - mu) / (l < mu ? s1 : s2);
    return std::exp(-0.5f * t * t);
}

// Sharpness and centres of the basis steps; chosen (by a small search) so that the colorimetric
// basis stays within [−0.005, 1] per wavelength, i.e. physically plausible reflectances.
constexpr float kBlueEdge = 491.0f, kRedEdge = 588.0f, kSteep = 0.2f;

struct Tables {
    std::array<Vec3f, kTableSize> weight; // rgbWeight per nm
    std::array<Vec3f, kTableSize> basis;  // (R(λ), G(λ), B(λ))
    Tables() {
        // White-balanced weights: constant spectrum 1 → RGB (1, 1, 1).
        Vec3f sum(0, 0, 0);
        std::array<Vec3f, kTableSize> raw;
        for (int i = 0; i < kTableSize; ++i) {
            raw[i] = xyzToLinearRec709(cieXyzBar(kLambdaMin + float(i)));
            float w = (i == 0 || i == kTableSize - 1) ? 0.5f : 1.0f;
            sum += raw[i] * w;
        }
        for (int i = 0; i < kTableSize; ++i) weight[i] = raw[i] / sum;
        // Step-like smooth bases summing to 1, then made exactly colorimetric: B' = B·P⁻ᵀ.
        std::array<Vec3f, kTableSize> b0;
        double P[3][3] = {};
        for (int i = 0; i < kTableSize; ++i) {
            float l = kLambdaMin + float(i);
            float blue = 1.0f / (1.0f + std::exp(kSteep * (l - kBlueEdge)));
            float red = 1.0f / (1.0f + std::exp(-kSteep * (l - kRedEdge)));
            b0[i] = Vec3f(red, 1.0f - red - blue, blue);
            float w = (i == 0 || i == kTableSize - 1) ? 0.5f : 1.0f;
            for (int c = 0; c < 3; ++c)     // output channel
                for (int j = 0; j < 3; ++j) // basis function
                    P[c][j] += double(weight[i][c]) * double(b0[i][j]) * w;
        }
        // Q = P⁻¹ so that rgb(Σ_k b_k Q[k][j]) = e_j.
        double a = P[0][0], b = P[0][1], c = P[0][2], d = P[1][0], e = P[1][1], f = P[1][2],
               g = P[2][0], h = P[2][1], k = P[2][2];
        double det = a * (e * k - f * h) - b * (d * k - f * g) + c * (d * h - e * g);
        double Q[3][3] = {{(e * k - f * h) / det, (c * h - b * k) / det, (b * f - c * e) / det},
                          {(f * g - d * k) / det, (a * k - c * g) / det, (c * d - a * f) / det},
                          {(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det}};
        for (int i = 0; i < kTableSize; ++i)
            for (int j = 0; j < 3; ++j) {
                double s = 0;
                for (int m = 0; m < 3; ++m) s += double(b0[i][m]) * Q[m][j];
                basis[i][j] = float(s);
            }
    }
};

const Tables& tables() {
    static const Tables t;
    return t;
}

inline Vec3f lookup(const std::array<Vec3f, kTableSize>& table, float lambda) {
    float x = std::clamp(lambda - kLambdaMin, 0.0f, float(kTableSize - 1));
    int i = std::min(int(x), kTableSize - 2);
    float f = x - float(i);
    return table[i] * (1.0f - f) + table[i + 1] * f;
}

// sech² pdf (pbrt-v4's visible-wavelength shape) normalised over [360, 830].
constexpr float kVisA = 0.0072f, kVisMu = 538.0f;
struct VisibleConstants {
    float t0, t1, norm;
    VisibleConstants() {
        t0 = std::tanh(kVisA * (kLambdaMin - kVisMu));
        t1 = std::tanh(kVisA * (kLambdaMax - kVisMu));
        norm = kVisA / (t1 - t0);
    }
};
const VisibleConstants& visible() {
    static const VisibleConstants v;
    return v;
}

} // namespace

Vec3f cieXyzBar(float l) {
    float x = 1.056f * lobe(l, 599.8f, 37.9f, 31.0f) + 0.362f * lobe(l, 442.0f, 16.0f, 26.7f) -
              0.065f * lobe(l, 501.1f, 20.4f, 26.2f);
    float y = 0.821f * lobe(l, 568.8f, 46.9f, 40.5f) + 0.286f * lobe(l, 530.9f, 16.3f, 31.1f);
    float z = 1.217f * lobe(l, 437.0f, 11.8f, 36.0f) + 0.681f * lobe(l, 459.0f, 26.0f, 13.8f);
    return {x, y, z};
}

Vec3f xyzToLinearRec709(const Vec3f& c) {
    return {3.2404542f * c.x - 1.5371385f * c.y - 0.4985314f * c.z,
            -0.9692660f * c.x + 1.8760108f * c.y + 0.0415560f * c.z,
            0.0556434f * c.x - 0.2040259f * c.y + 1.0572252f * c.z};
}

Vec3f linearRec709ToXyz(const Vec3f& c) {
    return {0.4124564f * c.x + 0.3575761f * c.y + 0.1804375f * c.z,
            0.2126729f * c.x + 0.7151522f * c.y + 0.0721750f * c.z,
            0.0193339f * c.x + 0.1191920f * c.y + 0.9503041f * c.z};
}

Vec3f rgbWeight(float lambda) {
    return lookup(tables().weight, lambda);
}

float rgbToSpectrum(const Vec3f& rgb, float lambda) {
    Vec3f b = lookup(tables().basis, lambda);
    return std::max(0.0f, rgb.x * b.x + rgb.y * b.y + rgb.z * b.z);
}

float visibleWavelengthPdf(float lambda) {
    if (lambda < kLambdaMin || lambda > kLambdaMax) return 0;
    float c = std::cosh(kVisA * (lambda - kVisMu));
    return visible().norm / (c * c);
}

float sampleVisibleWavelength(float u) {
    const VisibleConstants& v = visible();
    float l = kVisMu + std::atanh(v.t0 + u * (v.t1 - v.t0)) / kVisA;
    return std::clamp(l, kLambdaMin, kLambdaMax);
}

float blackbody(float lambda, float kelvin) {
    if (kelvin <= 0) return 0;
    const double c = 299792458.0, h = 6.62606957e-34, kb = 1.3806488e-23;
    double l = double(lambda) * 1e-9;
    double le = (2 * h * c * c) / (std::pow(l, 5) * (std::exp((h * c) / (l * kb * kelvin)) - 1));
    return float(le);
}

namespace {
float blackbodyY(float kelvin) {
    // Y of the raw Planck spectrum in our white-balanced units (Y row of the RGB weights).
    double y = 0;
    for (int l = int(kLambdaMin); l <= int(kLambdaMax); ++l) {
        Vec3f w = rgbWeight(float(l));
        double wy = 0.2126 * w.x + 0.7152 * w.y + 0.0722 * w.z;
        double ww = (l == int(kLambdaMin) || l == int(kLambdaMax)) ? 0.5 : 1.0;
        y += wy * ww * double(blackbody(float(l), kelvin));
    }
    return float(y);
}
} // namespace

float blackbodyNormalized(float lambda, float kelvin) {
    // Called per sample: cache the normaliser for the last temperature seen per thread.
    thread_local float lastK = -1, lastNorm = 1;
    if (kelvin != lastK) {
        float y = blackbodyY(kelvin);
        lastNorm = y > 0 ? 1.0f / y : 0.0f;
        lastK = kelvin;
    }
    return blackbody(lambda, kelvin) * lastNorm;
}

Vec3f blackbodyRgb(float kelvin) {
    return spectrumToRgb([kelvin](float l) { return blackbodyNormalized(l, kelvin); });
}

SampledWavelengths SpectralContext::deferWavelengths(float u) const {
    SampledWavelengths wl;
    wl.u = u;
    return wl;
}

bool SpectralContext::commit(SampledWavelengths& wl,
                             std::initializer_list<SampledSpectrum*> carried) const {
    if (!spectral() || wl.spectral) return false;
    const SampledWavelengths committed = sampleWavelengths(wl.u);
    for (SampledSpectrum* s : carried) *s = fromRgb(Vec3f(s->v[0], s->v[1], s->v[2]), committed);
    wl = committed;
    return true;
}

SampledWavelengths SpectralContext::sampleWavelengths(float u) const {
    SampledWavelengths wl;
    wl.u = u;
    if (!spectral()) return wl;
    wl.spectral = true;
    // The same inverse CDF as sampleVisibleWavelength, cheaper and exact: with
    // y = tanh(a(λ - μ)) drawn uniformly in [t0, t1], λ = μ + atanh(y) / a needs one log, and the
    // pdf a·sech²(a(λ - μ)) / (t1 - t0) = norm · (1 - y²) none (the photon pass draws 4 per
    // photon).
    const VisibleConstants& v = visible();
    const float span = v.t1 - v.t0;
    for (int i = 0; i < kSpectrumSamples; ++i) {
        float ui = u + float(i) / float(kSpectrumSamples);
        if (ui >= 1.0f) ui -= 1.0f;
        float y = v.t0 + ui * span;
        float l = kVisMu + (0.5f / kVisA) * std::log((1.0f + y) / (1.0f - y));
        wl.lambda[i] = std::clamp(l, kLambdaMin, kLambdaMax);
        wl.pdf[i] = v.norm * std::max(0.0f, 1.0f - y * y);
    }
    return wl;
}

SampledSpectrum SpectralContext::fromRgb(const Vec3f& rgb, const SampledWavelengths& wl) const {
    if (!wl.spectral) return {rgb.x, rgb.y, rgb.z, 0.0f};
    // Grey is the flat spectrum (the bases sum to 1): skip the table for floors, walls, white
    // lights.
    if (rgb.x == rgb.y && rgb.y == rgb.z) return SampledSpectrum(std::max(0.0f, rgb.x));
    const auto& t = tables();
    SampledSpectrum s;
    for (int i = 0; i < kSpectrumSamples; ++i) {
        Vec3f b = lookup(t.basis, wl.lambda[i]);
        s.v[i] = std::max(0.0f, rgb.x * b.x + rgb.y * b.y + rgb.z * b.z);
    }
    return s;
}

Vec3f SpectralContext::toRgb(const SampledSpectrum& s, const SampledWavelengths& wl) const {
    if (!wl.spectral) return {s.v[0], s.v[1], s.v[2]};
    const auto& t = tables();
    Vec3f rgb(0, 0, 0);
    for (int i = 0; i < kSpectrumSamples; ++i) {
        if (wl.pdf[i] == 0 || s.v[i] == 0) continue;
        rgb += lookup(t.weight, wl.lambda[i]) * (s.v[i] / wl.pdf[i]);
    }
    return rgb / float(kSpectrumSamples);
}

} // namespace gpm
