#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# README command 2: set everything up and run the whole test suite:
#   1. the format check (clang-format),
#   2. the Release build with warnings as errors, and every test (unit, api, fuzz corpus
#      replays, integration: the CLI and the daemon, the soak included),
#   3. the unit, API and fuzz-corpus tests again under AddressSanitizer + UndefinedBehaviorSanitizer,
#   4. the arm64 cross build and its unit tests under qemu-aarch64 (tools/test-aarch64.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-$(nproc)}

tools/install-deps.sh

echo "== format check"
git ls-files '*.c' '*.cpp' '*.h' | xargs clang-format --dry-run --Werror

echo "== release build (-Werror) and all tests"
cmake --preset ci
cmake --build --preset ci -j "$JOBS"
ctest --preset ci -j "$JOBS"

echo "== unit, api and fuzz-corpus tests under ASan + UBSan"
cmake --preset asan
cmake --build --preset asan -j "$JOBS"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --preset asan -j "$JOBS"

echo "== arm64 cross build and unit tests under qemu-aarch64"
tools/test-aarch64.sh
