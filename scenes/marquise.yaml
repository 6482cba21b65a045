# A marquise ruby (ratio 2: corundum's index, the sapphire preset, red by absorbing green and
# blue) on a white floor under a warm key light.
version: 1
name: marquise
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
  ruby: {type: dielectric, ior: sapphire, absorption: [0.1, 1.6, 1.1]}
lights:
  - {type: area, center: [1.0, 1.7, 0.4], size: [0.25, 0.25], normal: [-1.0, -1.4, -0.4], temperature: 4500, power: 20}
  - {type: environment, color: [0.1, 0.1, 0.11]}
objects:
  # A table top just larger than the view: the environment light emits photons from a disk
  # covering the scene's bounds, so a huge floor would waste them.
  - {id: floor, type: quad, material: floor, vertices: [[-3, 0, -3.5], [-3, 0, 3], [3, 0, 3], [3, 0, -3.5]]}
  # 0.55 wide and 1.1 long, turned 25° so both points are in view; lifted by
  # (0.4308 + 0.01) × 0.55 plus 0.5 mm.
  - id: stone
    type: gem
    cut: marquise
    diameter: 0.55
    ratio: 2.0
    material: ruby
    transform: [{rotate: {axis: [0, 1, 0], degrees: -25}}, {translate: [0, 0.2429, 0]}]
