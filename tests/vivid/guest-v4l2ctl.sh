# SPDX-License-Identifier: Apache-2.0
# Payload phase 1 (sourced by guest-payload.sh): v4l2-ctl alone against vivid, to prove
# the harness and to see what the driver does before the daemon meets it.

CTL_W=640
CTL_H=480
CTL_FPS=25

# Summarises `v4l2-ctl --verbose --stream-mmap` output ("cap dqbuf: I seq: S bytesused:
# B ts: T ... (flags)"): frames, sequence gaps, timestamps not increasing, buffers
# flagged "error", buffers not flagged ts-monotonic, first sequence, smallest bytesused.
stream_summary() { # FILE
  awk '
    /^cap dqbuf:/ {
      seq = ""; ts = ""; used = ""
      for (i = 1; i <= NF; i++) {
        if ($i == "seq:") seq = $(i + 1) + 0
        if ($i == "bytesused:") used = $(i + 1) + 0
        if ($i == "ts:") ts = $(i + 1) + 0
      }
      if (n == 0) { first = seq; minused = used }
      else {
        if (seq > prev + 1) { gaps += seq - prev - 1; ev = ev sprintf("%sgap@%.0f+%d", ev ? "," : "", seq, seq - prev - 1) }
        if (seq <= prev) backwards++
        if (ts <= prevts) nonmono++
      }
      if (used < minused) minused = used
      if ($0 ~ /[(, ]error[,)]/) { errors++; ev = ev sprintf("%serror@%.0f", ev ? "," : "", seq) }
      if ($0 !~ /ts-monotonic/) notmono++
      prev = seq; prevts = ts; n++
      if (n == 1) t0 = ts
      t1 = ts
    }
    END {
      fps = (n > 1 && t1 > t0) ? (n - 1) / (t1 - t0) : 0
      printf "frames=%d first_seq=%.0f gaps=%d seq_backwards=%d ts_not_increasing=%d errors=%d not_ts_monotonic=%d min_bytesused=%d fps=%.2f events=%s\n",
        n, first, gaps, backwards, nonmono, errors, notmono, minused, fps, ev ? ev : "none"
    }' "$1"
}
field() { # SUMMARY KEY: the value of KEY=VALUE among SUMMARY's words
  local w
  for w in $1; do
    if [ "${w%%=*}" = "$2" ]; then
      echo "${w#*=}"
      return
    fi
  done
}

# Streams COUNT frames in FORMAT at CTL_WxCTL_H, CTL_FPS into OUT.raw, verbose log in OUT.log.
ctl_stream() { # FORMAT COUNT OUT
  timeout 120 v4l2-ctl -d "$DEV" --set-fmt-video="width=$CTL_W,height=$CTL_H,pixelformat=$1" \
    --set-parm="$CTL_FPS" --stream-mmap=4 --stream-count="$2" --stream-to="$3.raw" --verbose \
    >"$3.log" 2>&1
}

