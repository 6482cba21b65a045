// Image-based light: the piecewise-constant distributions, the latitude-longitude mapping, the
// map's sampling against its own pdf (chi-square), its pdf's normalisation and agreement with
// the texels, rotation, repaired texels, the studio presets, and renders that must equal the
// constant environment or an analytic value.
#include "core/distribution.h"
#include "core/rng.h"
#include "engine/lights/environment_map.h"
#include "engine/lights/light.h"
#include "engine/lights/studio.h"
#include "engine/output/output.h"
#include "engine/render.h"
#include "engine/spectral/spectrum.h"
#include "tests/engine/chi_square.h"
#include "tests/engine/test_scenes.h"
#include "tests/temp_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

using namespace gpm;

namespace {

// A 32 × 16 map with structure: a dim gradient, a bright patch, a black band and a coloured
// texel, so the sampler's rows and columns all differ.
EnvironmentMap structuredMap(const Mat4& rotation = {}) {
    const int w = 32, h = 16;
    std::vector<Vec3f> t(size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float g = 0.05f + 0.02f * float(x);
            Vec3f v(g, g, g);
            if (x >= 20 && x < 23 && y >= 3 && y < 5) v = Vec3f(40, 30, 20);
            if (y >= 10 && y < 12) v = Vec3f(0, 0, 0);
            if (x == 5 && y == 7) v = Vec3f(0, 0, 8);
            t[size_t(y) * w + x] = v;
        }
    return EnvironmentMap(w, h, std::move(t), rotation);
}

float texelWeight(const Vec3f& v, int y, int h) {
    return (0.2126f * v.x + 0.7152f * v.y + 0.0722f * v.z) *
           std::sin(kPi * (float(y) + 0.5f) / float(h));
}

} // namespace

TEST(Distribution, OneDimensionalSamplesFollowTheFunction) {
    std::vector<float> f = {1, 0, 3, 0.5f, 0, 2, -1, std::numeric_limits<float>::quiet_NaN()};
    Distribution1D d(f.data(), f.size());
    EXPECT_NEAR(d.integral(), 6.5 / 8, 1e-9);
    std::vector<double> obs(f.size(), 0), expect(f.size(), 0);
    Rng rng(3, 1);
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
        float pdf = 0;
        size_t cell = 0;
        float x = d.sample(rng.uniform(), pdf, cell);
        ASSERT_GE(x, 0.0f);
        ASSERT_LT(x, 1.0f);
        ASSERT_EQ(size_t(x * 8), cell);
        ASSERT_GT(f[cell], 0) << "a zero, negative or NaN cell was sampled";
        ASSERT_FLOAT_EQ(pdf, d.pdf(x));
        obs[cell] += 1;
    }
    for (size_t i = 0; i < f.size(); ++i) expect[i] = n * (f[i] > 0 ? f[i] / 6.5 : 0);
    EXPECT_GT(test::chiSquareTest(obs, expect), 0.01);
    // The discrete probability of each cell (the caustic emitter's facet choice): its share.
    for (size_t i = 0; i < f.size(); ++i)
        EXPECT_NEAR(d.probability(i), f[i] > 0 ? f[i] / 6.5 : 0.0, 1e-6) << i;
    EXPECT_EQ(d.probability(f.size()), 0.0f);
    // An all-zero function has nothing to sample in 2D.
    std::vector<float> zero(12, 0.0f);
    Distribution2D z(zero.data(), 4, 3);
    float pdf = 1;
    z.sample(Vec2f(0.3f, 0.6f), pdf);
    EXPECT_EQ(pdf, 0.0f);
}

