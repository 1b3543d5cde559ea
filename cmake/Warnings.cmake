# vibrobed_warnings(target): the project's warning set (warnings are errors in CI).
function(vibrobed_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(VIBROBED_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
