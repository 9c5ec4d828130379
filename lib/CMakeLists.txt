# SPDX-License-Identifier: Apache-2.0
# One static library per stage (internal C++ API, used by tools and tests) and the
# shared library marionette::marionette that exports only the C API.

# lib/core: images, arena, pixel formats, geometry. Highway kernels are compiled for
# every target hwy/foreach_target.h lists and chosen at run time.
add_library(marionette_core STATIC
  core/arena.cpp
  core/message_ring.cpp
  core/file_io.cpp
  core/resident_heap.cpp
  core/geometry.cpp
  core/status.cpp
  core/pixel_format.cpp
  core/pixel_format_reference.cpp
  core/pixel_format_hwy.cpp
  core/mjpeg.cpp)
target_include_directories(marionette_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(marionette_core PUBLIC PkgConfig::HWY PRIVATE PkgConfig::TURBOJPEG)
mn_target_defaults(marionette_core)

# lib/model: the articulated model, its file format (model.json) and its link textures
# (model_bundle: PNG through libpng; cv::Mat from opencv_core only, never imgcodecs).
add_library(marionette_model STATIC model/model.cpp model/model_io.cpp model/model_bundle.cpp model/model_save.cpp
            model/model_generation.cpp)
target_link_libraries(marionette_model PUBLIC marionette_core opencv_core
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::PNG)
mn_target_defaults(marionette_model)

# lib/kernels: the fused warp/residual/Gauss-Newton/mean-field loops, the E-step's
# shape and colour terms and the Sobel pair, Highway + scalar reference.
add_library(marionette_kernels STATIC kernels/warp_kernels_reference.cpp kernels/warp_kernels_hwy.cpp
  kernels/template_cost_reference.cpp kernels/template_cost_hwy.cpp
  kernels/layer_terms_reference.cpp kernels/layer_terms_hwy.cpp kernels/sobel_reference.cpp kernels/sobel_hwy.cpp)
# The layer terms' two versions agree bit for bit only if neither fuses multiply-adds.
set_source_files_properties(kernels/layer_terms_reference.cpp kernels/layer_terms_hwy.cpp
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(marionette_kernels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(marionette_kernels PUBLIC PkgConfig::HWY)
mn_target_defaults(marionette_kernels)

add_subdirectory(acquire)
add_subdirectory(track)
add_subdirectory(pipeline)

# lib/capi: the C boundary.
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.h.in
               ${PROJECT_BINARY_DIR}/include/marionette/version.h @ONLY)
add_library(marionette SHARED capi/capi.cpp)
add_library(marionette::marionette ALIAS marionette)
include(GenerateExportHeader)
generate_export_header(marionette BASE_NAME MN
  EXPORT_FILE_NAME ${PROJECT_BINARY_DIR}/include/marionette/export.h)
target_include_directories(marionette PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(marionette PRIVATE marionette_pipeline marionette_core marionette_model)
set_target_properties(marionette PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  LINK_FLAGS "-Wl,--exclude-libs,ALL")
mn_target_defaults(marionette)
