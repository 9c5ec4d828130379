# SPDX-License-Identifier: Apache-2.0
mn_add_test(core_test unit
  SOURCES core/arena_test.cpp core/message_ring_test.cpp core/geometry_test.cpp core/image_test.cpp core/pixel_format_test.cpp
          core/mjpeg_test.cpp
  LIBS marionette_core PkgConfig::HWY PkgConfig::TURBOJPEG)
mn_add_test(kernels_test unit SOURCES kernels/warp_kernels_test.cpp kernels/template_cost_test.cpp LIBS marionette_kernels)
mn_add_test(model_test unit SOURCES model/model_io_test.cpp model/model_bundle_test.cpp LIBS marionette_model PkgConfig::PNG)
if(MARIONETTE_BUILD_TOOLS)
  mn_add_test(synth_test unit SOURCES synth/synth_test.cpp LIBS marionette_toolkit)
  mn_add_test(eval_test unit SOURCES eval/assignment_test.cpp eval/eval_test.cpp eval/pose_log_test.cpp LIBS marionette_toolkit)
endif()
mn_add_test(acquire_test unit
  SOURCES acquire/registration_test.cpp acquire/layers_test.cpp acquire/joints_test.cpp acquire/tree_test.cpp
          acquire/features_test.cpp acquire/track_cluster_test.cpp acquire/link_split_test.cpp acquire/support_refine_test.cpp
          acquire/colour_parts_test.cpp
  LIBS marionette_acquire opencv_imgcodecs)
mn_add_test(track_test unit
  SOURCES
    track/one_euro_test.cpp
    track/chain_test.cpp
    track/tracker_test.cpp
    track/pose_stream_test.cpp
  LIBS marionette_track nlohmann_json::nlohmann_json)
mn_add_test(pipeline_test unit SOURCES pipeline/pipeline_test.cpp LIBS marionette_pipeline nlohmann_json::nlohmann_json)
# Its own binary: it replaces the process's allocation functions to count them.
mn_add_test(track_alloc_test unit SOURCES track/tracker_alloc_test.cpp LIBS marionette_track)
if(MARIONETTE_BUILD_FIRMWARE_APP)
  mn_add_test(daemon_config_test unit SOURCES daemon/config_test.cpp daemon/client_command_test.cpp
    LIBS marionetted_config nlohmann_json::nlohmann_json)
  mn_add_test(v4l2_capture_test unit SOURCES daemon/v4l2_capture_test.cpp daemon/fake_v4l2_device.cpp
    LIBS marionetted_capture nlohmann_json::nlohmann_json)
endif()
