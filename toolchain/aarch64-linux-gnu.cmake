# SPDX-License-Identifier: Apache-2.0
# Cross build for 64-bit Arm Linux (aarch64) on a Debian amd64 host, with Debian's cross
# compilers (g++-aarch64-linux-gnu) and multiarch arm64 packages (dpkg --add-architecture
# arm64; libhwy-dev:arm64 ...), tests run on the host under qemu-aarch64 (user mode).
# tools/test-aarch64.sh installs all of it, configures (preset aarch64), builds and tests.
#
#   cmake --preset aarch64     # = -DCMAKE_TOOLCHAIN_FILE=toolchain/aarch64-linux-gnu.cmake
#
# OpenCV: libopencv-dev:arm64 cannot be installed beside the host's libopencv-dev:amd64
# (it is not Multi-Arch: same, and libopencv-imgcodecs406:arm64 needs libgdal32:arm64,
# which is not either). The library needs only core, imgproc and video, whose arm64 -dev
# packages do co-install; they come without OpenCVConfig.cmake (that is libopencv-dev's),
# so without an arm64 OpenCV config this file points find_package(OpenCV) at
# toolchain/opencv-aarch64/, which imports those modules from the multiarch directories.
# Configure with MARIONETTE_OPENCV_IO=OFF (the preset does): no imgcodecs or videoio.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(MN_TRIPLET aarch64-linux-gnu)

set(CMAKE_C_COMPILER ${MN_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${MN_TRIPLET}-g++)
# Multiarch: the arm64 packages live in /usr/lib/aarch64-linux-gnu, beside the host's.
set(CMAKE_LIBRARY_ARCHITECTURE ${MN_TRIPLET})

# Headers, libraries and packages from the target's directories only (/usr/lib/<triplet>,
# arch-independent /usr/include and /usr/share), programs from the host.
set(CMAKE_FIND_ROOT_PATH /usr/${MN_TRIPLET} /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config: the arm64 .pc files (and the arch-independent ones), never the host's.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/${MN_TRIPLET}/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")
unset(ENV{PKG_CONFIG_SYSROOT_DIR})

if(NOT EXISTS /usr/lib/${MN_TRIPLET}/cmake/opencv4/OpenCVConfig.cmake)
  set(OpenCV_DIR ${CMAKE_CURRENT_LIST_DIR}/opencv-aarch64 CACHE PATH "OpenCV config for the arm64 modules")
endif()

# Tests (and gtest_discover_tests, at build time) run the arm64 binaries through this.
# -L /: the loader and every library at their real paths, i.e. the multiarch libc6:arm64's
# /lib/ld-linux-aarch64.so.1 with its own libc.so.6 (the arm64 -dev packages bring it).
# Not -L /usr/aarch64-linux-gnu: that loader is the cross toolchain's libc build
# (libc6-arm64-cross, 2.36-8cross1), which would load the multiarch libc.so.6 (2.36-9+deb12u15:
# the arm64 libraries are linked against it); a loader and libc of different builds broke
# pthread_create (a test's first OpenCV parallel_for_, starting TBB's threads, hung).
# QEMU_CPU in the environment picks the CPU (default: max, which has NEON, SVE and SVE2).
find_program(MN_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static)
if(MN_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${MN_QEMU_AARCH64} -L /)
else()
  message(WARNING "qemu-aarch64 not found (Debian: qemu-user): the tests cannot run on this host")
endif()
