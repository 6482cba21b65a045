#!/usr/bin/env bash
# docs/accuracy.md's progressive study: the references, then error against wall time for pt, pm
# and gpm on the diamond test scene at 5-80 s, and pm against gpm at 50 and 200 nearest photons on
# the diamond and the glass sphere. About 40 minutes on 2 cores (the references take 25).
# Usage: docs/accuracy/passes/run.sh [OUT (default out/accuracy-passes)]; set SKIP_REFERENCES=1
# to reuse references already in OUT.
set -euo pipefail
cd "$(dirname "$0")/../../.."
GPM=${GPM:-build-release/cli/gpm}
OUT=${1:-out/accuracy-passes}
P=docs/accuracy/passes
mkdir -p "$OUT"
if [ "${SKIP_REFERENCES:-0}" != 1 ]; then
  "$GPM" render $P/brilliant_reference.yaml -o "$OUT" --float
  "$GPM" render $P/glass_sphere_reference.yaml -o "$OUT" --float
fi
# One progressive render per method, read at seconds of passes: per pass pt 2 spp; pm and gpm
# 100,000 caustic photons (the scene's ratio of global ones) at 2 spp.
"$GPM" study scenes/brilliant.yaml --budget-mode seconds --budgets 5,10,20,40,80 \
  --methods pt,pm,gpm --photons 100000 --photon-spp 2 --pt-spp 2 \
  --reference "$OUT/brilliant_reference.exr" -o "$OUT/brilliant"
"$GPM" study $P/brilliant_k200.yaml --budget-mode seconds --budgets 10,20,40 \
  --methods pm,gpm --photons 100000 --photon-spp 2 \
  --reference "$OUT/brilliant_reference.exr" -o "$OUT/brilliant_k200"
"$GPM" study scenes/glass_sphere.yaml --budget-mode seconds --budgets 5,10,20,40 \
  --methods pt,pm,gpm --photons 25000 --photon-spp 2 --pt-spp 2 --caustic-focus \
  --reference "$OUT/glass_sphere_reference.exr" -o "$OUT/sphere"
"$GPM" study $P/glass_sphere_k200.yaml --budget-mode seconds --budgets 10,20,40 \
  --methods pm,gpm --photons 25000 --photon-spp 2 --caustic-focus \
  --reference "$OUT/glass_sphere_reference.exr" -o "$OUT/sphere_k200"
