# pathsafe::core — kinematics, geometry, safety rows, formulations, the cycle, file formats.
# Knows no solver backend (backends live in solvers/ and depend on this target).
file(GLOB PATHSAFE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(pathsafe_core STATIC ${PATHSAFE_CORE_SOURCES})
add_library(pathsafe::core ALIAS pathsafe_core)
set_target_properties(pathsafe_core PROPERTIES EXPORT_NAME core POSITION_INDEPENDENT_CODE ON)
target_compile_features(pathsafe_core PUBLIC cxx_std_17)
target_include_directories(pathsafe_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pathsafe_core PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json urdfdom::urdfdom_model)
if(TARGET pathsafe_warnings)
  target_link_libraries(pathsafe_core PRIVATE $<BUILD_INTERFACE:pathsafe_warnings>)
endif()
