#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# README command 1: set everything up and run the main job end to end on recorded
# frames, with no camera: generate the upper-body sequence (paper Fig. 5, 300 frames),
# run the kiosk daemon on it (`marionetted`, the recording as its camera: calibrate on
# the first 60 frames, learn the articulated model from them alone on its worker
# thread, track every frame, stream the poses on its Unix socket), print the stream
# with the socket client (`marionette-client`), then score the model and the track
# against the ground truth (`marionette eval`, the paper's Table 1) and draw the track
# on the frames (`marionette overlay`).
set -euo pipefail
cd "$(dirname "$0")/.."

tools/install-deps.sh
cmake --preset default >/dev/null
cmake --build --preset default --target marionette_cli marionetted marionette_client

OUT=build/demo
SEQ=$OUT/upper-body
SOCK=$OUT/poses.sock
rm -rf "$OUT"
mkdir -p "$OUT"
build/bin/marionette synth upper-body --out "$SEQ" --frames 300

# The daemon waits for one client before its first frame, so the client sees them all;
# @fast: as fast as the tracker goes, dropping nothing. It exits at the recording's end.
build/bin/marionetted --source "replay:$SEQ@fast" --listen "unix:$SOCK" --source.wait_clients=1 \
  --model.save="$OUT/model.json" --model.autosave=true 2> "$OUT/marionetted.log" &
DAEMON=$!
for _ in $(seq 100); do [ -S "$SOCK" ] && break; sleep 0.05; done
build/bin/marionette-client "unix:$SOCK" | tee "$OUT/stream.jsonl"
wait "$DAEMON"
echo
sed 's/^<[0-9]>/marionetted: /' "$OUT/marionetted.log"

grep '"type":"pose"' "$OUT/stream.jsonl" > "$OUT/poses.jsonl"
build/bin/marionette eval --gt "$SEQ/gt.json" --model "$OUT/model.json" --poses "$OUT/poses.jsonl"
build/bin/marionette eval --gt "$SEQ/gt.json" --model "$OUT/model.json" --poses "$OUT/poses.jsonl" --json \
  > "$OUT/eval.json"
build/bin/marionette overlay "$SEQ" --poses "$OUT/poses.jsonl" --model "$OUT/model.json" --out "$OUT/overlay.avi"

echo
echo "demo: frames in $SEQ/frames/, ground truth in $SEQ/gt.json"
echo "demo: the daemon's whole stream as the client got it (hello, state, model, a pose a frame, stats)"
echo "      in $OUT/stream.jsonl, its log in $OUT/marionetted.log"
echo "demo: the learned model the daemon saved in $OUT/model.json (+ link textures), the track drawn in $OUT/overlay.avi"
echo "demo: Table-1 scores in $OUT/eval.json"
