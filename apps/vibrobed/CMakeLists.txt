add_executable(vibrobed_cli main.cpp analysis_commands.cpp lammps_commands.cpp)
set_target_properties(vibrobed_cli PROPERTIES OUTPUT_NAME vibrobed)
target_link_libraries(vibrobed_cli PRIVATE vibrobed vibrobed_analysis vibrobed_paper vibrobed_study
                                           CLI11::CLI11 fmt::fmt)
vibrobed_warnings(vibrobed_cli)
