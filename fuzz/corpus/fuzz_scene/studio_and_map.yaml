version: 1
render: {integrator: pt, width: 8, height: 6, spp: 1}
materials:
  white: {type: matte, color: 0.5}
lights:
  - {type: studio, preset: dome, scale: 2}
  - {type: environment, file: sky.hdr, rotate: {axis: [0, 1, 0], degrees: 30}, scale: 0.5}
objects:
  - {type: sphere, material: white}
