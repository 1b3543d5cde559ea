# VIBROBED_SANITIZE=ON adds AddressSanitizer and UndefinedBehaviorSanitizer to every target;
# any UBSan report aborts the program (-fno-sanitize-recover), so a test cannot pass with a
# finding. VIBROBED_FUZZ=ON (clang only) also instruments every target for libFuzzer's
# coverage feedback (-fsanitize=fuzzer-no-link) and builds the fuzzers of fuzz/.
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
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
