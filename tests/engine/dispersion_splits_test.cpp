// Dispersion splits (render.dispersion_splits): a camera sample whose path commits to
// wavelengths is traced again from the same random numbers for the other heroes of its set and
// the traces averaged. The mean stays (z-test against one trace per sample), the colour noise in
// the stone falls, and a path that never commits is traced once.
#include "engine/integrators/integrator.h"
#include "engine/render.h"
#include "engine/scene/scene.h"
#include "tests/engine/test_scenes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace gpm;

namespace {

// A diamond ball on a grey floor under a small area light, seen from above the floor.
SceneDesc stoneScene(IntegratorKind kind, uint32_t splits, uint64_t seed) {
    SceneDesc s = test::baseScene(32, 24, 4);
    s.render.integrator = kind;
    s.render.spectral = SpectralMode::Auto;
    s.render.dispersionSplits = splits;
    s.render.seed = seed;
    s.render.maxDepth = 8;
    s.render.photons.caustic = 3000;
    s.render.photons.global = 3000;
    test::addDiamondBallOnFloor(s);
    s.lights.push_back(
        test::areaLight(Vec3f(0.5f, 2, 0.5f), Vec3f(0.3f, 0.3f, 0), Vec3f(0, -1, 0), 20));
    s.camera.from = Vec3f(0, 1.2f, 1.4f);
    s.camera.to = Vec3f(0, 0.25f, 0);
    return s;
}

struct SeedRuns {
    std::vector<Image> images;
    Vec3d meanFlux{0, 0, 0}, fluxStdError{0, 0, 0}; // per channel, over the seeds
};

SeedRuns runSeeds(IntegratorKind kind, uint32_t splits, int seeds) {
    SeedRuns r;
    std::vector<Vec3d> flux;
    for (int k = 0; k < seeds; ++k) {
        RenderResult out = render(stoneScene(kind, splits, 100 + uint64_t(k)));
        EXPECT_EQ(out.stats.number("image", "nan_inf_pixels"), 0);
        Vec3d f(0, 0, 0);
        for (const Vec3f& p : out.image.pixels) f += Vec3d(p);
        flux.push_back(f);
        r.images.push_back(std::move(out.image));
    }
    for (const Vec3d& f : flux) r.meanFlux += f / double(seeds);
    Vec3d ss(0, 0, 0);
    for (const Vec3d& f : flux) {
        const Vec3d d = f - r.meanFlux;
        ss += Vec3d(d.x * d.x, d.y * d.y, d.z * d.z);
    }
    const double n = double(seeds);
    r.fluxStdError = Vec3d(std::sqrt(ss.x / (n * (n - 1))), std::sqrt(ss.y / (n * (n - 1))),
                           std::sqrt(ss.z / (n * (n - 1))));
    return r;
}

// Each pixel's across-seed variance of its chroma (rgb − its mean).
std::vector<double> chromaVariance(const SeedRuns& r) {
    const size_t n = r.images.size(), px = r.images[0].pixels.size();
    std::vector<double> v(px);
    for (size_t i = 0; i < px; ++i) {
        std::vector<Vec3d> c(n);
        Vec3d mean(0, 0, 0);
        for (size_t k = 0; k < n; ++k) {
            const Vec3d p(r.images[k].pixels[i]);
            const double m = (p.x + p.y + p.z) / 3;
            c[k] = p - Vec3d(m, m, m);
            mean += c[k] / double(n);
        }
        double ss = 0;
        for (const Vec3d& x : c) ss += lengthSquared(x - mean);
        v[i] = ss / double(n - 1);
    }
    return v;
}

// The pixels that see only the stone: 16 jittered camera rays each all meet it first. (Floor
// pixels owe their colour to pm's caustic photons, which camera splits leave as they are.)
std::vector<char> stonePixels(const SceneDesc& d) {
    Scene scene(d, SpectralContext{});
    std::vector<char> stone(size_t(d.render.width) * d.render.height, 1);
    for (uint32_t y = 0; y < d.render.height; ++y)
        for (uint32_t x = 0; x < d.render.width; ++x) {
            Rng rng(7, y * d.render.width + x);
            for (int k = 0; k < 16; ++k) {
                Hit h;
                const bool met = scene.intersect(generateCameraRay(scene, int(x), int(y), rng), h);
                if (!met || h.material->name() != "diamond") stone[y * d.render.width + x] = 0;
            }
        }
    return stone;
}

// The colour noise of `v` over the stone's pixels where one trace per sample shows any: the
// median, not the mean, which one bright path decides. A path whose geometry does not depend on
// the wavelength (a reflection off the stone) sees the same four wavelengths in all four traces
// (they are the hero and companions of the first), so its colour noise stays; such a firefly in
// one seed moved the mean ratio from 0.11 to 0.70 between two compilers' random streams.
double medianChromaNoise(const std::vector<double>& v, const std::vector<double>& one,
                         const std::vector<char>& stone) {
    std::vector<double> kept;
    for (size_t i = 0; i < v.size(); ++i)
        if (stone[i] && one[i] > 0) kept.push_back(v[i]);
    if (kept.empty()) return 0;
    std::nth_element(kept.begin(), kept.begin() + kept.size() / 2, kept.end());
    return kept[kept.size() / 2];
}

} // namespace

