#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Fuzzes the parsers that read untrusted bytes (tests/fuzz: model.json, marionetted's
# config file and overrides, client commands): builds the libFuzzer targets with clang
# and AddressSanitizer + UndefinedBehaviorSanitizer in their own build directory, runs
# each for SECONDS (default 60), and merges the new inputs that add coverage into
# tests/fuzz/corpus/<target>/ (-merge=1, so the committed corpus only grows by inputs
# that reach new code). Crashes are kept as build-fuzz/artifacts/<target>-crash-*; fix
# the bug, then copy the input into the corpus so CTest replays it from then on.
#   tools/fuzz.sh [SECONDS]          FUZZ_BUILD_DIR (default build-fuzz), JOBS
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-60}
BUILD=${FUZZ_BUILD_DIR:-build-fuzz}
JOBS=${JOBS:-$(nproc)}
TARGETS=(model_file_fuzz config_fuzz client_command_fuzz)
declare -A MAX_LEN=([model_file_fuzz]=8192 [config_fuzz]=4096 [client_command_fuzz]=2048)

# Coverage instrumentation for every library the targets link, not only their own files,
# except nlohmann::json's own code (see the ignore list).
FLAGS="-fsanitize=fuzzer-no-link -fsanitize-coverage-ignorelist=$PWD/tests/fuzz/coverage_ignorelist.txt"
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_FLAGS="$FLAGS" -DCMAKE_CXX_FLAGS="$FLAGS" \
  -DMARIONETTE_SANITIZE=ON -DMARIONETTE_LIBFUZZER=ON -DMARIONETTE_BUILD_TOOLS=OFF >/dev/null
cmake --build "$BUILD" -j "$JOBS" --target "${TARGETS[@]}"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
failed=()
for t in "${TARGETS[@]}"; do
  corpus=tests/fuzz/corpus/$t
  work=$BUILD/work/$t
  rm -rf "$work" && mkdir -p "$work" "$BUILD/artifacts"
  # Seeds kept elsewhere in the tree.
  if [ "$t" = config_fuzz ]; then cp firmware_app/marionetted.conf.example "$work/"; fi
  before=$(find "$corpus" -type f | wc -l)
  echo "== $t: fuzzing for ${SECONDS_PER_TARGET}s from $before corpus inputs"
  # New inputs go to the first directory ($work); the committed corpus is only read.
  if ! "$BUILD/bin/$t" "$work" "$corpus" -dict="tests/fuzz/$t.dict" -max_len="${MAX_LEN[$t]}" -timeout=10 \
      -max_total_time="$SECONDS_PER_TARGET" -artifact_prefix="$BUILD/artifacts/$t-" -print_final_stats=1; then
    failed+=("$t")
    echo "== $t: FAILED, the input is in $BUILD/artifacts/ (not merging)"
    continue
  fi
  # Edges only (-use_counters=0): an input that merely runs a loop more often is not kept.
  "$BUILD/bin/$t" -merge=1 -use_counters=0 -max_len="${MAX_LEN[$t]}" -timeout=10 "$corpus" "$work" 2>&1 | grep -E "MERGE-OUTER: [0-9]+ new files" || true
  echo "== $t: corpus $before -> $(find "$corpus" -type f | wc -l) inputs"
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: crashes or broken invariants in: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: no crashes (${SECONDS_PER_TARGET}s per target)"
