#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Boots a Debian kernel in QEMU (software emulation, TCG) with the kernel's vivid V4L2
# test driver loaded, runs a payload in the guest against the real /dev/video0, and
# passes only if the guest printed a PASS marker for every check it was meant to run and
# no FAIL marker. The guest sees the host's root filesystem read-only over virtio-9p and
# chroots into it, so it runs the host's own v4l2-ctl and the build's marionetted
# against the host's shared libraries.
#
#   tests/vivid/run.sh [--payload v4l2ctl|daemon|all] [--bin-dir DIR] [--kernel VMLINUZ]
#                      [--timeout SECONDS] [--log FILE] [--smp N] [--keep]
#
# --payload   v4l2ctl: v4l2-ctl alone (the harness and the driver); daemon: marionetted
#             against vivid (needs --bin-dir); all (default): both, in one boot.
# --bin-dir   the build's bin directory (marionetted, marionette-client).
# --kernel    a vmlinuz whose /lib/modules/VERSION holds vivid.ko and 9p.ko; default:
#             the newest such one in /boot.
# --timeout   wall-clock limit of the whole boot (default 600 s); the guest is killed
#             and the test fails when it is reached.
# --log       where to keep the guest's serial output (default: a file in the temp dir,
#             printed on failure).
# Exit status: 0 all checks passed; 1 a check failed or a marker is missing; 2 bad
# usage; 3 something the test needs is not installed (qemu, busybox, the kernel).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
payload=all
bin_dir=""
kernel=""
timeout_s=600
log=""
smp=2
keep=0

die() { echo "vivid: $*" >&2; exit 2; }
missing() { echo "vivid: $*" >&2; exit 3; }

while [ $# -gt 0 ]; do
  case "$1" in
    --payload) payload="${2:?}"; shift 2 ;;
    --bin-dir) bin_dir="${2:?}"; shift 2 ;;
    --kernel) kernel="${2:?}"; shift 2 ;;
    --timeout) timeout_s="${2:?}"; shift 2 ;;
    --log) log="${2:?}"; shift 2 ;;
    --smp) smp="${2:?}"; shift 2 ;;
    --keep) keep=1; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown argument: $1" ;;
  esac
done
case "$payload" in v4l2ctl|daemon|all) ;; *) die "--payload must be v4l2ctl, daemon or all" ;; esac
if [ "$payload" != v4l2ctl ]; then
  [ -n "$bin_dir" ] || die "--payload $payload needs --bin-dir"
  bin_dir="$(cd "$bin_dir" && pwd)" || die "no such directory: $bin_dir"
  for b in marionetted marionette-client; do
    [ -x "$bin_dir/$b" ] || die "$bin_dir/$b is not built"
  done
fi

qemu="$(command -v qemu-system-x86_64)" || missing "qemu-system-x86_64 not found (tools/install-deps.sh installs qemu-system-x86)"
busybox=/bin/busybox
[ -x "$busybox" ] && [[ $'\n'"$("$busybox" --list 2>/dev/null)"$'\n' == *$'\n'insmod$'\n'* ]] ||
  missing "$busybox with insmod not found (busybox-static)"
# A dynamic busybox (the busybox package) cannot run in the initramfs, which has no libc.
[[ "$(LC_ALL=C ldd "$busybox" 2>&1 || true)" == *"not a dynamic executable"* ]] ||
  missing "$busybox is not statically linked (install busybox-static)"
command -v v4l2-ctl >/dev/null || missing "v4l2-ctl not found (v4l-utils)"
command -v cpio >/dev/null || missing "cpio not found"

# The kernel: the newest /boot/vmlinuz-* whose modules hold vivid and 9p.
has_modules() { # VERSION
  local dep="/lib/modules/$1/modules.dep"
  [ -r "$dep" ] && grep -q '/vivid\.ko[.a-z]*:' "$dep" && grep -q '/9p\.ko[.a-z]*:' "$dep"
}
if [ -z "$kernel" ]; then
  for v in $(ls /boot 2>/dev/null | sed -n 's/^vmlinuz-//p' | sort -rV); do
    if [ -r "/boot/vmlinuz-$v" ] && has_modules "$v"; then kernel="/boot/vmlinuz-$v"; break; fi
  done
  [ -n "$kernel" ] || missing "no /boot/vmlinuz-* with vivid.ko and 9p.ko under /lib/modules (install linux-image-*-amd64-unsigned)"
