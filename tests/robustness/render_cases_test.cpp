// Hard render cases: total internal reflection traps of 10,000+ bounces, extreme IORs under a
// white furnace, scale invariance (1e-4 .. 1e4), degenerate and misplaced lights and cameras,
// empty scenes, tiny photon maps. Each case renders finite or is refused with a clear message.
#include "experiments/image_metrics.h"
#include "tests/robustness/robustness_util.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <variant>

using namespace gpm;
using gpm::test::badPixels;
using gpm::test::meanValue;
using gpm::test::parseErrors;
using gpm::test::parseScene;
using gpm::test::renderFinite;
using gpm::test::sanitized;

namespace {

std::string num(double v) {
    std::ostringstream os;
    os.precision(9);
    os << v;
    return os.str();
}

// A glass cube of edge 2 around the origin with `inside` spliced into lights/camera: with ior 4
// (critical angle 14.5°) almost every direction inside is trapped by total internal reflection.
std::string trapScene(const std::string& integrator, uint32_t maxDepth, const std::string& camera,
                      const std::string& lights, const std::string& photons = "") {
    return "version: 1\nname: trap\nrender: {integrator: " + integrator +
           ", width: 8, height: 8, spp: 1, max_depth: " + std::to_string(maxDepth) + photons +
           "}\ncamera: " + camera +
           "\nmaterials:\n  glass: {type: dielectric, ior: 4.0}\n  floor: {type: matte, color: 0.5}"
           "\nlights:\n" +
           lights +
           "objects:\n"
           "  - {type: box, material: glass, min: [-1, -1, -1], max: [1, 1, 1]}\n"
           "  - {type: quad, material: floor, vertices: [[-4, -2, -4], [-4, -2, 4], [4, -2, 4], "
           "[4, -2, -4]]}\n";
}

// A string stat ("" when absent or not a string).
std::string stopOf(const RenderStats& st, const std::string& key) {
    const RenderStats::Entry* e = st.find("photons", key);
    if (!e) return "";
    const std::string* v = std::get_if<std::string>(&e->value);
    return v ? *v : "";
}

} // namespace

TEST(TotalInternalReflection, CameraInsideAHighIorCubeWith20000BouncesIsFinite) {
    // The camera sits inside the cube, so every camera path starts trapped; max_depth 20000
    // lets paths bounce past 10,000 times.
    std::string yaml = trapScene("pt", 1000, "{from: [0.1, 0.2, 0.3], to: [1, 0.7, -0.4], fov: 60}",
                                 "  - {type: point, position: [0.2, 3, 0], color: 1, power: 30}\n");
    SceneDesc s = parseScene(yaml);
    s.render.maxDepth = 20000; // the parser caps max_depth at 1000; the engine API does not
    auto r = renderFinite(s);
    double rays = r.stats.number("counts", "rays");
    std::printf("[          ] rays traced: %.0f for %u camera paths\n", rays,
                s.render.width * s.render.height);
    // Far more than 64 x 20 rays: at least some paths were trapped for thousands of bounces.
    EXPECT_GT(rays, 64.0 * 1000);
}

// With the light inside the cube nearly every photon is trapped for all 20,000 bounces: the
// photon passes stop at their segment budget (emission counts alone never bounded them: the
// render ran for over 9 minutes) and say so in the stats, so the render ends in seconds.
TEST(TotalInternalReflection, PhotonsTrappedInAHighIorCubeEndFinite) {
    std::string yaml =
        trapScene("pm", 1000, "{from: [0, 4, 5], to: [0, 0, 0], fov: 40}",
                  "  - {type: point, position: [0.1, 0.2, 0.3], color: 1, power: 30}\n",
                  ", photons: {caustic: 500, global: 500, nearest: 20}");
    SceneDesc s = parseScene(yaml);
    s.render.maxDepth = 20000;
    auto t0 = std::chrono::steady_clock::now();
    auto r = renderFinite(s);
    double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const RenderStats& st = r.stats;
    std::printf("[          ] %.1f s; caustic: %s, %.0f emitted, %.0f stored, %.0f segments; "
                "global: %s, %.0f emitted, %.0f stored, %.0f segments\n",
                wall, stopOf(st, "caustic_stop").c_str(), st.number("photons", "caustic_emitted"),
                st.number("photons", "caustic_stored"), st.number("photons", "caustic_segments"),
                stopOf(st, "global_stop").c_str(), st.number("photons", "global_emitted"),
                st.number("photons", "global_stored"), st.number("photons", "global_segments"));
    // Bounded by work, not by time: both passes stop at their segment budget (below). The wall
    // time is printed above (2.3-4.5 s in Release here; over 9 minutes before the budget).
    EXPECT_EQ(stopOf(st, "caustic_stop"), "segment_budget");
    EXPECT_EQ(stopOf(st, "global_stop"), "segment_budget");
    EXPECT_GT(st.number("photons", "caustic_emitted"), 0);
    // Each pass stops within its budget plus one small batch of whole photons.
    EXPECT_LT(st.number("photons", "caustic_segments"), 2.0 * double(1 << 24));
    EXPECT_LT(st.number("photons", "global_segments"), 2.0 * double(1 << 24));
    int budgetWarnings = 0;
    for (const std::string& w : st.warnings())
        if (w.find("stopped at its budget") != std::string::npos) ++budgetWarnings;
    EXPECT_EQ(budgetWarnings, 2);
}

