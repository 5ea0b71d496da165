# pathsafe::sim — support for the case study of section IV: the RAPID motion task as a
# Cartesian path (MoveL segments with trapezoidal speed), its joint path by inverse
# kinematics (Ceres), the loader of data/case_study/path.json, and the simulation loop (its PC
# cycle is pathsafe::pc's PcStep).
#
# Ceres solves the inverse kinematics of the case study's Cartesian path; with
# PATHSAFE_WITH_CERES=OFF the target is not built.
if(NOT PATHSAFE_WITH_CERES OR NOT TARGET Ceres::ceres)
  message(STATUS "pathsafe: sim/ needs Ceres (PATHSAFE_WITH_CERES=ON), pathsafe_sim not built")
  return()
endif()

# Every src/*.cpp, as in lib/: the path and IK (cartesian_path, inverse_kinematics,
# joint_path, case_study_path) and the simulation loop's files added beside them.
file(GLOB PATHSAFE_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)

if(COMMAND pathsafe_add_library)
  pathsafe_add_library(NAME pathsafe_sim EXPORT_NAME sim
    SOURCES ${PATHSAFE_SIM_SOURCES}
    PUBLIC_DEPS pathsafe::core pathsafe::pc Eigen3::Eigen
    PRIVATE_DEPS Ceres::ceres nlohmann_json::nlohmann_json)
else()
  add_library(pathsafe_sim STATIC ${PATHSAFE_SIM_SOURCES})
  add_library(pathsafe::sim ALIAS pathsafe_sim)
  set_target_properties(pathsafe_sim PROPERTIES EXPORT_NAME sim)
  target_compile_features(pathsafe_sim PUBLIC cxx_std_17)
  target_include_directories(pathsafe_sim PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(pathsafe_sim
    PUBLIC pathsafe::core pathsafe::pc Eigen3::Eigen
    PRIVATE Ceres::ceres nlohmann_json::nlohmann_json)
endif()
set_target_properties(pathsafe_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The top level installs lib/ and solvers/*/ headers; this folder's headers are installed here.
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp")