fi
[ -r "$kernel" ] || die "cannot read $kernel"
kver="${kernel##*/vmlinuz-}"
has_modules "$kver" || missing "/lib/modules/$kver lacks vivid.ko or 9p.ko"
moddir="/lib/modules/$kver"

work="$(mktemp -d /tmp/vivid-test.XXXXXX)"
cleanup() { if [ "$keep" = 0 ]; then rm -rf "$work"; else echo "vivid: kept $work"; fi; }
trap cleanup EXIT
[ -n "$log" ] || log="$work/serial.log"
: >"$log"

# --- the initramfs: static busybox, the modules in load order, /init and its settings.
root="$work/initramfs"
mkdir -p "$root"/{bin,dev,proc,sys,newroot,lib/modules}
cp "$busybox" "$root/bin/busybox"

# Modules named by file stem (kernel/fs/9p/9p.ko -> 9p), each after what it needs,
# found through modules.dep (what modprobe reads). Compressed ones are unpacked here,
# since busybox's insmod may not read them.
declare -A loaded=()
order=()
dep_line() { grep -E "(^|/)$1\.ko(\.(xz|zst|gz))?:" "$moddir/modules.dep" | head -n1; }
add_module() { # STEM
  local stem="$1" line file deps d
  [ -z "${loaded[$stem]:-}" ] || return 0
  line="$(dep_line "$stem")"
  [ -n "$line" ] || missing "module $stem not in $moddir/modules.dep"
  file="${line%%:*}"
  deps="${line#*:}"
  loaded[$stem]=1
  # modules.dep lists a module's dependencies with the ones the others need last.
  local rev=()
  for d in $deps; do rev=("$d" "${rev[@]}"); done
  for d in "${rev[@]}"; do
    d="${d##*/}"
    add_module "${d%%.ko*}"
  done
  case "$file" in
    *.ko) cp "$moddir/$file" "$root/lib/modules/$stem.ko" ;;
    *.ko.xz) xz -dc "$moddir/$file" >"$root/lib/modules/$stem.ko" ;;
    *.ko.zst) zstd -qdc "$moddir/$file" >"$root/lib/modules/$stem.ko" ;;
    *.ko.gz) gzip -dc "$moddir/$file" >"$root/lib/modules/$stem.ko" ;;
  esac
  order+=("$stem")
}
# virtio-pci and 9p for the host's root; vivid for the camera. A module built into
# the kernel is simply absent from modules.dep: only modular ones are looked up.
for m in virtio_pci 9pnet_virtio 9p vivid; do
  if [ -n "$(dep_line "$m")" ]; then
    add_module "$m"
  elif ! grep -qE "/$m\.ko" "$moddir/modules.builtin" 2>/dev/null; then
    missing "module $m neither in modules.dep nor built in ($moddir)"
  fi
done
printf '%s\n' "${order[@]}" >"$root/modules.order"

# vivid: one instance, video capture only (node_types bit 0), webcam input, the fault
# controls on (no_error_inj=0 is the default; said here because the test relies on it).
cat >"$root/settings.env" <<EOF
VIVID_PARAMS='n_devs=1 node_types=0x1 num_inputs=1 input_types=0x0 no_error_inj=0'
PAYLOAD='$payload'
TESTS_DIR='$here'
BIN_DIR='$bin_dir'
EOF
cp "$here/guest-init.sh" "$root/init"
chmod 755 "$root/init"
(cd "$root" && find . | cpio -o -H newc --quiet) >"$work/initramfs.cpio"

