# Installation and the exported CMake package (docs/python.md, "C++ from another project"):
# headers under include/vibrobed, the static libraries and the CLI, and the targets
# vibrobed::vibrobed (the library: runner, engines, sweeps, fits) and
# vibrobed::vibrobed_<module>, found with find_package(vibrobed).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(VIBROBED_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/vibrobed CACHE STRING
    "Where the CMake package files go, relative to the prefix")

set(vibrobed_library_targets
    vibrobed_core vibrobed_observe vibrobed_scenario vibrobed_contact vibrobed_md vibrobed_io
    vibrobed_runner vibrobed_lammps vibrobed_analysis vibrobed_paper vibrobed)
if(TARGET vibrobed_ed)
  list(APPEND vibrobed_library_targets vibrobed_ed)
endif()

install(TARGETS ${vibrobed_library_targets} EXPORT vibrobedTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS vibrobed_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/vibrobed ${PROJECT_BINARY_DIR}/generated/vibrobed
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.hpp")
install(EXPORT vibrobedTargets NAMESPACE vibrobed:: FILE vibrobed-targets.cmake
        DESTINATION ${VIBROBED_INSTALL_CMAKEDIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/vibrobed-config.cmake.in
                              ${PROJECT_BINARY_DIR}/vibrobed-config.cmake
                              INSTALL_DESTINATION ${VIBROBED_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vibrobed-config-version.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vibrobed-config.cmake
              ${PROJECT_BINARY_DIR}/vibrobed-config-version.cmake
        DESTINATION ${VIBROBED_INSTALL_CMAKEDIR})
