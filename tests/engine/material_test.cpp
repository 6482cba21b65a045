// Materials: chi-square tests of the sampling, Fresnel and total internal reflection, dispersion.
#include "core/rng.h"
#include "engine/materials/material.h"
#include "tests/engine/chi_square.h"
#include "tests/engine/test_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace gpm;
using test::chiSquareTest;

namespace {

Vec3f dirFromAngle(float theta) {
    return {std::sin(theta), 0.0f, std::cos(theta)};
}

} // namespace

TEST(Material, MatteCosineSamplingChiSquare) {
    SpectralContext sc{ColorMode::Rgb};
    Material m(test::matte("m", 0.5f), sc);
    const Vec3f normals[] = {Vec3f(0, 0, 1), normalize(Vec3f(0.3f, -0.8f, 0.5f))};
    for (const Vec3f& ng : normals) {
        Frame frame(ng);
        const int nT = 10, nP = 20, n = 200000;
        std::vector<double> obs(nT * nP, 0), exp(nT * nP, 0);
        Rng rng(3, 1);
        Vec3f wo = normalize(ng + frame.s * 0.4f);
        SampledWavelengths wl;
        for (int i = 0; i < n; ++i) {
            BsdfSample bs = m.sample(wo, ng, wl, rng.uniform(), rng.uniform2());
            ASSERT_TRUE(bs.valid());
            Vec3f l = frame.toLocal(bs.wi);
            ASSERT_GT(l.z, 0);
            EXPECT_NEAR(bs.pdf, m.pdf(wo, bs.wi, ng), 1e-4f);
            float theta = std::acos(std::clamp(l.z, -1.0f, 1.0f));
            float phi = std::atan2(l.y, l.x);
            if (phi < 0) phi += 2 * kPi;
            int ti = std::min(nT - 1, int(theta / (kPi / 2) * nT));
            int pi = std::min(nP - 1, int(phi / (2 * kPi) * nP));
            obs[size_t(ti * nP + pi)] += 1;
        }
        for (int ti = 0; ti < nT; ++ti)
            for (int pi = 0; pi < nP; ++pi) {
                double t0 = ti * (kPi / 2) / nT, t1 = (ti + 1) * (kPi / 2) / nT;
                double p = (std::pow(std::sin(t1), 2) - std::pow(std::sin(t0), 2)) / 2.0 *
                           (2 * kPi / nP) / kPi;
                exp[size_t(ti * nP + pi)] = p * n;
            }
        EXPECT_GT(chiSquareTest(obs, exp), 0.01);
    }
}

TEST(Material, MatteEvalIsAlbedoOverPiAndTwoSided) {
    SpectralContext sc{ColorMode::Rgb};
    Material m(test::matte("m", 0.6f), sc);
    SampledWavelengths wl;
    Vec3f ng(0, 0, 1);
    EXPECT_NEAR(m.eval(Vec3f(0, 0, 1), normalize(Vec3f(1, 0, 1)), ng, wl)[0], 0.6f / kPi, 1e-6f);
    EXPECT_NEAR(m.eval(Vec3f(0, 0, -1), normalize(Vec3f(1, 0, -1)), ng, wl)[0], 0.6f / kPi, 1e-6f);
    EXPECT_EQ(m.eval(Vec3f(0, 0, 1), Vec3f(0, 0, -1), ng, wl)[0], 0.0f);
}

TEST(Material, MirrorReflectsWithItsColour) {
    SpectralContext sc{ColorMode::Rgb};
    Material m(test::mirror("m", 0.9f), sc);
    SampledWavelengths wl;
    Vec3f ng(0, 0, 1);
    for (float th : {0.0f, 0.3f, 1.0f, 1.5f}) {
        Vec3f wo = dirFromAngle(th);
        BsdfSample bs = m.sample(wo, ng, wl, 0.5f, Vec2f(0.5f, 0.5f));
        ASSERT_TRUE(bs.valid());
        EXPECT_TRUE(bs.delta);
        EXPECT_NEAR(bs.wi.x, -wo.x, 1e-6f);
        EXPECT_NEAR(bs.wi.z, wo.z, 1e-6f);
        EXPECT_NEAR(bs.weight[0], 0.9f, 1e-6f);
    }
}

