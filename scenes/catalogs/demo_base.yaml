# The base scene of the demo catalog (demo.yaml): a stone on a white floor, a key light and a soft
# environment, at preview resolution.
version: 1
name: demo
render:
  integrator: gpm
  width: 320
  height: 240
  spp: 16
  max_depth: 12
  photons: {caustic: 100000, global: 20000, nearest: 50}
camera: {from: [0, 2.2, 2.2], to: [0, 0.2, 0], up: [0, 1, 0], fov: 33}  # room for the 1.6-long marquise
materials:
  floor: {type: matte, color: 0.8}
  diamond: {type: dielectric, ior: diamond}
  cubic_zirconia: {type: dielectric, ior: cubic_zirconia}
lights:
  # A small softbox 1.6 m from the stone: close enough that many photons reach it.
  - {type: area, center: [0.8, 1.3, 0.6], size: [0.25, 0.25], normal: [-0.8, -1.3, -0.6], power: 20}
  - {type: environment, color: 0.1}
objects:
  # A table top just larger than the view: the environment light emits photons from a disk
  # covering the scene, so a huge floor would waste them.
  - {id: floor, type: quad, material: floor, vertices: [[-2.5, 0, -3], [-2.5, 0, 2.5], [2.5, 0, 2.5], [2.5, 0, -3]]}
  # Table up; lifted by the deepest of the cuts (the emerald, 0.357) so none sinks into the
  # floor (the others float 5 mm).
  - {id: stone, type: gem, cut: brilliant, diameter: 0.8, material: diamond, transform: [{translate: [0, 0.3578, 0]}]}
