# SPDX-License-Identifier: Apache-2.0
# The real `marionette` binary on generated sequences and on broken inputs.
mn_add_test(cli_test integration SOURCES cli_test.cpp cli_runner.cpp
  LIBS marionette_toolkit nlohmann_json::nlohmann_json)
add_dependencies(cli_test marionette_cli)
mn_add_test(frame_source_test integration SOURCES frame_source_test.cpp cli_runner.cpp LIBS marionette_toolkit)
mn_add_test(acquire_cli_test integration SOURCES acquire_cli_test.cpp cli_runner.cpp
  LIBS nlohmann_json::nlohmann_json ${OpenCV_LIBS})
add_dependencies(acquire_cli_test marionette_cli)
mn_add_test(bench_cli_test integration SOURCES bench_cli_test.cpp cli_runner.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(bench_cli_test marionette_cli)
mn_add_test(middlebury_affine_test integration SOURCES middlebury_affine_test.cpp
  LIBS marionette_acquire opencv_imgcodecs)
mn_add_test(overlay_cli_test integration SOURCES overlay_cli_test.cpp cli_runner.cpp
  LIBS nlohmann_json::nlohmann_json ${OpenCV_LIBS})
add_dependencies(overlay_cli_test marionette_cli)
mn_add_test(track_cli_test integration SOURCES track_cli_test.cpp cli_runner.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(track_cli_test marionette_cli)
# marionetted and marionette-client as real processes on real sockets.
mn_add_test(daemon_test integration SOURCES daemon_test.cpp daemon_runner.cpp cli_runner.cpp
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(daemon_test marionette_cli marionetted marionette_client)
# marionetted under faulty clients: real daemon processes, raw sockets. Its frame-rate
# comparisons need the machine to themselves, so its tests run serially: RUN_SERIAL rides
# in after the label, which mn_add_test passes on among the test properties.
if(MARIONETTE_BUILD_FIRMWARE_APP)
  mn_add_test(daemon_fault_test "integration;RUN_SERIAL;TRUE" SOURCES daemon_fault_test.cpp cli_runner.cpp socket_client.cpp
    LIBS nlohmann_json::nlohmann_json)
  add_dependencies(daemon_fault_test marionette_cli marionetted)
endif()
# The daemon's soak (54,000 frames through the tracker and the pose server, in process so
# that allocations are counted): labelled soak as well, to be run alone with
# `ctest -L soak`. It asserts nothing about time, so it may share the machine.
if(MARIONETTE_BUILD_FIRMWARE_APP)
  add_executable(daemon_soak_test daemon_soak_test.cpp cli_runner.cpp socket_client.cpp)
  target_link_libraries(daemon_soak_test PRIVATE marionette::marionette marionetted_core opencv_imgcodecs
    nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(daemon_soak_test PRIVATE MN_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
  mn_target_defaults(daemon_soak_test)
  # Its counting allocators must also replace those the shared libraries call (OpenCV
  # takes pixels from posix_memalign): exported even when no library named them at link.
  foreach(sym malloc calloc realloc free memalign aligned_alloc valloc posix_memalign _Znw* _Zna* _Zdl* _Zda*)
    target_link_options(daemon_soak_test PRIVATE "LINKER:--export-dynamic-symbol=${sym}")
  endforeach()
  add_dependencies(daemon_soak_test marionette_cli)
  add_test(NAME daemon_soak_test COMMAND daemon_soak_test)
  # COST: CTest starts it first, beside the short tests, rather than last and alone (a clone
  # has no CTestCostData.txt to order by).
  set_tests_properties(daemon_soak_test PROPERTIES LABELS "integration;soak" TIMEOUT 1200 COST 1000)
endif()
