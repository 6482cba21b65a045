// Helpers shared by the sceneformat tests: parse a scene from text, mesh measurements.
#pragma once

#include "sceneformat/parser.h"
#include "tests/temp_dir.h"

#include <gtest/gtest.h>
#include <string>

namespace gpm::test {

inline const std::string kHeader = R"(version: 1
render: {integrator: pt}
materials:
  white: {type: matte, color: 0.5}
  glass: {type: dielectric, ior: 1.5}
lights:
  - {type: point, position: [0, 2, 0], power: 10}
)";

// Parses text (relative paths against tests/data); fails the test with all errors on failure.
inline SceneDesc parseOk(const std::string& text, const ParseOptions& opt = {}) {
    SceneParseResult r = parseSceneText(text, "test.yaml", GPM_TEST_DATA, opt);
    std::string all;
    for (auto& e : r.errors)
        if (!e.warning) all += e.format() + "\n";
    EXPECT_TRUE(r.ok()) << all;
    return r.scene ? *r.scene : SceneDesc{};
}

inline std::vector<SceneError> parseErrors(const std::string& text, const ParseOptions& opt = {}) {
    SceneParseResult r = parseSceneText(text, "test.yaml", GPM_TEST_DATA, opt);
    EXPECT_FALSE(r.ok());
    std::vector<SceneError> errs;
    for (auto& e : r.errors)
        if (!e.warning) errs.push_back(e);
    return errs;
}

// Signed volume of a closed mesh (positive when outward-facing).
inline double signedVolume(const MeshData& m) {
    double v = 0;
    for (auto& t : m.triangles) {
        Vec3d a(m.positions[t[0]]), b(m.positions[t[1]]), c(m.positions[t[2]]);
        v += dot(a, cross(b, c)) / 6.0;
    }
    return v;
}

inline float minY(const MeshData& m) {
    float y = 1e30f;
    for (auto& p : m.positions) y = std::min(y, p.y);
    return y;
}

} // namespace gpm::test
