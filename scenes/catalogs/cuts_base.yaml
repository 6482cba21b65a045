# The base scene of cuts.yaml: one stone on a white table under a small softbox and a soft
# environment (the demo's studio), with the three stone materials defined.
version: 1
name: cuts
render:
  integrator: gpm
  width: 480
  height: 360
  spp: 16
  max_depth: 12
  photons: {caustic: 200000, global: 20000, nearest: 50}
camera: {from: [0, 2.2, 2.2], to: [0, 0.2, 0], up: [0, 1, 0], fov: 33}  # room for the 1.6-long marquise
materials:
  floor: {type: matte, color: 0.8}
  diamond: {type: dielectric, ior: diamond}
  cubic_zirconia: {type: dielectric, ior: cubic_zirconia}
  sapphire: {type: dielectric, ior: sapphire}
lights:
  - {type: area, center: [0.8, 1.3, 0.6], size: [0.25, 0.25], normal: [-0.8, -1.3, -0.6], power: 20}
  - {type: environment, color: 0.1}
objects:
  - {id: floor, type: quad, material: floor, vertices: [[-2.5, 0, -3], [-2.5, 0, 2.5], [2.5, 0, 2.5], [2.5, 0, -3]]}
  # Table up, lifted by the deepest of the cuts (the emerald) so none sinks into the floor.
  - {id: stone, type: gem, cut: brilliant, diameter: 0.8, material: diamond, transform: [{translate: [0, 0.3578, 0]}]}
