// Wavelengths only where dispersion makes them: paths carry RGB until a dispersive interface,
// commit there (carrying what they found), and draw their hero wavelengths from a stratified
// sequence. A scene without dispersion renders exactly as in RGB; the floor beside a diamond
// has no colour noise.
#include "core/sampling.h"
#include "engine/integrators/integrator.h"
#include "engine/render.h"
#include "tests/engine/test_scenes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

using namespace gpm;

TEST(DeferredSpectral, GoldenSequenceSpreadsAnyRunEvenly) {
    for (float offset : {0.0f, 0.37f, 0.91f})
        for (uint64_t n : {4u, 16u, 64u, 256u}) {
            std::vector<float> u;
            for (uint64_t i = 0; i < n; ++i) u.push_back(goldenSequence(offset, i));
            std::sort(u.begin(), u.end());
            float gap = u.front() + 1.0f - u.back(); // around the circle
            for (size_t i = 1; i < u.size(); ++i) gap = std::max(gap, u[i] - u[i - 1]);
            // Three-gap theorem: the largest gap of n golden-ratio points is below 2.7/n,
            // where n independent uniforms leave gaps of about ln(n)/n.
            EXPECT_LT(gap, 2.7f / float(n)) << "n " << n << " offset " << offset;
            EXPECT_GE(u.front(), 0.0f);
            EXPECT_LT(u.back(), 1.0f);
        }
    EXPECT_EQ(pixelWavelengthOffset(7, 10, 3, 4), pixelWavelengthOffset(7, 10, 3, 4));
    EXPECT_NE(pixelWavelengthOffset(7, 10, 3, 4), pixelWavelengthOffset(8, 10, 3, 4));
}

TEST(DeferredSpectral, CommitUpsamplesWhatThePathCarries) {
    SpectralContext spectral{ColorMode::Spectral}, rgb{ColorMode::Rgb};
    SampledWavelengths wl = spectral.deferWavelengths(0.3f);
    EXPECT_FALSE(wl.spectral);
    SampledSpectrum beta(0.5f), found(0.25f, 0.5f, 1.0f, 0.0f);
    beta.v[3] = 0;
    ASSERT_TRUE(spectral.commit(wl, {&beta, &found}));
    EXPECT_TRUE(wl.spectral);
    const SampledWavelengths direct = spectral.sampleWavelengths(0.3f);
    for (int i = 0; i < kSpectrumSamples; ++i) {
        EXPECT_EQ(wl.lambda[i], direct.lambda[i]);
        EXPECT_FLOAT_EQ(beta.v[i], 0.5f); // grey is the flat spectrum
    }
    EXPECT_EQ(found[0], spectral.fromRgb(Vec3f(0.25f, 0.5f, 1.0f), wl)[0]);
    EXPECT_FALSE(spectral.commit(wl, {&beta})) << "a path commits once";
    SampledWavelengths plain = rgb.deferWavelengths(0.3f);
    EXPECT_FALSE(rgb.commit(plain, {&beta})) << "RGB mode never commits";
    EXPECT_FALSE(plain.spectral);
}

namespace {

// A coloured matte ball on a grey floor under a warm light (no dispersive material).
SceneDesc plainScene(IntegratorKind kind, SpectralMode mode) {
    SceneDesc s = test::baseScene(24, 18, 4);
    s.render.integrator = kind;
    s.render.spectral = mode;
    s.render.photons.caustic = 2000;
    s.render.photons.global = 5000;
    int floor = test::addMaterial(s, test::matte("floor", 0.7f));
    MaterialDesc red = test::matte("red", 0.6f);
    red.color = Vec3f(0.7f, 0.2f, 0.1f);
    int ball = test::addMaterial(s, red);
    int glass = test::addMaterial(s, test::glass("glass", 1.5));
    test::addFloor(s, 4, floor);
    test::addSphere(s, Vec3f(-0.4f, 0.3f, 0), 0.3f, 3, ball);
    test::addSphere(s, Vec3f(0.4f, 0.3f, 0), 0.3f, 3, glass);
    s.lights.push_back(
        test::areaLight(Vec3f(0, 2, 0.5f), Vec3f(0.5f, 0.5f, 0), Vec3f(0, -1, -0.2f), 20));
    s.lights.back().temperature = 3500;
    s.camera.from = Vec3f(0, 1.5f, 2.5f);
    s.camera.to = Vec3f(0, 0.2f, 0);
    return s;
}

} // namespace

TEST(DeferredSpectral, SceneWithoutDispersionRendersExactlyAsInRgb) {
    for (IntegratorKind kind : {IntegratorKind::Pt, IntegratorKind::Pm}) {
        RenderResult on = render(plainScene(kind, SpectralMode::On));
        RenderResult off = render(plainScene(kind, SpectralMode::Off));
        ASSERT_EQ(on.image.pixels.size(), off.image.pixels.size());
        size_t differ = 0;
        for (size_t i = 0; i < on.image.pixels.size(); ++i)
            differ += on.image.pixels[i] == off.image.pixels[i] ? 0 : 1;
        EXPECT_EQ(differ, 0u) << toString(kind) << ": no path ever commits to wavelengths";
        EXPECT_EQ(on.stats.number("counts", "spectral_paths", -1), 0) << toString(kind);
    }
}

TEST(DeferredSpectral, FloorBesideADiamondHasNoColourNoise) {
    // Direct light only (max_depth 1): a floor pixel is white light on a grey floor, exactly
    // grey in RGB. Before deferral every sample drew wavelengths and carried colour noise; now
    // only the paths that meet the diamond do.
    SceneDesc s = test::baseScene(32, 24, 4);
    s.render.spectral = SpectralMode::Auto;
    s.render.maxDepth = 1;
    test::addDiamondBallOnFloor(s);
    s.lights.push_back(
        test::areaLight(Vec3f(0.5f, 2, 0.5f), Vec3f(0.5f, 0.5f, 0), Vec3f(0, -1, 0), 20));
    s.camera.from = Vec3f(0, 1.5f, 2.5f);
    s.camera.to = Vec3f(0, 0.2f, 0);
    RenderResult r = render(s);
    size_t grey = 0, coloured = 0;
    for (const Vec3f& p : r.image.pixels) {
        if (p.x == 0 && p.y == 0 && p.z == 0) continue;
        (p.x == p.y && p.y == p.z ? grey : coloured) += 1;
    }
    const uint64_t samples = uint64_t(r.stats.number("counts", "samples"));
    const uint64_t spectral = uint64_t(r.stats.number("counts", "spectral_paths"));
    EXPECT_GT(spectral, 0u) << "the stone's pixels commit";
    EXPECT_LT(spectral, samples / 4) << "the floor's do not";
    EXPECT_GT(grey, 10 * coloured) << "grey floor pixels " << grey << ", coloured " << coloured;
    // Every floor pixel in the bottom rows (in front of the stone) is exactly grey.
    for (int x = 0; x < r.image.width; ++x) {
        const Vec3f& p = r.image.at(x, r.image.height - 1);
        EXPECT_TRUE(p.x == p.y && p.y == p.z) << "pixel " << x << ": " << p.x << " " << p.y;
    }
}