TEST(EnvironmentMap, DirectionsAndTexelsRoundTrip) {
    Rng rng(5, 2);
    for (int i = 0; i < 1000; ++i) {
        Vec2f uv = rng.uniform2();
        Vec3f d = EnvironmentMap::uvToDirection(uv);
        EXPECT_NEAR(length(d), 1.0f, 1e-5f);
        Vec2f back = EnvironmentMap::directionToUv(d);
        if (std::abs(back.x - uv.x) > 0.5f) back.x += back.x < uv.x ? 1.0f : -1.0f; // seam
        EXPECT_NEAR(back.x, uv.x, 1e-4f);
        EXPECT_NEAR(back.y, uv.y, 1e-4f);
    }
    // The documented convention: top row up, centre column +z, edges −z.
    EXPECT_NEAR(EnvironmentMap::uvToDirection({0.5f, 0.0f}).y, 1.0f, 1e-6f);
    EXPECT_NEAR(EnvironmentMap::uvToDirection({0.5f, 0.5f}).z, 1.0f, 1e-6f);
    EXPECT_NEAR(EnvironmentMap::uvToDirection({0.0f, 0.5f}).z, -1.0f, 1e-6f);
    EXPECT_NEAR(EnvironmentMap::uvToDirection({0.25f, 0.5f}).x, 1.0f, 1e-6f);
}

TEST(EnvironmentMap, SamplingPassesChiSquareAgainstItsPdf) {
    EnvironmentMap map = structuredMap();
    const int w = map.width(), h = map.height();
    std::vector<double> obs(size_t(w) * h, 0), expect(size_t(w) * h, 0);
    double total = 0;
    // Texel weights straight from the definition (luminance · sin θ), not from the sampler.
    EnvironmentMap copy = structuredMap();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Vec3f d = EnvironmentMap::uvToDirection({(x + 0.5f) / w, (y + 0.5f) / h});
            expect[size_t(y) * w + x] = texelWeight(copy.radiance(d), y, h);
            total += expect[size_t(y) * w + x];
        }
    const int n = 400000;
    for (double& e : expect) e *= n / total;
    Rng rng(11, 4);
    for (int i = 0; i < n; ++i) {
        float pdf = 0;
        Vec3f rgb;
        Vec3f d = map.sample(rng.uniform2(), pdf, rgb);
        ASSERT_GT(pdf, 0);
        // The sample's pdf and radiance are the map's at that direction.
        ASSERT_NEAR(pdf, map.pdf(d), 2e-3f * pdf);
        ASSERT_EQ(rgb.x, map.radiance(d).x);
        Vec2f uv = EnvironmentMap::directionToUv(d);
        int x = std::min(w - 1, int(uv.x * w)), y = std::min(h - 1, int(uv.y * h));
        ASSERT_GT(luminance(rgb), 0) << "a black texel was sampled";
        obs[size_t(y) * w + x] += 1;
    }
    EXPECT_GT(test::chiSquareTest(obs, expect), 0.01);
}

TEST(EnvironmentMap, PdfIntegratesToOneAndFollowsTheTexels) {
    EnvironmentMap map = structuredMap();
    // ∫ pdf dω by stratified quadrature over (u, v): dω = 2π² sin θ du dv.
    const int nu = 512, nv = 256;
    double sum = 0;
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            Vec2f uv((i + 0.5f) / nu, (j + 0.5f) / nv);
            sum += map.pdf(EnvironmentMap::uvToDirection(uv)) * 2 * kPi * kPi *
                   std::sin(kPi * uv.y) / (double(nu) * nv);
        }
    EXPECT_NEAR(sum, 1.0, 2e-3);
    // pdf · sin θ / (luminance · sin θ_row) is one constant wherever the map is not black.
    Rng rng(2, 9);
    double ratio0 = -1;
    for (int i = 0; i < 2000; ++i) {
        Vec2f uv = rng.uniform2();
        Vec3f d = EnvironmentMap::uvToDirection(uv);
        int y = std::min(map.height() - 1, int(uv.y * map.height()));
        float weight = texelWeight(map.radiance(d), y, map.height());
        float p = map.pdf(d);
        if (weight <= 0) {
            EXPECT_EQ(p, 0.0f);
            continue;
        }
        double ratio = p * std::sin(kPi * uv.y) / weight;
        if (ratio0 < 0) ratio0 = ratio;
        EXPECT_NEAR(ratio, ratio0, 1e-3 * ratio0);
    }
}

