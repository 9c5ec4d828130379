#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# README command 1: set everything up and run the main job end to end on the
# embedded default. Today: generate the upper-body sequence (paper Fig. 5) and score
# its ground-truth model with `marionette eval` (the paper's Table 1).
set -euo pipefail
cd "$(dirname "$0")/.."

tools/install-deps.sh
cmake --preset default >/dev/null
cmake --build --preset default --target marionette_cli

OUT=build/demo
rm -rf "$OUT/upper-body"
mkdir -p "$OUT"
build/bin/marionette synth upper-body --out "$OUT/upper-body" --frames 60
build/bin/marionette eval --gt "$OUT/upper-body/gt.json" --model "$OUT/upper-body/model_gt.json"
build/bin/marionette eval --gt "$OUT/upper-body/gt.json" --model "$OUT/upper-body/model_gt.json" --json > "$OUT/eval.json"

echo
echo "demo: frames in $OUT/upper-body/frames/, ground truth in $OUT/upper-body/gt.json,"
echo "demo: ground-truth model in $OUT/upper-body/model_gt.json, scores in $OUT/eval.json"
