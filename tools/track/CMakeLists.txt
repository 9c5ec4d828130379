# SPDX-License-Identifier: Apache-2.0
# `marionette track`: follows a model through recorded frames with lib/track.
add_library(marionette_track_tool STATIC track_command.cpp)
target_include_directories(marionette_track_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(marionette_track_tool PUBLIC marionette_tool_common marionette_track marionette_model
  ${OpenCV_LIBS})
mn_target_defaults(marionette_track_tool)
