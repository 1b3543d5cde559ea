# VIBROBED_SANITIZE=ON adds AddressSanitizer and UndefinedBehaviorSanitizer to every target;
# any UBSan report aborts the program (-fno-sanitize-recover), so a test cannot pass with a
# finding. VIBROBED_FUZZ=ON (clang only) builds the fuzzers of fuzz/ and instruments the code
# their inputs reach for libFuzzer's coverage feedback (-fsanitize=fuzzer-no-link): the
# modules named with vibrobed_fuzz_coverage() (scenario, io, runner, analysis: parsers,
# validation, pre-flight checks, sweep files). The engines are left out: the fuzzers do not
# run them, and the coverage counters and comparison hooks in their loops made every
# sanitized engine test 2-3 times slower.
option(VIBROBED_SANITIZE "Build with ASan and UBSan" OFF)
option(VIBROBED_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang)" OFF)
if(VIBROBED_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined)
endif()
if(VIBROBED_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VIBROBED_FUZZ needs clang (CXX=clang++; Debian: clang, libclang-rt-14-dev)")
  endif()
endif()
function(vibrobed_fuzz_coverage)
  if(VIBROBED_FUZZ)
    foreach(t IN LISTS ARGN)
      target_compile_options(${t} PRIVATE -fsanitize=fuzzer-no-link)
    endforeach()
  endif()
endfunction()
