# SPDX-License-Identifier: Apache-2.0
# Payload phase 2 (sourced by guest-payload.sh): marionetted streaming from vivid's
# /dev/video0, its `stats` read from the socket with marionette-client, vivid's fault
# controls pressed from a second process (v4l2-ctl -c) while it streams.
#
# Processes are dear under TCG (a fork and exec costs tens of milliseconds), so the
# stats are parsed by bash itself into associative arrays.

D_W=320
D_H=180
D_FPS=15
# Formats negotiated and streamed in a daemon run of their own, after YUYV's.
D_OTHER_FORMATS="NV12 GREY"  # (run.sh expects the checks of both: checks.sh)
SOCK="$SCRATCH/marionetted.sock"
# The kiosk's build of the daemon when the build has it (marionetted-lean: no OpenCV I/O,
# 40 libraries instead of 255, which also starts it in seconds under TCG, not 10-27 s).
DAEMON="$BIN_DIR/marionetted-lean"
[ -x "$DAEMON" ] || DAEMON="$BIN_DIR/marionetted"
DPID=""
CPID=""
TAG=""
DLOG=""
DSTREAM=""
declare -A S0=() S1=()

# load_stats NAME: the newest `stats` message into the associative array NAME: its t_us
# and state, and every member of its flat "capture" object (the daemon's capture
# counters and the negotiated format). NAME[stats] is "none" when there is none yet.
load_stats() {
  local -n a="$1"
  a=()
  local line kv k v cap
  line="$(grep '^{"type":"stats".*"capture":{' "$DSTREAM" 2>/dev/null | tail -n1)"
  if [ -z "$line" ]; then
    a[stats]=none
    return 1
  fi
  v="${line#*\"t_us\":}"
  a[t_us]="${v%%,*}"
  v="${line#*\"state\":\"}"
  a[state]="${v%%\"*}"
  cap="${line#*\"capture\":\{}"
  cap="${cap%%\}*}"
  local IFS=,
  for kv in $cap; do
    k="${kv%%:*}"
    v="${kv#*:}"
    a["${k//\"/}"]="${v//\"/}"
  done
}
# The array NAME as "key=value ..." (for the check lines).
describe_stats() {
  local -n a="$1"
  local k out=""
  for k in state format width height bytesperline sizeimage buffers fps streaming frames dropped errors short \
    io_errors interrupted stalls reopens restamped out_of_order; do
    out+="$k=${a[$k]:-?} "
  done
  echo "${out% }"
}
# D KEY: how much KEY grew from S0 to S1.
D() { echo $((${S1[$1]:-0} - ${S0[$1]:-0})); }
stats_count() { grep -c '^{"type":"stats".*"capture":{' "$DSTREAM" 2>/dev/null || true; }
# Waits until N more stats messages (one a second) have arrived; false on a timeout.
wait_stats() { # N
  local want=$(($(stats_count) + $1)) i
  for ((i = 0; i < ($1 + 10) * 10; i++)); do
    [ "$(stats_count)" -ge "$want" ] && return 0
    sleep 0.1
  done
  return 1
}
# Waits up to SECONDS for a line matching the extended regex in the daemon's log.
wait_log() { # REGEX SECONDS
  local i
  for ((i = 0; i < $2 * 10; i++)); do
    grep -qE "$1" "$DLOG" 2>/dev/null && return 0
    kill -0 "$DPID" 2>/dev/null || break
    sleep 0.1
  done
  grep -qE "$1" "$DLOG" 2>/dev/null
}
# Arithmetic on decimals: fcalc 'EXPRESSION' prints its value (awk; a comparison: 1 or 0).
fcalc() { awk "BEGIN { print ($1) }"; }

daemon_start() { # FORMAT TAG
  TAG="$2"
  DLOG="$SCRATCH/daemon-$TAG.log"
  DSTREAM="$SCRATCH/stream-$TAG.jsonl"
  rm -f "$SOCK" "$DLOG" "$DSTREAM"
  local t0 i
  t0=$(uptime_s)
  "$DAEMON" --source "v4l2:$DEV" --source.format="$1" --source.width=$D_W --source.height=$D_H \
    --source.fps=$D_FPS --source.buffers=4 --listen "unix:$SOCK" --server.stats_interval_s=1 2>"$DLOG" &
  DPID=$!
  for ((i = 0; i < 900; i++)); do
    [ -S "$SOCK" ] && break
    kill -0 "$DPID" 2>/dev/null || break
    sleep 0.1
  done
  CPID=""
  if [ -S "$SOCK" ]; then
    "$BIN_DIR/marionette-client" "unix:$SOCK" --out "$DSTREAM" 2>"$SCRATCH/client-$TAG.log" &
    CPID=$!
    say "INFO daemon $TAG listening $(fcalc "$(uptime_s) - $t0") s after it started"
  fi
}

