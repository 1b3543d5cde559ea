# Studies beyond the paper: sweeps, fits and figures on the public API (docs/3d.md).
add_library(vibrobed_study STATIC study_3d.cpp)
target_link_libraries(vibrobed_study PUBLIC vibrobed_paper vibrobed_analysis vibrobed_runner
                                     PRIVATE fmt::fmt)
vibrobed_warnings(vibrobed_study)