run_v4l2ctl() {
  local out s ok sizeimage frames
  say "INFO v4l2ctl start uptime=$(uptime_s)"

  v4l2-ctl -d "$DEV" --info >"$SCRATCH/info.txt" 2>&1
  grep -q 'Driver name *: vivid' "$SCRATCH/info.txt" && grep -q 'Streaming' "$SCRATCH/info.txt"
  check ctl-info $? "$(sed -n 's/^[[:space:]]*Card type *: */card=/p' "$SCRATCH/info.txt")"

  v4l2-ctl -d "$DEV" --list-formats >"$SCRATCH/formats.txt" 2>&1
  local fmts
  fmts="$(sed -n "s/.*\]: '\([A-Z0-9 ]*\)'.*/\1/p" "$SCRATCH/formats.txt" | tr -d ' ' | tr '\n' ',')"
  ok=0
  for f in YUYV NV12 GREY; do echo ",$fmts" | grep -q ",$f," || ok=1; done
  # The daemon also reads MJPEG; vivid has no compressed capture format, so that is
  # reported, not required.
  check ctl-formats $ok "formats=${fmts%,} mjpeg=$(echo ",$fmts" | grep -q ',MJPG,' && echo yes || echo no)"

  v4l2-ctl -d "$DEV" --list-ctrls >"$SCRATCH/ctrls.txt" 2>&1
  ok=0
  for c in disconnect percentage_of_dropped_buffers inject_v4l2_buf_flag_error; do
    if grep -qE "^ *$c 0x" "$SCRATCH/ctrls.txt"; then
      say "INFO control $(grep -E "^ *$c 0x" "$SCRATCH/ctrls.txt" | sed 's/^ *//; s/  */ /g')"
    else
      ok=1
    fi
  done
  check ctl-controls $ok "fault controls $(grep -cE '^ *(percentage_of_dropped|disconnect|inject_|wrap_)' "$SCRATCH/ctrls.txt") of $(grep -c ' 0x' "$SCRATCH/ctrls.txt")"
  show ctrls "$SCRATCH/ctrls.txt" 200 | grep -E 'percentage_of|disconnect|inject_|wrap_'

  # Plain streaming in two formats: every frame whole, increasing sequence numbers from
  # (about) 0, increasing CLOCK_MONOTONIC timestamps.
  for f in YUYV NV12; do
    out="$SCRATCH/stream-$f"
    ctl_stream "$f" 10 "$out"
    local rc=$?
    s="$(stream_summary "$out.log")"
    sizeimage="$(sed -n 's/^[[:space:]]*Size Image *: *//p' "$out.log" | tail -n1)"
    frames="$(field "$s" frames)"
    # Under TCG vivid's frame thread may miss a tick (it numbers the frame anyway, a
    # gap), even the first: a few gaps are tolerated, and reported.
    ok=0
    [ "$rc" = 0 ] && [ "$frames" = 10 ] && [ "$(field "$s" first_seq)" -le 3 ] && [ "$(field "$s" gaps)" -le 3 ] &&
      [ "$(field "$s" seq_backwards)" = 0 ] && [ "$(field "$s" ts_not_increasing)" = 0 ] &&
      [ "$(field "$s" not_ts_monotonic)" = 0 ] && [ "$(field "$s" errors)" = 0 ] &&
      [ -n "$sizeimage" ] && [ "$(stat -c %s "$out.raw")" = "$((10 * sizeimage))" ] &&
      [ "$(field "$s" min_bytesused)" = "$sizeimage" ] || ok=1
    check "ctl-stream-$f" $ok "rc=$rc ${CTL_W}x${CTL_H}@${CTL_FPS} sizeimage=$sizeimage file=$(stat -c %s "$out.raw" 2>/dev/null) $s"
    [ $ok = 0 ] || show "$f" "$out.log" 60
    rm -f "$out.raw"
  done

  # wrap_sequence_number, taken at STREAMON: the sequence starts 128 short of 2^32 (the
  # daemon's d-seq-wrap relies on it).
  out="$SCRATCH/seqwrap"
  v4l2-ctl -d "$DEV" -c wrap_sequence_number=1
  ctl_stream YUYV 4 "$out"
  rc=$?
  v4l2-ctl -d "$DEV" -c wrap_sequence_number=0
  s="$(stream_summary "$out.log")"
  ok=0
  [ "$rc" = 0 ] && [ "$(field "$s" frames)" = 4 ] && [ "$(field "$s" first_seq)" -ge $((4294967296 - 128)) ] || ok=1
  check ctl-seq-wrap $ok "rc=$rc $s"
  rm -f "$out.raw"

  # V4L2_BUF_FLAG_ERROR from a second process while streaming: one buffer so flagged.
  out="$SCRATCH/errflag"
  ctl_stream YUYV 40 "$out" &
  local pid=$!
  sleep 0.8
  v4l2-ctl -d "$DEV" -c inject_v4l2_buf_flag_error=1
  local crc=$?
  wait $pid
  local rc=$?
  s="$(stream_summary "$out.log")"
  ok=0
  # v4l2-ctl does not count a buffer flagged error towards --stream-count: 41 buffers.
  [ "$rc" = 0 ] && [ "$crc" = 0 ] && [ "$(field "$s" frames)" -ge 40 ] && [ "$(field "$s" errors)" = 1 ] || ok=1
  check ctl-error-flag $ok "rc=$rc ctrl_rc=$crc $s"
  [ $ok = 0 ] || show errflag "$out.log" 80
  grep -E '^cap dqbuf:.*[(, ]error[,)]' "$out.log" | sed 's/^/  [errflag] /'
  rm -f "$out.raw"

  # Dropped buffers: a baseline, then 50% dropped; the drops are sequence gaps.
  out="$SCRATCH/base"
  ctl_stream YUYV 40 "$out"
  local base
  base="$(stream_summary "$out.log")"
  rm -f "$out.raw"
  out="$SCRATCH/drop"
  v4l2-ctl -d "$DEV" -c percentage_of_dropped_buffers=50
  crc=$?
  ctl_stream YUYV 40 "$out"
  rc=$?
  v4l2-ctl -d "$DEV" -c percentage_of_dropped_buffers=0
  s="$(stream_summary "$out.log")"
  ok=0
  [ "$rc" = 0 ] && [ "$crc" = 0 ] && [ "$(field "$s" frames)" = 40 ] &&
    [ "$(field "$s" gaps)" -ge 10 ] && [ "$(field "$s" gaps)" -gt "$(($(field "$base" gaps) + 5))" ] || ok=1
  check ctl-drop $ok "rc=$rc baseline: $(field "$base" gaps) gaps in $(field "$base" frames) frames; 50%: $s"
  rm -f "$out.raw"

  # Disconnect: the streaming v4l2-ctl stops early (it says "qbuf error", or "VIDIOC_DQBUF:
  # failed: No such device" when the press lands while it waits for a buffer, and exits 0,
  # so its status proves nothing); once every handle is closed the device answers again.
  out="$SCRATCH/disc"
  ctl_stream YUYV 200 "$out" &
  pid=$!
  sleep 1.5
  v4l2-ctl -d "$DEV" -c disconnect=1
  crc=$?
  wait $pid
  rc=$?
  s="$(stream_summary "$out.log")"
  local back=1 i
  for i in $(seq 1 20); do
    if v4l2-ctl -d "$DEV" --info >/dev/null 2>&1; then
      back=0
      break
    fi
    sleep 0.2
  done
  ok=0
  [ "$crc" = 0 ] && [ "$(field "$s" frames)" -ge 1 ] && [ "$(field "$s" frames)" -lt 200 ] &&
    grep -qiE 'error|no such device|ENODEV' "$out.log" && [ "$back" = 0 ] || ok=1
  check ctl-disconnect $ok "stream_rc=$rc ctrl_rc=$crc reopened=$([ $back = 0 ] && echo yes || echo no) $s"
  grep -iE 'error|no such device|ENODEV' "$out.log" | head -n5 | sed 's/^/  [disconnect] /'
  rm -f "$out.raw"

  # The device streams again after the reconnect.
  out="$SCRATCH/after"
  ctl_stream YUYV 10 "$out"
  rc=$?
  s="$(stream_summary "$out.log")"
  ok=0
  [ "$rc" = 0 ] && [ "$(field "$s" frames)" = 10 ] || ok=1
  check ctl-after-disconnect $ok "rc=$rc $s"
  rm -f "$out.raw"
  say "INFO v4l2ctl end uptime=$(uptime_s)"
}