# SIGTERM, then the daemon's exit status (254: it had to be killed after 15 s); the
# client ends when the stream closes.
daemon_stop() {
  local rc=0 i w
  if [ -n "$DPID" ] && kill -0 "$DPID" 2>/dev/null; then
    kill -TERM "$DPID"
    for ((i = 0; i < 150; i++)); do
      kill -0 "$DPID" 2>/dev/null || break
      sleep 0.1
    done
    if kill -0 "$DPID" 2>/dev/null; then
      kill -KILL "$DPID"
      rc=254
    fi
  fi
  if [ -n "$DPID" ]; then
    wait "$DPID"
    w=$?
    [ "$rc" = 0 ] && rc=$w
  fi
  if [ -n "$CPID" ]; then
    for ((i = 0; i < 30; i++)); do
      kill -0 "$CPID" 2>/dev/null || break
      sleep 0.1
    done
    kill "$CPID" 2>/dev/null
    wait "$CPID" 2>/dev/null
  fi
  DPID=""
  CPID=""
  return $rc
}
show_daemon_log() {
  say "INFO daemon $TAG log ($(wc -l <"$DLOG") lines):"
  show "marionetted $TAG" "$DLOG" 80
}

# Negotiation and plain streaming in FORMAT: the daemon's open line and its stats report
# what the driver answered; frames flow at a sane share of the driver's rate; the
# sequence accounting (delivered + dropped + flagged + short) matches the frames the
# driver produced (vivid numbers a frame it had no buffer for too); every timestamp was
# the driver's CLOCK_MONOTONIC one (restamped 0) and increasing (out_of_order 0).
#   With RESTAMP=all the driver's timestamps are known to be far off (vivid's
# wrap_timestamp): then every frame must have been restamped, still in order.
check_stream() { # FORMAT BYTESPERLINE SIZEIMAGE [all]
  local f="$1" bpl="$2" size="$3" restamp="${4:-none}" ok line want_restamped
  wait_log "v4l2: $DEV: streaming $f ${D_W}x${D_H}, bytesperline $bpl, sizeimage $size, [0-9]+ buffers" 90
  ok=$?
  line="$(grep -m1 -oE "v4l2: $DEV: streaming .*" "$DLOG")"
  check "d-open-$f" $ok "${line:-no open line; the log ends: $(tail -n3 "$DLOG" | tr '\n' '|')}"
  wait_stats 2
  load_stats S0
  wait_stats 5
  load_stats S1
  local dt rate seqrate
  dt=$(fcalc "(${S1[t_us]:-0} - ${S0[t_us]:-0}) / 1e6")
  rate=$(fcalc "$dt > 0 ? int(100 * $(D frames) / $dt) / 100 : 0")
  seqrate=$(fcalc "$dt > 0 ? int(100 * ($(D frames) + $(D dropped) + $(D errors) + $(D short)) / $dt) / 100 : 0")
  want_restamped=0
  [ "$restamp" = all ] && want_restamped="${S1[frames]}"
  ok=0
  [ "${S1[format]}" = "$f" ] && [ "${S1[width]}" = $D_W ] && [ "${S1[height]}" = $D_H ] &&
    [ "${S1[bytesperline]}" = "$bpl" ] && [ "${S1[sizeimage]}" = "$size" ] && [ "${S1[buffers]}" -ge 2 ] &&
    [ "${S1[streaming]}" = true ] && [ "${S1[errors]}" = 0 ] && [ "${S1[short]}" = 0 ] &&
    [ "${S1[restamped]}" = "$want_restamped" ] && [ "${S1[out_of_order]}" = 0 ] && [ "${S1[reopens]}" = 0 ] &&
    [ "$(fcalc "$rate >= 0.25 * ${S1[fps]}")" = 1 ] &&
    [ "$(fcalc "$seqrate >= 0.8 * ${S1[fps]} && $seqrate <= 1.2 * ${S1[fps]}")" = 1 ] || ok=1
  check "d-stream-$f" $ok "delivered ${rate}/s, sequence ${seqrate}/s over ${dt} s; $(describe_stats S1)"
  BASE_DROP_RATE=$(fcalc "$dt > 0 ? $(D dropped) / $dt : 0")
}

