# SPDX-License-Identifier: Apache-2.0
# marionetted, the kiosk daemon (capture backends, pose server, config, systemd).
# marionetted_config: the daemon's parsers, on their own so that unit tests and the fuzz
# targets (tests/fuzz) link them without the daemon: the config file and its
# command-line overrides (config.h, inih), and the commands clients send (client_command.h).
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
add_library(marionetted_config STATIC config.cpp client_command.cpp)
target_include_directories(marionetted_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(marionetted_config PRIVATE PkgConfig::INIH nlohmann_json::nlohmann_json)
mn_target_defaults(marionetted_config)

# marionetted_capture: V4L2 capture (v4l2/), free of OpenCV and of the tracker, so that
# its unit tests drive it over a scripted device and the platform tests cross-build it.
add_library(marionetted_capture STATIC clock.cpp v4l2/v4l2_capture.cpp v4l2/kernel_device.cpp)
target_include_directories(marionetted_capture PUBLIC ${PROJECT_SOURCE_DIR}/firmware_app)
# mn_pixel_format only: the public headers, not the library
target_include_directories(marionetted_capture PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/include)
mn_target_defaults(marionetted_capture)

# How replay: reads recordings (replay_reader.h): through OpenCV's imgcodecs and videoio
# (any frames directory or video; needs the tools' reader), or, OFF, frames directories
# only through libpng and TurboJPEG, so that a kiosk's daemon maps no OpenCV I/O library.
set(_mn_opencv_replay_default ON)  # off by default where OpenCV's I/O is (MARIONETTE_OPENCV_IO)
if(DEFINED MARIONETTE_OPENCV_IO AND NOT MARIONETTE_OPENCV_IO)
  set(_mn_opencv_replay_default OFF)
endif()
option(MARIONETTED_OPENCV_REPLAY "marionetted replays videos too, through OpenCV imgcodecs/videoio"
  ${_mn_opencv_replay_default})
if(MARIONETTED_OPENCV_REPLAY AND NOT TARGET marionette_tool_common)
  message(WARNING "marionetted is not built: MARIONETTED_OPENCV_REPLAY needs the tools' reader (MARIONETTE_BUILD_TOOLS=ON), or configure with MARIONETTED_OPENCV_REPLAY=OFF")
  return()
endif()
# marionetted itself: the frame loop (daemon.cpp), its sources (replay_source +
# a replay reader, v4l2/), the pose server and the journald log. It talks to the
# tracker only through the public C API (libmarionette).
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(marionetted_core STATIC daemon.cpp log.cpp pose_server.cpp source.cpp replay_source.cpp v4l2/v4l2_source.cpp)
target_include_directories(marionetted_core PUBLIC ${PROJECT_SOURCE_DIR}/firmware_app)
target_link_libraries(marionetted_core
  PUBLIC marionetted_config marionetted_capture marionette::marionette marionette_core
  PRIVATE PkgConfig::SYSTEMD Threads::Threads)
# The two replay readers, one linked into each daemon binary.
add_library(marionetted_replay_lean STATIC replay_reader_lean.cpp)
target_link_libraries(marionetted_replay_lean PRIVATE marionette_core PkgConfig::PNG PkgConfig::TURBOJPEG)
target_include_directories(marionetted_replay_lean PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/include)
mn_target_defaults(marionetted_replay_lean)
if(TARGET marionette_tool_common)
  add_library(marionetted_replay_opencv STATIC replay_reader_opencv.cpp)
  target_link_libraries(marionetted_replay_opencv PRIVATE marionette_tool_common)
  target_include_directories(marionetted_replay_opencv PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/include)
  mn_target_defaults(marionetted_replay_opencv)
endif()
mn_target_defaults(marionetted_core)
add_executable(marionetted main.cpp)
if(MARIONETTED_OPENCV_REPLAY)
  target_link_libraries(marionetted PRIVATE marionetted_core marionetted_replay_opencv)
else()
  target_link_libraries(marionetted PRIVATE marionetted_core marionetted_replay_lean)
endif()
mn_target_defaults(marionetted)
# The lean daemon beside it, not installed: the tests show it streams the same and maps
# none of OpenCV's I/O libraries, and the memory report measures it (docs/daemon.md, "Memory").
if(MARIONETTED_OPENCV_REPLAY)
  add_executable(marionetted-lean main.cpp)
  target_link_libraries(marionetted-lean PRIVATE marionetted_core marionetted_replay_lean)
  mn_target_defaults(marionetted-lean)
endif()
install(TARGETS marionetted RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
configure_file(marionetted.service.in ${CMAKE_CURRENT_BINARY_DIR}/marionetted.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/marionetted.service DESTINATION lib/systemd/system)
install(FILES marionetted.sysusers DESTINATION lib/sysusers.d RENAME marionetted.conf)
install(FILES marionetted.conf.example DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/marionetted RENAME marionetted.conf)
