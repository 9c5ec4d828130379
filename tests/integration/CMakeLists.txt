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
