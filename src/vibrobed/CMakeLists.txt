# One target per module; links follow the dependency rule of docs/ARCHITECTURE.md:
# core <- scenario <- contact <- {md, ed}; observe <- core; io <- scenario, observe;
# runner <- all engines, io.
add_library(vibrobed_core INTERFACE)
target_include_directories(vibrobed_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(vibrobed_core INTERFACE cxx_std_20)
configure_file(core/version.hpp.in ${PROJECT_BINARY_DIR}/generated/vibrobed/core/version.hpp @ONLY)
# Recorded in checkpoints (io/checkpoint.hpp): what must match for a bit-exact resume.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _vibrobed_bt)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_vibrobed_bt}}" VIBROBED_BUILD_FLAGS)
if(VIBROBED_HAS_MARCH_NATIVE)
  set(VIBROBED_NATIVE_FLAG "-march=native")
else()
  set(VIBROBED_NATIVE_FLAG "")
endif()
configure_file(io/build_info.hpp.in ${PROJECT_BINARY_DIR}/generated/vibrobed/io/build_info.hpp @ONLY)
# The sources' digest, also recorded in checkpoints (regenerated when a source changes; new
# files are found at the next configure, which CONFIGURE_DEPENDS triggers).
file(GLOB_RECURSE _vibrobed_digest_inputs CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/*.cpp ${PROJECT_SOURCE_DIR}/src/*.hpp ${PROJECT_SOURCE_DIR}/src/*.in
     ${PROJECT_SOURCE_DIR}/apps/*.cpp ${PROJECT_SOURCE_DIR}/apps/*.hpp)
set(_vibrobed_digest_header ${PROJECT_BINARY_DIR}/generated/vibrobed/io/source_digest.hpp)
add_custom_command(OUTPUT ${_vibrobed_digest_header}
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DOUT=${_vibrobed_digest_header}
          -P ${PROJECT_SOURCE_DIR}/cmake/source_digest.cmake
  DEPENDS ${_vibrobed_digest_inputs} ${PROJECT_SOURCE_DIR}/cmake/source_digest.cmake
  COMMENT "Digest of the sources (checkpoint identity)" VERBATIM)

add_library(vibrobed_observe INTERFACE)
target_link_libraries(vibrobed_observe INTERFACE vibrobed_core)

add_library(vibrobed_scenario STATIC scenario/scenario.cpp scenario/box.cpp scenario/packing.cpp
            scenario/contact_spec.cpp scenario/initial_state.cpp scenario/state_validation.cpp)
target_link_libraries(vibrobed_scenario PUBLIC vibrobed_core PRIVATE fmt::fmt)
vibrobed_warnings(vibrobed_scenario)

add_library(vibrobed_contact STATIC contact/spring_dashpot.cpp contact/hertz.cpp
                                    contact/contact_model.cpp)
target_link_libraries(vibrobed_contact PUBLIC vibrobed_scenario PRIVATE fmt::fmt)
vibrobed_warnings(vibrobed_contact)

# Threads in the MD engine: OpenMP from GCC (libgomp, part of the compiler's packages).
find_package(OpenMP REQUIRED COMPONENTS CXX)
add_library(vibrobed_md STATIC md/md_engine.cpp md/cell_list.cpp)
target_link_libraries(vibrobed_md PUBLIC vibrobed_contact vibrobed_scenario vibrobed_observe
                                  PRIVATE fmt::fmt OpenMP::OpenMP_CXX)
vibrobed_warnings(vibrobed_md)
# sqrt without the errno branch; no result changes.
target_compile_options(vibrobed_md PRIVATE -fno-math-errno)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ed/CMakeLists.txt)
  add_subdirectory(ed)
endif()

# Trajectories in H5MD go through the HDF5 C library (Debian: libhdf5-dev). Found with
# pkg-config: CMake's FindHDF5 needs the C language enabled for a test compile.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
add_library(vibrobed_io STATIC io/scenario_toml.cpp io/writers.cpp io/summary.cpp
                               io/state_csv.cpp io/text_file.cpp io/output_check.cpp
                               io/trajectory.cpp io/trajectory_xyz.cpp io/trajectory_h5md.cpp
                               io/trajectory_vtk.cpp io/checkpoint.cpp
                               io/scenario_document.cpp io/profile_table.cpp
                               ${_vibrobed_digest_header})
# Only checkpoint.cpp includes the digest: outside the unity sources, so that a change of any
# source recompiles that one file.
set_source_files_properties(io/checkpoint.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(vibrobed_io PUBLIC vibrobed_scenario vibrobed_observe nlohmann_json::nlohmann_json
                                  PRIVATE tomlplusplus::tomlplusplus fmt::fmt PkgConfig::HDF5)
vibrobed_warnings(vibrobed_io)

add_library(vibrobed_runner STATIC runner/run.cpp runner/preflight.cpp runner/run_output.cpp runner/checkpoint.cpp)
target_link_libraries(vibrobed_runner PUBLIC vibrobed_io vibrobed_md PRIVATE fmt::fmt)
if(TARGET vibrobed_ed)
  target_link_libraries(vibrobed_runner PUBLIC vibrobed_ed)
  target_compile_definitions(vibrobed_runner PRIVATE VIBROBED_HAVE_ED=1)
endif()
vibrobed_warnings(vibrobed_runner)
vibrobed_fuzz_coverage(vibrobed_scenario vibrobed_io vibrobed_runner)

# LAMMPS as an external engine (docs/lammps.md): export a scenario as an input deck, run
# the program, import its output. Uses the runner's protocol and observables, no engine.
add_library(vibrobed_lammps STATIC lammps/lammps_export.cpp lammps/lammps_import.cpp
                                   lammps/lammps_run.cpp)
target_link_libraries(vibrobed_lammps PUBLIC vibrobed_runner PRIVATE fmt::fmt)
vibrobed_warnings(vibrobed_lammps)

add_subdirectory(analysis)
add_subdirectory(paper)

# The whole library for users (exported as vibrobed::vibrobed): runs, engines, sweeps, fits.
add_library(vibrobed INTERFACE)
target_link_libraries(vibrobed INTERFACE vibrobed_runner vibrobed_lammps vibrobed_analysis)
add_subdirectory(study)
