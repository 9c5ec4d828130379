#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The arm64 cross build and its tests under qemu-aarch64 (docs/building.md, "ARM64:
# cross build and tests under qemu"):
#   1. installs the cross compiler, qemu-user and the arm64 packages
#      (tools/install-deps.sh --aarch64: Debian multiarch, as root or with sudo),
#   2. configures and builds preset aarch64 in build-aarch64/ (toolchain/aarch64-linux-gnu.cmake:
#      libmarionette, marionetted and the tests, no tools),
#   3. runs the unit, API and fuzz-corpus tests under qemu-aarch64 (ctest --preset aarch64):
#      the SIMD equivalence tests on every Highway target the build compiled (NEON, SVE and SVE2 on qemu's `max`
#      CPU with 512-bit vectors; SVE_256 and SVE2_128 with 256- and 128-bit ones),
#   4. prints the sizes of the arm64 library (and of marionetted).
# Each step says how long it took.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-$(nproc)}

step() {
  echo "== aarch64: $1 ($(( SECONDS - t0 )) s)"
  t0=$SECONDS
}
t0=$SECONDS

tools/install-deps.sh --aarch64
step "installed"

cmake --preset aarch64
cmake --build --preset aarch64 -j "$JOBS"
step "built"

ctest --preset aarch64 -j "$JOBS"
step "tested under $(qemu-aarch64 --version | head -n 1)"

echo "== aarch64: sizes (aarch64-linux-gnu-size: text data bss dec hex)"
aarch64-linux-gnu-size build-aarch64/lib/libmarionette.so.*.*.* $(ls build-aarch64/bin/marionetted 2>/dev/null)
for a in build-aarch64/lib/libmarionette_*.a; do
  echo "$(aarch64-linux-gnu-size -t "$a" | tail -n 1 | sed 's/(TOTALS)//') $a"
done
