# vibrobed_warnings(target [NO_PEDANTIC]): the project's warning set (warnings are errors in
# CI). NO_PEDANTIC leaves out -Wpedantic, which changes the predefined macros: the tests
# that use the shared precompiled header (tests/CMakeLists.txt) must compile with the flags
# it was built with.
function(vibrobed_warnings target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "NO_PEDANTIC" "" "")
  set(pedantic -Wpedantic)
  if(arg_NO_PEDANTIC)
    set(pedantic "")
  endif()
  target_compile_options(${target} PRIVATE -Wall -Wextra ${pedantic} -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(VIBROBED_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
