find_package(GTest REQUIRED)
include(GoogleTest)

# The settings every test executable shares (vibrobed_test_target): the include path of
# tests/support, the definitions the tests read, and two measures that keep the test job
# within its time: GoogleTest, nlohmann-json, fmt and the standard headers are parsed once,
# into a precompiled header that every test reuses (parsing them was a third of a test's
# compile time at -O3 and most of it at -O0), and the test code itself is optimised less
# than the library it drives (-O1 in a Release build, -O0 under the sanitizers, where the
# library keeps the preset's -O1): the engines and every hot loop are compiled into the
# library, the tests' own code only sets up, compares and reports.
option(VIBROBED_TEST_PCH "One precompiled header for all tests (third-party and standard headers)" ON)
find_program(VIBROBED_TEST_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT VIBROBED_TEST_PYTHON)
  find_program(VIBROBED_TEST_PYTHON NAMES python3 REQUIRED)
endif()
add_library(vibrobed_test_settings INTERFACE)
target_include_directories(vibrobed_test_settings INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(vibrobed_test_settings INTERFACE cxx_std_20)
target_link_libraries(vibrobed_test_settings INTERFACE GTest::gtest_main fmt::fmt
                                                       nlohmann_json::nlohmann_json)
target_compile_definitions(vibrobed_test_settings INTERFACE
  VIBROBED_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VIBROBED_CLI="$<TARGET_FILE:vibrobed_cli>"
  VIBROBED_PYTHON="${VIBROBED_TEST_PYTHON}"
  VIBROBED_TRAJECTORY_READER="${CMAKE_CURRENT_SOURCE_DIR}/io/read_trajectory.py")
if(NOT VIBROBED_SANITIZE)
  # GCC 12 at -O1 reports false buffer overflows in std::string concatenation
  # (-Wstringop-overflow, a known false positive): off for the tests.
  target_compile_options(vibrobed_test_settings INTERFACE $<$<CONFIG:Release>:-O1>
                         $<$<CXX_COMPILER_ID:GNU>:-Wno-stringop-overflow>)
else()
  target_compile_options(vibrobed_test_settings INTERFACE -O0)
  # tests/support/build.hpp: a few long randomised tests take a smaller instance there.
  target_compile_definitions(vibrobed_test_settings INTERFACE VIBROBED_SANITIZED_BUILD=1)
endif()
if(VIBROBED_TEST_PCH)
  # An executable (linked with gtest_main) so that it is compiled exactly as the tests are.
  add_executable(vibrobed_test_pch support/pch_host.cpp)
  target_link_libraries(vibrobed_test_pch PRIVATE vibrobed_test_settings)
  target_precompile_headers(vibrobed_test_pch PRIVATE
    <gtest/gtest.h> <nlohmann/json.hpp> <fmt/format.h> <algorithm> <chrono> <cmath> <cstdint>
    <cstdio> <cstdlib> <filesystem> <fstream> <functional> <limits> <map> <memory> <numbers>
    <optional> <regex> <set> <sstream> <string> <thread> <vector>)
endif()

# vibrobed_test_target(NAME): the shared settings above on an existing test executable.
function(vibrobed_test_target name)
  target_link_libraries(${name} PRIVATE vibrobed_test_settings)
  if(VIBROBED_TEST_PCH)
    target_precompile_headers(${name} REUSE_FROM vibrobed_test_pch)
  endif()
endfunction()

# vibrobed_test(NAME LABEL SOURCES...): one GoogleTest executable, registered with ctest
# under the label (unit | property | validation | regression | cli). Listed explicitly.
# VIBROBED_BUILD_VALIDATION_TESTS=OFF leaves out the validation label (long physics runs;
# the sanitizer build does, scripts/sanitize.sh).
function(vibrobed_test name label)
  if(label STREQUAL "validation" AND NOT VIBROBED_BUILD_VALIDATION_TESTS)
    return()
  endif()
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE vibrobed)
  vibrobed_test_target(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

vibrobed_test(test_spring_dashpot unit unit/test_spring_dashpot.cpp)
vibrobed_test(test_scenario unit unit/test_scenario.cpp)
vibrobed_test(test_state_csv unit unit/test_state_csv.cpp)
vibrobed_test(test_state_validation unit unit/test_state_validation.cpp)
vibrobed_test(test_resources unit unit/test_resources.cpp)
vibrobed_test(test_observe unit unit/test_observe.cpp)
vibrobed_test(test_scenario_geometry unit unit/test_scenario_geometry.cpp)
vibrobed_test(test_packing unit unit/test_packing.cpp)
vibrobed_test(test_resting_height unit unit/test_resting_height.cpp)
vibrobed_test(test_cylinder_wall unit unit/test_cylinder_wall.cpp)
vibrobed_test(test_periodic_domain unit unit/test_periodic_domain.cpp)
vibrobed_test(test_huge_pages unit unit/test_huge_pages.cpp)
vibrobed_test(test_contact_laws unit unit/test_contact_laws.cpp)
vibrobed_test(test_contact_input unit unit/test_contact_input.cpp)
vibrobed_test(test_summary unit unit/test_summary.cpp)
vibrobed_test(test_scenario_document unit unit/test_scenario_document.cpp)
vibrobed_test(test_md_collision unit unit/test_md_collision.cpp)
vibrobed_test(test_md_cylinder unit unit/test_md_cylinder.cpp)
vibrobed_test(test_cell_list property property/test_cell_list.cpp)
vibrobed_test(test_md_conservation property property/test_md_conservation.cpp)
vibrobed_test(test_md_threads property property/test_md_threads.cpp)
vibrobed_test(test_both_engines property property/test_both_engines.cpp)
vibrobed_test(test_engines_conservation property property/test_engines_conservation.cpp)
vibrobed_test(test_md_huge_speeds unit regression/test_md_huge_speeds.cpp)
vibrobed_test(test_extreme_values property property/test_extreme_values.cpp)
vibrobed_test(test_cli cli regression/test_cli.cpp)
add_dependencies(test_cli vibrobed_cli)
vibrobed_test(test_input_errors cli regression/test_input_errors.cpp)
add_dependencies(test_input_errors vibrobed_cli)
vibrobed_test(test_initial_state_cli cli regression/test_initial_state_cli.cpp)
add_dependencies(test_initial_state_cli vibrobed_cli)
vibrobed_test(test_cli_output cli regression/test_cli_output.cpp)
add_dependencies(test_cli_output vibrobed_cli)
vibrobed_test(test_checkpoint regression regression/test_checkpoint.cpp)
vibrobed_test(test_resume_cli cli regression/test_resume_cli.cpp)
add_dependencies(test_resume_cli vibrobed_cli)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ed/CMakeLists.txt AND TARGET vibrobed_ed)
  add_subdirectory(ed)
