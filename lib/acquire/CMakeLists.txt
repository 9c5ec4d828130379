# SPDX-License-Identifier: Apache-2.0
# lib/acquire: the model from the video alone (paper Sect. 3-4).
add_library(marionette_acquire STATIC registration.cpp motion_hypotheses.cpp layers.cpp links.cpp link_split.cpp colour_parts.cpp hinge_parts.cpp window_residuals.cpp support_refine.cpp motion_rewalk.cpp pinned_joints.cpp acquire.cpp
  stages/state.cpp stages/paper/tracks.cpp stages/paper/layers.cpp stages/paper/links.cpp stages/paper/joints.cpp
  stages/added/window_check.cpp stages/added/hypotheses.cpp stages/added/supports.cpp stages/added/joints.cpp)
include(${CMAKE_CURRENT_LIST_DIR}/tracks_cluster.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/joints_tree.cmake)
target_link_libraries(marionette_acquire PUBLIC marionette_core marionette_model marionette_kernels
  opencv_core opencv_imgproc opencv_video PRIVATE Eigen3::Eigen)
mn_target_defaults(marionette_acquire)
