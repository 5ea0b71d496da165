# The `pathsafe` command line: thin over the library (pathsafe::core) and the backends.
# Subcommands live one per file in pathsafe/; the backends it can use are those of
# pathsafe::registry (solvers/registry/), which links every backend that was built.
# CLI11 and nlohmann_json are found by the top-level CMakeLists.txt (tools/ is added only
# with PATHSAFE_BUILD_TOOLS, which requires CLI11).

# What the command line shares with the Python module (python/): the names of formulations,
# solvers and capsule rules and their lookup, the option-to-CycleOptions mapping, the
# human-motion options and the case study's laws. A static library, not installed.
set(PATHSAFE_CLI_SHARED_SOURCES
  pathsafe/registry.cpp
  pathsafe/cycle_args.cpp
  pathsafe/human_motion_options.cpp
  pathsafe/pair_run.cpp
  pathsafe/case_study_laws.cpp)
add_library(pathsafe_cli_shared STATIC ${PATHSAFE_CLI_SHARED_SOURCES})
set_target_properties(pathsafe_cli_shared PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_features(pathsafe_cli_shared PUBLIC cxx_std_17)
target_include_directories(pathsafe_cli_shared PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/pathsafe")
target_link_libraries(pathsafe_cli_shared PUBLIC
  pathsafe::core
  pathsafe::registry
  CLI11::CLI11
  nlohmann_json::nlohmann_json)
if(TARGET pathsafe::sim)
  target_link_libraries(pathsafe_cli_shared PUBLIC pathsafe::sim)
endif()

# Every other pathsafe/*.cpp: main.cpp and one file per subcommand.
file(GLOB PATHSAFE_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/pathsafe/*.cpp")
foreach(shared IN LISTS PATHSAFE_CLI_SHARED_SOURCES)
  list(REMOVE_ITEM PATHSAFE_CLI_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/${shared}")
endforeach()
add_executable(pathsafe ${PATHSAFE_CLI_SOURCES})
target_compile_features(pathsafe PRIVATE cxx_std_17)
target_link_libraries(pathsafe PRIVATE
  pathsafe_cli_shared
  pathsafe::core
  pathsafe::registry
  CLI11::CLI11
  nlohmann_json::nlohmann_json)
if(TARGET pathsafe_warnings)
  target_link_libraries(pathsafe PRIVATE pathsafe_warnings)
endif()

# `pathsafe case-study` runs the section IV simulation of pathsafe::sim (which needs Ceres).
# Without that target the command is still listed and exits 2 saying why.
# The code asks config.hpp (PATHSAFE_HAS_CERES, PATHSAFE_HAS_BRIDGE), as for the backends.
if(TARGET pathsafe::sim)
  target_link_libraries(pathsafe PRIVATE pathsafe::sim)
endif()

# `pathsafe serve` runs the external-PC bridge of pathsafe::bridge (POSIX sockets); its
# --path needs pathsafe::sim. Without the bridge the command is still listed and exits 2.
if(TARGET pathsafe::bridge)
  target_link_libraries(pathsafe PRIVATE pathsafe::bridge)
endif()
