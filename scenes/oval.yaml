# An oval diamond (ratio 1.4) on a white floor under a small softbox and a soft environment.
version: 1
name: oval
render:
  integrator: gpm
  width: 640
  height: 480
  spp: 16
  max_depth: 16
  photons: {caustic: 500000, global: 100000, nearest: 50}
camera: {from: [0, 2.0, 2.2], to: [0, 0.2, 0], up: [0, 1, 0], fov: 30}
materials:
  floor: {type: matte, color: 0.8}
  diamond: {type: dielectric, ior: diamond}
lights:
  - {type: area, center: [1.0, 1.7, 0.5], size: [0.25, 0.25], normal: [-1.0, -1.5, -0.5], power: 20}
  - {type: environment, color: 0.08}
objects:
  # A table top just larger than the view: the environment light emits photons from a disk
  # covering the scene's bounds, so a huge floor would waste them.
  - {id: floor, type: quad, material: floor, vertices: [[-3, 0, -3.5], [-3, 0, 3], [3, 0, 3], [3, 0, -3.5]]}
  # Table up, long axis turned 20° from x; lifted by the pavilion depth and half the girdle
  # ((0.4308 + 0.01) × 0.7, plus 0.5 mm) so the culet rests on the floor.
  - id: stone
    type: gem
    cut: oval
    diameter: 0.7
    ratio: 1.4
    material: diamond
    transform: [{rotate: {axis: [0, 1, 0], degrees: -20}}, {translate: [0, 0.3091, 0]}]
