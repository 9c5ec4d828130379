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

if(NOT TARGET marionette_tool_common)
  message(WARNING "marionetted is not built: its replay source reads recordings with the tools' reader (configure with MARIONETTE_BUILD_TOOLS=ON)")
  return()
endif()
# marionetted itself: the frame loop (daemon.cpp), its sources (replay here: recorded
# input read by the tools' FrameSource), the pose server and the journald log. It talks
# to the tracker only through the public C API (libmarionette).
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(marionetted_core STATIC daemon.cpp log.cpp pose_server.cpp source.cpp replay_source.cpp v4l2/v4l2_source.cpp)
target_include_directories(marionetted_core PUBLIC ${PROJECT_SOURCE_DIR}/firmware_app)
target_link_libraries(marionetted_core
  PUBLIC marionetted_config marionetted_capture marionette::marionette marionette_core
  PRIVATE marionette_tool_common PkgConfig::SYSTEMD Threads::Threads)
mn_target_defaults(marionetted_core)
add_executable(marionetted main.cpp)
target_link_libraries(marionetted PRIVATE marionetted_core)
mn_target_defaults(marionetted)
install(TARGETS marionetted RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
configure_file(marionetted.service.in ${CMAKE_CURRENT_BINARY_DIR}/marionetted.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/marionetted.service DESTINATION lib/systemd/system)
install(FILES marionetted.sysusers DESTINATION lib/sysusers.d RENAME marionetted.conf)
install(FILES marionetted.conf.example DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/marionetted RENAME marionetted.conf)
