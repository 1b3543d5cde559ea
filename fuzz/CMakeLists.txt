# Fuzz harnesses (fuzz/README.md). Every harness is built twice:
#  - fuzz_replay_NAME (any compiler): replays the seed corpus fuzz/corpus/NAME and every
#    input a fuzzer ever crashed on, fuzz/regressions/NAME, as a ctest (label unit);
#  - fuzz_NAME (VIBROBED_FUZZ=ON, clang): the libFuzzer program scripts/fuzz.sh runs.
set(VIBROBED_FUZZ_HARNESSES state_csv scenario sweep)
foreach(name IN LISTS VIBROBED_FUZZ_HARNESSES)
  set(libs vibrobed_io vibrobed_runner)
  if(name STREQUAL "sweep")
    set(libs vibrobed_analysis)
  endif()
  add_executable(fuzz_replay_${name} fuzz_${name}.cpp replay_main.cpp)
  target_link_libraries(fuzz_replay_${name} PRIVATE ${libs})
  target_compile_definitions(fuzz_replay_${name} PRIVATE
    VIBROBED_FUZZ_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  vibrobed_warnings(fuzz_replay_${name})
  if(VIBROBED_BUILD_TESTS)
    add_test(NAME Fuzz.replay_${name}
             COMMAND fuzz_replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(Fuzz.replay_${name} PROPERTIES LABELS unit)
  endif()
  if(VIBROBED_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE ${libs})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    vibrobed_fuzz_coverage(fuzz_${name})
    target_compile_definitions(fuzz_${name} PRIVATE
      VIBROBED_FUZZ_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  endif()
endforeach()
