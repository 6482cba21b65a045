# The long path-traced reference of the progressive-render consistency test
# (tests/photon/progressive_consistency_test.cpp): the glass-sphere box of tests/photon/pm_scenes.h
# at 64x64. Rendered once with
#   gpm render tests/data/progressive/glass_sphere_reference.yaml -o tests/data/progressive --float
version: 1
name: glass_sphere_pt_reference
render: {integrator: pt, width: 64, height: 64, spp: 16384, max_depth: 10, seed: 11}
camera: {from: [0, 1.7, 3.0], to: [0.25, 0.15, 0], up: [0, 1, 0], fov: 40}
materials:
  wall: {type: matte, color: 0.5}
  glass: {type: dielectric, ior: 1.5}
lights:
  - {type: area, center: [-0.6, 1.99, 0], size: [0.500000, 0.500000], normal: [0, -1, 0], color: 1, power: 40}
objects:
  - {type: quad, material: wall, vertices: [[-1, 0, -1], [-1, 0, 1], [1, 0, 1], [1, 0, -1]]}
  - {type: quad, material: wall, vertices: [[-1, 2, -1], [1, 2, -1], [1, 2, 1], [-1, 2, 1]]}
  - {type: quad, material: wall, vertices: [[-1, 0, -1], [1, 0, -1], [1, 2, -1], [-1, 2, -1]]}
  - {type: quad, material: wall, vertices: [[-1, 0, -1], [-1, 2, -1], [-1, 2, 1], [-1, 0, 1]]}
  - {type: quad, material: wall, vertices: [[1, 0, -1], [1, 0, 1], [1, 2, 1], [1, 2, -1]]}
  - {type: sphere, material: glass, center: [0, 0.8, 0], radius: 0.3, subdivisions: 4}
