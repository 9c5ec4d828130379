#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs everything Marionette builds and tests with, from Debian's packages only.
# Idempotent: when every package is already installed it changes nothing and needs no network.
# --aarch64: also the arm64 cross build's (tools/test-aarch64.sh): the cross compiler,
# qemu-user and the arm64 -dev packages (multiarch: adds the dpkg architecture arm64).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libopencv-dev libeigen3-dev libhwy-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-format universal-ctags ccache
  libpng-dev libturbojpeg0-dev libinih-dev libsystemd-dev
  clang libclang-rt-14-dev
  qemu-system-x86 busybox-static v4l-utils cpio xz-utils
)
# OpenCV: core, imgproc and video only; libopencv-dev:arm64 and imgcodecs/videoio:arm64
# cannot be installed beside the amd64 ones (toolchain/README.md).
AARCH64_PACKAGES=(
  g++-aarch64-linux-gnu qemu-user
  libhwy-dev:arm64 libgtest-dev:arm64 libgmock-dev:arm64 libpng-dev:arm64 libturbojpeg0-dev:arm64
  libinih-dev:arm64 libsystemd-dev:arm64
  libopencv-core-dev:arm64 libopencv-imgproc-dev:arm64 libopencv-video-dev:arm64
)
aarch64=0
for arg in "$@"; do
  case "$arg" in
    --aarch64) aarch64=1; PACKAGES+=("${AARCH64_PACKAGES[@]}") ;;
    *) echo "usage: $0 [--aarch64]" >&2; exit 2 ;;
  esac
done

# The vivid test (tests/vivid) boots Debian's own kernel in QEMU for its vivid driver:
# any installed linux-image-VERSION-amd64-unsigned will do (not -cloud, which has no
# media drivers, nor -rt). When there is none, the one linux-image-amd64 points at now.
kernel_installed() {
  dpkg-query -W -f='${Package} ${Status}\n' 'linux-image-*-amd64-unsigned' 2>/dev/null |
    grep -vE -- '-(cloud|rt)-amd64-unsigned ' | grep -qE '^linux-image-[0-9][^ ]*-amd64-unsigned install ok installed$'
}
need_kernel=0
if [ "$(dpkg --print-architecture)" = amd64 ] && ! kernel_installed; then
  need_kernel=1
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ] && [ "$need_kernel" = 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages (and a kernel for the vivid test) already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
if [ "$aarch64" = 1 ] && ! dpkg --print-foreign-architectures | grep -qx arm64; then
  $SUDO dpkg --add-architecture arm64
fi
$SUDO apt-get update -q
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
if [ "$need_kernel" = 1 ]; then
  abi="$(apt-cache depends linux-image-amd64 2>/dev/null | sed -n 's/^ *Depends: linux-image-\([0-9][^ ]*-amd64\)$/\1/p' | head -n1)"
  kernel="linux-image-$abi-unsigned"
  if [ -z "$abi" ] || ! apt-cache show "$kernel" >/dev/null 2>&1; then
    kernel="$(apt-cache search --names-only '^linux-image-[0-9][^ ]*-[0-9]+-amd64-unsigned$' | cut -d' ' -f1 | sort -V | tail -n1)"
  fi
  [ -n "$kernel" ] || { echo "install-deps: no linux-image-*-amd64-unsigned package in apt's lists" >&2; exit 1; }
  echo "install-deps: installing $kernel (for the vivid test; no initramfs is built for it)"
  # INITRD=No: the kernel's initramfs-tools hook skips building an initramfs, which the
  # test does not use and which takes minutes; nothing about the machine's boot changes
  # (the package's other hooks only update /vmlinuz links). Packages of the same source
  # (linux-libc-dev, ...) are left at their versions.
  $SUDO env INITRD=No DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
    -o APT::Get::Upgrade-By-Source-Package=false "$kernel"
fi
