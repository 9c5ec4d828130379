#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# README command 1: set everything up and run the main job end to end on the
# embedded default. Today: generate the upper-body sequence (paper Fig. 5), learn its
# articulated model from the frames alone with `marionette acquire`, and score it
# against the ground truth with `marionette eval` (the paper's Table 1).
set -euo pipefail
cd "$(dirname "$0")/.."

tools/install-deps.sh
cmake --preset default >/dev/null
cmake --build --preset default --target marionette_cli

OUT=build/demo
SEQ=$OUT/upper-body
rm -rf "$OUT"
mkdir -p "$OUT"
build/bin/marionette synth upper-body --out "$SEQ" --frames 60
build/bin/marionette acquire "$SEQ" --out "$OUT/model.json" --overlay-out "$OUT/overlay.png"
build/bin/marionette eval --gt "$SEQ/gt.json" --model "$OUT/model.json"
build/bin/marionette eval --gt "$SEQ/gt.json" --model "$OUT/model.json" --json > "$OUT/eval.json"

echo
echo "demo: frames in $SEQ/frames/, ground truth in $SEQ/gt.json"
echo "demo: learned model in $OUT/model.json (+ link textures), picture in $OUT/overlay.png"
echo "demo: Table-1 scores in $OUT/eval.json"
