# SPDX-License-Identifier: Apache-2.0
# lib/pipeline: the calibrate -> acquire -> track state machine behind the C API and the daemon.
add_library(marionette_pipeline STATIC pipeline.cpp frame_slots.cpp acquisition_worker.cpp)
target_link_libraries(marionette_pipeline PUBLIC marionette_acquire marionette_track opencv_core opencv_imgproc Threads::Threads)
mn_target_defaults(marionette_pipeline)
