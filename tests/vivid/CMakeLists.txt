# SPDX-License-Identifier: Apache-2.0
# marionetted on a real kernel's V4L2 driver: Debian's kernel booted in QEMU (TCG) with
# vivid, the daemon run in the guest against /dev/video0 and vivid's fault controls
# (tests/vivid/README.md). Registered when qemu-system-x86_64 is installed; the kernel,
# busybox-static and v4l-utils come from tools/install-deps.sh, and run.sh fails, naming
# what is missing, without them. Label vivid: `ctest --preset ci -L vivid` runs it alone.
if(CMAKE_CROSSCOMPILING OR NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  return()  # the guest is x86-64 and runs the build's own binaries
endif()
find_program(MN_QEMU_SYSTEM_X86_64 qemu-system-x86_64)
if(NOT MN_QEMU_SYSTEM_X86_64)
  message(STATUS "vivid test: qemu-system-x86_64 not found; not registered (tools/install-deps.sh installs it)")
  return()
endif()
# The guest's own limit (run.sh --timeout) ends a wedged guest with its serial log
# printed; CTest's TIMEOUT is only the backstop behind it.
add_test(NAME vivid_v4l2_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh --payload all --bin-dir ${PROJECT_BINARY_DIR}/bin
          --timeout 720 --log ${CMAKE_CURRENT_BINARY_DIR}/vivid-serial.log)
# RUN_SERIAL: its rates are measured under software emulation, which needs the cores.
set_tests_properties(vivid_v4l2_test PROPERTIES LABELS vivid RUN_SERIAL TRUE TIMEOUT 780)
