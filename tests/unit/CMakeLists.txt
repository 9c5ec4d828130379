# SPDX-License-Identifier: Apache-2.0
mn_add_test(core_test unit
  SOURCES core/arena_test.cpp core/message_ring_test.cpp core/geometry_test.cpp core/image_test.cpp core/pixel_format_test.cpp
          core/mjpeg_test.cpp core/resident_heap_test.cpp
  LIBS marionette_core PkgConfig::HWY PkgConfig::TURBOJPEG)
mn_add_test(kernels_test unit SOURCES kernels/warp_kernels_test.cpp kernels/template_cost_test.cpp kernels/layer_terms_test.cpp
  kernels/sobel_test.cpp
  LIBS marionette_kernels)
mn_add_test(model_test unit SOURCES model/model_io_test.cpp model/model_bundle_test.cpp LIBS marionette_model PkgConfig::PNG)
if(MARIONETTE_BUILD_TOOLS)
  mn_add_test(synth_test unit SOURCES synth/synth_test.cpp LIBS marionette_toolkit)
  mn_add_test(eval_test unit SOURCES eval/assignment_test.cpp eval/eval_test.cpp eval/pose_log_test.cpp
    eval/supports_test.cpp LIBS marionette_toolkit)
endif()
if(MARIONETTE_OPENCV_IO)  # features_test reads a picture
  mn_add_test(acquire_test unit
    SOURCES acquire/registration_test.cpp acquire/layers_test.cpp acquire/joints_test.cpp acquire/tree_test.cpp
            acquire/features_test.cpp acquire/track_cluster_test.cpp acquire/link_split_test.cpp acquire/support_refine_test.cpp
            acquire/colour_parts_test.cpp acquire/hinge_parts_test.cpp acquire/window_colour_test.cpp
            acquire/links_test.cpp acquire/motion_rewalk_test.cpp acquire/pinned_joints_test.cpp
            acquire/stage_flags_test.cpp
    LIBS marionette_acquire opencv_imgcodecs)
endif()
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
# Cross-built for arm64 and run under qemu-aarch64 (toolchain/aarch64-linux-gnu.cmake): qemu's
# default `max` CPU has 512-bit SVE vectors, so the tests above exercise NEON, SVE and SVE2;
# these run the SIMD equivalence tests again on the targets Highway keeps for 256-bit SVE
# (SVE_256, e.g. Neoverse V1) and 128-bit SVE2 (SVE2_128, e.g. Neoverse N2), and fail if the
# emulated CPU did not make Highway dispatch to them.
if(CMAKE_CROSSCOMPILING_EMULATOR AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  foreach(vl "256;SVE_256" "128;SVE2_128")
    list(GET vl 0 bits)
    list(GET vl 1 target)
    math(EXPR bytes "${bits} / 8")
    add_test(NAME kernels_test.sve${bits} COMMAND kernels_test "--gtest_filter=*/${target}:WarpKernelsTargets.*")
    add_test(NAME core_test.pixel_format_sve${bits} COMMAND core_test "--gtest_filter=*/${target}:PixelFormatTargets.*")
    set_tests_properties(kernels_test.sve${bits} core_test.pixel_format_sve${bits} PROPERTIES LABELS unit
      ENVIRONMENT "QEMU_CPU=max,sve-default-vector-length=${bytes};MN_EXPECT_HWY_TARGETS=NEON SVE SVE2 ${target}")
  endforeach()
endif()
