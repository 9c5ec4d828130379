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
  # The folders go only to the sources that name them: they differ from clone to clone, and
  # on every other source they would keep ccache from sharing the object between clones.
  foreach(src IN LISTS T_SOURCES)
    file(READ ${src} text)
    get_source_file_property(defs ${src} COMPILE_DEFINITIONS)
    if(text MATCHES "MN_(SOURCE|SHARED|BIN)_DIR" AND NOT defs MATCHES "MN_BIN_DIR")
      set_property(SOURCE ${src} APPEND PROPERTY COMPILE_DEFINITIONS
        MN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        MN_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
        MN_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
    endif()
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${src})
  endforeach()
  mn_target_defaults(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(unit)
add_subdirectory(api)
add_subdirectory(fuzz)
add_subdirectory(reliability)
if(MARIONETTE_BUILD_TOOLS)
  add_subdirectory(integration)
endif()
# vivid: the daemon against the kernel's vivid V4L2 driver in a QEMU guest (label vivid;
# registered only where qemu-system-x86_64 is installed).
option(MARIONETTE_VIVID_TEST "Register the vivid test (the daemon on a real V4L2 driver, in QEMU)" ON)
if(MARIONETTE_VIVID_TEST AND MARIONETTE_BUILD_TOOLS AND MARIONETTE_BUILD_FIRMWARE_APP)
  add_subdirectory(vivid)
endif()