TEST(EnvironmentMap, ConstantMapIntegralRotationAndRepairedTexels) {
    EnvironmentMap c(64, 32, std::vector<Vec3f>(64 * 32, Vec3f(0.5f, 0.25f, 1.0f)));
    EXPECT_NEAR(c.integral().x, 0.5 * 4 * kPi, 2e-3 * 4 * kPi);
    EXPECT_NEAR(c.integral().z, 1.0 * 4 * kPi, 4e-3 * 4 * kPi);
    // A quarter turn about +y carries the bright patch's direction along.
    Mat4 r = Mat4::rotate(Vec3d(0, 1, 0), 90);
    EnvironmentMap plain = structuredMap(), turned = structuredMap(r);
    Rng rng(4, 4);
    for (int i = 0; i < 200; ++i) {
        Vec3f d = EnvironmentMap::uvToDirection(rng.uniform2());
        Vec3f rd(Mat4(r).vector(Vec3d(d)));
        EXPECT_EQ(turned.radiance(rd).x, plain.radiance(d).x);
        EXPECT_NEAR(turned.pdf(rd), plain.pdf(d), 1e-4f * (1 + plain.pdf(d)));
    }
    // Negative and non-finite texels emit nothing and are counted.
    std::vector<Vec3f> t(8 * 4, Vec3f(1, 1, 1));
    t[3] = Vec3f(std::numeric_limits<float>::quiet_NaN(), 1, 1);
    t[9] = Vec3f(-2, 1, 1);
    t[17] = Vec3f(std::numeric_limits<float>::infinity(), 0, 0);
    EnvironmentMap bad(8, 4, std::move(t));
    EXPECT_EQ(bad.repairedTexels(), 3u);
    EXPECT_TRUE(std::isfinite(bad.integral().x));
}

TEST(EnvironmentMap, StudiosHaveTheirDocumentedGeometry) {
    const Vec3f view = normalize(Vec3f(0, 1, 1));
    EnvironmentMap box = makeStudio(StudioPreset::Lightbox, view);
    EXPECT_EQ(box.radiance(view).x, 0.0f);            // the opening
    EXPECT_EQ(box.radiance(-view).x, 1.0f);           // the box behind the stone
    EXPECT_EQ(box.radiance(Vec3f(0, -1, 0)).x, 1.0f); // its floor
    const double opening = 2 * kPi * (1 - std::cos(15.0 * kPi / 180));
    EXPECT_NEAR(box.integral().x, 4 * kPi - opening, 0.01);

    EnvironmentMap dome = makeStudio(StudioPreset::Dome, view);
    EXPECT_EQ(dome.radiance(view).x, 0.0f); // the viewer's head
    EXPECT_EQ(dome.radiance(normalize(Vec3f(0, 1, -1))).x, 1.0f);
    EXPECT_EQ(dome.radiance(Vec3f(0, -1, 0.1f)).x, 0.0f); // below the horizon
    const double head = 2 * kPi * (1 - std::cos(20.0 * kPi / 180));
    EXPECT_NEAR(dome.integral().x, 2 * kPi - head, 0.02);

    // Spots: six 2.5° discs of radiance 60 on black.
    EnvironmentMap spots = makeStudio(StudioPreset::Spots, view);
    const double disc = 2 * kPi * (1 - std::cos(2.5 * kPi / 180));
    EXPECT_NEAR(spots.integral().x, 6 * 60 * disc, 0.03 * 6 * 60 * disc);
    EXPECT_EQ(spots.radiance(view).x, 0.0f);
    float pdf = 0;
    Vec3f rgb;
    Rng rng(8, 8);
    for (int i = 0; i < 100; ++i) {
        spots.sample(rng.uniform2(), pdf, rgb);
        EXPECT_GT(rgb.x, 0.0f) << "the spots' black background was sampled";
    }
}

