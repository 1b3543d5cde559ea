# Tests of the LAMMPS export, import and runs (src/vibrobed/lammps, docs/lammps.md).
# Included from tests/CMakeLists.txt after vibrobed_test() is defined.
vibrobed_test(test_lammps_export unit test_lammps_export.cpp)
