# The eight cuts (round brilliant, emerald, pear, oval, marquise, cushion, princess, heart) in
# three materials: diamond (n 2.42, dispersion 0.044), cubic zirconia (n 2.16, 0.060) and sapphire
# (n 1.77, 0.018). 24 items.
# `gpm catalog scenes/catalogs/cuts.yaml -o out/cuts/` (add --scale 0.5 for a quick look).
catalog: cuts
base: cuts_base.yaml
matrix:
  stone.cut: [brilliant, emerald, pear, oval, marquise, cushion, princess, heart]
  stone.material: [diamond, cubic_zirconia, sapphire]
