# The reference of docs/accuracy.md's adaptive-sampling study: the diamond test scene (scenes/brilliant.yaml)
# rendered by pm in adaptive passes for 20 minutes (photon radii shrinking: consistent; camera
# samples where the error is, so the highlights that hold the error are sharper). Rendered with
#   gpm render docs/accuracy/adaptive/brilliant_reference.yaml -o out/adaptive --float
version: 1
name: brilliant_adaptive_reference
render:
  integrator: pm
  width: 685
  height: 490
  spp: 4
  passes: 1000000
  time_limit: 1200
  seed: 20261225
  adaptive: true
  aovs: [caustic]
  max_depth: 16
  spectral: auto
  photons: {caustic: 250000, global: 25000, nearest: 50}
  grouping: {min_photons: 3, valid_fraction: 0.9, simplify_step: 0.05, boundary_m: 1.25}
camera: {from: [0, 2.0, 2.4], to: [0, 0.25, 0], up: [0, 1, 0], fov: 30}
materials:
  floor: {type: matte, color: 0.8}
  diamond: {type: dielectric, ior: diamond}
lights:
  # A 0.25 m square, about 2 m away, up and to the right, aimed at the stone.
  - {type: area, center: [1.0, 1.8, 0.5], size: [0.25, 0.25], normal: [-1.0, -1.55, -0.5], color: 1, power: 20}
  - {type: environment, color: 0.03}
objects:
  # A table top just larger than the view: the environment light emits photons from a disk
  # covering the scene's bounds, so a huge floor would waste them.
  - id: floor
    type: quad
    vertices: [[-3, 0, -3.5], [-3, 0, 3], [3, 0, 3], [3, 0, -3.5]]
    material: floor
  # Girdle at y = 0 in the stone's frame; tilted 20° about x, then lifted so the culet (the
  # lowest point) rests on the floor.
  - id: stone
    type: gem
    cut: brilliant
    diameter: 1.0
    proportions: {table: 0.56, crown_angle: 34.5, pavilion_angle: 40.75, girdle: 0.02}
    material: diamond
    transform: [{rotate: {axis: [1, 0, 0], degrees: 20}}, {translate: [0, 0.4148, 0]}]