TEST(EnvironmentMap, StudioHeadTrayAndAsetChannels) {
    const Vec3f up(0, 1, 0);
    const double deg = kPi / 180;
    // A lightbox on a dark tray, the head 10° wide: light from the upper hemisphere but the head.
    EnvironmentMap box = makeStudio(StudioPreset::Lightbox, up, {10.0f, up});
    EXPECT_NEAR(box.integral().x, 2 * kPi * std::cos(10 * deg), 0.01);
    EXPECT_EQ(box.radiance(Vec3f(0, -1, 0.2f)).x, 0.0f);
    EXPECT_EQ(box.radiance(normalize(Vec3f(0, 1, 0.1f))).x, 0.0f); // inside the head
    EXPECT_EQ(box.radiance(normalize(Vec3f(0, 1, 0.3f))).x, 1.0f); // outside it
    // A tilted tray: its dark side tilts with it.
    const Vec3f tilted = normalize(Vec3f(0, 1, 0.5f));
    EnvironmentMap t = makeStudio(StudioPreset::Lightbox, up, {10.0f, tilted});
    EXPECT_EQ(t.radiance(normalize(Vec3f(0, 0.1f, -1))).x,
              0.0f); // above the horizon, below the tray
    EXPECT_EQ(t.radiance(normalize(Vec3f(0, 0.1f, 1))).x, 1.0f);
    EXPECT_EQ(defaultHeadDegrees(StudioPreset::Spots), 0.0f);
    // ASET: red from 45° up, green below, blue the head, nothing below the horizon.
    EnvironmentMap aset = makeStudio(StudioPreset::Aset, up, {15.0f, Vec3f(0, 0, 0)});
    EXPECT_NEAR(aset.integral().x, 2 * kPi * (std::cos(15 * deg) - std::cos(45 * deg)), 0.01);
    EXPECT_NEAR(aset.integral().y, 2 * kPi * std::cos(45 * deg), 0.01);
    EXPECT_NEAR(aset.integral().z, 2 * kPi * (1 - std::cos(15 * deg)), 0.01);
    EXPECT_EQ(aset.radiance(Vec3f(0, -1, 0)), Vec3f(0, 0, 0));
}

TEST(EnvironmentMap, LightFluxAndNextEventPdfsAgree) {
    SpectralContext sc{ColorMode::Rgb};
    LightDesc env;
    env.type = LightType::Environment;
    env.color = Vec3f(0.5f);
    auto constantMap =
        std::make_shared<EnvironmentMap>(64, 32, std::vector<Vec3f>(64 * 32, Vec3f(1, 1, 1)));
    const float R = 2;
    Light plain(env, sc, Vec3f(0, 0, 0), R), mapped(env, sc, Vec3f(0, 0, 0), R, constantMap);
    EXPECT_NEAR(mapped.power(), plain.power(), 2e-3f * plain.power());
    // Photons from a map light carry its flux on average, from the sampled direction.
    auto structured = std::make_shared<EnvironmentMap>(structuredMap());
    Light l(env, sc, Vec3f(0, 0, 0), R, structured);
    Vec3d sum(0, 0, 0);
    Rng rng(6, 6);
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        SampledWavelengths wl;
        LightEmissionSample es = l.sampleEmission(rng.uniform2(), rng.uniform2(), wl);
        ASSERT_GT(es.pdf, 0);
        sum += Vec3d(es.power[0], es.power[1], es.power[2]);
        // Sampled next-event directions carry the pdf pdfLi reports.
        LightLiSample ls = l.sampleLi(Vec3f(0, 0, 0), Vec3f(0, 1, 0), rng.uniform2(), wl);
        ASSERT_TRUE(ls.valid());
        ASSERT_NEAR(ls.pdf, l.pdfLi(Vec3f(0, 0, 0), Vec3f(0, 1, 0), ls.wi, kInfinity),
                    2e-3f * ls.pdf);
    }
    Vec3f mean(sum / double(n));
    EXPECT_NEAR(mean.x, l.fluxRgb().x, 0.02f * l.fluxRgb().x);
    EXPECT_NEAR(mean.z, l.fluxRgb().z, 0.02f * l.fluxRgb().z);
}

