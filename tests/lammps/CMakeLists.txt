# Tests of the LAMMPS export, import and runs (src/vibrobed/lammps, docs/lammps.md).
# Included from tests/CMakeLists.txt after vibrobed_test() is defined.
vibrobed_test(test_lammps_export unit test_lammps_export.cpp)

# vibrobed MD against Debian's LAMMPS on the same beds (label lammps; a minute or two each).
# Registered only where LAMMPS and mpirun are installed (scripts/setup-debian.sh installs
# the Debian packages lammps and openmpi-bin).
find_program(VIBROBED_LMP lmp)
find_program(VIBROBED_MPIRUN mpirun)
if(VIBROBED_LMP AND VIBROBED_MPIRUN)
  add_executable(test_lammps_vs_md test_lammps_vs_md.cpp)
  target_link_libraries(test_lammps_vs_md PRIVATE vibrobed GTest::gtest_main fmt::fmt)
  target_compile_definitions(test_lammps_vs_md PRIVATE VIBROBED_CLI="$<TARGET_FILE:vibrobed_cli>")
  add_dependencies(test_lammps_vs_md vibrobed_cli)
  vibrobed_warnings(test_lammps_vs_md)
  gtest_discover_tests(test_lammps_vs_md PROPERTIES LABELS "lammps;validation" TIMEOUT 900
                       DISCOVERY_TIMEOUT 60)
else()
  message(STATUS "LAMMPS (lmp) or mpirun not found: the LAMMPS comparison tests are not built")
endif()
