#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# README command 1: set everything up and run the main job end to end on recorded
# frames. Today: generate the upper-body sequence (paper Fig. 5, 300 frames), run the
# daemon's state machine on it offline (`marionette replay`: calibrate on the first 60
# frames, learn the articulated model from them alone, track every frame), score the
# model and the track against the ground truth (`marionette eval`, the paper's Table 1)
# and draw the track on the frames (`marionette overlay`). When the daemon lands it
# runs here instead, with a socket client printing the poses.
set -euo pipefail
cd "$(dirname "$0")/.."

tools/install-deps.sh
cmake --preset default >/dev/null
cmake --build --preset default --target marionette_cli

OUT=build/demo
SEQ=$OUT/upper-body
rm -rf "$OUT"
mkdir -p "$OUT"
build/bin/marionette synth upper-body --out "$SEQ" --frames 300
build/bin/marionette replay "$SEQ" --out "$OUT/poses.jsonl" --model-out "$OUT/model.json"
build/bin/marionette eval --gt "$SEQ/gt.json" --model "$OUT/model.json" --poses "$OUT/poses.jsonl"
build/bin/marionette eval --gt "$SEQ/gt.json" --model "$OUT/model.json" --poses "$OUT/poses.jsonl" --json \
  > "$OUT/eval.json"
build/bin/marionette overlay "$SEQ" --poses "$OUT/poses.jsonl" --model "$OUT/model.json" --out "$OUT/overlay.avi"

echo
echo "demo: frames in $SEQ/frames/, ground truth in $SEQ/gt.json"
echo "demo: every message of the run (state, model, one pose a frame) in $OUT/poses.jsonl"
echo "demo: learned model in $OUT/model.json (+ link textures), the track drawn in $OUT/overlay.avi"
echo "demo: Table-1 scores in $OUT/eval.json"
