#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Are two builds' outputs byte for byte the same? Runs tools/acquire_matrix.sh and
# tools/track_matrix.sh with each CLI and compares every model.json, link texture and
# poses.jsonl they wrote (a refactor must change none of them). Prints IDENTICAL with the
# number of files compared, or each file that differs, and exits 1 then.
#
#   tools/compare_matrices.sh OLD_CLI NEW_CLI [OUT]
# e.g. keep a copy of build/bin before a change (cp -a build/bin /tmp/old-bin), rebuild,
# then: tools/compare_matrices.sh /tmp/old-bin/marionette build/bin/marionette
# OUT (default build/compare-matrices) gets old/ and new/, one folder per matrix each.
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 OLD_CLI NEW_CLI [OUT]" >&2; exit 2; }
old=$(realpath "$1") new=$(realpath "$2")
cd "$(dirname "$0")/.."
OUT=${3:-build/compare-matrices}
for side in old new; do
  bin=$old; [ "$side" = new ] && bin=$new
  [ -x "$bin" ] || { echo "compare_matrices: $bin is not an executable" >&2; exit 2; }
  rm -rf "$OUT/$side"
  mkdir -p "$OUT/$side"
  MARIONETTE_BIN=$bin tools/acquire_matrix.sh "$OUT/$side/acq" >"$OUT/$side/acq.txt" 2>&1
  MARIONETTE_BIN=$bin tools/track_matrix.sh "$OUT/$side/trk" >"$OUT/$side/trk.txt" 2>&1
done
files=$(cd "$OUT/old" && find acq trk -name model.json -o -name '*.png' -path '*link*' -o -name poses.jsonl | grep -v '/seq/' | sort)
n=0 bad=0
for f in $files; do
  n=$((n + 1))
  cmp -s "$OUT/old/$f" "$OUT/new/$f" || { echo "DIFFERS: $f"; bad=1; }
done
[ "$n" -gt 0 ] || { echo "compare_matrices: the old build wrote no outputs (see $OUT/old/*.txt)" >&2; exit 1; }
[ "$bad" = 0 ] || exit 1
echo "IDENTICAL: $n files (models, textures, poses) of the acquire and track matrices"
