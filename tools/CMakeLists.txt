# SPDX-License-Identifier: Apache-2.0
# The host CLI `marionette` and the libraries behind its subcommands, which the
# integration tests link too.
add_library(marionette_tool_common STATIC common/args.cpp common/progress.cpp common/frame_source.cpp
  common/alloc_counter.cpp
  common/ground_truth.cpp)
target_include_directories(marionette_tool_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(marionette_tool_common PUBLIC marionette_core ${OpenCV_LIBS}
  PRIVATE nlohmann_json::nlohmann_json)
mn_target_defaults(marionette_tool_common)

add_subdirectory(synth)
add_subdirectory(eval)
add_subdirectory(acquire)
add_subdirectory(bench)
add_subdirectory(track)
add_subdirectory(replay)
add_subdirectory(overlay)

add_library(marionette_toolkit INTERFACE)
target_link_libraries(marionette_toolkit INTERFACE marionette_synth marionette_eval marionette_acquire_tool
  marionette_track_tool marionette_replay_tool
  marionette_overlay
  marionette_bench marionette_tool_common)

add_executable(marionette_cli marionette/main.cpp)
set_target_properties(marionette_cli PROPERTIES OUTPUT_NAME marionette)
target_link_libraries(marionette_cli PRIVATE marionette_toolkit)
mn_target_defaults(marionette_cli)
install(TARGETS marionette_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# marionette-client: prints the pose stream of a running marionetted.
add_executable(marionette_client pose_client/pose_client.cpp)
set_target_properties(marionette_client PROPERTIES OUTPUT_NAME marionette-client)
mn_target_defaults(marionette_client)
install(TARGETS marionette_client RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