namespace {

// A matte sphere on a matte floor, seen from above, under an environment.
SceneDesc envScene(IntegratorKind kind, uint32_t spp) {
    SceneDesc s = test::baseScene(32, 24, spp);
    s.render.integrator = kind;
    s.render.spectral = SpectralMode::Off;
    s.render.maxDepth = 8;
    int floor = test::addMaterial(s, test::matte("floor", 0.6f));
    int ball = test::addMaterial(s, test::matte("ball", 0.8f));
    test::addFloor(s, 20, floor);
    test::addSphere(s, Vec3f(0, 0.5f, 0), 0.5f, 3, ball);
    s.camera.from = Vec3f(0, 3, 2);
    s.camera.to = Vec3f(0, 0.3f, 0);
    s.camera.fov = 40;
    return s;
}

} // namespace

TEST(EnvironmentMap, ConstantMapRendersLikeTheConstantEnvironment) {
    test::TempDir dir("envmap");
    Image img(16, 8);
    for (auto& p : img.pixels) p = Vec3f(0.5f, 0.5f, 0.5f);
    std::string file = (dir.path / "grey.exr").string();
    writeExr(file, img, true, {});

    LightDesc constant;
    constant.type = LightType::Environment;
    constant.color = Vec3f(0.5f);
    LightDesc mapped;
    mapped.type = LightType::Environment;
    mapped.file = file;
    mapped.resolvedFile = file;
    SceneDesc a = envScene(IntegratorKind::Pt, 64), b = a;
    a.lights.push_back(constant);
    b.lights.push_back(mapped);
    RenderResult ra = render(a), rb = render(b);
    // Same expectation, independent noise: the image means agree within a few standard errors
    // (a 64-spp pixel's relative noise here is about 10 %, over 768 pixels about 0.4 %).
    Vec3f ma = test::meanRgb(ra.image, 0, 0, 32, 24), mb = test::meanRgb(rb.image, 0, 0, 32, 24);
    EXPECT_NEAR(mb.x, ma.x, 0.015f * ma.x);
    double d2 = 0;
    for (size_t i = 0; i < ra.image.pixels.size(); ++i) {
        float d = ra.image.pixels[i].x - rb.image.pixels[i].x;
        d2 += d * d;
    }
    EXPECT_LT(std::sqrt(d2 / ra.image.pixels.size()), 0.08 * ma.x) << "per-pixel RMS difference";
    const RenderStats::Entry* size = rb.stats.find("scene", "environment_map_size");
    ASSERT_NE(size, nullptr);
    EXPECT_EQ(std::get<std::string>(size->value), "16x8");
}

TEST(EnvironmentMap, FloorUnderTheDomeHasItsAnalyticRadiance) {
    // An unoccluded matte floor of albedo ρ under radiance L from the upper hemisphere only
    // reflects ρ·L, whatever the integrator: the camera looks at open floor, far from the ball.
    for (IntegratorKind kind : {IntegratorKind::Pt, IntegratorKind::Pm}) {
        SceneDesc s = envScene(kind, 16);
        s.objects.pop_back(); // no ball
        s.render.photons.global = 200000;
        s.render.photons.caustic = 1000;
        LightDesc l;
        l.type = LightType::Environment;
        l.studio = StudioPreset::Dome;
        l.scale = 2.0f;
        s.lights.push_back(l);
        s.camera.from = Vec3f(0, 2, 0.01f);
        s.camera.to = Vec3f(0, 0, 0);
        s.camera.fov = 20;
        RenderResult r = render(s);
        // The head shadow (20° around the camera's direction) removes its share of cos-weighted
        // irradiance: sin²(20°).
        const float head = std::pow(std::sin(20.0f * kPi / 180), 2.0f);
        const float want = 0.6f * 2.0f * (1 - head);
        Vec3f m = test::meanRgb(r.image, 0, 0, 32, 24);
        EXPECT_NEAR(m.x, want, 0.03f * want) << toString(kind);
    }
}