// The same trap with a bounded depth: the photon pass ends, the image is finite.
TEST(TotalInternalReflection, PhotonsTrappedAtMaxDepth40EndFinite) {
    std::string yaml =
        trapScene("pm", 40, "{from: [0, 4, 5], to: [0, 0, 0], fov: 40}",
                  "  - {type: point, position: [0.1, 0.2, 0.3], color: 1, power: 30}\n",
                  ", photons: {caustic: 500, global: 500, nearest: 20}");
    renderFinite(parseScene(yaml));
}

namespace {

// White furnace: a non-absorbing glass sphere alone under a uniform white environment. Light is
// only redirected, so every pixel is 1 (a path cut at max_depth loses energy: ≤ 1).
std::string furnace(const std::string& integrator, double ior) {
    return "version: 1\nname: furnace\nrender: {integrator: " + integrator +
           ", width: 16, height: 16, spp: 16, max_depth: 64, photons: {caustic: 2000, global: "
           "2000, "
           "nearest: 20}}\n"
           "camera: {from: [0, 0, 3], to: [0, 0, 0], fov: 30}\n"
           "materials:\n  glass: {type: dielectric, ior: " +
           num(ior) +
           "}\nlights:\n  - {type: environment, color: 1}\n"
           "objects:\n  - {type: sphere, material: glass, center: [0, 0, 0], radius: 0.6, "
           "subdivisions: 4}\n";
}

void checkFurnace(const std::string& integrator, double ior) {
    auto r = renderFinite(parseScene(furnace(integrator, ior)));
    double maxV = 0;
    for (auto& p : r.image.pixels) maxV = std::max<double>(maxV, std::max({p.x, p.y, p.z}));
    double mean = meanValue(r.image);
    std::printf("[          ] %s ior %.4f: mean %.4f max %.4f\n", integrator.c_str(), ior, mean,
                maxV);
    EXPECT_LE(mean, 1.02) << "more energy out than in";
    EXPECT_GT(mean, 0.9) << "energy lost beyond what max_depth explains";
}

} // namespace

TEST(ExtremeIor, BarelyAboveOneFurnaceIsFiniteAndConserving) {
    checkFurnace("pt", 1.0001);
}
TEST(ExtremeIor, FourFurnaceIsFiniteAndConserving) {
    checkFurnace("pt", 4.0);
}
TEST(ExtremeIor, PhotonMappingAtExtremeIorsIsFinite) {
    for (double ior : {1.0001, 4.0}) {
        auto r = renderFinite(parseScene(furnace("pm", ior)));
        EXPECT_LE(meanValue(r.image), 1.05) << "ior " << ior;
    }
}

