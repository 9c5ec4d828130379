#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The tracking matrix (its figures: docs/results.md): 300-frame scenes of `marionette
# synth`, each tracked (`marionette track`) with the model acquired on its first 60
# frames (the defaults), scored with `marionette eval`. Prints one line per case:
#   CASE  SEED  eval's Mean(Delta) row (per joint, over every tracked frame) | eval's
#   summary | how many frames were in each tracker state
# or the step that failed. Two cases run at a time (this machine has two cores). Output
# and sequences go to OUT (default build/track-matrix); a sequence already there is reused.
#
#   tools/track_matrix.sh [OUT]
# MARIONETTE_BIN=path (from where the script is called) runs another build of the CLI,
# to compare two builds on one tree. RESULTS=FILE (e.g. docs/results.md) also appends
# the table to FILE as a section with the date and commit (tools/append_results.sh).
set -euo pipefail
COMMAND="${MARIONETTE_BIN:+MARIONETTE_BIN=$MARIONETTE_BIN }tools/track_matrix.sh${*:+ $*}"
[ -n "${MARIONETTE_BIN:-}" ] && MARIONETTE_BIN=$(realpath "$MARIONETTE_BIN")
[ -n "${RESULTS:-}" ] && RESULTS=$(realpath -m "$RESULTS")
cd "$(dirname "$0")/.."
OUT=${1:-build/track-matrix}
BIN=${MARIONETTE_BIN:-build/bin/marionette}
[ -x "$BIN" ] || { echo "track_matrix: build first ($BIN is missing)" >&2; exit 1; }
mkdir -p "$OUT"

run_case() {  # SCENE SEED
  local scene=$1 seed=$2
  local dir=$OUT/$scene-seed$seed
  mkdir -p "$dir"
  if [ ! -f "$dir/seq/gt.json" ]; then
    "$BIN" synth "$scene" --out "$dir/seq" --frames 300 --seed "$seed" >/dev/null 2>&1 ||
      { printf '%-12s seed %s  fails: synth\n' "$scene" "$seed"; return; }
  fi
  "$BIN" acquire "$dir/seq" --out "$dir/model.json" --quiet >"$dir/acquire.txt" 2>&1 ||
    { printf '%-12s seed %s  fails: %s\n' "$scene" "$seed" "$(tail -n 1 "$dir/acquire.txt")"; return; }
  "$BIN" track "$dir/seq" --model "$dir/model.json" --out "$dir/poses.jsonl" --quiet >"$dir/track.txt" 2>&1 ||
    { printf '%-12s seed %s  fails: %s\n' "$scene" "$seed" "$(tail -n 1 "$dir/track.txt")"; return; }
  "$BIN" eval --gt "$dir/seq/gt.json" --model "$dir/model.json" --poses "$dir/poses.jsonl" >"$dir/eval.txt" 2>&1
  printf '%-12s seed %s  %s | %s | %s\n' "$scene" "$seed" "$(grep '^Mean(Delta)' "$dir/eval.txt" | tr -s ' ')" \
    "$(grep '^joints found' "$dir/eval.txt")" \
    "$(grep -o '"state":"[A-Za-z]*"' "$dir/poses.jsonl" | sort | uniq -c | awk '{printf "%s%s %s", sep, $1, $2; sep=", "}')"
}
export -f run_case
export OUT BIN

matrix() {
  for c in "upper-body 1" "upper-body 2" "upper-body 3" "upper-body 4" "arm 1" "arm 2" "zoom 1" "zoom 2" "walker-leg 1"; do
    echo "$c"
  done | xargs -P 2 -L 1 bash -c 'run_case "$@"' _ | sort -s -k1,1 -k3,3
}

# With RESULTS the same table also goes to that file.
if [ -z "${RESULTS:-}" ]; then matrix; else matrix | tools/append_results.sh --tee "$RESULTS" "tools/track_matrix.sh" "$COMMAND"; fi
