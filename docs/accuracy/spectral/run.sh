#!/usr/bin/env bash
# docs/accuracy.md's "Colour noise" measurements: the diamond test scene (scenes/brilliant.yaml,
# 685x490, 16 spp, 1M caustic photons) with gpm and pm, before deferred spectral transport (every
# path draws wavelengths: a gpm built from commit a86864e, GPM_BEFORE) and after it, judged by
# `gpm compare` against the adaptive pm reference of docs/accuracy/adaptive (20 minutes; make it
# with docs/accuracy/adaptive/run.sh). Then how the caustic's chroma error falls with `nearest`
# and with passes. About 6 minutes on 2 cores.
# Usage: GPM_BEFORE=/path/to/old/gpm docs/accuracy/spectral/run.sh [OUT (default out/spectral)]
set -euo pipefail
cd "$(dirname "$0")/../../.."
GPM=${GPM:-build-release/cli/gpm}
BEFORE=${GPM_BEFORE:?set GPM_BEFORE to a gpm built before deferred spectral transport}
OUT=${1:-out/spectral}
REF=${REF:-out/adaptive/brilliant_adaptive_reference.exr}
SCENE=scenes/brilliant.yaml
mkdir -p "$OUT"/{before,after,nearest,passes}
for m in gpm pm; do
  "$BEFORE" render $SCENE --integrator $m --float -o "$OUT/before/$m" >/dev/null
  "$GPM" render $SCENE --integrator $m --float -o "$OUT/after/$m" >/dev/null
done
"$GPM" compare --reference "$REF" --scene $SCENE "$OUT"/before/{gpm,pm}/brilliant.exr \
  "$OUT"/after/{gpm,pm}/brilliant.exr | tee "$OUT/before_after.md"
# The caustic's chroma error with the photons each estimate gathers (one pass) and with passes
# of 250,000 caustic photons (pm, radii shrinking).
for k in 50 100 200; do
  sed "s/nearest: 50/nearest: $k/; s/^name: brilliant/name: brilliant_k$k/" $SCENE \
    > "$OUT/nearest/brilliant_k$k.yaml"
  "$GPM" render "$OUT/nearest/brilliant_k$k.yaml" --integrator pm --float -o "$OUT/nearest" \
    >/dev/null
done
for p in 1 4 16; do
  sed "s/caustic: 1000000/caustic: 250000/; s/^name: brilliant/name: brilliant_p$p/" $SCENE \
    > "$OUT/passes/brilliant_p$p.yaml"
  "$GPM" render "$OUT/passes/brilliant_p$p.yaml" --integrator pm --passes $p --spp 4 --float \
    -o "$OUT/passes" >/dev/null
done
"$GPM" compare --reference "$REF" --scene $SCENE "$OUT"/nearest/brilliant_k{50,100,200}.exr \
  "$OUT"/passes/brilliant_p{1,4,16}.exr | tee "$OUT/nearest_passes.md"
