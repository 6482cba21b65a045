# A cushion moissanite (n 2.65, more fire than diamond) on a white floor with a key light and a
# soft environment.
version: 1
name: cushion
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
  moissanite: {type: dielectric, ior: moissanite}
lights:
  - {type: area, center: [-0.9, 1.6, 0.7], size: [0.3, 0.3], normal: [0.9, -1.4, -0.7], power: 20}
  - {type: environment, color: 0.1}
objects:
  # A table top just larger than the view: the environment light emits photons from a disk
  # covering the scene's bounds, so a huge floor would waste them.
  - {id: floor, type: quad, material: floor, vertices: [[-3, 0, -3.5], [-3, 0, 3], [3, 0, 3], [3, 0, -3.5]]}
  # Square (ratio 1), turned 30°; lifted by (0.4308 + 0.01) × 0.7 plus 0.5 mm.
  - id: stone
    type: gem
    cut: cushion
    diameter: 0.7
    material: moissanite
    transform: [{rotate: {axis: [0, 1, 0], degrees: 30}}, {translate: [0, 0.3091, 0]}]
