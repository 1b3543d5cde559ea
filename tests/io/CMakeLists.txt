# Trajectory writers read back by other programs' libraries (h5py, Python's XML parser).
# Debian's interpreter first: python3-h5py is installed for it (a python3 earlier on PATH,
# e.g. a private build, may not have it).
find_program(VIBROBED_TEST_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT VIBROBED_TEST_PYTHON)
  find_program(VIBROBED_TEST_PYTHON NAMES python3 REQUIRED)
endif()

vibrobed_test(test_trajectory cli test_trajectory.cpp)
target_compile_definitions(test_trajectory PRIVATE
  VIBROBED_PYTHON="${VIBROBED_TEST_PYTHON}"
  VIBROBED_TRAJECTORY_READER="${CMAKE_CURRENT_SOURCE_DIR}/read_trajectory.py")
target_link_libraries(test_trajectory PRIVATE fmt::fmt)
add_dependencies(test_trajectory vibrobed_cli)

vibrobed_test(test_writers unit test_writers.cpp)
