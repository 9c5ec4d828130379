# SPDX-License-Identifier: Apache-2.0
# `marionette acquire`: reads recorded frames and runs lib/acquire.
add_library(marionette_acquire_tool STATIC acquire_command.cpp)
target_include_directories(marionette_acquire_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(marionette_acquire_tool PUBLIC marionette_tool_common marionette_acquire marionette_model
  ${OpenCV_LIBS})
mn_target_defaults(marionette_acquire_tool)