namespace {

// The glass-sphere box with every length multiplied by `s` and the light's power by s², which
// keeps radiance (power / area) and therefore the image.
std::string scaledBox(const std::string& integrator, double s, int spp) {
    auto v = [&](double x, double y, double z) {
        return "[" + num(x * s) + ", " + num(y * s) + ", " + num(z * s) + "]";
    };
    auto quad = [&](std::array<std::array<double, 3>, 4> q) {
        std::string out = "  - {type: quad, material: wall, vertices: [";
        for (int i = 0; i < 4; ++i)
            out += (i ? ", " : "") + v(q[size_t(i)][0], q[size_t(i)][1], q[size_t(i)][2]);
        return out + "]}\n";
    };
    return "version: 1\nname: scaled\nrender: {integrator: " + integrator +
           ", width: 32, height: 32, spp: " + std::to_string(spp) +
           ", max_depth: 6, photons: {caustic: 20000, global: 20000, nearest: 40}}\n"
           "camera: {from: " +
           v(0, 1, 3.5) + ", to: " + v(0, 0.8, 0) +
           ", fov: 40}\nmaterials:\n  wall: {type: matte, color: 0.5}\n"
           "  glass: {type: dielectric, ior: 1.5}\nlights:\n  - {type: area, center: " +
           v(0, 1.99, 0) + ", size: [" + num(0.5 * s) + ", " + num(0.5 * s) +
           "], normal: [0, -1, 0], color: 1, power: " + num(40 * s * s) + "}\nobjects:\n" +
           quad({{{-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}}}) +
           quad({{{-1, 2, -1}, {1, 2, -1}, {1, 2, 1}, {-1, 2, 1}}}) +
           quad({{{-1, 0, -1}, {1, 0, -1}, {1, 2, -1}, {-1, 2, -1}}}) +
           quad({{{-1, 0, -1}, {-1, 2, -1}, {-1, 2, 1}, {-1, 0, 1}}}) +
           quad({{{1, 0, -1}, {1, 0, 1}, {1, 2, 1}, {1, 2, -1}}}) +
           "  - {type: sphere, material: glass, center: " + v(0, 0.5, 0) +
           ", radius: " + num(0.4 * s) + ", subdivisions: 3}\n";
}

void checkScales(const std::string& integrator, int spp) {
    Image ref = renderFinite(parseScene(scaledBox(integrator, 1.0, spp))).image;
    double mean = meanValue(ref);
    ASSERT_GT(mean, 0.0);
    for (double s : {1e-4, 1e4}) {
        Image img = renderFinite(parseScene(scaledBox(integrator, s, spp))).image;
        double rel = rmse(img, ref) / mean;
        std::printf("[          ] %s scale %g: rmse / mean = %.4f (means %.4f vs %.4f)\n",
                    integrator.c_str(), s, rel, meanValue(img), mean);
        // Same seeds, so only float rounding at the other scale separates the images; 0.25 is far
        // below what a leak, a lost light or a wrong photon radius would give.
        EXPECT_LT(rel, 0.25) << "scale " << s;
        EXPECT_NEAR(meanValue(img) / mean, 1.0, 0.05) << "scale " << s;
    }
}

} // namespace

TEST(Scale, PathTracerImageIsTheSameAtScales1em4And1e4) {
    checkScales("pt", sanitized() ? 4 : 8);
}
TEST(Scale, PhotonMapImageIsTheSameAtScales1em4And1e4) {
    checkScales("pm", 2);
}

// ---- lights, cameras, empty scenes ----

namespace {
const char* kFloorAndStone =
    "materials:\n  floor: {type: matte, color: 0.5}\n  glass: {type: dielectric, ior: 2.4}\n"
    "objects:\n"
    "  - {type: quad, material: floor, vertices: [[-2, 0, -2], [-2, 0, 2], [2, 0, 2], [2, 0, "
    "-2]]}\n"
    "  - {type: gem, cut: brilliant, diameter: 1, material: glass, transform: [{translate: [0, "
    "0.6, 0]}]}\n";

std::string withLights(const std::string& integrator, const std::string& camera,
                       const std::string& lights) {
    return "version: 1\nname: lights\nrender: {integrator: " + integrator +
           ", width: 16, height: 16, spp: 2, max_depth: 8, photons: {caustic: 2000, global: 2000, "
           "nearest: 20}}\ncamera: " +
           camera + "\n" + kFloorAndStone + "lights:\n" + lights;
}
const char* kOutsideCamera = "{from: [0, 2, 3], to: [0, 0.5, 0], fov: 40}";
} // namespace

TEST(Lights, ZeroAreaLightIsRejectedAtParseWithItsPath) {
    std::string errors = parseErrors(withLights(
        "pt", kOutsideCamera,
        "  - {type: area, center: [0, 2, 0], size: [0, 0.5], normal: [0, -1, 0], power: 10}\n"));
    EXPECT_NE(errors.find("lights[0].size"), std::string::npos) << errors;
    errors = parseErrors(
        withLights("pt", kOutsideCamera, "  - {type: point, position: [0, 2, 0], power: 0}\n"));
    EXPECT_NE(errors.find("lights[0].power"), std::string::npos) << errors;
}

TEST(Lights, ZeroAreaLightBuiltInCodeRendersBlackOrIsRefused) {
    // The parser refuses it; a SceneDesc built in code (the API) must still not produce NaN.
    SceneDesc s = parseScene(withLights(
        "pm", kOutsideCamera,
        "  - {type: area, center: [0, 2, 0], size: [0.5, 0.5], normal: [0, -1, 0], power: 10}\n"));
    s.lights[0].size = Vec3f(0, 0, 0);
    for (auto kind : {IntegratorKind::Pt, IntegratorKind::Pm, IntegratorKind::Gpm}) {
        s.render.integrator = kind;
        try {
            auto r = render(s);
            EXPECT_EQ(badPixels(r.image), 0u) << toString(kind);
        } catch (const std::runtime_error& e) {
            EXPECT_GT(std::string(e.what()).size(), 10u) << "a refusal says why";
        }
    }
}

