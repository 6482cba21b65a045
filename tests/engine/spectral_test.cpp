// Colour science: CMF fit, RGB↔spectrum round trips, wavelength sampling, black bodies, RNG.
#include "core/rng.h"
#include "engine/spectral/spectrum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

using namespace gpm;

TEST(Spectral, ConstantSpectrumIsWhite) {
    Vec3f w = spectrumToRgb([](float) { return 1.0f; });
    EXPECT_NEAR(w.x, 1.0f, 1e-4f);
    EXPECT_NEAR(w.y, 1.0f, 1e-4f);
    EXPECT_NEAR(w.z, 1.0f, 1e-4f);
}

TEST(Spectral, CmfFitPeaks) {
    // The fit's ȳ peaks at ~555 nm with value ~1 (CIE 1931: 1.0 at 555 nm).
    float best = 0, at = 0;
    for (float l = 400; l < 700; l += 1)
        if (cieXyzBar(l).y > best) best = cieXyzBar(l).y, at = l;
    EXPECT_NEAR(at, 556, 6);
    EXPECT_NEAR(best, 1.0f, 0.03f);
}

TEST(Spectral, RgbSpectrumRgbRoundTripExact) {
    const Vec3f colors[] = {{1, 1, 1},          {0.5f, 0.5f, 0.5f},  {0.63f, 0.065f, 0.05f},
                            {0.1f, 0.8f, 0.2f}, {0.05f, 0.1f, 0.9f}, {0.9f, 0.7f, 0.1f}};
    for (const Vec3f& c : colors) {
        Vec3f r = spectrumToRgb([&](float l) { return rgbToSpectrum(c, l); });
        EXPECT_NEAR(r.x, c.x, 0.01f) << c.x << "," << c.y << "," << c.z;
        EXPECT_NEAR(r.y, c.y, 0.01f);
        EXPECT_NEAR(r.z, c.z, 0.01f);
    }
}

TEST(Spectral, ReflectanceSpectraArePlausible) {
    // An albedo in [0,1]³ stays a reflectance in [0, 1] at every wavelength (tiny tolerance).
    for (float l = kLambdaMin; l <= kLambdaMax; l += 1) {
        for (Vec3f c : {Vec3f(1, 0, 0), Vec3f(0, 1, 0), Vec3f(0, 0, 1), Vec3f(1, 1, 1)}) {
            float v = rgbToSpectrum(c, l);
            EXPECT_GE(v, 0.0f);
            EXPECT_LE(v, 1.01f);
        }
    }
}

TEST(Spectral, WhiteLitDiffuseMonteCarloRoundTrip) {
    // A white-lit diffuse surface: radiance spectrum = albedo spectrum × constant light.
    // The hero-wavelength estimator must return its RGB.
    SpectralContext sc{ColorMode::Spectral};
    Vec3f albedo(0.63f, 0.3f, 0.1f);
    Rng rng(1, 2, 3);
    Vec3d sum(0, 0, 0);
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        SampledWavelengths wl = sc.sampleWavelengths(rng.uniform());
        SampledSpectrum L = sc.fromRgb(albedo, wl) * sc.fromRgb(Vec3f(1, 1, 1), wl);
        sum += Vec3d(sc.toRgb(L, wl));
    }
    Vec3f m(sum / double(n));
    EXPECT_NEAR(m.x, albedo.x, 0.01f);
    EXPECT_NEAR(m.y, albedo.y, 0.01f);
    EXPECT_NEAR(m.z, albedo.z, 0.01f);
}

TEST(Spectral, RgbModeCarriesRgb) {
    SpectralContext sc{ColorMode::Rgb};
    SampledWavelengths wl = sc.sampleWavelengths(0.3f);
    SampledSpectrum s = sc.fromRgb(Vec3f(0.1f, 0.2f, 0.3f), wl);
    EXPECT_EQ(s[0], 0.1f);
    EXPECT_EQ(s[1], 0.2f);
    EXPECT_EQ(s[2], 0.3f);
    EXPECT_EQ(s[3], 0.0f);
    Vec3f r = sc.toRgb(s, wl);
    EXPECT_EQ(r, Vec3f(0.1f, 0.2f, 0.3f));
}

