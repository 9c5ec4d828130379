#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# README command 2: set everything up and run the whole test suite:
#   1. the format check (clang-format) and the function-length check (universal-ctags: no
#      function in lib/ or firmware_app/ over 80 lines),
#   2. the Release build with warnings as errors, and every test (unit, api, fuzz corpus
#      replays, integration: the CLI and the daemon, the soak included, and the vivid guest),
#   3. the unit, API and fuzz-corpus tests again under AddressSanitizer + UndefinedBehaviorSanitizer,
#   4. the arm64 cross build and its unit tests under qemu-aarch64 (tools/test-aarch64.sh).
# Compiles go through ccache when it is installed (tools/install-deps.sh installs it), with
# the cache outside the clone so that the next run on the same machine reuses it, wherever
# that clone is: $CCACHE_DIR, by default /var/cache/marionette/ccache as root and
# ~/.cache/marionette/ccache otherwise. Each stage prints how long it took, and the end a
# summary of them all.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-$(nproc)}

# No function in lib/ or firmware_app/ over 80 lines, as universal-ctags measures it: from
# the line its tag is on (the signature) to its end line, both included.
check_function_length() {
  local max=80 long
  ctags --version 2>/dev/null | grep -q 'Universal Ctags' ||
    { echo "function length: needs universal-ctags (tools/install-deps.sh installs it)" >&2; return 1; }
  long=$(ctags -R --languages=C,C++ --kinds-c++=f --kinds-c=f --fields=+ne -f - lib firmware_app |
    awk -F'\t' -v max="$max" '{
      line = ""; end = ""
      for (i = 4; i <= NF; i++) { if ($i ~ /^line:/) line = substr($i, 6); if ($i ~ /^end:/) end = substr($i, 5) }
      if (end != "" && end - line + 1 > max) print end - line + 1, $2 ":" line, $1
    }' | sort -rn)
  if [ -n "$long" ]; then
    echo "function length: $(echo "$long" | wc -l) functions in lib/ and firmware_app/ are over $max lines (lines, file:line, name):"
    echo "$long"
    return 1
  fi
  echo "function length: none over $max lines in lib/ and firmware_app/"
}

t_start=$SECONDS
summary=()
stage_name=""
# stage NAME: ends the stage running (its time goes into the summary) and starts NAME.
stage() {
  if [ -n "$stage_name" ]; then
    summary+=("$(printf '%6d s  %s' $((SECONDS - stage_t0)) "$stage_name")")
    echo "== $stage_name: $((SECONDS - stage_t0)) s"
  fi
  stage_name=$1
  stage_t0=$SECONDS
  if [ -n "$stage_name" ]; then echo "== $stage_name (at $((SECONDS - t_start)) s)"; fi
}
print_summary() {
  local rc=$?
  stage ""
  echo "== stages (wall-clock seconds)"
  printf '%s\n' "${summary[@]}"
  printf '%6d s  total%s\n' $((SECONDS - t_start)) "$([ "$rc" = 0 ] || echo ", FAILED (exit $rc)")"
}
trap print_summary EXIT

stage "install dependencies"
tools/install-deps.sh --aarch64

# Paths inside the clone are hashed relative to it (CCACHE_BASEDIR), so a clone in another
# folder hits the same entries; NOHASHDIR leaves the build folder out of the hash too (only
# the debug info's compilation directory would tell, which nothing here reads).
if command -v ccache >/dev/null; then
  if [ -z "${CCACHE_DIR:-}" ]; then
    if [ "$(id -u)" = 0 ]; then CCACHE_DIR=/var/cache/marionette/ccache; else CCACHE_DIR=${XDG_CACHE_HOME:-$HOME/.cache}/marionette/ccache; fi
  fi
  export CCACHE_DIR CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=true CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-5G}
  mkdir -p "$CCACHE_DIR"
  export CMAKE_C_COMPILER_LAUNCHER=ccache CMAKE_CXX_COMPILER_LAUNCHER=ccache
  ccache --zero-stats >/dev/null
  echo "ccache: $CCACHE_DIR ($(ccache --get-config max_size) at most)"
else
  echo "ccache: not installed, every file compiles (tools/install-deps.sh installs it)"
fi

stage "format check"
git ls-files '*.c' '*.cpp' '*.h' | xargs clang-format --dry-run --Werror

stage "function length check"
check_function_length

stage "release build (-Werror)"
cmake --preset ci
cmake --build --preset ci -j "$JOBS"

# The Release tests wait much of their time (sockets, daemons, the vivid guest): the ASan
# and arm64 builds run beside them at the lowest priority, taking what the tests leave of
# the cores (their output is printed when they end). The vivid guest, which mostly waits
# but whose harness checks want the cores when it does not, runs after the other tests,
# still beside those builds, which yield to it.
stage "release: all tests, the ASan and arm64 builds beside them (nice 19)"
mkdir -p build
side_log=build/side-builds.log
(
  set -e
  t0=$SECONDS
  cmake --preset asan
  nice -n 19 cmake --build --preset asan -j "$JOBS"
  echo "== asan build: $((SECONDS - t0)) s"
  t0=$SECONDS
  cmake --preset aarch64
  nice -n 19 cmake --build --preset aarch64 -j "$JOBS"
  echo "== aarch64 build: $((SECONDS - t0)) s"
) >"$side_log" 2>&1 &
side_pid=$!
tests_rc=0
ctest --preset ci -j "$JOBS" -LE '^vivid$' || tests_rc=$?
echo "== release tests but vivid: exit $tests_rc after $((SECONDS - stage_t0)) s"
vivid_rc=0
ctest --preset ci -L '^vivid$' || vivid_rc=$?
[ "$tests_rc" != 0 ] || tests_rc=$vivid_rc
echo "== release tests: exit $tests_rc after $((SECONDS - stage_t0)) s; waiting for the side builds"
side_rc=0
wait "$side_pid" || side_rc=$?
cat "$side_log"
[ "$side_rc" = 0 ] || { echo "== the ASan or arm64 build failed (exit $side_rc; above)" >&2; exit "$side_rc"; }
[ "$tests_rc" = 0 ] || exit "$tests_rc"

stage "asan: unit, api and fuzz-corpus tests under ASan + UBSan"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --preset asan -j "$JOBS"

stage "arm64: unit tests under qemu-aarch64 (the build above)"
tools/test-aarch64.sh

if command -v ccache >/dev/null; then
  stage ""
  echo "== ccache"
  ccache --show-stats | grep -E 'Hits|Misses|Cache size' || true
fi
