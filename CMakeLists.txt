# SPDX-License-Identifier: Apache-2.0
# Marionette: learns an articulated model of a user from video and tracks it.
cmake_minimum_required(VERSION 3.25)
project(marionette VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Articulated-body acquisition and tracking for set-top cameras")

option(MARIONETTE_BUILD_TESTS "Build the unit, API and integration tests" ON)
option(MARIONETTE_BUILD_TOOLS "Build the marionette host CLI" ON)
option(MARIONETTE_BUILD_FIRMWARE_APP "Build marionetted, the kiosk daemon" ON)
option(MARIONETTE_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(MARIONETTE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The library needs OpenCV's core, imgproc and video only; the tools, marionetted's replay
# source and some tests also read and write pictures and videos (imgcodecs, videoio). OFF:
# the library and its tests without those (the arm64 cross build: toolchain/README.md).
option(MARIONETTE_OPENCV_IO "Build what needs OpenCV imgcodecs and videoio (the tools, marionetted)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Internal symbols stay internal: only MN_API functions leave the shared library.
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

include(GNUInstallDirs)
include(cmake/MarionetteWarnings.cmake)

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
if(MARIONETTE_OPENCV_IO)
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc video imgcodecs videoio)
elseif(MARIONETTE_BUILD_TOOLS)
  message(FATAL_ERROR "MARIONETTE_BUILD_TOOLS needs MARIONETTE_OPENCV_IO (OpenCV imgcodecs, videoio)")
else()
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc video)
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
pkg_check_modules(HWY REQUIRED IMPORTED_TARGET libhwy)
# libpng codes the model's link textures and libjpeg-turbo the MJPEG camera frames inside
# the library, which must not depend on OpenCV's imgcodecs (docs/design.md, "Layout").
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)

add_subdirectory(lib)
if(MARIONETTE_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(MARIONETTE_BUILD_FIRMWARE_APP)
  add_subdirectory(firmware_app)
endif()
if(MARIONETTE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(cmake/MarionetteInstall.cmake)
