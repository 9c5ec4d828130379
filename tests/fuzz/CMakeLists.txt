# SPDX-License-Identifier: Apache-2.0
# Fuzz targets for the parsers that read untrusted bytes: model.json, marionetted's config
# file and what clients send. With the normal compiler each target is linked to a replay
# driver and CTest runs it over its committed corpus (label fuzz); tools/fuzz.sh builds
# them with clang and libFuzzer (MARIONETTE_LIBFUZZER) to look for new inputs.
option(MARIONETTE_LIBFUZZER "Link the fuzz targets with libFuzzer (clang; tools/fuzz.sh turns it on)" OFF)

# mn_add_fuzz(NAME LIBS ... [EXTRA_INPUTS FILE...]): NAME.cpp, replayed over corpus/NAME and
# the extra files (inputs kept elsewhere in the tree, e.g. the example config).
function(mn_add_fuzz name)
  cmake_parse_arguments(F "" "" "LIBS;EXTRA_INPUTS" ${ARGN})
  if(MARIONETTE_LIBFUZZER)
    add_executable(${name} ${name}.cpp)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${name} ${name}.cpp replay_main.cpp)
    add_test(NAME ${name}_corpus COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${F_EXTRA_INPUTS})
    set_tests_properties(${name}_corpus PROPERTIES LABELS fuzz)
  endif()
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  mn_target_defaults(${name})
endfunction()

mn_add_fuzz(model_file_fuzz LIBS marionette_model)
if(MARIONETTE_BUILD_FIRMWARE_APP)
  mn_add_fuzz(config_fuzz LIBS marionetted_config
    EXTRA_INPUTS ${PROJECT_SOURCE_DIR}/firmware_app/marionetted.conf.example)
  mn_add_fuzz(client_command_fuzz LIBS marionetted_config nlohmann_json::nlohmann_json)
endif()
