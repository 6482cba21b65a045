#!/usr/bin/env bash
# docs/accuracy.md's adaptive-sampling study: an adaptive pm reference of the diamond test scene
# (20 minutes), then pt, pm and gpm with and without adaptive sampling at 10, 20 and 40 s, and the
# heat map of where pm's adaptive samples went by 20 s. About 27 minutes on 2 cores.
# Usage: docs/accuracy/adaptive/run.sh [OUT (default out/adaptive)]; set SKIP_REFERENCE=1 to
# reuse the reference already in OUT.
set -euo pipefail
cd "$(dirname "$0")/../../.."
GPM=${GPM:-build-release/cli/gpm}
OUT=${1:-out/adaptive}
A=docs/accuracy/adaptive
mkdir -p "$OUT"
if [ "${SKIP_REFERENCE:-0}" != 1 ]; then
  "$GPM" render $A/brilliant_reference.yaml -o "$OUT" --float
fi
REF="$OUT/brilliant_adaptive_reference.exr"
# One progressive render per method, read at seconds of passes: per pass pt 4 spp; pm and gpm
# 100,000 caustic photons (the scene's ratio of global ones) at 4 spp. "+adaptive" turns
# render.adaptive on; the plain methods sample uniformly.
"$GPM" study scenes/brilliant.yaml --budget-mode seconds --budgets 10,20,40 \
  --methods pt,pt+adaptive,pm,pm+adaptive,gpm,gpm+adaptive --photons 100000 --photon-spp 4 \
  --pt-spp 4 --reference "$REF" -o "$OUT/brilliant"
"$GPM" study scenes/brilliant.yaml --budget-mode seconds --budgets 20 --methods pm+adaptive \
  --photons 100000 --photon-spp 4 --reference "$REF" -o "$OUT/map"
cp "$OUT/brilliant/study.md" $A/brilliant_study.md
cp "$OUT/brilliant/study.csv" $A/brilliant_study.csv
cp "$OUT/brilliant/study_rmse.png" $A/brilliant_rmse.png
cp "$OUT/brilliant/study_caustic_rmse.png" $A/brilliant_caustic_rmse.png
cp "$OUT/map/pm+adaptive.samples.png" $A/brilliant_pm_samples.png
cp "$OUT/brilliant_adaptive_reference.stats.md" $A/brilliant_reference.stats.md
