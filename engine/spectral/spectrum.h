// Spectral transport types: hero-wavelength samples (Wilkie et al. 2014), 4-wide sampled spectra,
// and the ColorMode switch that lets integrators carry RGB in the same type when spectral is off.
#pragma once

#include "core/math.h"

#include <cmath>
#include <initializer_list>

namespace gpm {

constexpr float kLambdaMin = 360.0f;
constexpr float kLambdaMax = 830.0f;
constexpr int kSpectrumSamples = 4;
// Wavelength at which a dispersive IOR is evaluated in RGB mode (sodium D line, the catalogue n).
constexpr float kRgbModeLambda = 589.3f;

// Four values: radiance/throughput at the 4 sampled wavelengths (spectral mode) or R, G, B in
// v[0..2] with v[3] = 0 (RGB mode). Component-wise arithmetic.
struct SampledSpectrum {
    float v[kSpectrumSamples] = {0, 0, 0, 0};

    SampledSpectrum() = default;
    explicit SampledSpectrum(float c) : v{c, c, c, c} {}
    SampledSpectrum(float a, float b, float c, float d) : v{a, b, c, d} {}

    float operator[](int i) const { return v[i]; }
    float& operator[](int i) { return v[i]; }
    SampledSpectrum operator+(const SampledSpectrum& o) const {
        return {v[0] + o.v[0], v[1] + o.v[1], v[2] + o.v[2], v[3] + o.v[3]};
    }
    SampledSpectrum& operator+=(const SampledSpectrum& o) {
        for (int i = 0; i < kSpectrumSamples; ++i) v[i] += o.v[i];
        return *this;
    }
    SampledSpectrum operator-(const SampledSpectrum& o) const {
        return {v[0] - o.v[0], v[1] - o.v[1], v[2] - o.v[2], v[3] - o.v[3]};
    }
    SampledSpectrum& operator-=(const SampledSpectrum& o) {
        for (int i = 0; i < kSpectrumSamples; ++i) v[i] -= o.v[i];
        return *this;
    }
    SampledSpectrum operator*(const SampledSpectrum& o) const {
        return {v[0] * o.v[0], v[1] * o.v[1], v[2] * o.v[2], v[3] * o.v[3]};
    }
    SampledSpectrum& operator*=(const SampledSpectrum& o) {
        for (int i = 0; i < kSpectrumSamples; ++i) v[i] *= o.v[i];
        return *this;
    }
    // Division that yields 0 where the divisor is 0 (terminated wavelengths, black channels).
    SampledSpectrum safeDiv(const SampledSpectrum& o) const {
        SampledSpectrum r;
        for (int i = 0; i < kSpectrumSamples; ++i) r.v[i] = o.v[i] != 0 ? v[i] / o.v[i] : 0.0f;
        return r;
    }
    SampledSpectrum operator*(float s) const { return {v[0] * s, v[1] * s, v[2] * s, v[3] * s}; }
    SampledSpectrum operator/(float s) const { return *this * (1.0f / s); }
    SampledSpectrum& operator*=(float s) {
        for (float& x : v) x *= s;
        return *this;
    }
    bool isBlack() const { return v[0] == 0 && v[1] == 0 && v[2] == 0 && v[3] == 0; }
    float maxValue() const { return std::max(std::max(v[0], v[1]), std::max(v[2], v[3])); }
    float average() const { return 0.25f * (v[0] + v[1] + v[2] + v[3]); }
    bool isFinite() const {
        return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) &&
               std::isfinite(v[3]);
    }
};
inline SampledSpectrum operator*(float s, const SampledSpectrum& a) {
    return a * s;
}
inline SampledSpectrum exp(const SampledSpectrum& a) {
    return {std::exp(a.v[0]), std::exp(a.v[1]), std::exp(a.v[2]), std::exp(a.v[3])};
}

// The wavelengths one camera path or photon carries: a hero wavelength and 3 companions rotated
// evenly through the sampling CDF (`spectral`), or none yet: the path carries linear RGB in
// v[0..2] and commits to wavelengths only where dispersion needs them (SpectralContext::commit),
// drawing the hero from `u`. Uncommitted, lambda[] is unused and pdf[] = 1.
struct SampledWavelengths {
    float lambda[kSpectrumSamples] = {kRgbModeLambda, kRgbModeLambda, kRgbModeLambda,
                                      kRgbModeLambda};
    float pdf[kSpectrumSamples] = {1, 1, 1, 1};
    bool secondaryTerminated = false;
    bool spectral = false; // committed: lambda[] and pdf[] are samples
    float u = 0;           // the uniform a deferred commit draws the hero wavelength from

