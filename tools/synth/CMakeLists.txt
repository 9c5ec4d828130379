# SPDX-License-Identifier: Apache-2.0
# `marionette synth`: procedural articulated scenes with exact ground truth.
add_library(marionette_synth STATIC
  texture.cpp
  scene.cpp
  scenes.cpp
  render.cpp
  ground_truth.cpp
  sequence.cpp
  synth_command.cpp)
target_include_directories(marionette_synth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(marionette_synth
  PUBLIC marionette_tool_common marionette_model ${OpenCV_LIBS}
  PRIVATE nlohmann_json::nlohmann_json)
mn_target_defaults(marionette_synth)