# Under TCG the kernel's own decompression of an xz bzImage takes ~8-11 s. The
# uncompressed vmlinux boots straight into its PVH entry point (an ELF note of type
# 0x12, XEN_ELFNOTE_PHYS32_ENTRY; Debian's kernels have CONFIG_PVH=y), so it is
# unpacked here (~2 s) when it can be; otherwise the bzImage boots as it is.
boot_image="$kernel"
xz_at="$(LC_ALL=C grep -obUaP '\xfd7zXZ\x00' "$kernel" 2>/dev/null | head -n1 | cut -d: -f1 || true)"
# (No pipes into xz or grep -q here: pipefail would count their readers' early exit.)
if [ -n "$xz_at" ] && command -v xz >/dev/null && command -v readelf >/dev/null &&
  xz -dc --single-stream < <(tail -c +"$((xz_at + 1))" "$kernel") >"$work/vmlinux" 2>/dev/null &&
  [[ "$(readelf -n "$work/vmlinux" 2>/dev/null)" == *"(0x00000012)"* ]]; then
  boot_image="$work/vmlinux"
else
  rm -f "$work/vmlinux"
fi

# --- boot. The guest powers itself off when its payload ends (-no-reboot turns a
# panic's reboot into an exit too); `timeout` ends a guest that wedges.
echo "vivid: kernel $kernel (booting $boot_image), payload $payload, timeout ${timeout_s}s, serial log $log"
start_ns=$(date +%s%N)
set +e
timeout --kill-after=10 "$timeout_s" "$qemu" \
  -accel tcg -cpu max -smp "$smp" -m 1024 -nographic -no-reboot -monitor none \
  -kernel "$boot_image" -initrd "$work/initramfs.cpio" \
  -append "console=ttyS0 loglevel=4 panic=-1 rdinit=/init" \
  -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
  -nic none </dev/null >"$log" 2>&1
qrc=$?
set -e
elapsed_ms=$((($(date +%s%N) - start_ns) / 1000000))
elapsed="$((elapsed_ms / 1000)).$(printf %03d $((elapsed_ms % 1000)))"
tr -d '\r' <"$log" >"$work/serial.txt"

fail=0
if [ "$qrc" = 124 ] || [ "$qrc" = 137 ]; then
  echo "vivid: FAIL: the guest did not finish within ${timeout_s}s (qemu killed)"
  fail=1
elif [ "$qrc" != 0 ]; then
  echo "vivid: FAIL: qemu exited with status $qrc"
  fail=1
fi
m() { grep -E "^VIVID-TEST: $1" "$work/serial.txt" || true; }

# The checks each payload must report PASS for.
expect=(boot modules video0 hostroot)
# shellcheck source=checks.sh
. "$here/checks.sh"
case "$payload" in
  v4l2ctl) expect+=("${V4L2CTL_CHECKS[@]}") ;;
  daemon) expect+=("${DAEMON_CHECKS[@]}") ;;
  all) expect+=("${V4L2CTL_CHECKS[@]}" "${DAEMON_CHECKS[@]}") ;;
esac

for c in "${expect[@]}"; do
  [ -n "$c" ] || continue
  if ! grep -qE "^VIVID-TEST: PASS $c( |$)" "$work/serial.txt"; then
    echo "vivid: FAIL: no PASS marker for check '$c'"
    fail=1
  fi
done
if grep -qE '^VIVID-TEST: FAIL' "$work/serial.txt"; then
  fail=1
fi
done_line="$(m 'DONE' | tail -n1)"
[ -n "$done_line" ] || { echo "vivid: FAIL: the guest never reported DONE"; fail=1; }

echo "vivid: guest markers:"
m '(PASS|FAIL|INFO|DONE|TIME)' | sed 's/^/  /'
echo "vivid: wall time ${elapsed}s (qemu status $qrc)"
if [ "$fail" != 0 ]; then
  echo "vivid: ---- guest serial output ($log) ----"
  cat "$work/serial.txt"
  echo "vivid: ---- end of guest serial output ----"
  echo "vivid: FAILED"
  exit 1
fi
echo "vivid: all ${#expect[@]} checks passed"
