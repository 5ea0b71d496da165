# Tests: every tests/*_test.cpp goes into one GoogleTest executable, pathsafe_tests, linked
# with the core and every backend that was built. Helpers shared by several tests can live
# in tests/support/ (*.cpp compiled in, headers included as "support/<name>.hpp").
#
# Compile definitions available to the tests:
#   PATHSAFE_SOURCE_DIR   the repository root (data/, paper references)
#   PATHSAFE_CLI          the pathsafe executable, when the tools are built
#   PATHSAFE_TEST_TMPDIR  a scratch folder in the build tree for files the tests write

file(GLOB PATHSAFE_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
file(GLOB PATHSAFE_TEST_SUPPORT_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp")

if(PATHSAFE_TEST_SOURCES AND TARGET pathsafe::core)
  add_executable(pathsafe_tests ${PATHSAFE_TEST_SOURCES} ${PATHSAFE_TEST_SUPPORT_SOURCES})
  target_include_directories(pathsafe_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(pathsafe_tests PRIVATE pathsafe::core GTest::gtest_main GTest::gmock nlohmann_json::nlohmann_json)
  # The shared allocation counter replaces operator new in this program (allocation_test.cpp).
  include("${PROJECT_SOURCE_DIR}/support/allocation/allocation_counter.cmake")
  target_link_libraries(pathsafe_tests PRIVATE pathsafe_allocation_counter)

  # Every backend that exists is linked, so a typed test can run over all of them.
  get_property(pathsafe_extra_targets GLOBAL PROPERTY PATHSAFE_EXPORT_TARGETS)
  foreach(backend pathsafe::closed_form pathsafe::glpk pathsafe::ipopt pathsafe::nlopt
                  pathsafe::native ${pathsafe_extra_targets})
    if(TARGET ${backend})
      target_link_libraries(pathsafe_tests PRIVATE ${backend})
    endif()
  endforeach()

  set(PATHSAFE_TEST_TMPDIR "${CMAKE_CURRENT_BINARY_DIR}/tmp")
  file(MAKE_DIRECTORY "${PATHSAFE_TEST_TMPDIR}")
  target_compile_definitions(pathsafe_tests PRIVATE
    PATHSAFE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PATHSAFE_TEST_TMPDIR="${PATHSAFE_TEST_TMPDIR}")
  if(TARGET pathsafe)
    target_compile_definitions(pathsafe_tests PRIVATE PATHSAFE_CLI="$<TARGET_FILE:pathsafe>")
    add_dependencies(pathsafe_tests pathsafe)
  endif()

  # One ctest per test, except the suite whose fixture solves the whole case-study path by
  # inverse kinematics once (SetUpTestSuite): it runs in one process, not once per test.
  gtest_discover_tests(pathsafe_tests
    TEST_FILTER "-CaseStudyJointPath.*"
    DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 600)
  add_test(NAME CaseStudyJointPath COMMAND pathsafe_tests --gtest_filter=CaseStudyJointPath.*)
  set_tests_properties(CaseStudyJointPath PROPERTIES TIMEOUT 600)
else()
  message(STATUS "pathsafe: no tests/*_test.cpp (or no pathsafe::core) yet, pathsafe_tests not built")
endif()

# Header hygiene (STYLE: no header that does not compile on its own): one translation
# unit per public header (lib/include, solvers/<name>/include, sim/include, bridge/include), generated in
# the build tree, each including only that header, twice (the second checks the guard).
set(header_roots "lib/include|pathsafe_core" "pc/include|pathsafe_pc" "sim/include|pathsafe_sim" "bridge/include|pathsafe_bridge")
file(GLOB backend_dirs LIST_DIRECTORIES true "${PROJECT_SOURCE_DIR}/solvers/*")
foreach(dir IN LISTS backend_dirs)
  get_filename_component(backend "${dir}" NAME)
  list(APPEND header_roots "solvers/${backend}/include|pathsafe_${backend}")
endforeach()

set(header_check_sources "")
set(header_check_targets "")
foreach(entry IN LISTS header_roots)
  string(REPLACE "|" ";" entry "${entry}")
  list(GET entry 0 root)
  list(GET entry 1 target)
  if(NOT TARGET ${target} OR NOT IS_DIRECTORY "${PROJECT_SOURCE_DIR}/${root}")
    continue()
  endif()
  list(APPEND header_check_targets ${target})
  file(GLOB_RECURSE headers CONFIGURE_DEPENDS
    RELATIVE "${PROJECT_SOURCE_DIR}/${root}" "${PROJECT_SOURCE_DIR}/${root}/*.hpp")
  foreach(header IN LISTS headers)
    string(MAKE_C_IDENTIFIER "${header}" stem)
    set(source "${CMAKE_CURRENT_BINARY_DIR}/header_check/${stem}.cpp")
    set(content "#include <${header}>\n#include <${header}>\n")
    set(existing "")
    if(EXISTS "${source}")
      file(READ "${source}" existing)
    endif()
    if(NOT existing STREQUAL content)  # rewrite only on change: no needless rebuilds
      file(WRITE "${source}" "${content}")
    endif()
    list(APPEND header_check_sources "${source}")
  endforeach()
endforeach()
if(header_check_sources)
  add_library(pathsafe_header_check OBJECT ${header_check_sources})
  target_link_libraries(pathsafe_header_check PRIVATE ${header_check_targets})
endif()

# The installed package, used from outside: install this build into a scratch prefix,
# then configure, build and run tests/consumer/ against it with find_package(pathsafe).
if(TARGET pathsafe::core)
  add_test(NAME consumer_project
    COMMAND "${CMAKE_COMMAND}"
      "-DPATHSAFE_BUILD_DIR=${PROJECT_BINARY_DIR}"
      "-DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer"
      "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_project"
      "-DCONFIG=$<CONFIG>"
      "-DGENERATOR=${CMAKE_GENERATOR}"
      "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
      "-DEXPECTED_VERSION=${PROJECT_VERSION}"
      -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake")
  set_tests_properties(consumer_project PROPERTIES TIMEOUT 600 LABELS consumer)
endif()
