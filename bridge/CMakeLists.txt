# pathsafe::bridge — the external PC of Figs. 5–6 over real sockets (docs/bridge.md): the wire
# formats, the server loop behind `pathsafe serve`, and a simulated controller that behaves
# like data/rapid/SafetyWatcher.mod while it runs the case-study path. POSIX sockets only.
#
# Its cycle is pathsafe::pc's PcStep, the one the simulation runs; it needs no Ceres.
if(WIN32)
  message(STATUS "pathsafe: bridge/ uses POSIX sockets, pathsafe_bridge not built on Windows")
  return()
endif()

file(GLOB PATHSAFE_BRIDGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pathsafe_add_library(NAME pathsafe_bridge EXPORT_NAME bridge
  SOURCES ${PATHSAFE_BRIDGE_SOURCES}
  PUBLIC_DEPS pathsafe::core pathsafe::pc)
set_target_properties(pathsafe_bridge PROPERTIES POSITION_INDEPENDENT_CODE ON)

install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp")

# pathsafe_sim_controller: the simulated IRC5 as a program, to run against `pathsafe serve`;
# it runs the case-study path, so it needs pathsafe::sim.
if(TARGET CLI11::CLI11 AND TARGET pathsafe::sim)
  add_executable(pathsafe_sim_controller tools/sim_controller.cpp)
  target_link_libraries(pathsafe_sim_controller PRIVATE pathsafe::bridge pathsafe::sim CLI11::CLI11)
  install(TARGETS pathsafe_sim_controller RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
