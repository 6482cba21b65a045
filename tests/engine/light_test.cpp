// Lights and cameras: flux normalisation of every light type, next-event pdfs, spot cone, black
// body power, power-proportional selection; pinhole and thin-lens rays.
#include "engine/camera/camera.h"
#include "engine/lights/light.h"
#include "core/rng.h"
#include "tests/engine/test_scenes.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace gpm;

TEST(Light, EverySamplesMeanFluxIsThePower) {
    SpectralContext sc{ColorMode::Rgb};
    LightDesc area = test::areaLight(Vec3f(0, 2, 0), Vec3f(0.5f, 0.2f, 0), Vec3f(0, -1, 0), 30);
    LightDesc point = test::pointLight(Vec3f(0, 2, 0), 12, Vec3f(1, 0.5f, 0.25f));
    LightDesc spot = point;
    spot.type = LightType::Spot;
    spot.angle = 20;
    LightDesc env;
    env.type = LightType::Environment;
    env.color = Vec3f(0.2f);
    const float R = 3;
    for (const LightDesc& d : {area, point, spot, env}) {
        Light l(d, sc, Vec3f(0, 0, 0), R);
        Vec3d sum(0, 0, 0);
        Rng rng(1, uint64_t(d.type));
        const int n = 1000;
        for (int i = 0; i < n; ++i) {
            SampledWavelengths wl;
            Vec2f a = rng.uniform2();
            Vec2f b = rng.uniform2();
            LightEmissionSample es = l.sampleEmission(a, b, wl);
            ASSERT_GT(es.pdf, 0);
            EXPECT_NEAR(length(es.ray.d), 1.0f, 1e-5f);
            sum += Vec3d(es.power[0], es.power[1], es.power[2]);
        }
        Vec3f mean(sum / double(n));
        Vec3f want = d.type == LightType::Environment ? env.color * (4 * kPi * kPi * R * R)
                                                      : d.color * d.power;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], want[c], 1e-4f * want[c] + 1e-6f);
        EXPECT_NEAR(l.fluxRgb().x, want.x, 1e-4f * want.x);
    }
}

TEST(Light, AreaLightRadianceIntegratesToItsPower) {
    // Φ = L·π·A for a Lambertian emitter, and the NEE estimate of irradiance right under a small
    // light matches the inverse-square law.
    SpectralContext sc{ColorMode::Rgb};
    LightDesc d = test::areaLight(Vec3f(0, 3, 0), Vec3f(0.1f, 0.1f, 0), Vec3f(0, -1, 0), 5);
    Light l(d, sc, Vec3f(0, 0, 0), 3);
    SampledWavelengths wl;
    float L = l.Le(Vec3f(0, 1, 0), wl)[0];
    EXPECT_NEAR(L * kPi * l.area(), 5.0f, 1e-4f);
    EXPECT_EQ(l.Le(Vec3f(0, -1, 0), wl)[0], 0.0f); // one-sided
    Rng rng(2, 2);
    double E = 0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) {
        LightLiSample ls = l.sampleLi(Vec3f(0, 0, 0), Vec3f(0, 1, 0), rng.uniform2(), wl);
        ASSERT_TRUE(ls.valid());
        EXPECT_NEAR(ls.pdf, l.pdfLi(Vec3f(0, 0, 0), Vec3f(0, 1, 0), ls.wi, ls.dist),
                    1e-3f * ls.pdf);
        E += ls.Li[0] * ls.wi.y / ls.pdf;
    }
    // A small Lambertian source of flux Φ straight overhead: E ≈ Φ/(π h²).
    EXPECT_NEAR(E / n, 5.0 / (kPi * 9.0), 2e-3 * 5.0 / (kPi * 9.0));
}

