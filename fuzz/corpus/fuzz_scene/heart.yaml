# A heart-shaped pink sapphire (the sapphire preset, pink by absorbing green) on a white floor.
# The generated heart's top is straight between the lobes (a convex stone has no cleft).
version: 1
name: heart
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
  pink_sapphire: {type: dielectric, ior: sapphire, absorption: [0.15, 1.0, 0.35]}
lights:
  - {type: area, center: [1.0, 1.7, 0.4], size: [0.25, 0.25], normal: [-1.0, -1.4, -0.4], power: 20}
  - {type: environment, color: [0.11, 0.1, 0.1]}
objects:
  # A table top just larger than the view: the environment light emits photons from a disk
  # covering the scene's bounds, so a huge floor would waste them.
  - {id: floor, type: quad, material: floor, vertices: [[-3, 0, -3.5], [-3, 0, 3], [3, 0, 3], [3, 0, -3.5]]}
  # Point towards the camera (+x turned to +z), lobes behind; lifted by (0.4308 + 0.01) × 0.7
  # plus 0.5 mm.
  - id: stone
    type: gem
    cut: heart
    diameter: 0.7
    material: pink_sapphire
    transform: [{rotate: {axis: [0, 1, 0], degrees: -90}}, {translate: [0, 0.3091, 0]}]
