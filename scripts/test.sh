#!/usr/bin/env bash
# The whole test suite, what CI runs (.ci/run). docs/robustness.md ("What runs where") says which
# test runs in which stage and why:
#   1. Release build (warnings are errors) and every test through CTest;
#   2. the libFuzzer targets (fuzz/, a separate clang build), a bounded run each;
#   3. an AddressSanitizer + UndefinedBehaviorSanitizer build and the suite under it, less the
#      tests that drive the `gpm` binary and the long renders (both ran in stage 1).
# Usage: scripts/test.sh [--no-asan]
set -euo pipefail
cd "$(dirname "$0")/.."
ASAN=1
for a in "$@"; do
  case "$a" in
    --no-asan) ASAN=0 ;;
    *) echo "usage: scripts/test.sh [--no-asan]" >&2; exit 2 ;;
  esac
done

scripts/install_deps.sh

# A throwaway PostgreSQL for the shared-store tests (they skip themselves without it).
if PG_URL=$(scripts/pg_test_server.sh start 2>/dev/null); then
  export GPM_TEST_PG_URL="$PG_URL"
  trap 'scripts/pg_test_server.sh stop' EXIT
  echo "PostgreSQL test server: $GPM_TEST_PG_URL"
else
  echo "PostgreSQL tests skipped: no PostgreSQL server binaries (apt-get install postgresql)"
fi

start=$(date +%s)
# Unity builds: eight sources per compiler run, about four times faster from a clean clone.
cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=Release -DGPM_WERROR=ON -DCMAKE_UNITY_BUILD=ON
cmake --build build-release -j2
ctest --test-dir build-release -j2 --output-on-failure --timeout 900 --no-tests=error
echo "release suite: $(( $(date +%s) - start )) s"

# libFuzzer targets (fuzz/, a separate clang build), a bounded run each; see docs/robustness.md.
if command -v clang++ >/dev/null; then
  scripts/fuzz.sh "${GPM_FUZZ_SECONDS:-25}"
else
  echo "fuzzing skipped: clang++ not installed"
fi

# Not under the sanitizers (they ran in Release above): tests that drive the `gpm` binary or its
# servers as child processes (the sanitizers check the code they run in-process: the parser, the
# job store, the HTTP API), and renders that take half a minute or more under ASan while unit
# tests cover the same code (docs/robustness.md lists them with their ASan times).
ASAN_E2E='StartupCli\.|ServerAbuse\.|GradeCli\.|ScaleOut\.|EndToEnd\.|GemCli\.|ValidateCli\.|MemoryLimit\.|ReproduceCommand\.|CatalogCommand\.|StudyCommand\.|RenderCommand\.|Dashboard\.'
ASAN_HEAVY='BadMeshes\.HoledBunnyRendersFinite|TotalInternalReflection\.PhotonsTrapped|PmConsistency\.AgreesWithPathTracerAndBiasShrinks|GemCheck\.ParameterBoxCornersAreSoundOrRefused|GemCheck\.RandomProportionsAreSoundOrRefusedForTheStarRule|PhotonTracer\.TargetedCausticEmissionIsUnbiased|CausticFlux\.BrilliantFloorIntegralKeepsTheFlux|Merge\.DissertationSphereMergesInSeconds|ProgressiveConsistency\.|ProgressiveRender\.BitIdenticalForOneAndTwoThreadsWithFourPasses|PassShards\.MergedShardsAreTheSingleMachineRenderBitForBit|AdaptiveRender\.BitIdenticalForOneAndTwoThreads|AdaptiveRender\.NoisyRegionGetsTheSamples|ExampleScenes\.EveryOneRendersALitImageSmall|StudyRun\.RowsTablesAndReport|Grade\.IdenticalForOneAndTwoThreads|OptimizeScore\.EveryScoreIsMeasuredByTheMetricsItSelects|RenderPasses\.AlternatedBandsRenderWhatOneRenderDoes'
ASAN_SKIP="^($ASAN_E2E|$ASAN_HEAVY)"

if [ "$ASAN" = 1 ]; then
  start=$(date +%s)
  # No benchmarks and no `gpm` binary: the tests that drive it are skipped here (ASAN_E2E).
  # Built with clang where it is installed (the fuzz stage needs it anyway): it compiles this
  # instrumented build about 1.4 times as fast as gcc, and a second compiler's view of the code.
  COMPILER=()
  command -v clang++ >/dev/null && COMPILER=(-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang)
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Asan -DGPM_BUILD_BENCHMARKS=OFF \
    -DGPM_BUILD_CLI=OFF -DCMAKE_UNITY_BUILD=ON "${COMPILER[@]}"
  cmake --build build-asan -j2
  # Leak checking stays on; only OpenMesh's own leaks are suppressed (fuzz/lsan.supp says which).
  # intercept_tls_get_addr=0: the runtime's DTLS tracking can crash LSan's tracer at exit
  # (docs/robustness.md, "Leak checks").
  LSAN_OPTIONS=suppressions="$PWD/fuzz/lsan.supp" \
  ASAN_OPTIONS=abort_on_error=1:detect_stack_use_after_return=0:intercept_tls_get_addr=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  GPM_SANITIZED=1 \
    ctest --test-dir build-asan -j2 --output-on-failure --timeout 1800 --no-tests=error \
      -LE 'no_asan' -E "$ASAN_SKIP"
  echo "sanitizer suite: $(( $(date +%s) - start )) s"
fi
