# pathsafe::pc — the external PC of Figs. 4–6 without the simulation: the skeleton and body
# model, the scaling laws, the SpeedRefresh link and the one PC step that the simulation
# (pathsafe::sim) and the bridge (pathsafe::bridge) both run. No Ceres.
file(GLOB PATHSAFE_PC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pathsafe_add_library(NAME pathsafe_pc EXPORT_NAME pc
  SOURCES ${PATHSAFE_PC_SOURCES}
  PUBLIC_DEPS pathsafe::core Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
set_target_properties(pathsafe_pc PROPERTIES POSITION_INDEPENDENT_CODE ON)

install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp")
