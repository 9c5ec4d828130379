#!/bin/bash
# SPDX-License-Identifier: Apache-2.0
# Runs in the vivid test's guest, chrooted into the host's root (read-only, over
# virtio-9p), with /dev/video0 from vivid. Prints one "VIVID-TEST: PASS|FAIL <check>
# <measured values>" line per check (run.sh fails on a FAIL or on a missing PASS);
# scratch files live in /run/vivid (tmpfs). Environment: PAYLOAD (v4l2ctl, daemon or
# all), TESTS_DIR (this directory), BIN_DIR (the build's bin directory, for daemon).
set -u
export LC_ALL=C
DEV=/dev/video0
SCRATCH=/run/vivid
failures=0

say() { echo "VIVID-TEST: $*"; }
pass() { say "PASS $*"; }
fail() {
  say "FAIL $*"
  failures=$((failures + 1))
}
# check NAME CONDITION-STATUS DETAILS: PASS or FAIL on the status of the last command.
check() {
  local name="$1" ok="$2"
  shift 2
  if [ "$ok" = 0 ]; then pass "$name $* (t=$(uptime_s))"; else fail "$name $* (t=$(uptime_s))"; fi
}
# Prefixes a file's lines on the console, so the log shows what a check looked at.
show() { # PREFIX FILE [MAX-LINES]
  sed -n "1,${3:-200}p" "$2" | sed "s/^/  [$1] /"
}
uptime_s() { cut -d' ' -f1 /proc/uptime; }

# shellcheck source=guest-v4l2ctl.sh
. "$TESTS_DIR/guest-v4l2ctl.sh"
# shellcheck source=guest-daemon.sh
. "$TESTS_DIR/guest-daemon.sh"

case "$PAYLOAD" in
  v4l2ctl) run_v4l2ctl ;;
  daemon) run_daemon ;;
  all)
    run_v4l2ctl
    run_daemon
    ;;
  *) fail "payload unknown payload '$PAYLOAD'" ;;
esac
say "INFO payload $PAYLOAD finished with $failures failure(s) at uptime $(uptime_s)"
[ "$failures" = 0 ]
