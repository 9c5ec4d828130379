# SPDX-License-Identifier: Apache-2.0
# Installs libmarionette with its public headers, a CMake package
# (find_package(marionette) -> marionette::marionette) and a pkg-config file.
include(CMakePackageConfigHelpers)

install(TARGETS marionette EXPORT marionetteTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/include/marionette/marionette.h
              ${PROJECT_BINARY_DIR}/include/marionette/version.h
              ${PROJECT_BINARY_DIR}/include/marionette/export.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/marionette)

set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/marionette)
install(EXPORT marionetteTargets NAMESPACE marionette:: DESTINATION ${config_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/marionette-config.cmake.in
  ${PROJECT_BINARY_DIR}/marionette-config.cmake INSTALL_DESTINATION ${config_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/marionette-config-version.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/marionette-config.cmake ${PROJECT_BINARY_DIR}/marionette-config-version.cmake
  DESTINATION ${config_dir})

# The .pc file finds its prefix relative to itself, so an installed tree can be moved.
file(RELATIVE_PATH pc_to_prefix "/root/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/root")
set(PC_PREFIX "\${pcfiledir}/${pc_to_prefix}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/marionette.pc.in ${PROJECT_BINARY_DIR}/marionette.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/marionette.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
