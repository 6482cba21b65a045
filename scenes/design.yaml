# A GemCad design in a scene: designs/gpm_round.asc (a 57-facet round brilliant written for gpm)
# cut from diamond, its index taken from the design's `I` line (ior: design), on a white floor.
version: 1
name: design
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
  # n = 2.42 from the design (it gives no dispersion, so the index is constant).
  stone: {type: dielectric, ior: design}
lights:
  - {type: area, center: [1.0, 1.8, 0.5], size: [0.25, 0.25], normal: [-1.0, -1.55, -0.5], power: 20}
  - {type: environment, color: 0.06}
objects:
  # A table top just larger than the view: the environment light emits photons from a disk
  # covering the scene's bounds, so a huge floor would waste them.
  - {id: floor, type: quad, material: floor, vertices: [[-3, 0, -3.5], [-3, 0, 3], [3, 0, 3], [3, 0, -3.5]]}
  # 0.8 wide: the design's culet is 0.889 of its 2-unit width below the girdle's centre, so the
  # stone is lifted by 0.4 × 0.889 plus 0.5 mm.
  - {id: stone, type: gem, design: designs/gpm_round.asc, diameter: 0.8, material: stone, transform: [{translate: [0, 0.3562, 0]}]}
