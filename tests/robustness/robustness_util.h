// Helpers shared by the robustness tests: parsing YAML scenes, finiteness checks on images, and
// smaller workloads under sanitizers (GPM_SANITIZED=1).
#pragma once

#include "engine/render.h"
#include "sceneformat/parser.h"

#include "tests/test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace gpm::test {

// A floor under a point light with a glass ball: a small photon-mapping scene.
inline std::string photonScene(const std::string& integrator, uint64_t caustic, uint64_t global,
                               uint32_t nearest, const std::string& name = "photons") {
    return "version: 1\nname: " + name + "\nrender: {integrator: " + integrator +
           ", width: 16, height: 16, spp: 1, max_depth: 6, photons: {caustic: " +
           std::to_string(caustic) + ", global: " + std::to_string(global) +
           ", nearest: " + std::to_string(nearest) + "}}\n" +
           "camera: {from: [0, 3, 0.01], to: [0, 0, 0], up: [0, 0, -1], fov: 40}\n"
           "materials:\n  floor: {type: matte, color: 0.8}\n  glass: {type: dielectric, ior: 1.5}\n"
           "lights:\n  - {type: point, position: [0.5, 2.5, 0], power: 50}\n"
           "objects:\n"
           "  - {type: quad, material: floor, vertices: [[-2, 0, -2], [-2, 0, 2], [2, 0, 2], [2, "
           "0, -2]]}\n"
           "  - {type: sphere, material: glass, center: [0, 0.8, 0], radius: 0.3, subdivisions: "
           "2}\n";
}

// The parsed scene; records a test failure with the parser's messages when it does not parse.
inline SceneDesc parseScene(const std::string& yaml, const std::string& dir = ".") {
    SceneParseResult r = parseSceneText(yaml, "robustness.yaml", dir);
    std::string errors;
    for (auto& e : r.errors) errors += e.format() + "\n";
    EXPECT_TRUE(r.ok()) << errors;
    return r.ok() ? *r.scene : SceneDesc{};
}

// The parser's messages joined, empty when the scene parses.
inline std::string parseErrors(const std::string& yaml, const std::string& dir = ".") {
    SceneParseResult r = parseSceneText(yaml, "robustness.yaml", dir);
    std::string errors;
    for (auto& e : r.errors) errors += e.format() + "\n";
    return errors;
}

// Pixels of the colour layer that are NaN, infinite or negative.
inline size_t badPixels(const Image& img) {
    size_t bad = 0;
    for (const Vec3f& p : img.pixels)
        for (float c : {p.x, p.y, p.z})
            if (!std::isfinite(c) || c < 0) ++bad;
    return bad;
}

inline double meanValue(const Image& img) {
    double s = 0;
    for (const Vec3f& p : img.pixels) s += (double(p.x) + p.y + p.z) / 3.0;
    return img.pixels.empty() ? 0 : s / double(img.pixels.size());
}

// Renders and checks the image is complete and finite; returns the result.
inline RenderResult renderFinite(const SceneDesc& s) {
    RenderResult r = render(s);
    EXPECT_EQ(r.image.width, int(s.render.width));
    EXPECT_EQ(r.image.height, int(s.render.height));
    EXPECT_EQ(badPixels(r.image), 0u) << "NaN, Inf or negative pixels reached the image";
    return r;
}

} // namespace gpm::test
