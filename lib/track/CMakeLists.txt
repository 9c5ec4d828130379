# SPDX-License-Identifier: Apache-2.0
# lib/track: following the model through the frames (paper Sect. 5) and smoothing the
# poses for the gesture client. One source a line, so that adding one is a one-line edit.
add_library(marionette_track STATIC
  pose.cpp
  one_euro.cpp
  chain.cpp
  tracker.cpp
  pose_stream.cpp
  from_textures.cpp
)
target_link_libraries(marionette_track PUBLIC marionette_core marionette_model marionette_kernels opencv_core PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
mn_target_defaults(marionette_track)