TEST(Material, FresnelNormalIncidenceAndSymmetry) {
    for (float n : {1.33f, 1.5f, 2.4173f}) {
        float r0 = (n - 1) * (n - 1) / ((n + 1) * (n + 1));
        EXPECT_NEAR(fresnelDielectric(1.0f, n), r0, 1e-6f);
        EXPECT_NEAR(fresnelDielectric(1.0f, 1.0f / n), r0, 1e-6f);
        // Reciprocity: F(θi, n) = F(θt, 1/n) for the refracted angle.
        for (float ti : {0.2f, 0.6f, 1.0f, 1.4f}) {
            float st = std::sin(ti) / n;
            float tt = std::asin(st);
            EXPECT_NEAR(fresnelDielectric(std::cos(ti), n), fresnelDielectric(std::cos(tt), 1 / n),
                        1e-5f);
        }
    }
    // Brewster angle: p-polarised reflectance vanishes, F = Rs/2.
    float n = 1.5f, tb = std::atan(n);
    float ct = std::sqrt(1 - std::pow(std::sin(tb) / n, 2));
    float rs = std::pow((std::cos(tb) - n * ct) / (std::cos(tb) + n * ct), 2);
    EXPECT_NEAR(fresnelDielectric(std::cos(tb), n), 0.5f * rs, 1e-6f);
}

TEST(Material, DiamondCriticalAngleTir) {
    const double n = 2.4173;
    const double tc = std::asin(1.0 / n); // 24.44 degrees
    EXPECT_NEAR(tc * 180 / M_PI, 24.44, 0.01);
    SpectralContext sc{ColorMode::Rgb};
    Material m(test::glass("d", n), sc);
    SampledWavelengths wl;
    Vec3f ng(0, 0, 1);
    // Inside the stone: wo below the surface (dot(wo, ng) < 0), leaving.
    auto insideDir = [](double th) {
        return Vec3f(float(std::sin(th)), 0.0f, float(-std::cos(th)));
    };
    float fAbove = fresnelDielectric(float(std::cos(tc + 1e-6)), float(1.0 / n));
    float fBelow = fresnelDielectric(float(std::cos(tc - 1e-6)), float(1.0 / n));
    EXPECT_EQ(fAbove, 1.0f);
    EXPECT_LT(fBelow, 1.0f);
    EXPECT_GT(fBelow, 0.9f); // continuous towards 1 at the critical angle
    // Sampling: past the critical angle every sample reflects.
    Rng rng(1, 1);
    for (int i = 0; i < 1000; ++i) {
        BsdfSample bs = m.sample(insideDir(tc + 1e-6), ng, wl, rng.uniform(), rng.uniform2());
        ASSERT_TRUE(bs.valid());
        EXPECT_FALSE(bs.transmission);
        EXPECT_NEAR(bs.weight[0], 1.0f, 1e-6f);
    }
    // Just before it, refraction exists and leaves at grazing angles.
    BsdfSample bs = m.sample(insideDir(tc - 1e-6), ng, wl, 0.99999f, Vec2f(0.5f, 0.5f));
    ASSERT_TRUE(bs.valid());
    EXPECT_TRUE(bs.transmission);
    EXPECT_GT(bs.wi.z, 0.0f);
    EXPECT_LT(bs.wi.z, 0.05f);
}

TEST(Material, DielectricChoiceChiSquareAndSnell) {
    SpectralContext sc{ColorMode::Rgb};
    const double iors[] = {1.5, 2.4173};
    for (double n : iors) {
        Material m(test::glass("g", n), sc);
        Vec3f ng(0, 0, 1);
        for (float th : {0.0f, 0.4f, 0.8f, 1.2f, 1.5f}) {
            for (int side = 0; side < 2; ++side) {
                Vec3f wo = dirFromAngle(th);
                if (side) wo.z = -wo.z;
                float eta = side ? float(1 / n) : float(n);
                float F = fresnelDielectric(std::cos(th), eta);
                Rng rng(11, uint64_t(th * 100), side);
                const int N = 20000;
                double refl = 0;
                for (int i = 0; i < N; ++i) {
                    SampledWavelengths wl;
                    BsdfSample bs = m.sample(wo, ng, wl, rng.uniform(), rng.uniform2());
                    ASSERT_TRUE(bs.valid());
                    if (!bs.transmission) {
                        refl += 1;
                        EXPECT_NEAR(bs.pdf, F, 1e-6f);
                    } else {
                        // Snell: n_i sin θi = n_t sin θt, and the ray crosses the surface.
                        float sinT = std::sqrt(bs.wi.x * bs.wi.x + bs.wi.y * bs.wi.y);
                        EXPECT_NEAR(std::sin(th), eta * sinT, 1e-4f);
                        EXPECT_LT(bs.wi.z * wo.z, 0.0f);
                        EXPECT_NEAR(bs.pdf, 1 - F, 1e-6f);
                    }
                }
                if (F >= 1.0f) {
                    EXPECT_EQ(refl, N);
                    continue;
                }
                std::vector<double> obs{refl, N - refl}, exp{F * N, (1 - F) * N};
                if (exp[0] < 5 || exp[1] < 5) continue;
                EXPECT_GT(chiSquareTest(obs, exp), 0.001) << "n=" << n << " th=" << th;
            }
        }
    }
}

