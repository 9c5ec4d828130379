#!/bin/busybox sh
# SPDX-License-Identifier: Apache-2.0
# /init of the vivid test's initramfs (busybox sh, PID 1 in the guest): loads the
# modules, mounts the host's root (virtio-9p, read-only) with a fresh /dev, /proc,
# /sys and a tmpfs /run, and runs the payload there with the host's bash. Markers go
# to the serial console as "VIVID-TEST: PASS|FAIL|INFO|DONE ..."; the guest powers
# off at the end whatever happened.
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
. /settings.env

say() { echo "VIVID-TEST: $*"; }
uptime_s() { cut -d' ' -f1 /proc/uptime; }
finish() {
  say "DONE rc=$1 uptime=$(uptime_s)"
  sync
  poweroff -f
  sleep 5
  echo o >/proc/sysrq-trigger
}

echo  # the firmware leaves escape codes on the line
say "PASS boot uptime=$(uptime_s) kernel=$(uname -r)"

nfail=0
for m in $(cat /modules.order); do
  args=""
  [ "$m" = vivid ] && args="$VIVID_PARAMS"
  # shellcheck disable=SC2086
  if ! out=$(insmod "/lib/modules/$m.ko" $args 2>&1); then
    say "FAIL modules insmod $m: $out"
    nfail=$((nfail + 1))
  fi
done
[ "$nfail" = 0 ] && say "PASS modules $(wc -l </modules.order) loaded uptime=$(uptime_s)"

i=0
while [ ! -c /dev/video0 ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
if [ -c /dev/video0 ]; then
  say "PASS video0 $(cat /sys/class/video4linux/video0/name 2>/dev/null)"
else
  say "FAIL video0 no /dev/video0 after insmod vivid"
  finish 1
fi

# cache=loose lets the guest mmap the host's shared libraries; the share is read-only.
i=0
until mount -t 9p -o trans=virtio,version=9p2000.L,cache=loose,msize=524288,ro hostroot /newroot 2>/tmp.err; do
  i=$((i + 1))
  if [ $i -ge 20 ]; then
    say "FAIL hostroot mount: $(cat /tmp.err 2>/dev/null)"
    finish 1
  fi
  sleep 0.2
done
mount -t devtmpfs devtmpfs /newroot/dev
mkdir -p /newroot/dev/shm /newroot/dev/pts
mount -t tmpfs -o mode=1777 tmpfs /newroot/dev/shm
mount -t devpts devpts /newroot/dev/pts
mount -t proc proc /newroot/proc
mount -t sysfs sysfs /newroot/sys
# /run is the guest's scratch space (the host's /tmp stays visible, read-only, so a
# build tree there still runs).
mount -t tmpfs -o mode=755,size=256m tmpfs /newroot/run
mkdir -p /newroot/run/vivid/tmp
if [ -x /newroot/bin/bash ] && [ -r "/newroot$TESTS_DIR/guest-payload.sh" ]; then
  say "PASS hostroot mounted uptime=$(uptime_s)"
else
  say "FAIL hostroot no /bin/bash or $TESTS_DIR/guest-payload.sh in the host's root"
  finish 1
fi

chroot /newroot /usr/bin/env -i PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
  HOME=/run/vivid TMPDIR=/run/vivid/tmp LANG=C.UTF-8 \
  PAYLOAD="$PAYLOAD" TESTS_DIR="$TESTS_DIR" BIN_DIR="$BIN_DIR" \
  /bin/bash "$TESTS_DIR/guest-payload.sh"
rc=$?
finish $rc
