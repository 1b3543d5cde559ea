# Trajectory writers read back by other programs' libraries (h5py, Python's XML parser).
# Python: VIBROBED_PYTHON (tests/CMakeLists.txt; Debian's interpreter first, python3-h5py is
# installed for it, a python3 earlier on PATH may not have it) runs VIBROBED_TRAJECTORY_READER.
vibrobed_test(test_trajectory cli test_trajectory.cpp)
add_dependencies(test_trajectory vibrobed_cli)

vibrobed_test(test_writers unit test_writers.cpp)
