# The Python module `vibrobed` (docs/python.md): a pybind11 extension _vibrobed linked to the
# same static, position-independent libraries as the CLI, plus the pure-Python package
# around it. Built when Python 3 (with its headers) and pybind11 are found; importable from
# the build tree with PYTHONPATH=build/python; installed into the interpreter's site
# directory under the install prefix.

# Debian's interpreter by default (its python3-numpy, -matplotlib and -pytest are the ones
# scripts/setup-debian.sh installs), even where another python3 comes first on PATH.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the vibrobed module")
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "vibrobed: Python module not built (needs python3-dev and pybind11-dev)")
  return()
endif()
execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy"
                RESULT_VARIABLE vibrobed_numpy_missing OUTPUT_QUIET ERROR_QUIET)
if(vibrobed_numpy_missing)
  message(STATUS "vibrobed: Python module not built (${Python_EXECUTABLE} has no numpy: python3-numpy)")
  return()
endif()
message(STATUS "vibrobed: Python module for ${Python_EXECUTABLE} (Python ${Python_VERSION})")

set(VIBROBED_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
# NO_EXTRAS: no link-time optimisation, so the library code is the very code the CLI links.
pybind11_add_module(_vibrobed MODULE NO_EXTRAS
  src/module.cpp src/convert.cpp src/scenario.cpp src/run.cpp src/engine.cpp src/sweep.cpp)
target_link_libraries(_vibrobed PRIVATE vibrobed vibrobed_analysis fmt::fmt)
target_include_directories(_vibrobed PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
vibrobed_warnings(_vibrobed)
if(TARGET vibrobed_ed)
  target_compile_definitions(_vibrobed PRIVATE VIBROBED_HAVE_ED=1)
endif()
set_target_properties(_vibrobed PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${VIBROBED_PYTHON_DIR}/vibrobed)

# The pure-Python part, copied next to the extension so that the build tree is importable.
set(vibrobed_python_sources __init__.py _progress.py _results.py)
foreach(f ${vibrobed_python_sources})
  configure_file(vibrobed/${f} ${VIBROBED_PYTHON_DIR}/vibrobed/${f} COPYONLY)
endforeach()

# Install into the interpreter's site directory for the install prefix: Debian's python3
# (scheme posix_local) reads PREFIX/lib/python3.X/dist-packages for PREFIX = /usr/local,
# other interpreters PREFIX/lib/python3.X/site-packages. VIBROBED_PYTHON_INSTALL_DIR
# (relative to the prefix) overrides it.
execute_process(
  COMMAND ${Python_EXECUTABLE} -c
    "import os, sysconfig\nscheme = sysconfig.get_default_scheme()\np = sysconfig.get_path('platlib', scheme, vars={'base': '/P', 'platbase': '/P'})\nrel = os.path.relpath(p, '/P')\nprint(rel[len('local/'):] if scheme == 'posix_local' and rel.startswith('local/') else rel)"
  OUTPUT_VARIABLE vibrobed_site_rel OUTPUT_STRIP_TRAILING_WHITESPACE)
set(VIBROBED_PYTHON_INSTALL_DIR ${vibrobed_site_rel} CACHE STRING
    "Where `cmake --install` puts the Python package, relative to the install prefix")
install(TARGETS _vibrobed LIBRARY DESTINATION ${VIBROBED_PYTHON_INSTALL_DIR}/vibrobed)
foreach(f ${vibrobed_python_sources})
  install(FILES vibrobed/${f} DESTINATION ${VIBROBED_PYTHON_INSTALL_DIR}/vibrobed)
endforeach()

if(VIBROBED_BUILD_TESTS)
  # The pytest suite (tests/python) and the examples (examples/python), run with the same
  # interpreter against the build tree; each file is one ctest.
  set(vibrobed_pytests test_scenario.py test_run.py test_engine.py test_interrupt.py
                       test_sweep.py test_examples.py)
  foreach(t ${vibrobed_pytests})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python.${name}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${PROJECT_SOURCE_DIR}/tests/python/${t}
             WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
    set_tests_properties(python.${name} PROPERTIES LABELS python TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${VIBROBED_PYTHON_DIR};VIBROBED_CLI=$<TARGET_FILE:vibrobed_cli>;VIBROBED_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg")
  endforeach()
endif()
