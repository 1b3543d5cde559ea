# Tests of the event-driven engine (src/vibrobed/ed). Included from tests/CMakeLists.txt
# with add_subdirectory(ed) after find_package(GTest) and include(GoogleTest). Listed
# explicitly, label unit.
foreach(name test_ed_kinematics test_ed_plate_root test_ed_event_queue test_ed_engine
             test_ed_haff test_ed_rough test_ed_cylinder_column test_ed_pair_batch)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE vibrobed_ed)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  vibrobed_test_target(${name})
  vibrobed_warnings(${name} NO_PEDANTIC)
  gtest_discover_tests(${name} PROPERTIES LABELS "unit")
endforeach()