    // After a wavelength-dependent direction change only the hero survives; it then stands for
    // all four samples (pbrt-v4's TerminateSecondary), keeping the estimate unbiased.
    void terminateSecondary() {
        if (secondaryTerminated) return;
        for (int i = 1; i < kSpectrumSamples; ++i) pdf[i] = 0;
        pdf[0] /= float(kSpectrumSamples);
        secondaryTerminated = true;
    }
};

enum class ColorMode { Rgb, Spectral };

// What integrators need to turn scene colours into SampledSpectrum and back, written once for
// both modes. All functions are cheap (table lookups) and thread-safe.
struct SpectralContext {
    ColorMode mode = ColorMode::Rgb;
    bool spectral() const { return mode == ColorMode::Spectral; }

    // Spectral: hero λ from u by the visible-wavelength pdf, companions at CDF offsets k/4.
    // RGB: the fixed RGB-mode sample (pdf 1).
    SampledWavelengths sampleWavelengths(float u) const;
    // What the integrators start every camera path and photon with: RGB, to be committed to
    // the wavelengths sampleWavelengths(u) would give where the path first meets a dispersive
    // interface (spectral mode), so paths that never do carry no colour noise.
    SampledWavelengths deferWavelengths(float u) const;
    // Commits a deferred sample (spectral mode, not yet committed; else does nothing and returns
    // false) and turns each carried RGB quantity (throughput, radiance found so far) into the
    // spectrum fromRgb gives it at the new wavelengths.
    bool commit(SampledWavelengths& wl, std::initializer_list<SampledSpectrum*> carried) const;
    // A linear Rec.709 reflectance/albedo (or any linear RGB quantity: absorption coefficients,
    // emission) as a spectrum at `wl` (uncommitted: the colour itself).
    SampledSpectrum fromRgb(const Vec3f& rgb, const SampledWavelengths& wl) const;
    // Monte Carlo estimate of linear Rec.709 RGB from a sampled spectrum (uncommitted: v[0..2]).
    Vec3f toRgb(const SampledSpectrum& s, const SampledWavelengths& wl) const;
};

// ---- spectral helpers (spectral/color.cpp) ---------------------------------------------------

// pdf over [360, 830] nm proportional to sech²(0.0072 (λ − 538)) (the shape of pbrt-v4's
// visible-wavelength sampling), and its inverse CDF.
float visibleWavelengthPdf(float lambda);
float sampleVisibleWavelength(float u);

// CIE 1931 2° colour matching functions, the multi-lobe piecewise-Gaussian fit of Wyman, Sloan
// and Shirley (JCGT 2013), in the CIE's own units.
Vec3f cieXyzBar(float lambda);
// XYZ → linear Rec.709 (sRGB primaries, D65 matrix of IEC 61966-2-1).
Vec3f xyzToLinearRec709(const Vec3f& xyz);
// Linear Rec.709 → XYZ.
Vec3f linearRec709ToXyz(const Vec3f& rgb);
// Rec.709 luminance (Y).
inline float luminance(const Vec3f& rgb) {
    return 0.2126f * rgb.x + 0.7152f * rgb.y + 0.0722f * rgb.z;
}

// RGB → spectrum: s(λ) = r·R(λ) + g·G(λ) + b·B(λ) with three smooth basis spectra made exactly
// colorimetric (see docs/engine.md): the round trip RGB → spectrum → RGB is the identity, and
// white (1,1,1) is the constant spectrum 1. Reflectances are clamped to [0, ∞) per wavelength.
float rgbToSpectrum(const Vec3f& rgb, float lambda);
// Exact (deterministic, 1 nm quadrature) RGB of a spectrum function, normalised so that the
// constant spectrum 1 maps to (1, 1, 1) (equal-energy white is the white point).
template <typename F> Vec3f spectrumToRgb(F&& spectrum);
// Planck's law (relative), and its normalised form: Y of the spectrum = 1.
float blackbody(float lambda, float kelvin);
float blackbodyNormalized(float lambda, float kelvin);
// RGB of a normalised black body (luminance 1), for RGB mode.
Vec3f blackbodyRgb(float kelvin);

// Per-wavelength RGB weight w(λ) such that rgb = ∫ s(λ) w(λ) dλ (the white-balanced XYZ→RGB
// matrix applied to the CMFs, divided by ∫ȳ).
Vec3f rgbWeight(float lambda);

template <typename F> Vec3f spectrumToRgb(F&& spectrum) {
    Vec3f sum(0, 0, 0);
    for (int l = int(kLambdaMin); l <= int(kLambdaMax); ++l) {
        float w = (l == int(kLambdaMin) || l == int(kLambdaMax)) ? 0.5f : 1.0f;
        sum += rgbWeight(float(l)) * (w * float(spectrum(float(l))));
    }
    return sum;
}

} // namespace gpm
