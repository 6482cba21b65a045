# The reference of docs/accuracy.md's progressive nearest-photon comparison on the glass sphere
# (scenes/glass_sphere.yaml): pt in passes for 5 minutes (unbiased; the caustic comes from the
# large area light). Rendered with
#   gpm render docs/accuracy/passes/glass_sphere_reference.yaml -o out/accuracy-passes --float
version: 1
name: glass_sphere_reference
render:
  integrator: pt
  width: 512
  height: 512
  spp: 16
  passes: 1000000
  time_limit: 300
  seed: 20261224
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
  # Walls face into the box (counter-clockwise seen from inside).
  - {id: floor, type: quad, material: wall, vertices: [[-1, 0, -1], [-1, 0, 1], [1, 0, 1], [1, 0, -1]]}
  - {id: ceiling, type: quad, material: wall, vertices: [[-1, 2, -1], [1, 2, -1], [1, 2, 1], [-1, 2, 1]]}
  - {id: back, type: quad, material: wall, vertices: [[-1, 0, -1], [1, 0, -1], [1, 2, -1], [-1, 2, -1]]}
  - {id: left, type: quad, material: wall, vertices: [[-1, 0, -1], [-1, 2, -1], [-1, 2, 1], [-1, 0, 1]]}
  - {id: right, type: quad, material: wall, vertices: [[1, 0, -1], [1, 0, 1], [1, 2, 1], [1, 2, -1]]}
  # 20·4^5 = 20,480 triangles.
  - {id: sphere, type: sphere, material: glass, center: [0, 0.45, 0], radius: 0.45, subdivisions: 5}
