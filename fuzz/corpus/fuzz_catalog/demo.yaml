# The README's demo: 3 cuts × 2 materials of one stone at preview size (6 items, about a minute
# in total on 2 cores).
catalog: cut-study
base: demo_base.yaml
matrix:
  stone.cut: [brilliant, emerald, pear, oval, marquise, cushion, princess, heart]
  stone.material: [diamond, cubic_zirconia]
set: {render.spp: 16}
