# Tests of the LAMMPS export, import and runs (src/vibrobed/lammps, docs/lammps.md).
# Included from tests/CMakeLists.txt after vibrobed_test() is defined.
vibrobed_test(test_lammps_export unit test_lammps_export.cpp)

# vibrobed MD against Debian's LAMMPS on the same beds (label lammps; a minute or two each).
# Registered only where LAMMPS and mpirun are installed (scripts/setup-debian.sh installs
# the Debian packages lammps and openmpi-bin), and with the validation tests.
find_program(VIBROBED_LMP lmp)
find_program(VIBROBED_MPIRUN mpirun)
if(VIBROBED_LMP AND VIBROBED_MPIRUN AND VIBROBED_BUILD_VALIDATION_TESTS)
  add_executable(test_lammps_vs_md test_lammps_vs_md.cpp)
  target_link_libraries(test_lammps_vs_md PRIVATE vibrobed)
  vibrobed_test_target(test_lammps_vs_md)
  add_dependencies(test_lammps_vs_md vibrobed_cli)
  vibrobed_warnings(test_lammps_vs_md NO_PEDANTIC)
  # Two MPI ranks advance in lockstep: beside other busy tests (ctest -j) each exchange
  # waits for both ranks to get a core, and a 20 s run took 650 s. RUN_SERIAL keeps the
  # rest of the suite off the machine meanwhile. One label, lammps: gtest_discover_tests
  # writes a list-valued property unquoted into the discovered tests' file, where
  # "lammps;validation" split and shifted every property after it.
  gtest_discover_tests(test_lammps_vs_md PROPERTIES RUN_SERIAL TRUE TIMEOUT 900 LABELS lammps
                       DISCOVERY_TIMEOUT 60)
else()
  message(STATUS "LAMMPS comparison tests not built (no lmp or mpirun, or no validation tests)")
endif()
