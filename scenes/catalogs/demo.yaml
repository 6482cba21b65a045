# The README's demo: the 8 cuts in diamond, one stone at preview size (8 items, 40 s in total
# on 2 cores when measured).
catalog: cut-study
base: demo_base.yaml
matrix:
  stone.cut: [brilliant, emerald, pear, oval, marquise, cushion, princess, heart]
  stone.material: [diamond]
set: {render.spp: 16}