endif()

vibrobed_test(test_paper_bed validation validation/test_paper_bed.cpp)
vibrobed_test(test_md_ed_agreement validation validation/test_md_ed_agreement.cpp)
vibrobed_test(test_temperature_profile validation validation/test_temperature_profile.cpp)
vibrobed_test(test_contact_benchmarks validation validation/test_contact_benchmarks.cpp)
vibrobed_test(test_md_ed_friction validation validation/test_md_ed_friction.cpp)
vibrobed_test(test_md_ed_agreement_3d validation validation/test_md_ed_agreement_3d.cpp)
vibrobed_test(test_column_eq4 validation validation/test_column_eq4.cpp)
if(TARGET test_column_eq4)
  target_link_libraries(test_column_eq4 PRIVATE vibrobed_analysis fmt::fmt)
endif()

add_subdirectory(analysis)
add_subdirectory(io)
add_subdirectory(lammps)
vibrobed_test(test_paper_cli validation regression/test_paper_cli.cpp)
if(TARGET test_paper_cli)
  add_dependencies(test_paper_cli vibrobed_cli)
endif()
vibrobed_test(test_study_cli validation regression/test_study_cli.cpp)
if(TARGET test_study_cli)
  add_dependencies(test_study_cli vibrobed_cli)
endif()

# The cluster path through a real single-node Slurm (skipped, status 77, without Slurm).
add_test(NAME SlurmArray.MatchesLocalPool
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cluster/slurm_array_test.sh $<TARGET_FILE:vibrobed_cli>)
set_tests_properties(SlurmArray.MatchesLocalPool PROPERTIES LABELS cluster SKIP_RETURN_CODE 77 TIMEOUT 900)

# find_package(vibrobed) against the install tree (tests/package/test_install.sh).
add_test(NAME Package.ConsumerBuildsAgainstInstallTree
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/test_install.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(Package.ConsumerBuildsAgainstInstallTree PROPERTIES LABELS package TIMEOUT 600)
