# Tests of sweeps, the results store and fits (src/vibrobed/analysis, docs/sweeps.md).
# Included from tests/CMakeLists.txt with add_subdirectory(analysis) after find_package(GTest)
# and include(GoogleTest).
function(vibrobed_analysis_test name label)
  if(label STREQUAL "validation" AND NOT VIBROBED_BUILD_VALIDATION_TESTS)
    return()
  endif()
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE vibrobed_analysis vibrobed)
  vibrobed_test_target(${name})
  add_dependencies(${name} vibrobed_cli)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

vibrobed_analysis_test(test_fit unit test_fit.cpp)
vibrobed_analysis_test(test_sweep_spec unit test_sweep_spec.cpp)
vibrobed_analysis_test(test_sweep_cli cli test_sweep_cli.cpp)
vibrobed_analysis_test(test_sweep_hardening cli ../regression/test_sweep_hardening.cpp)
vibrobed_analysis_test(test_sweep_values unit test_sweep_values.cpp)
vibrobed_analysis_test(test_run_id_neutral_keys unit test_run_id_neutral_keys.cpp)
# kill -9 at moments from fixed seeds, then rerun; reads the store with SQLite directly.
find_package(SQLite3 REQUIRED)
vibrobed_analysis_test(test_sweep_durability cli test_sweep_durability.cpp)
target_link_libraries(test_sweep_durability PRIVATE SQLite::SQLite3)
# Turns a store into one of an earlier schema (no failures.build column).
target_link_libraries(test_sweep_cli PRIVATE SQLite::SQLite3)
# Writes another program's SQLite database to check it is refused unchanged.
target_link_libraries(test_sweep_hardening PRIVATE SQLite::SQLite3)