TEST(DispersionSplits, TheMeanStaysAndTheStonesColourNoiseFalls) {
    for (IntegratorKind kind : {IntegratorKind::Pt, IntegratorKind::Pm}) {
        const int seeds = 8;
        const SeedRuns one = runSeeds(kind, 1, seeds), four = runSeeds(kind, 4, seeds);
        const std::vector<double> v1 = chromaVariance(one), v4 = chromaVariance(four);
        const std::vector<char> stone = stonePixels(stoneScene(kind, 1, 100));
        const double n1 = medianChromaNoise(v1, v1, stone), n4 = medianChromaNoise(v4, v1, stone);
        std::printf("%s: median chroma variance of the stone's pixels, 1 trace %.4g, 4 traces "
                    "%.4g (ratio %.3f)\n",
                    toString(kind), n1, n4, n4 / n1);
        ASSERT_GT(n1, 0) << toString(kind);
        EXPECT_LT(n4, 0.4 * n1) << toString(kind);
        // Unbiased: the image's flux per channel agrees within 4 standard errors.
        for (int c = 0; c < 3; ++c) {
            const double d = one.meanFlux[c] - four.meanFlux[c];
            const double se = std::hypot(one.fluxStdError[c], four.fluxStdError[c]);
            EXPECT_LT(std::abs(d), 4 * se + 1e-9 * one.meanFlux[c])
                << toString(kind) << " channel " << c << ": " << one.meanFlux[c] << " vs "
                << four.meanFlux[c];
        }
    }
}

TEST(DispersionSplits, OnlyCommittedSamplesAreTracedAgain) {
    const RenderResult r = render(stoneScene(IntegratorKind::Pt, 4, 1));
    const double committed = r.stats.number("counts", "spectral_paths");
    EXPECT_GT(committed, 0);
    EXPECT_LT(committed, r.stats.number("counts", "samples"));
    EXPECT_EQ(r.stats.number("counts", "dispersion_replays"), 3 * committed);
    // A constant-index stone never commits: splitting changes no bit.
    SceneDesc plain = stoneScene(IntegratorKind::Pt, 4, 1), once = plain;
    plain.materials[1] = test::glass("stone", 2.42);
    once.materials[1] = plain.materials[1];
    once.render.dispersionSplits = 1;
    plain.render.spectral = once.render.spectral = SpectralMode::On;
    const RenderResult a = render(plain), b = render(once);
    EXPECT_EQ(a.stats.number("counts", "dispersion_replays"), 0);
    EXPECT_TRUE(a.image.pixels == b.image.pixels);
}

// The replays of a sample cast the same camera ray as its first trace: they read its hit from
// the sample's FirstHitCache instead of casting it again.
TEST(DispersionSplits, ReplaysReadTheCameraRaysHitInsteadOfCastingIt) {
    const SceneDesc d = stoneScene(IntegratorKind::Pt, 4, 1);
    Scene scene(d, SpectralContext{});
    const Ray ray{d.camera.from, normalize(Vec3f(0, 0.3f, 0) - d.camera.from)};
    Hit direct;
    ASSERT_TRUE(scene.intersect(ray, direct));
    FirstHitCache cache;
    const uint64_t before = scene.rayCount();
    for (int k = 0; k < 4; ++k) {
        Hit h;
        ASSERT_TRUE(intersectFirst(scene, ray, h, &cache));
        EXPECT_EQ(h.t, direct.t);
        EXPECT_EQ(h.facet, direct.facet);
        EXPECT_EQ(h.object, direct.object);
    }
    EXPECT_EQ(scene.rayCount() - before, 1u) << "only the first trace casts the camera ray";
    // A miss is kept too.
    FirstHitCache missed;
    const Ray up{d.camera.from, Vec3f(0, 1, 0)};
    Hit h;
    EXPECT_FALSE(intersectFirst(scene, up, h, &missed));
    EXPECT_FALSE(intersectFirst(scene, up, h, &missed));
    EXPECT_EQ(scene.rayCount() - before, 2u);
}
