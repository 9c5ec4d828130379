# SPDX-License-Identifier: Apache-2.0
# Tests by kind, as CTest labels: unit (one stage, closed-form truths, fast),
# api (public header only), integration (the CLI on generated sequences), fuzz (the
# parsers' fuzz corpora replayed, tests/fuzz).
find_package(GTest REQUIRED)
include(GoogleTest)

# mn_add_test(NAME LABEL SOURCES ... LIBS ...): one GoogleTest binary, tests discovered
# into CTest with the given label.
function(mn_add_test name label)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    MN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MN_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    MN_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
  mn_target_defaults(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(unit)
add_subdirectory(api)
add_subdirectory(fuzz)
if(MARIONETTE_BUILD_TOOLS)
  add_subdirectory(integration)
endif()
# vivid: the daemon against the kernel's vivid V4L2 driver in a QEMU guest (label vivid;
# registered only where qemu-system-x86_64 is installed).
option(MARIONETTE_VIVID_TEST "Register the vivid test (the daemon on a real V4L2 driver, in QEMU)" ON)
if(MARIONETTE_VIVID_TEST AND MARIONETTE_BUILD_TOOLS AND MARIONETTE_BUILD_FIRMWARE_APP)
  add_subdirectory(vivid)
endif()
