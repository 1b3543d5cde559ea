find_package(benchmark REQUIRED)
add_executable(bench_md md_bench.cpp)
target_link_libraries(bench_md PRIVATE vibrobed_md benchmark::benchmark)
if(TARGET vibrobed_ed AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ed_bench.cpp)
  add_executable(bench_ed ed_bench.cpp)
  target_link_libraries(bench_ed PRIVATE vibrobed_ed benchmark::benchmark)
endif()
# Soak: long runs of both engines checked for hangs, overlaps and non-finite states
# (docs/reliability.md, "Soak"); not part of the test suite.
if(TARGET vibrobed_ed)
  add_executable(bench_soak soak.cpp)
  target_link_libraries(bench_soak PRIVATE vibrobed_ed vibrobed_md)
  vibrobed_warnings(bench_soak)
endif()
