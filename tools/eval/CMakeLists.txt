# SPDX-License-Identifier: Apache-2.0
# `marionette eval`: ground truth, pose logs, assignment and Table-1 scoring.
add_library(marionette_eval STATIC
  pose_log.cpp assignment.cpp eval.cpp supports.cpp eval_command.cpp)
target_include_directories(marionette_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(marionette_eval PUBLIC marionette_tool_common marionette_model
  PRIVATE nlohmann_json::nlohmann_json)
mn_target_defaults(marionette_eval)
