# SPDX-License-Identifier: Apache-2.0
# `marionette overlay`: a pose stream drawn on its recorded frames.
add_library(marionette_overlay STATIC overlay_command.cpp)
target_include_directories(marionette_overlay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(marionette_overlay PUBLIC marionette_tool_common marionette_eval marionette_model
  ${OpenCV_LIBS})
mn_target_defaults(marionette_overlay)
