# SPDX-License-Identifier: Apache-2.0
# `marionette replay`: the daemon's state machine (lib/pipeline) offline.
add_library(marionette_replay_tool STATIC replay_command.cpp)
target_include_directories(marionette_replay_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(marionette_replay_tool PUBLIC marionette_tool_common marionette_acquire_tool marionette_pipeline
  ${OpenCV_LIBS})
mn_target_defaults(marionette_replay_tool)
