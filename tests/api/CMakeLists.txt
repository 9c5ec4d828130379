# SPDX-License-Identifier: Apache-2.0
# Tests that see only the public header and link only marionette::marionette. One is C.
mn_add_test(api_test api SOURCES api_test.cpp LIBS marionette::marionette)
add_executable(api_c_test api_c_test.c)
target_link_libraries(api_c_test PRIVATE marionette::marionette)
target_compile_options(api_c_test PRIVATE -std=c99 -Werror)
mn_target_defaults(api_c_test)
add_test(NAME api.c_header COMMAND api_c_test)
set_tests_properties(api.c_header PROPERTIES LABELS api)
# The shared library exports the C API and nothing else.
add_test(NAME api.exports_only_mn_symbols
  COMMAND ${CMAKE_COMMAND} -DLIB=$<TARGET_FILE:marionette> -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)
set_tests_properties(api.exports_only_mn_symbols PROPERTIES LABELS api)
# The installed library is usable from outside: find_package and pkg-config.
set(consumer_flags "")
if(MARIONETTE_SANITIZE)
  set(consumer_flags "-fsanitize=address,undefined")
endif()
add_test(NAME api.install_and_consume
  COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_test
    -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer -DC_FLAGS=${consumer_flags}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.cmake)
set_tests_properties(api.install_and_consume PROPERTIES LABELS api)
