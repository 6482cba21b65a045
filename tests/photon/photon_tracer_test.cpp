// The photon pass: Russian roulette is unbiased (stored flux in a closed box against the analytic
// geometric series), maps are identical for 1 and 2 threads, histories are well formed, maps
// reach their targets at a photon boundary.
#include "engine/photon_map/photon_tracer.h"
#include "engine/scene/scene.h"
#include "pm_scenes.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <cstring>

using namespace gpm;
using namespace gpm::test;

namespace {

// A closed box (matte, albedo `albedo`) around a point light: every photon hits a wall.
std::string closedBox(const std::string& albedo, const std::string& spectral = "off") {
    return R"(version: 1
render: {integrator: pm, width: 8, height: 8, spectral: )" +
           spectral + R"(}
camera: {from: [0, 1, 0.5], to: [0, 1, 0], up: [0, 1, 0], fov: 40}
materials:
  wall: {type: matte, color: )" +
           albedo + R"(}
lights:
  - {type: point, position: [0.2, 1.3, -0.1], color: [1, 0.8, 0.6], power: 10}
objects:
  - {type: box, min: [-1, 0, -1], max: [1, 2, 1], material: wall}
)";
}

Vec3d storedFlux(const PhotonMapData& m) {
    Vec3d s(0, 0, 0);
    for (const Photon& p : m.photons) s += Vec3d(p.relativePower());
    return s * double(m.powerScale);
}

struct Traced {
    std::unique_ptr<SceneDesc> desc; // the Scene keeps a reference: must not move
    std::unique_ptr<Scene> scene;
    PhotonPassResult pass;
};

Traced trace(const std::string& yaml, const PhotonTracerSettings& st, int threads = 0,
             bool spectral = false) {
    Traced t;
    t.desc = std::make_unique<SceneDesc>(parseOrDie(yaml));
    SpectralContext sc;
    sc.mode = spectral ? ColorMode::Spectral : ColorMode::Rgb;
    auto run = [&] {
        t.scene = std::make_unique<Scene>(*t.desc, sc);
        t.pass = tracePhotons(*t.scene, st, RenderControl{});
    };
    if (threads > 0)
        tbb::task_arena(threads).execute(run);
    else
        run();
    return t;
}

// Σ_{k=from}^{to-1} ρ^k
double series(double rho, int from, int to) {
    double s = 0;
    for (int k = from; k < to; ++k) s += std::pow(rho, k);
    return s;
}

} // namespace

TEST(PhotonTracer, RussianRouletteIsUnbiasedInAClosedBox) {
    for (GlobalMapContent content : {GlobalMapContent::All, GlobalMapContent::IndirectOnly}) {
        PhotonTracerSettings st;
        st.globalTarget = 200000;
        st.globalContent = content;
        st.maxDepth = 10;
        Traced t = trace(closedBox("0.5"), st);
        const Vec3f flux = t.scene->lights()[0].fluxRgb();
        // Arrivals at bounce k (0-based) carry Φ ρ^k; IndirectOnly drops the first (direct).
        double factor = series(0.5, content == GlobalMapContent::All ? 0 : 1, 10);
        Vec3d got = storedFlux(t.pass.global);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(got[c] / (double(flux[c]) * factor), 1.0, 0.01) << "channel " << c;
        EXPECT_TRUE(t.pass.global.complete);
        EXPECT_GE(t.pass.global.photons.size(), st.globalTarget);
        EXPECT_LT(t.pass.global.photons.size(), st.globalTarget + st.maxDepth);
        EXPECT_EQ(t.pass.caustic.photons.size(), 0u); // nothing specular
    }
}

TEST(PhotonTracer, RussianRouletteWithColouredAlbedo) {
    // Survival by the mean albedo (0.5); each channel must still follow its own series.
    PhotonTracerSettings st;
    st.globalTarget = 300000;
    st.globalContent = GlobalMapContent::All;
    st.maxDepth = 8;
    Traced t = trace(closedBox("[0.8, 0.5, 0.2]"), st);
    const Vec3f flux = t.scene->lights()[0].fluxRgb();
    Vec3d got = storedFlux(t.pass.global);
    const double rho[3] = {0.8, 0.5, 0.2};
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(got[c] / (double(flux[c]) * series(rho[c], 0, 8)), 1.0, 0.015)
            << "channel " << c;
}

