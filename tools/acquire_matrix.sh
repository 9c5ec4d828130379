#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The acquisition's scene matrix: every scene of `marionette synth` (and the
# same-sleeve and noisy upper-body variants) on seeds 1-4, 60 frames each, acquired
# with the defaults and scored with `marionette eval`. Prints one line per case:
#   CASE  SEED  SECONDS  eval's summary (joints found, spurious, mean Delta at the
#   reference) | eval's per-joint Delta(t=ref) row | each true link's support coverage
#   (eval --supports, gt.json's link order), or the reason acquisition gave up.
# Two cases run at a time (this machine
# has two cores). Output and sequences go to OUT (default build/acquire-matrix).
#
#   tools/acquire_matrix.sh [OUT] [extra acquire options...]
# MARIONETTE_BIN=path (from where the script is called) runs another build of the CLI,
# to compare two builds on one tree. RESULTS=FILE (e.g. docs/results.md) also appends
# the table to FILE as a section with the date and commit (tools/append_results.sh).
set -euo pipefail
COMMAND="${MARIONETTE_BIN:+MARIONETTE_BIN=$MARIONETTE_BIN }tools/acquire_matrix.sh${*:+ $*}"
[ -n "${MARIONETTE_BIN:-}" ] && MARIONETTE_BIN=$(realpath "$MARIONETTE_BIN")
[ -n "${RESULTS:-}" ] && RESULTS=$(realpath -m "$RESULTS")
cd "$(dirname "$0")/.."
OUT=${1:-build/acquire-matrix}
shift || true
BIN=${MARIONETTE_BIN:-build/bin/marionette}
[ -x "$BIN" ] || { echo "acquire_matrix: build first ($BIN is missing)" >&2; exit 1; }
mkdir -p "$OUT"

run_case() {  # NAME SEED SCENE [synth options...]
  local name=$1 seed=$2 scene=$3
  shift 3
  local dir=$OUT/$name-seed$seed
  rm -rf "$dir"
  mkdir -p "$dir"
  "$BIN" synth "$scene" --out "$dir/seq" --frames 60 --seed "$seed" "$@" >/dev/null 2>&1
  local start end
  start=$(date +%s.%N)
  if "$BIN" acquire "$dir/seq" --out "$dir/model.json" --quiet $ACQUIRE_OPTIONS >"$dir/acquire.txt" 2>&1; then
    end=$(date +%s.%N)
    "$BIN" eval --gt "$dir/seq/gt.json" --model "$dir/model.json" --supports "$dir/seq/model_gt.json" \
      >"$dir/eval.txt" 2>&1
    printf '%-18s seed %s %5.1fs  %s | %s | coverage %s\n' "$name" "$seed" "$(awk "BEGIN{print $end - $start}")" \
      "$(grep '^joints found' "$dir/eval.txt")" "$(grep '^Delta(t=' "$dir/eval.txt" | tr -s ' ')" \
      "$(awk '/^support /{on=1; next} on{printf "%s%.2f", sep, $4; sep=" "}' "$dir/eval.txt")"
  else
    end=$(date +%s.%N)
    printf '%-18s seed %s %5.1fs  fails: %s\n' "$name" "$seed" "$(awk "BEGIN{print $end - $start}")" \
      "$(tail -n 1 "$dir/acquire.txt" | sed 's/.*acquisition failed: //')"
  fi
}
export -f run_case
export OUT BIN
export ACQUIRE_OPTIONS="$*"

matrix() {
  for seed in 1 2 3 4; do
    echo "upper-body $seed upper-body"
    echo "same-sleeve $seed upper-body --same-sleeve"
    echo "walker-leg $seed walker-leg"
    echo "arm $seed arm"
    echo "sway $seed sway"
    echo "zoom $seed zoom"
    echo "noisy-upper-body $seed upper-body --noise 6 --jpeg 70"
  done | xargs -P 2 -L 1 bash -c 'run_case "$@"' _ | sort -s -k1,1 -k3,3
}

# With RESULTS the same table also goes to that file.
if [ -z "${RESULTS:-}" ]; then matrix; else matrix | tools/append_results.sh --tee "$RESULTS" "tools/acquire_matrix.sh" "$COMMAND"; fi