TEST(Material, DispersiveDielectricChiSquareOverWavelengths) {
    // With spectral wavelengths the reflect/refract choice follows the hero wavelength's Fresnel:
    // the reflect share is E_λ[F(λ)], and refraction terminates the companions.
    SpectralContext sc{ColorMode::Spectral};
    MaterialDesc d = test::diamond();
    Material m(d, sc);
    EXPECT_TRUE(m.isDispersive());
    EXPECT_NEAR(m.ior(589.3f), 2.4173f, 2e-3f);
    EXPECT_NEAR(m.ior(486.1f), 2.4355f, 2e-3f);
    Vec3f ng(0, 0, 1);
    for (float th : {0.3f, 1.2f}) {
        Vec3f wo = dirFromAngle(th);
        wo.z = -wo.z; // inside: strong wavelength dependence of TIR near the critical angle
        Rng rng(2, uint64_t(th * 1000));
        const int N = 40000;
        double refl = 0, expected = 0;
        for (int i = 0; i < N; ++i) {
            SampledWavelengths wl = sc.sampleWavelengths(rng.uniform());
            float nh = m.ior(wl.lambda[0]);
            expected += fresnelDielectric(std::cos(th), 1.0f / nh);
            BsdfSample bs = m.sample(wo, ng, wl, rng.uniform(), rng.uniform2());
            ASSERT_TRUE(bs.valid());
            if (bs.transmission) {
                EXPECT_TRUE(wl.secondaryTerminated);
                float sinT = std::sqrt(bs.wi.x * bs.wi.x + bs.wi.y * bs.wi.y);
                EXPECT_NEAR(nh * std::sin(th), sinT, 1e-4f);
            } else {
                refl += 1;
                EXPECT_FALSE(wl.secondaryTerminated);
            }
        }
        double F = expected / N;
        std::vector<double> obs{refl, N - refl}, exp{F * N, (1 - F) * N};
        if (exp[1] < 5) {
            EXPECT_EQ(refl, N);
            continue;
        }
        EXPECT_GT(chiSquareTest(obs, exp), 0.001) << th;
    }
    // A dispersive prism deviates blue more than red.
    SampledWavelengths wl = sc.sampleWavelengths(0.0f);
    float lo = 1e9, hi = 0;
    for (float l = 400; l <= 700; l += 50) lo = std::min(lo, m.ior(l)), hi = std::max(hi, m.ior(l));
    EXPECT_GT(m.ior(420.f), m.ior(680.f));
    EXPECT_GT(hi - lo, 0.03f);
    (void)wl;
}

TEST(Material, AbsorptionIsBeerLambert) {
    SpectralContext sc{ColorMode::Rgb};
    Material m(test::glass("g", 1.5, Vec3f(0.5f, 1.0f, 2.0f)), sc);
    SampledWavelengths wl;
    SampledSpectrum t = m.transmittance(2.0f, wl);
    EXPECT_NEAR(t[0], std::exp(-1.0f), 1e-6f);
    EXPECT_NEAR(t[1], std::exp(-2.0f), 1e-6f);
    EXPECT_NEAR(t[2], std::exp(-4.0f), 1e-6f);
}

TEST(Material, ImportanceModeSkipsRadianceScaling) {
    SpectralContext sc{ColorMode::Rgb};
    Material m(test::glass("g", 1.5), sc);
    SampledWavelengths wl;
    Vec3f ng(0, 0, 1), wo(0, 0, 1);
    BsdfSample r = m.sample(wo, ng, wl, 0.99f, Vec2f(0, 0), TransportMode::Radiance);
    BsdfSample p = m.sample(wo, ng, wl, 0.99f, Vec2f(0, 0), TransportMode::Importance);
    ASSERT_TRUE(r.transmission && p.transmission);
    EXPECT_NEAR(r.weight[0] * 1.5f * 1.5f, p.weight[0], 1e-5f);
    EXPECT_NEAR(p.weight[0], 1.0f, 1e-6f);
}
