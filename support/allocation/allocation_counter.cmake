# pathsafe_allocation_counter: the shared allocation counter (counter.hpp says why it is an
# OBJECT library). Included by benchmarks/ and tests/, whichever comes first defines it.
include_guard(GLOBAL)

add_library(pathsafe_allocation_counter OBJECT "${CMAKE_CURRENT_LIST_DIR}/counter.cpp")
get_filename_component(pathsafe_support_dir "${CMAKE_CURRENT_LIST_DIR}" DIRECTORY)
target_include_directories(pathsafe_allocation_counter PUBLIC "${pathsafe_support_dir}")  # "allocation/counter.hpp"
target_compile_features(pathsafe_allocation_counter PUBLIC cxx_std_17)
if(TARGET pathsafe_warnings)
  target_link_libraries(pathsafe_allocation_counter PRIVATE $<BUILD_INTERFACE:pathsafe_warnings>)
endif()