TEST(PhotonTracer, PhotonsStayRgbWithoutDispersionInSpectralMode) {
    // Spectral mode, but nothing dispersive: no photon commits to wavelengths (so none carries
    // colour noise), and the flux follows the analytic series for the coloured light.
    PhotonTracerSettings st;
    st.globalTarget = 200000;
    st.globalContent = GlobalMapContent::All;
    st.maxDepth = 10;
    Traced t = trace(closedBox("0.5", "on"), st, 0, true);
    const Vec3f flux = t.scene->lights()[0].fluxRgb();
    Vec3d got = storedFlux(t.pass.global);
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(got[c] / (double(flux[c]) * series(0.5, 0, 10)), 1.0, 0.015) << "channel " << c;
    for (const Photon& p : t.pass.global.photons) ASSERT_FALSE(p.flags & kPhotonSpectral);
    EXPECT_EQ(t.pass.spectralPhotons, 0u);
}

TEST(PhotonTracer, MapsAreIdenticalForOneAndTwoThreads) {
    PhotonTracerSettings st;
    st.causticTarget = 20000;
    st.globalTarget = 20000;
    st.recordHistories = true;
    st.batchSize = 4096;
    std::string yaml = glassSphereScene("integrator: pm");
    Traced a = trace(yaml, st, 1), b = trace(yaml, st, 2);
    for (auto [ma, mb] :
         {std::pair{&a.pass.caustic, &b.pass.caustic}, std::pair{&a.pass.global, &b.pass.global}}) {
        ASSERT_EQ(ma->photons.size(), mb->photons.size());
        ASSERT_GT(ma->photons.size(), 0u);
        EXPECT_EQ(0, std::memcmp(ma->photons.data(), mb->photons.data(),
                                 ma->photons.size() * sizeof(Photon)));
        EXPECT_EQ(ma->histories.ids, mb->histories.ids);
        EXPECT_EQ(ma->histories.offsets, mb->histories.offsets);
        EXPECT_EQ(ma->emitted, mb->emitted);
    }
    // A different batch size gives the same maps too (the cut is at a photon boundary).
    st.batchSize = 1u << 16;
    Traced c = trace(yaml, st, 2);
    ASSERT_EQ(c.pass.caustic.photons.size(), a.pass.caustic.photons.size());
    EXPECT_EQ(0, std::memcmp(c.pass.caustic.photons.data(), a.pass.caustic.photons.data(),
                             a.pass.caustic.photons.size() * sizeof(Photon)));
    EXPECT_EQ(c.pass.caustic.emitted, a.pass.caustic.emitted);
}

TEST(PhotonTracer, HistoriesAreWellFormed) {
    PhotonTracerSettings st;
    st.causticTarget = 5000;
    st.globalTarget = 5000;
    st.recordHistories = true;
    Traced t = trace(glassSphereScene("integrator: pm"), st);
    const uint32_t facets = t.scene->facetCount();
    for (const PhotonMapData* m : {&t.pass.caustic, &t.pass.global}) {
        ASSERT_EQ(m->histories.size(), m->photons.size());
        for (size_t i = 0; i < m->photons.size(); ++i) {
            const Photon& p = m->photons[i];
            EXPECT_EQ(p.index, i);
            ASSERT_GE(m->histories.length(i), 2u);
            EXPECT_EQ(m->histories.light(i), 0u);
            EXPECT_EQ(m->histories.receiver(i), p.facet);
            for (const uint32_t* f = m->histories.begin(i) + 1; f != m->histories.end(i); ++f)
                EXPECT_LT(*f, facets);
            // history = light + one facet per surface interaction up to the deposit
            EXPECT_EQ(m->histories.length(i), size_t(p.depth()) + 2);
        }
    }
    // Caustic photons took at least one specular bounce, and carry the caustic flag.
    for (const Photon& p : t.pass.caustic.photons) {
        EXPECT_GE(p.depth(), 1);
        EXPECT_TRUE(p.flags & kPhotonCaustic);
    }
    // Indirect-only global photons took at least one bounce before the deposit.
    for (const Photon& p : t.pass.global.photons) EXPECT_GE(p.depth(), 1);
}

TEST(PhotonTracer, NoSpecularMeansNoCausticPhotons) {
    PhotonTracerSettings st;
    st.causticTarget = 1000;
    st.globalTarget = 1000;
    Traced t = trace(closedBox("0.5"), st);
    EXPECT_EQ(t.pass.caustic.photons.size(), 0u);
    EXPECT_EQ(t.pass.global.photons.size() >= 1000, true);
}

