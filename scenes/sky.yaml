# A round brilliant diamond outdoors: lit only by an HDR environment map (data/sky.hdr, made by
# scripts/make_sky_hdr.py: a blue sky, a warm sun at 40° elevation, a dull ground), turned so the
# sun stands behind the viewer's left shoulder. The map is importance sampled for next-event
# estimation and emits the photons of the sun's caustic.
version: 1
name: sky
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
  - {type: environment, file: data/sky.hdr, rotate: {axis: [0, 1, 0], degrees: 160}, scale: 0.5}
objects:
  - {id: floor, type: quad, material: floor, vertices: [[-2, 0, -2], [-2, 0, 2], [2, 0, 2], [2, 0, -2]]}
  - {id: stone, type: gem, cut: brilliant, diameter: 0.8, material: diamond, transform: [{translate: [0, 0.3527, 0]}]}
