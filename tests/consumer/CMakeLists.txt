# A downstream project built against the installed pathsafe package.
# Run by ctest's consumer_project (run_consumer_test.cmake); by hand:
#   cmake --install build --prefix /tmp/pathsafe-prefix
#   cmake -S tests/consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=/tmp/pathsafe-prefix
#   cmake --build /tmp/consumer && /tmp/consumer/pathsafe_consumer
cmake_minimum_required(VERSION 3.16)
project(pathsafe_consumer LANGUAGES CXX)

find_package(pathsafe CONFIG REQUIRED)
if(EXPECTED_PATHSAFE_VERSION AND NOT pathsafe_VERSION VERSION_EQUAL EXPECTED_PATHSAFE_VERSION)
  message(FATAL_ERROR "found pathsafe ${pathsafe_VERSION} at ${pathsafe_DIR}, expected ${EXPECTED_PATHSAFE_VERSION}")
endif()
message(STATUS "pathsafe ${pathsafe_VERSION} from ${pathsafe_DIR}")

add_executable(pathsafe_consumer main.cpp)
# C++17 and Eigen come with pathsafe::core: nothing else is set here on purpose.
target_link_libraries(pathsafe_consumer PRIVATE pathsafe::core)
# Every installed backend (and pathsafe::sim) too, so that their native libraries, found
# again by the package config, must resolve on the link line.
foreach(backend closed_form native glpk ipopt nlopt registry sim)
  if(TARGET pathsafe::${backend})
    target_link_libraries(pathsafe_consumer PRIVATE pathsafe::${backend})
    message(STATUS "pathsafe::${backend} linked")
  endif()
endforeach()