TEST(Spectral, VisiblePdfNormalisedAndSamplerMatches) {
    double integral = 0;
    for (double l = kLambdaMin; l < kLambdaMax; l += 0.1)
        integral += visibleWavelengthPdf(float(l + 0.05)) * 0.1;
    EXPECT_NEAR(integral, 1.0, 1e-3);
    // The sampler's histogram follows the pdf (chi-square-free check: bin means within 5%).
    Rng rng(5, 0);
    const int bins = 47, n = 200000;
    std::vector<int> h(bins, 0);
    for (int i = 0; i < n; ++i) {
        float l = sampleVisibleWavelength(rng.uniform());
        ASSERT_GE(l, kLambdaMin);
        ASSERT_LE(l, kLambdaMax);
        h[std::min(bins - 1, int((l - kLambdaMin) / 10))]++;
    }
    for (int b = 0; b < bins; ++b) {
        double p = 0;
        for (double l = kLambdaMin + b * 10; l < kLambdaMin + (b + 1) * 10; l += 0.1)
            p += visibleWavelengthPdf(float(l + 0.05)) * 0.1;
        double expected = p * n;
        EXPECT_NEAR(h[size_t(b)], expected, 5 * std::sqrt(expected) + 1) << "bin " << b;
    }
}

TEST(Spectral, HeroCompanionsEvenlyRotatedAndTerminate) {
    SpectralContext sc{ColorMode::Spectral};
    SampledWavelengths wl = sc.sampleWavelengths(0.1f);
    std::set<float> distinct(wl.lambda, wl.lambda + 4);
    EXPECT_EQ(distinct.size(), 4u);
    float p0 = wl.pdf[0];
    wl.terminateSecondary();
    EXPECT_TRUE(wl.secondaryTerminated);
    EXPECT_FLOAT_EQ(wl.pdf[0], p0 / 4);
    EXPECT_EQ(wl.pdf[1], 0.0f);
    // Terminating twice changes nothing.
    wl.terminateSecondary();
    EXPECT_FLOAT_EQ(wl.pdf[0], p0 / 4);
}

TEST(Spectral, BlackbodyNormalisedToUnitLuminance) {
    for (float k : {2700.0f, 3200.0f, 6500.0f, 9000.0f}) {
        Vec3f rgb = blackbodyRgb(k);
        EXPECT_NEAR(luminance(rgb), 1.0f, 1e-3f) << k;
    }
    // Warm light is red-heavy, hot light blue-heavy.
    EXPECT_GT(blackbodyRgb(2700).x, blackbodyRgb(2700).z);
    EXPECT_LT(blackbodyRgb(12000).x, blackbodyRgb(12000).z);
}

TEST(Rng, DeterministicAndKeyed) {
    Rng a(1, 2, 3), b(1, 2, 3), c(1, 2, 4), d(2, 2, 3);
    for (int i = 0; i < 100; ++i) {
        uint32_t x = a.next();
        EXPECT_EQ(x, b.next());
    }
    int same = 0;
    Rng a2(1, 2, 3);
    for (int i = 0; i < 100; ++i) {
        uint32_t x = a2.next();
        same += (x == c.next()) + (x == d.next());
    }
    EXPECT_LT(same, 3);
    Rng u(9, 9);
    double mean = 0;
    for (int i = 0; i < 100000; ++i) {
        float f = u.uniform();
        ASSERT_GE(f, 0.0f);
        ASSERT_LT(f, 1.0f);
        mean += f;
    }
    EXPECT_NEAR(mean / 100000, 0.5, 0.005);
}

TEST(Spectral, GreyShortcutMatchesTheBasis) {
    SpectralContext sc{ColorMode::Spectral};
    for (float u : {0.0f, 0.3f, 0.77f}) {
        SampledWavelengths wl = sc.sampleWavelengths(u);
        SampledSpectrum s = sc.fromRgb(Vec3f(0.42f), wl);
        for (int i = 0; i < 4; ++i)
            EXPECT_NEAR(s[i], rgbToSpectrum(Vec3f(0.42f), wl.lambda[i]), 1e-5f);
    }
}
