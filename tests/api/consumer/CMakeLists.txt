# SPDX-License-Identifier: Apache-2.0
# A program outside the project that finds the installed library the two ways an
# integrator would: the CMake package and pkg-config.
cmake_minimum_required(VERSION 3.25)
project(marionette_consumer C)
find_package(marionette REQUIRED)
add_executable(consumer_cmake ${CMAKE_CURRENT_SOURCE_DIR}/../api_c_test.c)
target_link_libraries(consumer_cmake PRIVATE marionette::marionette)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MN REQUIRED IMPORTED_TARGET marionette)
add_executable(consumer_pkgconfig ${CMAKE_CURRENT_SOURCE_DIR}/../api_c_test.c)
target_link_libraries(consumer_pkgconfig PRIVATE PkgConfig::MN)
