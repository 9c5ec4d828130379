# SPDX-License-Identifier: Apache-2.0
# Warning flags and sanitizers for every Marionette target (mn_target_defaults).
add_library(marionette_build_flags INTERFACE)
target_compile_options(marionette_build_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow=local -Wno-unused-parameter $<$<COMPILE_LANGUAGE:CXX>:-Wnon-virtual-dtor>)
if(MARIONETTE_WERROR)
  target_compile_options(marionette_build_flags INTERFACE -Werror)
endif()
if(MARIONETTE_SANITIZE)
  target_compile_options(marionette_build_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(marionette_build_flags INTERFACE -fsanitize=address,undefined)
endif()

function(mn_target_defaults target)
  target_link_libraries(${target} PRIVATE marionette_build_flags)
endfunction()
