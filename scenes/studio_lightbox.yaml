# A round brilliant diamond in a light box, as graders see a stone: white light from every
# direction but the opening the viewer looks through (the dark reflections are that opening,
# mirrored by the pavilion). The white floor is the box's tray. docs/lights.md gives the geometry.
version: 1
name: studio_lightbox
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
  diamond: {type: dielectric, ior: diamond}
lights:
  - {type: studio, preset: lightbox}
objects:
  - {id: floor, type: quad, material: floor, vertices: [[-2, 0, -2], [-2, 0, 2], [2, 0, 2], [2, 0, -2]]}
  # Table up, lifted by its pavilion depth so it stands on the floor.
  - {id: stone, type: gem, cut: brilliant, diameter: 0.8, material: diamond, transform: [{translate: [0, 0.3527, 0]}]}
