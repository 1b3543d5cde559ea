# Sweeps, results store and fits (docs/sweeps.md): sweep files, run ids, the SQLite store,
# the local worker pool, shard/collect and Slurm scripts, power-law fits with GSL.
find_package(SQLite3 REQUIRED)
find_package(GSL REQUIRED)
find_package(Threads REQUIRED)

add_library(vibrobed_analysis STATIC
  run_id.cpp run_claim.cpp sweep_spec.cpp run_directory.cpp results_store.cpp sweep_runner.cpp
  slurm_script.cpp fit.cpp store_fit.cpp series_sweeps.cpp)
target_link_libraries(vibrobed_analysis
  PUBLIC vibrobed_runner vibrobed_lammps nlohmann_json::nlohmann_json
  PRIVATE SQLite::SQLite3 GSL::gsl tomlplusplus::tomlplusplus fmt::fmt Threads::Threads)
vibrobed_warnings(vibrobed_analysis)
vibrobed_fuzz_coverage(vibrobed_analysis)
