# Tests of the event-driven engine (src/vibrobed/ed). Included from tests/CMakeLists.txt
# with add_subdirectory(ed) after find_package(GTest) and include(GoogleTest).
add_executable(test_ed_kinematics test_ed_kinematics.cpp)
target_link_libraries(test_ed_kinematics PRIVATE vibrobed_ed GTest::gtest_main)
gtest_discover_tests(test_ed_kinematics PROPERTIES LABELS "unit")

add_executable(test_ed_plate_root test_ed_plate_root.cpp)
target_link_libraries(test_ed_plate_root PRIVATE vibrobed_ed GTest::gtest_main)
gtest_discover_tests(test_ed_plate_root PROPERTIES LABELS "unit")

add_executable(test_ed_event_queue test_ed_event_queue.cpp)
target_link_libraries(test_ed_event_queue PRIVATE vibrobed_ed GTest::gtest_main)
gtest_discover_tests(test_ed_event_queue PROPERTIES LABELS "unit")

add_executable(test_ed_engine test_ed_engine.cpp)
target_link_libraries(test_ed_engine PRIVATE vibrobed_ed GTest::gtest_main)
gtest_discover_tests(test_ed_engine PROPERTIES LABELS "unit")

add_executable(test_ed_haff test_ed_haff.cpp)
target_link_libraries(test_ed_haff PRIVATE vibrobed_ed GTest::gtest_main)
gtest_discover_tests(test_ed_haff PROPERTIES LABELS "unit")

add_executable(test_ed_cylinder_column test_ed_cylinder_column.cpp)
target_link_libraries(test_ed_cylinder_column PRIVATE vibrobed_ed GTest::gtest_main)
gtest_discover_tests(test_ed_cylinder_column PROPERTIES LABELS "unit")