TEST(PhotonTracer, TargetedCausticEmissionIsUnbiased) {
    // The caustic map's total flux with emission aimed at the specular objects equals the one
    // from plain power-proportional emission, for every light type (two glass spheres, so the
    // target mixture pdf with overlapping cones is exercised too).
    const char* lights[] = {
        "{type: area, center: [0.3, 2.0, 0.2], size: [0.6, 0.4], normal: [-0.2, -1, 0], power: 20}",
        "{type: point, position: [0.8, 2.0, 0.1], power: 20}",
        "{type: spot, position: [0.1, 2.2, 0], direction: [0, -1, 0.1], angle: 20, power: 20}",
        "{type: environment, color: 0.5}"};
    for (const char* light : lights) {
        std::string yaml = std::string(R"(version: 1
render: {integrator: pm}
camera: {from: [0, 3, 3], to: [0, 0, 0]}
materials: {floor: {type: matte, color: 0.7}, glass: {type: dielectric, ior: 1.5}}
lights: [)") + light + R"(]
objects:
  - {type: quad, material: floor, vertices: [[-2, 0, -2], [-2, 0, 2], [2, 0, 2], [2, 0, -2]]}
  - {type: sphere, material: glass, center: [0, 0.8, 0], radius: 0.3, subdivisions: 3}
  - {type: sphere, material: glass, center: [0.35, 0.6, 0.1], radius: 0.2, subdivisions: 3}
)";
        PhotonTracerSettings st;
        st.causticTarget = 30000;
        st.maxDepth = 10;
        Traced targeted = trace(yaml, st);
        st.targetCaustics = false;
        Traced plain = trace(yaml, st);
        Vec3d a = storedFlux(targeted.pass.caustic), b = storedFlux(plain.pass.caustic);
        ASSERT_GT(b.y, 0) << light;
        EXPECT_NEAR(a.y / b.y, 1.0, 0.03) << light;
        // Aiming pays (the spot's cone already points at the targets: about even there).
        EXPECT_LT(double(targeted.pass.caustic.emitted), 1.01 * double(plain.pass.caustic.emitted))
            << light;
        std::printf("%-12.12s caustic flux targeted %.5f plain %.5f, emitted %llu vs %llu\n",
                    light + 7, a.y, b.y, (unsigned long long)targeted.pass.caustic.emitted,
                    (unsigned long long)plain.pass.caustic.emitted);
    }
}

TEST(PhotonTracer, CausticPhotonsAimedAtAConvexStoneAllMeetIt) {
    // A tilted round brilliant (closed and convex: aimed at facet by facet) on a floor, under an
    // area light and a point light. Every traced caustic-pass photon's first segment meets the
    // stone, and the caustic flux equals plain emission's.
    const std::string yaml = R"(version: 1
render: {integrator: pm}
camera: {from: [0, 3, 3], to: [0, 0, 0]}
materials: {floor: {type: matte, color: 0.7}, glass: {type: dielectric, ior: 2.0}}
lights:
  - {type: area, center: [1.0, 1.8, 0.5], size: [0.4, 0.3], normal: [-1.0, -1.55, -0.5], power: 20}
  - {type: point, position: [-0.6, 1.5, 0.4], power: 10}
objects:
  - {type: quad, material: floor, vertices: [[-3, 0, -3], [-3, 0, 3], [3, 0, 3], [3, 0, -3]]}
  - {type: gem, cut: brilliant, diameter: 1.0, material: glass,
     transform: [{rotate: {axis: [1, 0, 0], degrees: 20}}, {translate: [0, 0.42, 0]}]}
)";
    PhotonTracerSettings st; // no global map: every traced photon is the caustic pass's
    st.causticTarget = 40000;
    st.maxDepth = 12;
    st.recordRaysEvery = 3;
    Traced aimed = trace(yaml, st);
    ASSERT_NE(aimed.scene->convexSolid(1), nullptr) << "the brilliant is a convex solid";
    size_t traced = 0, hitStone = 0;
    for (size_t i = 0; i < aimed.pass.recordedRays.size(); ++i) {
        if (aimed.pass.recordedDepths[i] != 0) continue;
        Hit h;
        ++traced;
        hitStone += aimed.scene->intersect(aimed.pass.recordedRays[i], h) && h.object == 1;
    }
    ASSERT_GT(traced, 1000u);
    EXPECT_GE(double(hitStone), 0.999 * double(traced));
    st.recordRaysEvery = 0;
    st.targetCaustics = false;
    Traced plain = trace(yaml, st);
    Vec3d a = storedFlux(aimed.pass.caustic), b = storedFlux(plain.pass.caustic);
    ASSERT_GT(b.y, 0);
    EXPECT_NEAR(a.y / b.y, 1.0, 0.03);
    std::printf("first segments meeting the stone: %zu of %zu; caustic flux aimed %.5f plain "
                "%.5f, emitted %llu vs %llu\n",
                hitStone, traced, a.y, b.y, (unsigned long long)aimed.pass.caustic.emitted,
                (unsigned long long)plain.pass.caustic.emitted);
}