TEST(Light, SpotConeAndEnvironmentPdf) {
    SpectralContext sc{ColorMode::Rgb};
    LightDesc d = test::pointLight(Vec3f(0, 2, 0), 10);
    d.type = LightType::Spot;
    d.direction = Vec3f(0, -2, 0); // need not be unit
    d.angle = 30;
    Light l(d, sc, Vec3f(0, 0, 0), 3);
    SampledWavelengths wl;
    Rng rng(3, 3);
    // Inside the cone: intensity Φ/(2π(1 − cos 30°)) / d².
    LightLiSample in = l.sampleLi(Vec3f(0.5f, 0, 0), Vec3f(0, 1, 0), rng.uniform2(), wl);
    ASSERT_TRUE(in.valid());
    float I = 10 / (2 * kPi * (1 - std::cos(30 * kPi / 180)));
    EXPECT_NEAR(in.Li[0], I / (4.25f), 1e-4f);
    EXPECT_TRUE(in.delta);
    LightLiSample out = l.sampleLi(Vec3f(2, 0, 0), Vec3f(0, 1, 0), rng.uniform2(), wl);
    EXPECT_FALSE(out.valid());
    for (int i = 0; i < 1000; ++i) {
        LightEmissionSample es = l.sampleEmission(rng.uniform2(), rng.uniform2(), wl);
        EXPECT_GE(-es.ray.d.y, std::cos(30 * kPi / 180) - 1e-5f);
    }
    LightDesc e;
    e.type = LightType::Environment;
    e.color = Vec3f(0.5f);
    Light env(e, sc, Vec3f(0, 0, 0), 3);
    for (int i = 0; i < 100; ++i) {
        LightLiSample ls = env.sampleLi(Vec3f(0, 0, 0), Vec3f(0, 0, 1), rng.uniform2(), wl);
        ASSERT_TRUE(ls.valid());
        EXPECT_GE(ls.wi.z, 0.0f);
        EXPECT_NEAR(ls.pdf, env.pdfLi(Vec3f(0, 0, 0), Vec3f(0, 0, 1), ls.wi, kInfinity), 1e-5f);
        EXPECT_TRUE(std::isinf(ls.dist));
    }
}

TEST(Light, BlackbodyKeepsPowerAndSamplerFollowsPower) {
    SpectralContext sc{ColorMode::Rgb};
    LightDesc warm = test::pointLight(Vec3f(0, 1, 0), 40);
    warm.temperature = 3200.0f;
    LightDesc cold = test::pointLight(Vec3f(0, 1, 0), 10);
    std::vector<Light> lights{Light(warm, sc, Vec3f(), 1), Light(cold, sc, Vec3f(), 1)};
    EXPECT_NEAR(lights[0].power(), 40.0f, 0.05f); // luminance of the flux = power
    EXPECT_GT(lights[0].fluxRgb().x, lights[0].fluxRgb().z);
    LightSampler ls(lights);
    EXPECT_NEAR(ls.pmf(0), 0.8f, 1e-3f);
    int counts[2] = {0, 0};
    Rng rng(4, 4);
    for (int i = 0; i < 10000; ++i) {
        float pmf;
        counts[ls.sample(rng.uniform(), pmf)]++;
    }
    EXPECT_NEAR(counts[0] / 10000.0, 0.8, 0.02);
    // Spectral mode: the same light's spectrum has the same RGB.
    SpectralContext sp{ColorMode::Spectral};
    Light ws(warm, sp, Vec3f(), 1);
    Vec3d sum(0, 0, 0);
    for (int i = 0; i < 50000; ++i) {
        SampledWavelengths wl = sp.sampleWavelengths(rng.uniform());
        LightEmissionSample es = ws.sampleEmission(rng.uniform2(), rng.uniform2(), wl);
        sum += Vec3d(sp.toRgb(es.power, wl));
    }
    Vec3f mean(sum / 50000.0);
    EXPECT_NEAR(mean.x, lights[0].fluxRgb().x, 0.02f * lights[0].fluxRgb().x);
    EXPECT_NEAR(mean.z, lights[0].fluxRgb().z, 0.03f * lights[0].fluxRgb().x);
}

TEST(Camera, PinholeAndThinLens) {
    CameraDesc d;
    d.from = Vec3f(0, 0, 5);
    d.to = Vec3f(0, 0, 0);
    d.fov = 90;
    Camera pin(d, 200, 100);
    Ray centre = pin.generateRay(100, 50, Vec2f(0.3f, 0.7f));
    EXPECT_NEAR(centre.d.z, -1.0f, 1e-6f);
    Ray top = pin.generateRay(100, 0, Vec2f(0.5f, 0.5f));
    EXPECT_NEAR(std::atan2(top.d.y, -top.d.z), 45 * kPi / 180, 1e-5f); // vertical half-fov
    Ray left = pin.generateRay(0, 50, Vec2f(0.5f, 0.5f));
    EXPECT_LT(left.d.x, 0); // x grows to the right
    // Thin lens: every lens sample of one film point meets at the focus distance.
    d.aperture = 0.2f;
    d.focusDistance = 4;
    Camera lens(d, 200, 100);
    Vec3f focus;
    for (int i = 0; i < 16; ++i) {
        Ray r = lens.generateRay(37, 71, Vec2f((i % 4 + 0.5f) / 4, (i / 4 + 0.5f) / 4));
        float t = 4.0f / -r.d.z;
        Vec3f p = r.o + r.d * t;
        if (i == 0) focus = p;
        EXPECT_NEAR(length(p - focus), 0.0f, 1e-4f);
        EXPECT_LE(length(r.o - d.from), 0.2f + 1e-6f);
    }
}
