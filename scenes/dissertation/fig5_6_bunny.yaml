# Fig. 5.6: the glass bunny (69,451 faces, scenes/data/bunny.ply: render with
# --allow-paths scenes/data; `gpm reproduce` passes it) in the box of fig. 5.1; the LOD curve is
# grouping.caustic_lod_csv in its stats. bunny.ply is wound inward (signed volume < 0) and the
# engine takes windings as outward, so until the file is reversed this bunny renders as air in
# glass (docs/gpm.md decision 7 measures both).
version: 1
name: fig5_6_bunny
render:
  integrator: gpm
  width: 512
  height: 512
  spp: 16
  max_depth: 10
  photons: {caustic: 100000, global: 100000, nearest: 50}
  grouping: {min_photons: 3, valid_fraction: 0.9, simplify_step: 0.05, boundary_m: 1.25, maps: [caustic]}
camera: {from: [0, 1, 3.9], to: [0, 1, 0], up: [0, 1, 0], fov: 38}
materials:
  wall: {type: matte, color: 0.5}
  glass: {type: dielectric, ior: 1.5}
lights:
  - {type: area, center: [0, 1.99, 0], size: [0.5, 0.5], normal: [0, -1, 0], color: 1, power: 40}
objects:
  - {id: floor, type: quad, material: wall, vertices: [[-1, 0, -1], [-1, 0, 1], [1, 0, 1], [1, 0, -1]]}
  - {id: ceiling, type: quad, material: wall, vertices: [[-1, 2, -1], [1, 2, -1], [1, 2, 1], [-1, 2, 1]]}
  - {id: back, type: quad, material: wall, vertices: [[-1, 0, -1], [1, 0, -1], [1, 2, -1], [-1, 2, -1]]}
  - {id: left, type: quad, material: wall, vertices: [[-1, 0, -1], [-1, 2, -1], [-1, 2, 1], [-1, 0, 1]]}
  - {id: right, type: quad, material: wall, vertices: [[1, 0, -1], [1, 0, 1], [1, 2, 1], [1, 2, -1]]}
  # The Stanford bunny is 0.155 tall with its feet at y = 0.033: centred, on the floor, scale 6.
  - {id: bunny, type: mesh, file: ../data/bunny.ply, material: glass, transform: [{translate: [0.0168, -0.0329874, 0.0015]}, {scale: 6}]}
