version: 1
render:
  integrator: pm
  photons: {pixel_reuse: 1.5}
