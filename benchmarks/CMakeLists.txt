# Benchmarks (docs/benchmarks.md): `pathsafe-bench` (µs per cycle per formulation × solver on
# the case study's states, the capsule and degree-of-freedom sweeps, the targets) and
# `pathsafe-microbench` (Google Benchmark, the kernels). Thin over the library: the states
# come from pathsafe::sim (the case study's path and operator), the backends from solvers/.
# Timing never fails a build or a test; the ctest entries only check the JSON's shape.
if(NOT TARGET pathsafe::sim)
  message(STATUS "pathsafe: benchmarks need pathsafe::sim (PATHSAFE_WITH_CERES=ON) for the case-study states, not built")
  return()
endif()
if(NOT TARGET benchmark::benchmark)
  find_package(benchmark CONFIG REQUIRED)
endif()
if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 CONFIG REQUIRED)
endif()
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3.2 CONFIG REQUIRED)
endif()

# What both executables share: the state sequences, the backend list, statistics, the machine.
add_library(pathsafe_bench_support STATIC states.cpp problems.cpp statistics.cpp machine.cpp)
target_include_directories(pathsafe_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pathsafe_bench_support PUBLIC pathsafe::core pathsafe::sim pathsafe::registry)
target_compile_definitions(pathsafe_bench_support PUBLIC
  PATHSAFE_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

# The allocation counter replaces operator new and malloc, so it is an OBJECT library that only
# pathsafe-bench links (pathsafe-microbench counts nothing and keeps the system allocator).
include("${PROJECT_SOURCE_DIR}/support/allocation/allocation_counter.cmake")
add_executable(pathsafe-bench pathsafe_bench.cpp measure.cpp sweeps.cpp targets.cpp report.cpp allocation_counter.cpp)
target_link_libraries(pathsafe-bench PRIVATE pathsafe_bench_support pathsafe_allocation_counter
                                             CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(pathsafe-microbench microbench.cpp)
target_link_libraries(pathsafe-microbench PRIVATE pathsafe_bench_support benchmark::benchmark)

foreach(target pathsafe_bench_support pathsafe-bench pathsafe-microbench)
  if(TARGET pathsafe_warnings)
    target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:pathsafe_warnings>)
  endif()
endforeach()

# ctest -L bench: a quick run writes JSON, then its shape is checked (fields present, the
# closed form and the native solver allocation-free). Never a timing threshold.
if(PATHSAFE_BUILD_TESTS)
  enable_testing()  # the top level enables testing after this folder is added
  set(PATHSAFE_BENCH_QUICK_JSON "${CMAKE_CURRENT_BINARY_DIR}/bench_quick.json")
  add_test(NAME bench.quick COMMAND pathsafe-bench --quick --json "${PATHSAFE_BENCH_QUICK_JSON}")
  add_test(NAME bench.quick_json_shape
    COMMAND ${CMAKE_COMMAND} -DJSON_FILE=${PATHSAFE_BENCH_QUICK_JSON}
            -P "${CMAKE_CURRENT_SOURCE_DIR}/check_bench_json.cmake")
  add_test(NAME bench.bad_input
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:pathsafe-bench> -P "${CMAKE_CURRENT_SOURCE_DIR}/check_bench_cli.cmake")
  # scripts/bench-tables.py (README's and docs/benchmarks.md's tables) reads every field it prints.
  add_test(NAME bench.tables
    COMMAND ${PATHSAFE_PYTHON} "${PROJECT_SOURCE_DIR}/scripts/bench-tables.py" "${PATHSAFE_BENCH_QUICK_JSON}")
  add_test(NAME bench.tables_bad_input
    COMMAND ${PATHSAFE_PYTHON} "${PROJECT_SOURCE_DIR}/scripts/bench-tables.py" "${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt")
  set_tests_properties(bench.tables PROPERTIES LABELS bench FIXTURES_REQUIRED bench_quick_json
    PASS_REGULAR_EXPRESSION "\\| target \\|.*\\| closed-form eq14 cycle vs kernel floor")
  set_tests_properties(bench.tables_bad_input PROPERTIES LABELS bench
    PASS_REGULAR_EXPRESSION "bench-tables: [^\n]*CMakeLists.txt: ")
  set_tests_properties(bench.quick PROPERTIES LABELS bench TIMEOUT 600 FIXTURES_SETUP bench_quick_json)
  set_tests_properties(bench.quick_json_shape PROPERTIES LABELS bench FIXTURES_REQUIRED bench_quick_json)
  set_tests_properties(bench.bad_input PROPERTIES LABELS bench)
endif()
