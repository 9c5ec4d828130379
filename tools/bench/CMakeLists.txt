# SPDX-License-Identifier: Apache-2.0
# `marionette bench`: Google Benchmark for the kernels, wall time and peak memory for acquisition.
find_package(benchmark REQUIRED)
add_library(marionette_bench STATIC bench_command.cpp)
target_include_directories(marionette_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(marionette_bench PUBLIC marionette_acquire_tool marionette_synth marionette_track benchmark::benchmark
  PRIVATE nlohmann_json::nlohmann_json)
mn_target_defaults(marionette_bench)
