# libFuzzer targets (scripts/fuzz.sh; docs/reliability.md): the file readers, the bridge's
# parsers and SafetyCycle::update. Clang only (-fsanitize=fuzzer); the `fuzz` preset builds
# every library with coverage instrumentation, ASan and UBSan, and each target here links
# libFuzzer's main. Each target is one ctest (label `fuzz`): a bounded run of
# PATHSAFE_FUZZ_SECONDS over the committed seed corpus fuzz/corpus/<target>/ and the data
# files that are valid inputs already; any crash, hang (> 10 s for one input), leak, sanitizer
# report or failed property fails it and leaves the input in build-fuzz/fuzz/artifacts/.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "PATHSAFE_BUILD_FUZZERS needs clang (libFuzzer): configure with the `fuzz` preset")
endif()

set(PATHSAFE_FUZZ_SECONDS 60 CACHE STRING "Length of each fuzz target's bounded run in ctest [s]")
file(MAKE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/artifacts")

# support/: the byte reader and the checks every target shares (header-only).
add_library(pathsafe_fuzz_support INTERFACE)
target_include_directories(pathsafe_fuzz_support INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(pathsafe_fuzz_support INTERFACE PATHSAFE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(pathsafe_fuzz_support INTERFACE pathsafe::core)

add_custom_target(pathsafe_fuzzers)

# pathsafe_add_fuzzer(<name> LIBS <target>... [SEEDS <folder>...]): fuzz_<name> from <name>.cpp.
function(pathsafe_add_fuzzer name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LIBS;SEEDS")
  add_executable(fuzz_${name} ${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE pathsafe_fuzz_support ${arg_LIBS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(pathsafe_fuzzers fuzz_${name})

  set(corpus "${CMAKE_CURRENT_BINARY_DIR}/corpus/${name}")  # what the run adds; the seeds stay read-only
  file(MAKE_DIRECTORY "${corpus}")
  set(seeds "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
  foreach(folder IN LISTS arg_SEEDS)
    list(APPEND seeds "${PROJECT_SOURCE_DIR}/${folder}")
  endforeach()
  add_test(NAME fuzz.${name}
    COMMAND fuzz_${name} -max_total_time=${PATHSAFE_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
            -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name}-
            "${corpus}" ${seeds})
  math(EXPR timeout "${PATHSAFE_FUZZ_SECONDS} * 3 + 120")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT ${timeout})
endfunction()

pathsafe_add_fuzzer(robot_json LIBS pathsafe::core SEEDS data/robots)
pathsafe_add_fuzzer(scenario_json LIBS pathsafe::core
  SEEDS data/scenarios data/reference/scenarios tests/data/bad tests/data/regression)
pathsafe_add_fuzzer(skeleton_csv LIBS pathsafe::pc SEEDS tests/data/skeleton)
if(TARGET pathsafe::sim)
  pathsafe_add_fuzzer(path_json LIBS pathsafe::sim SEEDS data/case_study)
else()
  message(STATUS "pathsafe: no pathsafe::sim (Ceres), fuzz_path_json not built")
endif()
if(TARGET pathsafe::bridge)
  pathsafe_add_fuzzer(bridge_datagram LIBS pathsafe::bridge)
  pathsafe_add_fuzzer(bridge_line LIBS pathsafe::bridge)
endif()
pathsafe_add_fuzzer(cycle_update LIBS pathsafe::closed_form pathsafe::native)
