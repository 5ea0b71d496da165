# The `pathsafe` Python module (pybind11): the library, the backends of this build, the case
# study and the benchmark states, with NumPy arrays. Built by default when pybind11 and the
# Python development files are found; the Python is Debian's /usr/bin/python3 unless
# PATHSAFE_PYTHON says otherwise (the first python3 on PATH may be another interpreter without
# numpy). Output: <build>/python/pathsafe.<abi>.so and pathsafe.pyi, so that
#   PYTHONPATH=build/python /usr/bin/python3 -c "import pathsafe"
# works; installed into <prefix>/lib/python3.X/site-packages (PATHSAFE_PYTHON_INSTALL_DIR).
# Shares the command line's option names and laws (tools/, pathsafe_cli_shared).

if(NOT TARGET pathsafe_cli_shared)
  message(STATUS "pathsafe: the Python module needs the tools (PATHSAFE_BUILD_TOOLS=ON), not built")
  return()
endif()

if(NOT DEFINED Python_EXECUTABLE)
  set(Python_EXECUTABLE "${PATHSAFE_PYTHON}")
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  set(PYBIND11_FINDPYTHON ON)  # pybind11 takes the Python found above
  find_package(pybind11 2.6 CONFIG)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "pathsafe: Python module not built (needs pybind11 and the development files of "
                 "${PATHSAFE_PYTHON}: scripts/install-deps.sh)")
  return()
endif()

file(GLOB PATHSAFE_PYTHON_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
pybind11_add_module(pathsafe_python MODULE NO_EXTRAS ${PATHSAFE_PYTHON_SOURCES})
set(PATHSAFE_PYTHON_OUTPUT_DIR "${PROJECT_BINARY_DIR}/python")
set_target_properties(pathsafe_python PROPERTIES
  OUTPUT_NAME pathsafe
  LIBRARY_OUTPUT_DIRECTORY "${PATHSAFE_PYTHON_OUTPUT_DIR}"
  CXX_VISIBILITY_PRESET hidden)
target_compile_features(pathsafe_python PRIVATE cxx_std_17)
target_link_libraries(pathsafe_python PRIVATE pathsafe_cli_shared pathsafe::core pathsafe::registry)
target_compile_definitions(pathsafe_python PRIVATE PATHSAFE_PYTHON_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_include_directories(pathsafe_python PRIVATE "${PATHSAFE_GENERATED_INCLUDE_DIR}")

# The benchmark states (benchmarks/states.cpp, read-only here) compiled into the module, so the
# benchmarks' own targets and flags stay as they are.
set(PATHSAFE_PYTHON_STATES "${PROJECT_SOURCE_DIR}/benchmarks/states.cpp")
if(TARGET pathsafe::sim AND EXISTS "${PATHSAFE_PYTHON_STATES}")
  target_sources(pathsafe_python PRIVATE "${PATHSAFE_PYTHON_STATES}")
  target_include_directories(pathsafe_python PRIVATE "${PROJECT_SOURCE_DIR}/benchmarks")
  target_link_libraries(pathsafe_python PRIVATE pathsafe::sim)
  target_compile_definitions(pathsafe_python PRIVATE PATHSAFE_PYTHON_HAS_STATES=1)
else()
  target_compile_definitions(pathsafe_python PRIVATE PATHSAFE_PYTHON_HAS_STATES=0)
endif()

# The type stubs beside the module, in the build tree and installed.
configure_file(pathsafe.pyi "${PATHSAFE_PYTHON_OUTPUT_DIR}/pathsafe.pyi" COPYONLY)

set(PATHSAFE_PYTHON_INSTALL_DIR
  "${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
  CACHE PATH "Where the Python module is installed, relative to the install prefix")
install(TARGETS pathsafe_python LIBRARY DESTINATION "${PATHSAFE_PYTHON_INSTALL_DIR}")
install(FILES pathsafe.pyi DESTINATION "${PATHSAFE_PYTHON_INSTALL_DIR}")

# python/tests/test_*.py, one ctest each (pytest of this Python), against this build's module and
# its `pathsafe` executable. Nothing is written into the source tree (no cache, no bytecode).
if(PATHSAFE_BUILD_TESTS)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import pytest, numpy"
    RESULT_VARIABLE pytest_missing OUTPUT_QUIET ERROR_QUIET)
  if(pytest_missing)
    message(STATUS "pathsafe: ${Python_EXECUTABLE} lacks pytest or numpy: Python tests not registered "
                   "(scripts/install-deps.sh)")
  else()
    file(GLOB python_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py")
    foreach(test_file IN LISTS python_tests)
      get_filename_component(name "${test_file}" NAME_WE)
      add_test(NAME python_${name}
        COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${test_file}"
        WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
      set_tests_properties(python_${name} PROPERTIES
        LABELS python
        TIMEOUT 900
        ENVIRONMENT "PYTHONPATH=${PATHSAFE_PYTHON_OUTPUT_DIR};PYTHONDONTWRITEBYTECODE=1;PATHSAFE_CLI=$<TARGET_FILE:pathsafe>;PATHSAFE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
    endforeach()
    add_test(NAME python_installed
      COMMAND "${CMAKE_COMMAND}" "-DBUILD_DIR=${PROJECT_BINARY_DIR}"
              "-DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/installed" "-DSITE=${PATHSAFE_PYTHON_INSTALL_DIR}"
              "-DPYTHON=${Python_EXECUTABLE}" "-DSCENARIO=${PROJECT_SOURCE_DIR}/data/scenarios/fig3.json"
              -P "${CMAKE_CURRENT_SOURCE_DIR}/run_installed_test.cmake")
    set_tests_properties(python_installed PROPERTIES LABELS python TIMEOUT 600)
  endif()
endif()
