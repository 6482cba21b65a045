#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, a separate clang project in build-fuzz/) and runs each one
# for a bounded time on its seed corpus, two at a time (GPM_FUZZ_JOBS); exits non-zero if any
# target crashed, hung or leaked.
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET (default 40)] [TARGET...]
# The mutation seed is fixed (GPM_FUZZ_SEED, default 1) so a run can be replayed.
# Findings (crash-*, timeout-*, leak-*, oom-*) land in build-fuzz/findings/<target>/.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-40}
shift || true
ALL=(fuzz_scene fuzz_catalog fuzz_design fuzz_mesh_obj fuzz_mesh_ply fuzz_mesh_off fuzz_mesh_stl
  fuzz_http)
if [ $# -gt 0 ]; then TARGETS=("$@"); else TARGETS=("${ALL[@]}"); fi
BUILD=${GPM_FUZZ_BUILD_DIR:-build-fuzz}

command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ not found (scripts/install_deps.sh)" >&2; exit 2; }
start=$(date +%s)
cmake -S fuzz -B "$BUILD" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DCMAKE_UNITY_BUILD=ON >/dev/null
cmake --build "$BUILD" -j2
echo "fuzz build: $(( $(date +%s) - start )) s"

# Largest input per target: scenes and requests stay small so time goes to variety, not size.
max_len() {
  case "$1" in
    fuzz_http) echo 16384 ;;
    fuzz_scene|fuzz_catalog) echo 8192 ;;
    *) echo 4096 ;;
  esac
}

# One target's bounded run; its exit status goes to $BUILD/$t.rc.
run_target() {
  local t=$1
  local seeds="fuzz/corpus/$t"
  # New inputs go to a scratch corpus in the build folder; the committed seeds stay untouched.
  local work="$BUILD/corpus/$t" findings="$BUILD/findings/$t"
  mkdir -p "$work" "$findings"
  local flags=() dirs=("$work" "$seeds")
  # The server allocates on its own threads between inputs: LSan's per-input check would blame
  # the input for those; leaks are still checked at exit.
  [ "$t" = fuzz_http ] && flags+=(-detect_leaks=0)
  # Past findings are replayed too (new inputs are written only to the first folder, $work).
  [ -d "fuzz/regressions/$t" ] && dirs+=("fuzz/regressions/$t")
  local rc=0
  # Targets clean their temp folders on exit, but not after a crash: keep them in the build dir.
  local tmp="$BUILD/tmp/$t"
  case "$tmp" in /*) ;; *) tmp="$PWD/$tmp" ;; esac # GPM_FUZZ_BUILD_DIR may be absolute
  rm -rf "$tmp" && mkdir -p "$tmp"
  TMPDIR="$tmp" \
  LSAN_OPTIONS=suppressions="$PWD/fuzz/lsan.supp" \
  ASAN_OPTIONS=abort_on_error=0:detect_stack_use_after_return=0:intercept_tls_get_addr=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$BUILD/$t" -max_total_time="$SECONDS_PER_TARGET" -seed="${GPM_FUZZ_SEED:-1}" -timeout=10 \
      -rss_limit_mb=2048 \
      -max_len="$(max_len "$t")" -print_final_stats=1 -artifact_prefix="$findings/" \
      "${flags[@]}" "${dirs[@]}" >"$BUILD/$t.log" 2>&1 || rc=$?
  echo "$rc" >"$BUILD/$t.rc"
}

for t in "${TARGETS[@]}"; do
  [ -d "fuzz/corpus/$t" ] || { echo "fuzz.sh: no seed corpus fuzz/corpus/$t" >&2; exit 2; }
done
# libFuzzer runs one input at a time: the targets run side by side, one per core (GPM_FUZZ_JOBS,
# default 2), each for its full time, so the total is about (targets / jobs) x SECONDS.
JOBS=${GPM_FUZZ_JOBS:-2}
echo "== ${#TARGETS[@]} targets, ${SECONDS_PER_TARGET} s each, ${JOBS} at a time"
running=0
for t in "${TARGETS[@]}"; do
  if [ "$running" -ge "$JOBS" ]; then wait -n || true; running=$((running - 1)); fi
  run_target "$t" &
  running=$((running + 1))
done
wait || true

failed=()
for t in "${TARGETS[@]}"; do
  rc=$(cat "$BUILD/$t.rc" 2>/dev/null || echo 99)
  echo "== $t: $(grep -aE '^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' \
    "$BUILD/$t.log" | tr '\n' ' ' || true)"
  if [ "$rc" -ne 0 ]; then
    echo "!! $t failed (exit $rc); see $BUILD/$t.log and $BUILD/findings/$t/" >&2
    # The lines before the first report too: a target's own message says why it aborted.
    grep -m5 -B3 -E 'ERROR|SUMMARY|runtime error|Test unit written' "$BUILD/$t.log" >&2 || true
    failed+=("$t")
  fi
done
echo "fuzzing: $(( $(date +%s) - start )) s in total"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz targets with findings: ${failed[*]}" >&2
  exit 1
fi
