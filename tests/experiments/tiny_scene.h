// The experiments tests' tiny scene: a glass ball on a floor under a point light (a caustic in
// a few hundred pixels), with the render settings each test wants.
#pragma once

#include <string>

namespace gpm::test {

// `render` is the scene's render map, e.g. "{integrator: pt, width: 16, height: 16, spp: 2}".
inline std::string tinyScene(const std::string& render) {
    return "version: 1\nname: tiny\nrender: " + render +
           "\n"
           "camera: {from: [0, 1, 3], to: [0, 0.3, 0], fov: 40}\n"
           "materials: {floor: {type: matte, color: 0.8}, glass: {type: dielectric, ior: 1.5}}\n"
           "lights: [{type: point, position: [0.5, 2, 0.5], power: 20}]\n"
           "objects:\n"
           "  - {id: floor, type: quad, material: floor, vertices: [[-2, 0, -2], [-2, 0, 2], "
           "[2, 0, 2], [2, 0, -2]]}\n"
           "  - {id: ball, type: sphere, material: glass, center: [0, 0.3, 0], radius: 0.3, "
           "subdivisions: 2}\n";
}

} // namespace gpm::test
