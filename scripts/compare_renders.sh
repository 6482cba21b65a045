#!/usr/bin/env bash
# Renders every scene in scenes/ and scenes/dissertation/ (as written: gpm), plus the brilliant and
# the glass sphere with pm and pt, with two builds of gpm, and fails unless every image is
# bit-identical (EXR pixels through `oiiotool --diff` with a zero threshold, PNG previews byte for
# byte). For refactors that must not change a pixel.
#
#   scripts/compare_renders.sh REV            # builds REV in a git worktree (build-compare/)
#   GPM_BASE_BIN=/path/to/gpm scripts/compare_renders.sh   # or compares against a given binary
#
# The new side is build-release/cli/gpm (built first). Outputs: out/compare/{base,new}/.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
OUT=out/compare
NEW_BIN=$ROOT/build-release/cli/gpm
cmake --build build-release -j2 --target gpm >/dev/null

if [ -n "${GPM_BASE_BIN:-}" ]; then
  BASE_BIN=$GPM_BASE_BIN
else
  [ $# -eq 1 ] || { echo "usage: scripts/compare_renders.sh REV (or GPM_BASE_BIN=... with no REV)" >&2; exit 2; }
  WT=$ROOT/build-compare/src
  rm -rf "$ROOT/build-compare"
  git worktree prune
  git worktree add --detach "$WT" "$1" >/dev/null
  trap 'git -C "$ROOT" worktree remove --force "$WT" >/dev/null 2>&1 || true' EXIT
  cmake -S "$WT" -B "$ROOT/build-compare/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DGPM_BUILD_TESTS=OFF -DGPM_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$ROOT/build-compare/build" -j2 --target gpm >/dev/null
  BASE_BIN=$ROOT/build-compare/build/cli/gpm
fi

rm -rf "$OUT"
mkdir -p "$OUT/base" "$OUT/new"
renders=()
for f in scenes/*.yaml scenes/dissertation/*.yaml; do
  renders+=("$f|$(basename "$f" .yaml)|")
done
for f in scenes/brilliant.yaml scenes/glass_sphere.yaml; do
  for i in pm pt; do renders+=("$f|$(basename "$f" .yaml)-$i|--integrator $i --spp 4"); done
done

failed=0
for r in "${renders[@]}"; do
  IFS='|' read -r scene name extra <<<"$r"
  for side in base new; do
    bin=$BASE_BIN
    [ $side = new ] && bin=$NEW_BIN
    # scenes/dissertation/ shares scenes/data/ with the examples (as `gpm reproduce` allows).
    # shellcheck disable=SC2086
    "$bin" render "$scene" -o "$OUT/$side/$name" --threads 2 --allow-paths scenes $extra \
      >"$OUT/$side/$name.log" 2>&1 || echo "render failed: $bin $scene ($OUT/$side/$name.log)"
  done
  stem=$(basename "$scene" .yaml)
  b=$OUT/base/$name/$stem.exr n=$OUT/new/$name/$stem.exr
  if [ -f "$b" ] && [ -f "$n" ] && oiiotool --fail 0 --failpercent 0 --warn 0 "$b" "$n" --diff >"$OUT/$name.diff" 2>&1 &&
     cmp -s "$OUT/base/$name/$stem.png" "$OUT/new/$name/$stem.png"; then
    echo "same      $name"
  else
    echo "DIFFERENT $name ($OUT/$name.diff)"
    failed=$((failed + 1))
  fi
done
echo "${#renders[@]} renders compared, $failed different"
[ $failed -eq 0 ]