TEST(Lights, PointLightInsideAStoneRendersFinite) {
    for (const char* integ : {"pt", "pm", "gpm"}) {
        SCOPED_TRACE(integ);
        auto r = renderFinite(parseScene(withLights(
            integ, kOutsideCamera, "  - {type: point, position: [0, 0.5, 0], power: 10}\n")));
        // A point light behind glass reaches the floor only as a caustic: black under pt (which
        // reports caustics as not simulated), lit under pm and gpm.
        if (std::string(integ) != "pt") {
            EXPECT_GT(meanValue(r.image), 0.0) << "light escapes the stone";
        }
    }
}

TEST(Lights, CameraInsideAStoneRendersFinite) {
    for (const char* integ : {"pt", "pm", "gpm"}) {
        SCOPED_TRACE(integ);
        renderFinite(
            parseScene(withLights(integ, "{from: [0, 0.55, 0], to: [0.3, 0, 0.2], fov: 70}",
                                  "  - {type: point, position: [1, 2, 1], power: 10}\n")));
    }
}

namespace {
// Renders or refuses with a readable message; never crashes, never NaN.
void renderOrRefuse(const std::string& yaml, const std::string& what) {
    SceneParseResult p = parseSceneText(yaml, "robustness.yaml", ".");
    if (!p.ok()) {
        ASSERT_FALSE(p.errors.empty());
        std::printf("[          ] %s refused at parse: %s\n", what.c_str(),
                    p.errors[0].format().c_str());
        return;
    }
    for (auto kind : {IntegratorKind::Pt, IntegratorKind::Pm, IntegratorKind::Gpm}) {
        SceneDesc s = *p.scene;
        s.render.integrator = kind;
        try {
            auto r = render(s);
            EXPECT_EQ(badPixels(r.image), 0u) << what << " " << toString(kind);
            EXPECT_EQ(meanValue(r.image), 0.0) << what << ": nothing lit, nothing to see";
        } catch (const std::runtime_error& e) {
            std::printf("[          ] %s refused by %s: %s\n", what.c_str(), toString(kind),
                        e.what());
            EXPECT_GT(std::string(e.what()).size(), 10u);
        }
    }
}
const char* kEmptyHead = "version: 1\nname: empty\nrender: {integrator: pt, width: 8, height: 8, "
                         "spp: 1, photons: {caustic: 100, "
                         "global: 100, nearest: 10}}\ncamera: {from: [0, 0, 3], to: [0, 0, 0]}\n";
} // namespace

TEST(EmptyScene, NoObjectsNoLightsRendersBlackOrIsRefused) {
    renderOrRefuse(std::string(kEmptyHead) + "materials: {}\nobjects: []\nlights: []\n",
                   "no objects, no lights");
}
TEST(EmptyScene, ObjectsWithoutLightsRendersBlackOrIsRefused) {
    renderOrRefuse(std::string(kEmptyHead) +
                       "materials:\n  m: {type: matte}\nlights: []\n"
                       "objects:\n  - {type: sphere, material: m, center: [0, 0, 0], radius: 1}\n",
                   "no lights");
}
TEST(EmptyScene, LightWithoutObjectsRendersBlackOrIsRefused) {
    renderOrRefuse(std::string(kEmptyHead) + "materials: {}\nobjects: []\nlights:\n"
                                             "  - {type: point, position: [0, 1, 0], power: 5}\n",
                   "no objects");
}

// ---- tiny photon maps ----

namespace {
using gpm::test::photonScene;
} // namespace

TEST(TinyPhotonMaps, OnePhotonIsFinite) {
    for (const char* integ : {"pm", "gpm"}) {
        SCOPED_TRACE(integ);
        renderFinite(parseScene(photonScene(integ, 1, 1, 50)));
    }
}
TEST(TinyPhotonMaps, ZeroGlobalPhotonsIsFiniteAndStillLit) {
    for (const char* integ : {"pm", "gpm"}) {
        SCOPED_TRACE(integ);
        auto r = renderFinite(parseScene(photonScene(integ, 2000, 0, 30)));
        EXPECT_GT(meanValue(r.image), 0.0) << "direct light does not need the global map";
    }
}
TEST(TinyPhotonMaps, NearestLargerThanTheMapIsFinite) {
    for (const char* integ : {"pm", "gpm"}) {
        SCOPED_TRACE(integ);
        auto r = renderFinite(parseScene(photonScene(integ, 40, 40, 5000)));
        EXPECT_GT(meanValue(r.image), 0.0);
    }
}