run_daemon() {
  say "INFO daemon start uptime=$(uptime_s) daemon=$DAEMON"
  if [ ! -x "$DAEMON" ] || [ ! -x "$BIN_DIR/marionette-client" ]; then
    fail d-setup "no $DAEMON or marionette-client in '$BIN_DIR'"
    return
  fi
  # A still picture (no OSD counters): the pipeline sees nothing move, so it stays
  # calibrating (cheap) instead of starting an acquisition, which under TCG would take
  # minutes of CPU from the capture it is here to test.
  v4l2-ctl -d "$DEV" -c percentage_of_dropped_buffers=0,osd_text_mode=2 ||
    fail d-setup "v4l2-ctl -c percentage_of_dropped_buffers=0,osd_text_mode=2 failed"
  local ok i t0 rc

  # --- YUYV: negotiation, streaming, then each fault while it streams.
  daemon_start YUYV yuyv
  check_stream YUYV $((2 * D_W)) $((2 * D_W * D_H))

  # V4L2_BUF_FLAG_ERROR, three times from a second process: each flagged frame is
  # skipped and counted, the stream goes on.
  load_stats S0
  for i in 1 2 3; do
    v4l2-ctl -d "$DEV" -c inject_v4l2_buf_flag_error=1 || fail d-error-flag "v4l2-ctl -c inject_v4l2_buf_flag_error=1 failed"
    sleep 0.3
  done
  wait_stats 3
  load_stats S1
  ok=0
  [ "$(D errors)" = 3 ] && [ "$(D frames)" -ge "$D_FPS" ] && [ "$(D reopens)" = 0 ] && [ "${S1[streaming]}" = true ] &&
    grep -q 'V4L2_BUF_FLAG_ERROR is skipped' "$DLOG" || ok=1
  check d-error-flag $ok "pressed 3 times: errors +$(D errors), frames +$(D frames), reopens +$(D reopens), stalls +$(D stalls)"

  # Dropped buffers: 50% for about 4 s, counted from the sequence gaps.
  load_stats S0
  v4l2-ctl -d "$DEV" -c percentage_of_dropped_buffers=50 || fail d-drop "v4l2-ctl -c percentage_of_dropped_buffers=50 failed"
  sleep 4
  v4l2-ctl -d "$DEV" -c percentage_of_dropped_buffers=0
  wait_stats 2
  load_stats S1
  local dt expected_base
  dt=$(fcalc "(${S1[t_us]:-0} - ${S0[t_us]:-0}) / 1e6")
  expected_base=$(fcalc "int(10 * $BASE_DROP_RATE * $dt) / 10")
  ok=0
  [ "$(D dropped)" -ge $((D_FPS)) ] && [ "$(fcalc "$(D dropped) > $expected_base + 10")" = 1 ] &&
    [ "$(D frames)" -ge "$D_FPS" ] && [ "$(D reopens)" = 0 ] && [ "${S1[streaming]}" = true ] || ok=1
  check d-drop $ok "50% for 4 s: dropped +$(D dropped) (+$expected_base at the rate without), frames +$(D frames) over $dt s, reopens +$(D reopens), stalls +$(D stalls)"

  # A fatal streaming error (vb2_queue_error: DQBUF and QBUF fail with EIO until the
  # stream is stopped): the daemon restarts the stream, without reopening the device,
  # and frames resume.
  load_stats S0
  v4l2-ctl -d "$DEV" -c inject_fatal_streaming_error=1 || fail d-fatal-error "v4l2-ctl -c inject_fatal_streaming_error=1 failed"
  wait_stats 1
  load_stats S1
  local frames_then=${S1[frames]:-0}
  wait_stats 3
  load_stats S1
  ok=0
  [ "$(D io_errors)" -ge 1 ] && [ "$(D reopens)" = 0 ] && [ "${S1[streaming]}" = true ] &&
    [ "$((S1[frames] - frames_then))" -ge "$D_FPS" ] && kill -0 "$DPID" 2>/dev/null || ok=1
  check d-fatal-error $ok "io_errors +$(D io_errors), stalls +$(D stalls), reopens +$(D reopens), frames +$((S1[frames] - frames_then)) in the 3 s after; log: $(grep -E 'v4l2: .*(I/O|input/output|restarting|QBUF)' "$DLOG" | head -n3 | tr '\n' '|')"

  # Disconnect: the daemon sees ENODEV, closes (which lets vivid come back: it returns
  # once every handle is closed), reopens on its own and streams on; same process.
  load_stats S0
  t0=$(uptime_s)
  v4l2-ctl -d "$DEV" -c disconnect=1 || fail d-disconnect "v4l2-ctl -c disconnect=1 failed"
  wait_log 'v4l2: .*back after' 30
  local back=$? back_s
  back_s=$(fcalc "$(uptime_s) - $t0")
  wait_stats 1
  local frames_back
  load_stats S1
  frames_back=${S1[frames]:-0}
  wait_stats 3
  load_stats S1
  ok=0
  [ "$back" = 0 ] && grep -qE 'v4l2: .*ENODEV' "$DLOG" && kill -0 "$DPID" 2>/dev/null && [ "$(D reopens)" -ge 1 ] &&
    [ "${S1[streaming]}" = true ] && [ "$((S1[frames] - frames_back))" -ge "$D_FPS" ] &&
    [ "${S1[format]}" = YUYV ] && [ "${S1[width]}" = $D_W ] || ok=1
  check d-disconnect $ok "daemon's log says back ${back_s} s after the press ($(grep -m1 -oE 'v4l2: .*back after.*' "$DLOG" || echo 'no back line')); reopens +$(D reopens), frames +$((S1[frames] - frames_back)) since, same pid: $(kill -0 "$DPID" 2>/dev/null && echo yes || echo no); $(describe_stats S1)"
  grep -E 'v4l2:' "$DLOG" | sed 's/^/  [v4l2 events] /' | head -n 20

  daemon_stop
  rc=$?
  ok=0
  [ "$rc" = 0 ] && grep -q 'stopped:' "$DLOG" || ok=1
  check d-stop-yuyv $ok "SIGTERM: status $rc; $(grep -m1 -oE 'stopped: .*' "$DLOG")"
  [ "$failures" = 0 ] || show_daemon_log

  # --- The other formats: negotiation and streaming only.
  # NV12 with vivid's sequence numbers starting 128 short of 2^32 (wrap_sequence_number,
  # taken at STREAMON): the wrap is no gap. GREY with its timestamps 2^31 s ahead
  # (wrap_timestamp 32 Bit, taken at STREAMON): every frame restamped.
  local f
  for f in $D_OTHER_FORMATS; do
    case "$f" in
      NV12) v4l2-ctl -d "$DEV" -c wrap_sequence_number=1 || fail d-seq-wrap "v4l2-ctl -c wrap_sequence_number=1 failed" ;;
      GREY) v4l2-ctl -d "$DEV" -c wrap_timestamp=2 || fail d-stream-GREY "v4l2-ctl -c wrap_timestamp=2 failed" ;;
    esac
    daemon_start "$f" "${f,,}"
    case "$f" in
      NV12)
        check_stream NV12 $D_W $((D_W * D_H * 3 / 2))
        # Past the wrap (at frame 128): the count of dropped frames stays that of a stream.
        for ((i = 0; i < 30 && ${S1[frames]:-0} < 160; i++)); do
          wait_stats 1
          load_stats S1
        done
        ok=0
        [ "${S1[frames]:-0}" -ge 160 ] && [ "${S1[dropped]}" -lt "${S1[frames]}" ] && [ "${S1[reopens]}" = 0 ] &&
          [ "${S1[streaming]}" = true ] || ok=1
        check d-seq-wrap $ok "sequence from 2^32-128: frames ${S1[frames]}, dropped ${S1[dropped]}, reopens ${S1[reopens]}"
        v4l2-ctl -d "$DEV" -c wrap_sequence_number=0
        ;;
      GREY)
        check_stream GREY $D_W $((D_W * D_H)) all
        grep -q 'timestamps are far from CLOCK_MONOTONIC' "$DLOG"
        check d-ts-wrap $? "restamped ${S1[restamped]} of ${S1[frames]} frames; log: $(grep -m1 -oE 'v4l2: .*timestamps.*' "$DLOG")"
        v4l2-ctl -d "$DEV" -c wrap_timestamp=0
        ;;
    esac
    daemon_stop
    rc=$?
    check "d-stop-$TAG" "$([ "$rc" = 0 ] && echo 0 || echo 1)" "SIGTERM: status $rc; $(grep -m1 -oE 'stopped: .*' "$DLOG")"
    [ "$rc" = 0 ] || show_daemon_log
  done

  # vivid has no MJPEG: asking for it is refused at open, naming what the device offers.
  TAG=mjpeg
  DLOG="$SCRATCH/daemon-$TAG.log"
  timeout 90 "$DAEMON" --source "v4l2:$DEV" --source.format=MJPEG --listen "unix:$SOCK" 2>"$DLOG"
  rc=$?
  ok=0
  [ "$rc" != 0 ] && [ "$rc" != 124 ] && grep -q 'does not offer MJPG' "$DLOG" || ok=1
  check d-refuse-MJPEG $ok "status $rc: $(grep -m1 -oE 'cannot open the source: .{0,90}' "$DLOG")"
  say "INFO daemon end uptime=$(uptime_s)"
}
