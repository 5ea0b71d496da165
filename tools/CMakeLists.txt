# The `pathsafe` command line: thin over the library (pathsafe::core) and the backends.
# Subcommands live one per file in pathsafe/; the backends it can use are those of
# pathsafe::registry (solvers/registry/), which links every backend that was built.
# CLI11 and nlohmann_json are found by the top-level CMakeLists.txt (tools/ is added only
# with PATHSAFE_BUILD_TOOLS, which requires CLI11).

# Every pathsafe/*.cpp: main.cpp, the registry, and one file per subcommand.
file(GLOB PATHSAFE_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/pathsafe/*.cpp")
add_executable(pathsafe ${PATHSAFE_CLI_SOURCES})
target_compile_features(pathsafe PRIVATE cxx_std_17)
target_link_libraries(pathsafe PRIVATE
  pathsafe::core
  pathsafe::registry
  CLI11::CLI11
  nlohmann_json::nlohmann_json)
if(TARGET pathsafe_warnings)
  target_link_libraries(pathsafe PRIVATE pathsafe_warnings)
endif()

# `pathsafe case-study` runs the section IV simulation of pathsafe::sim (which needs Ceres).
# Without that target the command is still listed and exits 2 saying why.
if(TARGET pathsafe::sim)
  target_link_libraries(pathsafe PRIVATE pathsafe::sim)
endif()

# `pathsafe serve` runs the external-PC bridge of pathsafe::bridge (POSIX sockets); its
# --path needs pathsafe::sim. Without the bridge the command is still listed and exits 2.
# The code asks config.hpp (PATHSAFE_HAS_CERES, PATHSAFE_HAS_BRIDGE), as for the backends.
if(TARGET pathsafe::bridge)
  target_link_libraries(pathsafe PRIVATE pathsafe::bridge)
endif()
