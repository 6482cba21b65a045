# An emerald-cut sapphire under an even white dome, with the dark cap of the viewer's head
# around the view direction: the soft, even light in which a step cut's "hall of mirrors"
# shows. docs/lights.md gives the geometry.
version: 1
name: studio_dome
render:
  integrator: gpm
  width: 640
  height: 480
  spp: 16
  max_depth: 16
  photons: {caustic: 500000, global: 10000, nearest: 50}
camera: {from: [0, 2.0, 2.0], to: [0, 0.25, 0], up: [0, 1, 0], fov: 22}
materials:
  floor: {type: matte, color: 0.8}
  sapphire: {type: dielectric, ior: sapphire, absorption: [1.5, 0.7, 0.1]}
lights:
  - {type: studio, preset: dome}
objects:
  - {id: floor, type: quad, material: floor, vertices: [[-2, 0, -2], [-2, 0, 2], [2, 0, 2], [2, 0, -2]]}
  # Table up, lifted by its pavilion depth so it stands on the floor.
  - {id: stone, type: gem, cut: emerald, diameter: 0.8, ratio: 1.5, material: sapphire, transform: [{translate: [0, 0.3572, 0]}]}
