cmake_minimum_required(VERSION 3.25)
project(vibrobed VERSION 0.1.0 LANGUAGES CXX)

option(VIBROBED_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VIBROBED_BUILD_VALIDATION_TESTS "Build the tests of the validation label (long physics runs)" ON)
option(VIBROBED_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(VIBROBED_BUILD_EXAMPLES "Build the example programs" ON)
option(VIBROBED_WERROR "Treat warnings as errors" OFF)
option(VIBROBED_BUILD_PYTHON "Build the Python module (when Python 3 and pybind11 are found)" ON)
option(VIBROBED_UNITY_BUILD "Compile the orchestration modules, the CLI and the Python module in unity batches" ON)
# -march=native roughly halves the MD cost (AVX2/FMA in the Gear-5 pass). Results stay
# bit-identical for a given build; binaries are then tied to CPUs like the build machine's.
option(VIBROBED_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Every library is position-independent, so the same static libraries link into the CLI and
# the Python module and both give the same bits.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(Warnings)
include(Sanitizers)
if(VIBROBED_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native VIBROBED_HAS_MARCH_NATIVE)
  if(VIBROBED_HAS_MARCH_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()

find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)

if(VIBROBED_BUILD_TESTS)
  enable_testing()
endif()
add_subdirectory(src/vibrobed)
add_subdirectory(apps/vibrobed)
# Under the sanitizers, the command-line front end, the modules that only orchestrate runs
# (LAMMPS deck writing and import, the paper's and the studies' series and figures) and the
# output, checkpoint, runner and sweep code are built without optimisation: they hold no
# hot loop, and -O0 compiles them in two thirds of the time. The engines, the scenario and
# packing code, and the parsers and checks the fuzzers drive (scenario TOML, state CSV,
# sweep files, the pre-flight check) keep the preset's -O1. The -O0 is set per module and
# the -O1 of those parsers per file, so that the -O0 files of a module can share unity
# batches (CMake compiles files with options of their own alone).
if(VIBROBED_SANITIZE)
  foreach(t vibrobed_cli vibrobed_lammps vibrobed_paper vibrobed_study vibrobed_io
            vibrobed_runner vibrobed_analysis)
    target_compile_options(${t} PRIVATE -O0)
  endforeach()
  set(_vibrobed_lib ${PROJECT_SOURCE_DIR}/src/vibrobed)
  foreach(f io/scenario_toml io/state_csv io/text_file io/scenario_document)
    set_source_files_properties(${_vibrobed_lib}/${f}.cpp TARGET_DIRECTORY vibrobed_io
                                PROPERTIES COMPILE_OPTIONS -O1)
  endforeach()
  set_source_files_properties(${_vibrobed_lib}/runner/preflight.cpp TARGET_DIRECTORY vibrobed_runner
                              PROPERTIES COMPILE_OPTIONS -O1)
  set_source_files_properties(${_vibrobed_lib}/analysis/sweep_spec.cpp
                              TARGET_DIRECTORY vibrobed_analysis PROPERTIES COMPILE_OPTIONS -O1)
endif()
if(VIBROBED_BUILD_PYTHON)
  add_subdirectory(python)
endif()
# Unity batches (CMake's UNITY_BUILD: up to eight sources compiled as one) for the modules
# that hold no hot loop: the output, runner, LAMMPS, sweep and paper code, the command-line
# front end and the Python module. Each of their sources parses the same heavy headers
# (nlohmann-json, fmt, toml++, CLI11, pybind11); in batches they are parsed once, which takes
# about a quarter off the CPU time of a Release build. The engines, contact laws, scenario
# and packing code stay one file per object, so batching cannot change how their arithmetic
# is compiled. Sources of these modules share one namespace per batch: no two may define the
# same name in an anonymous namespace or declare `using` at namespace scope that another's
# names would shadow. Under the sanitizers, the parsers with their own -O1 (above) are
# compiled alone, as CMake leaves files with per-source options out of batches.
if(VIBROBED_UNITY_BUILD)
  foreach(t vibrobed_io vibrobed_runner vibrobed_lammps vibrobed_analysis vibrobed_paper
            vibrobed_cli _vibrobed)
    if(TARGET ${t})
      set_target_properties(${t} PROPERTIES UNITY_BUILD ON)
    endif()
  endforeach()
  # Its HDF5 handle types live in an anonymous namespace and are members of a type the
  # header declares, which GCC refuses once the file is included into a batch.
  set_source_files_properties(src/vibrobed/io/trajectory_h5md.cpp TARGET_DIRECTORY vibrobed_io
                              PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
include(VibrobedInstall)

if(VIBROBED_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(VIBROBED_BUILD_TESTS)
  add_subdirectory(tests)
endif()
add_subdirectory(fuzz)
if(VIBROBED_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
