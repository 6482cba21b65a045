// Small scenes (YAML text) and helpers shared by the photon-mapping tests.
#pragma once

#include "engine/render.h"
#include "sceneformat/parser.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace gpm::test {

inline SceneDesc parseOrDie(const std::string& yaml) {
    SceneParseResult r = parseSceneText(yaml, "test.yaml", ".");
    std::string errors;
    for (auto& e : r.errors) errors += e.format() + "\n";
    if (!r.ok()) ADD_FAILURE() << errors;
    return r.ok() ? *r.scene : SceneDesc{};
}

// The glass-sphere box, arranged so the caustic is seen directly: a box of matte 0.5 (open at
// the front), a square area light under the ceiling off to the left, a glass sphere (ior 1.5)
// floating above the floor so its caustic falls beside it. `render` is spliced into the render
// section.
inline std::string glassSphereScene(const std::string& render, float lightSize = 0.5f) {
    std::string ls = std::to_string(lightSize);
    return R"(version: 1
name: pm_glass_sphere
render: {)" +
           render + R"(}
camera: {from: [0, 1.7, 3.0], to: [0.25, 0.15, 0], up: [0, 1, 0], fov: 40}
materials:
  wall: {type: matte, color: 0.5}
  glass: {type: dielectric, ior: 1.5}
lights:
  - {type: area, center: [-0.6, 1.99, 0], size: [)" +
           ls + ", " + ls + R"(], normal: [0, -1, 0], color: 1, power: 40}
objects:
  - {type: quad, material: wall, vertices: [[-1, 0, -1], [-1, 0, 1], [1, 0, 1], [1, 0, -1]]}
  - {type: quad, material: wall, vertices: [[-1, 2, -1], [1, 2, -1], [1, 2, 1], [-1, 2, 1]]}
  - {type: quad, material: wall, vertices: [[-1, 0, -1], [1, 0, -1], [1, 2, -1], [-1, 2, -1]]}
  - {type: quad, material: wall, vertices: [[-1, 0, -1], [-1, 2, -1], [-1, 2, 1], [-1, 0, 1]]}
  - {type: quad, material: wall, vertices: [[1, 0, -1], [1, 0, 1], [1, 2, 1], [1, 2, -1]]}
  - {type: sphere, material: glass, center: [0, 0.8, 0], radius: 0.3, subdivisions: 4}
)";
}

// A glass sphere over a floor, lit by a point light: a caustic only photon mapping can render.
inline std::string pointCausticScene(const std::string& render) {
    return R"(version: 1
name: pm_point_caustic
render: {)" +
           render + R"(}
camera: {from: [0, 3, 0.01], to: [0, 0, 0], up: [0, 0, -1], fov: 40}
materials:
  floor: {type: matte, color: 0.8}
  glass: {type: dielectric, ior: 1.5}
lights:
  - {type: point, position: [1.2, 2.5, 0], color: 1, power: 50}
objects:
  - {type: quad, material: floor, vertices: [[-2, 0, -2], [-2, 0, 2], [2, 0, 2], [2, 0, -2]]}
  - {type: sphere, material: glass, center: [0, 0.8, 0], radius: 0.3, subdivisions: 4}
)";
}

// Mean of one channel-averaged image region: pixels where mask[i] is true (all when empty).
inline double meanRadiance(const std::vector<Vec3f>& px, const std::vector<char>& mask = {}) {
    double s = 0;
    size_t n = 0;
    for (size_t i = 0; i < px.size(); ++i) {
        if (!mask.empty() && !mask[i]) continue;
        s += (px[i].x + px[i].y + px[i].z) / 3.0;
        ++n;
    }
    return n ? s / double(n) : 0.0;
}

// The pixels that differ, bit for bit, between two images of one size.
inline size_t differingPixels(const Image& a, const Image& b) {
    EXPECT_EQ(a.pixels.size(), b.pixels.size());
    size_t n = 0;
    for (size_t i = 0; i < std::min(a.pixels.size(), b.pixels.size()); ++i)
        n += !(a.pixels[i] == b.pixels[i]);
    return n;
}

// The scene rendered on one thread and then on two (the images must be bit-identical).
inline std::pair<RenderResult, RenderResult> renderOnOneAndTwoThreads(SceneDesc d) {
    d.render.threads = 1;
    RenderResult one = render(d);
    d.render.threads = 2;
    return {std::move(one), render(d)};
}

// The caustic region: pixels whose caustic estimate is above a fifth of the brightest.
inline std::vector<char> causticMask(const Image& img) {
    const auto& c = img.aovs.at("caustic");
    float peak = 0;
    for (auto& p : c) peak = std::max(peak, p.y);
    std::vector<char> mask(c.size(), 0);
    for (size_t i = 0; i < c.size(); ++i) mask[i] = c[i].y > 0.2f * peak;
    return mask;
}

// The pixels within `width` pixels of the mask but outside it (the caustic's dark surround).
inline std::vector<char> ringAround(const std::vector<char>& mask, int width, int res = 64) {
    std::vector<char> ring(mask.size(), 0);
    for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x) {
            if (mask[size_t(y) * res + x]) continue;
            for (int dy = -width; dy <= width; ++dy)
                for (int dx = -width; dx <= width; ++dx) {
                    int xx = x + dx, yy = y + dy;
                    if (xx >= 0 && yy >= 0 && xx < res && yy < res && mask[size_t(yy) * res + xx])
                        ring[size_t(y) * res + x] = 1;
                }
        }
    return ring;
}

// RMSE over the masked pixels (channel-averaged squares).
inline double rmse(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b,
                   const std::vector<char>& mask) {
    double e2 = 0;
    size_t n = 0;
    for (size_t i = 0; i < a.size(); ++i)
        if (mask[i]) {
            Vec3f d = a[i] - b[i];
            e2 += (d.x * d.x + d.y * d.y + d.z * d.z) / 3.0;
            ++n;
        }
    return n ? std::sqrt(e2 / double(n)) : 0.0;
}

} // namespace gpm::test
