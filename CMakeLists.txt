cmake_minimum_required(VERSION 3.16)

# The one place the version is written; config.hpp and the package version file take it
# from here.
project(pathsafe
  VERSION 0.1.0
  DESCRIPTION "Path-consistent safety velocity scaling (Zanchettin & Rocco, IROS 2013)"
  LANGUAGES CXX)

list(INSERT CMAKE_MODULE_PATH 0 "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(pathsafeHelpers)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(PATHSAFE_IS_TOP_LEVEL ON)
else()
  set(PATHSAFE_IS_TOP_LEVEL OFF)
endif()

# No forced build type: only a default when none was given to a single-config generator.
get_property(PATHSAFE_MULTI_CONFIG GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(PATHSAFE_IS_TOP_LEVEL AND NOT PATHSAFE_MULTI_CONFIG AND NOT CMAKE_BUILD_TYPE)
  message(STATUS "pathsafe: no CMAKE_BUILD_TYPE given, using Release")
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS Debug Release RelWithDebInfo MinSizeRel)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# --- options -------------------------------------------------------------------------

option(PATHSAFE_WARNINGS_AS_ERRORS "Treat compiler warnings in pathsafe's own targets as errors" OFF)
option(PATHSAFE_BUILD_TESTS "Build the tests (GoogleTest) and the consumer-project test" ${PATHSAFE_IS_TOP_LEVEL})
option(PATHSAFE_BUILD_BENCHMARKS "Build the benchmarks (Google Benchmark)" ${PATHSAFE_IS_TOP_LEVEL})
option(PATHSAFE_BUILD_TOOLS "Build the pathsafe command-line tool (CLI11)" ON)
option(PATHSAFE_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang; the `fuzz` preset)" OFF)
option(PATHSAFE_BUILD_PYTHON "Build the Python module (python/) when pybind11 is found" ON)
set(PATHSAFE_PYTHON "/usr/bin/python3" CACHE FILEPATH "The Python the module is built for and tested with")

# --- dependencies --------------------------------------------------------------------
# Every dependency comes from find_package(); nothing is downloaded at configure time.

set(PATHSAFE_EIGEN_MIN_VERSION 3.4)
set(PATHSAFE_JSON_MIN_VERSION 3.2)
find_package(Eigen3 ${PATHSAFE_EIGEN_MIN_VERSION} CONFIG REQUIRED)
find_package(nlohmann_json ${PATHSAFE_JSON_MIN_VERSION} CONFIG REQUIRED)
find_package(urdfdom CONFIG REQUIRED)  # Debian liburdfdom-dev: robots in the URDF form

# Optional backends: each is ON by default when its dependency is found, and asking for
# one whose dependency is missing is an error rather than a silent skip.
find_package(GLPK)                  # cmake/FindGLPK.cmake -> GLPK::GLPK
find_package(Ipopt)                 # cmake/FindIpopt.cmake (pkg-config 'ipopt') -> Ipopt::Ipopt
find_package(NLopt CONFIG QUIET)    # NLopt::nlopt (C API; nlopt.hpp is header-only over it)
find_package(Ceres CONFIG QUIET)    # Ceres::ceres (inverse kinematics in the case study)

if(NLopt_FOUND AND NOT TARGET NLopt::nlopt)
  # Debian's nlopt_cxx package config names its target NLopt::nlopt_cxx.
  if(TARGET NLopt::nlopt_cxx)
    add_library(NLopt::nlopt INTERFACE IMPORTED)
    set_property(TARGET NLopt::nlopt PROPERTY INTERFACE_LINK_LIBRARIES NLopt::nlopt_cxx)
  else()
    set(NLopt_FOUND FALSE)
  endif()
endif()

option(PATHSAFE_WITH_GLPK "Build the GLPK backend (GPL-3; the reference LP solver)" ${GLPK_FOUND})
option(PATHSAFE_WITH_IPOPT "Build the Ipopt backend (EPL-2.0)" ${Ipopt_FOUND})
option(PATHSAFE_WITH_NLOPT "Build the NLopt backend" ${NLopt_FOUND})
option(PATHSAFE_WITH_CERES "Build pathsafe::sim, the case study (Ceres inverse kinematics)" ${Ceres_FOUND})

foreach(pair "GLPK;GLPK" "IPOPT;Ipopt" "NLOPT;NLopt" "CERES;Ceres")
  list(GET pair 0 option_suffix)
  list(GET pair 1 package)
  if(PATHSAFE_WITH_${option_suffix} AND NOT ${package}_FOUND)
    message(FATAL_ERROR
      "PATHSAFE_WITH_${option_suffix} is ON but ${package} was not found: install it "
      "(scripts/install-deps.sh) or configure with -DPATHSAFE_WITH_${option_suffix}=OFF")
  endif()
endforeach()

if(PATHSAFE_BUILD_TOOLS)
  find_package(CLI11 CONFIG REQUIRED)   # Debian: /usr/share/cmake/CLI11 -> CLI11::CLI11
endif()
if(PATHSAFE_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)   # GTest::gtest, GTest::gtest_main, GTest::gmock
  include(GoogleTest)
endif()
if(PATHSAFE_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)  # benchmark::benchmark
endif()

# --- the project's folders -----------------------------------------------------------

pathsafe_define_warnings_target()

# config.hpp is generated into the build tree (never the source tree) and installed.
set(PATHSAFE_GENERATED_INCLUDE_DIR "${PROJECT_BINARY_DIR}/generated/include")

pathsafe_add_subdirectory_if_present(lib)
if(TARGET pathsafe_core)
  target_include_directories(pathsafe_core PUBLIC
    $<BUILD_INTERFACE:${PATHSAFE_GENERATED_INCLUDE_DIR}>)
  target_compile_features(pathsafe_core PUBLIC cxx_std_17)
endif()

pathsafe_add_subdirectory_if_present(solvers)
pathsafe_add_subdirectory_if_present(pc)
pathsafe_add_subdirectory_if_present(sim)
pathsafe_add_subdirectory_if_present(bridge)
if(PATHSAFE_BUILD_TOOLS)
  pathsafe_add_subdirectory_if_present(tools)
endif()
if(PATHSAFE_BUILD_TESTS)
  enable_testing()  # before benchmarks/, whose quick run is a test too
endif()
if(PATHSAFE_BUILD_BENCHMARKS)
  pathsafe_add_subdirectory_if_present(benchmarks)
endif()
if(PATHSAFE_BUILD_PYTHON AND PATHSAFE_BUILD_TOOLS)
  pathsafe_add_subdirectory_if_present(python)  # its pytest files are tests too
endif()
if(PATHSAFE_BUILD_TESTS)
  pathsafe_add_subdirectory_if_present(tests)
  pathsafe_add_subdirectory_if_present(notebooks)  # each notebook executed headless
endif()
if(PATHSAFE_BUILD_FUZZERS)
  enable_testing()  # each target's bounded run is a test (label fuzz)
  pathsafe_add_subdirectory_if_present(fuzz)
endif()

# Warning flags (and -Werror with PATHSAFE_WARNINGS_AS_ERRORS) on every target of ours.
get_property(PATHSAFE_SUBDIRS DIRECTORY "${PROJECT_SOURCE_DIR}" PROPERTY SUBDIRECTORIES)
foreach(dir IN LISTS PATHSAFE_SUBDIRS)
  pathsafe_enable_warnings_in_directory("${dir}")
endforeach()

# --- config.hpp ----------------------------------------------------------------------
# PATHSAFE_HAS_<X> is 1 only when the target was actually built (the bridge has no option:
# it is built wherever POSIX sockets are).

set(PATHSAFE_WITH_BRIDGE ON)
foreach(pair "GLPK;pathsafe_glpk" "IPOPT;pathsafe_ipopt" "NLOPT;pathsafe_nlopt" "CERES;pathsafe_sim"
             "BRIDGE;pathsafe_bridge")
  list(GET pair 0 suffix)
  list(GET pair 1 target)
  if(PATHSAFE_WITH_${suffix} AND TARGET ${target})
    set(PATHSAFE_HAS_${suffix} ON)
  else()
    set(PATHSAFE_HAS_${suffix} OFF)
  endif()
endforeach()
configure_file(cmake/config.hpp.in "${PATHSAFE_GENERATED_INCLUDE_DIR}/pathsafe/config.hpp" @ONLY)

# --- install rules and the exported package ------------------------------------------

set(PATHSAFE_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/pathsafe")

# The exported libraries: the core, the backends, and whatever pathsafe_add_library() made.
get_property(PATHSAFE_EXPORT_TARGETS GLOBAL PROPERTY PATHSAFE_EXPORT_TARGETS)
foreach(target pathsafe_core pathsafe_closed_form pathsafe_glpk pathsafe_ipopt
               pathsafe_nlopt pathsafe_native pathsafe_pc pathsafe_sim)
  if(TARGET ${target})
    list(APPEND PATHSAFE_EXPORT_TARGETS ${target})
  endif()
endforeach()
list(REMOVE_DUPLICATES PATHSAFE_EXPORT_TARGETS)

# The package config looks up a backend's native dependency only when an exported target
# links it.
set(PATHSAFE_EXPORTED_LINKS "")
foreach(target IN LISTS PATHSAFE_EXPORT_TARGETS)
  target_compile_features(${target} PUBLIC cxx_std_17)
  get_target_property(links ${target} LINK_LIBRARIES)
  get_target_property(interface_links ${target} INTERFACE_LINK_LIBRARIES)
  string(APPEND PATHSAFE_EXPORTED_LINKS ";${links};${interface_links}")
endforeach()
foreach(pair "GLPK;GLPK::" "IPOPT;Ipopt::" "NLOPT;NLopt::" "CERES;Ceres::")
  list(GET pair 0 suffix)
  list(GET pair 1 namespace)
  string(FIND "${PATHSAFE_EXPORTED_LINKS}" "${namespace}" position)
  if(position GREATER_EQUAL 0)
    set(PATHSAFE_EXPORT_NEEDS_${suffix} ON)
  else()
    set(PATHSAFE_EXPORT_NEEDS_${suffix} OFF)
  endif()
endforeach()

if(PATHSAFE_EXPORT_TARGETS)
  install(TARGETS ${PATHSAFE_EXPORT_TARGETS}
    EXPORT pathsafeTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT pathsafeTargets
    NAMESPACE pathsafe::
    FILE pathsafeTargets.cmake
    DESTINATION ${PATHSAFE_INSTALL_CMAKEDIR})
endif()

if(TARGET pathsafe)
  install(TARGETS pathsafe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# Public headers: lib/include/ and each backend's solvers/<name>/include/, plus config.hpp.
if(EXISTS "${PROJECT_SOURCE_DIR}/lib/include")
  install(DIRECTORY lib/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
endif()
file(GLOB PATHSAFE_BACKEND_INCLUDE_DIRS LIST_DIRECTORIES true "${PROJECT_SOURCE_DIR}/solvers/*/include")
foreach(dir IN LISTS PATHSAFE_BACKEND_INCLUDE_DIRS)
  get_filename_component(backend_dir "${dir}" DIRECTORY)
  get_filename_component(backend "${backend_dir}" NAME)
  if(IS_DIRECTORY "${dir}" AND TARGET pathsafe_${backend})
    install(DIRECTORY "${dir}/" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
      FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
  endif()
endforeach()
install(FILES "${PATHSAFE_GENERATED_INCLUDE_DIR}/pathsafe/config.hpp"
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pathsafe)

configure_package_config_file(cmake/pathsafeConfig.cmake.in
  "${PROJECT_BINARY_DIR}/pathsafeConfig.cmake"
  INSTALL_DESTINATION ${PATHSAFE_INSTALL_CMAKEDIR})
write_basic_package_version_file("${PROJECT_BINARY_DIR}/pathsafeConfigVersion.cmake"
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMajorVersion)
install(FILES
  "${PROJECT_BINARY_DIR}/pathsafeConfig.cmake"
  "${PROJECT_BINARY_DIR}/pathsafeConfigVersion.cmake"
  cmake/FindGLPK.cmake
  cmake/FindIpopt.cmake
  DESTINATION ${PATHSAFE_INSTALL_CMAKEDIR})

# --- summary -------------------------------------------------------------------------

if(PATHSAFE_MULTI_CONFIG)
  set(PATHSAFE_BUILD_TYPE_NOTE "multi-config")
else()
  set(PATHSAFE_BUILD_TYPE_NOTE "${CMAKE_BUILD_TYPE}")
endif()
message(STATUS "pathsafe ${PROJECT_VERSION} (${PATHSAFE_BUILD_TYPE_NOTE}), "
               "warnings as errors: ${PATHSAFE_WARNINGS_AS_ERRORS}")
message(STATUS "pathsafe dependencies:")
pathsafe_dependency_line(Eigen3 "${Eigen3_FOUND}" "${Eigen3_VERSION}" "Eigen3::Eigen")
pathsafe_dependency_line(nlohmann_json "${nlohmann_json_FOUND}" "${nlohmann_json_VERSION}" "nlohmann_json::nlohmann_json")
pathsafe_dependency_line(GLPK "${GLPK_FOUND}" "${GLPK_VERSION}" "GLPK::GLPK, backend PATHSAFE_WITH_GLPK=${PATHSAFE_WITH_GLPK}, built=${PATHSAFE_HAS_GLPK}")
pathsafe_dependency_line(Ipopt "${Ipopt_FOUND}" "${Ipopt_VERSION}" "Ipopt::Ipopt (pkg-config ipopt), backend PATHSAFE_WITH_IPOPT=${PATHSAFE_WITH_IPOPT}, built=${PATHSAFE_HAS_IPOPT}")
pathsafe_dependency_line(NLopt "${NLopt_FOUND}" "${NLopt_VERSION}" "NLopt::nlopt, backend PATHSAFE_WITH_NLOPT=${PATHSAFE_WITH_NLOPT}, built=${PATHSAFE_HAS_NLOPT}")
pathsafe_dependency_line(Ceres "${Ceres_FOUND}" "${Ceres_VERSION}" "Ceres::ceres, PATHSAFE_WITH_CERES=${PATHSAFE_WITH_CERES}, pathsafe::sim built=${PATHSAFE_HAS_CERES}")
if(PATHSAFE_BUILD_TOOLS)
  pathsafe_dependency_line(CLI11 "${CLI11_FOUND}" "${CLI11_VERSION}" "CLI11::CLI11 (tools)")
else()
  message(STATUS "  CLI11         not needed (PATHSAFE_BUILD_TOOLS=OFF)")
endif()
if(PATHSAFE_BUILD_TESTS)
  pathsafe_dependency_line(GTest "${GTest_FOUND}" "${GTest_VERSION}" "GTest::gtest_main (tests)")
else()
  message(STATUS "  GTest         not needed (PATHSAFE_BUILD_TESTS=OFF)")
endif()
if(PATHSAFE_BUILD_BENCHMARKS)
  pathsafe_dependency_line(benchmark "${benchmark_FOUND}" "${benchmark_VERSION}" "benchmark::benchmark (benchmarks)")
else()
  message(STATUS "  benchmark     not needed (PATHSAFE_BUILD_BENCHMARKS=OFF)")
endif()
