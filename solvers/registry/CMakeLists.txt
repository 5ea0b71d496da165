# pathsafe::registry: every backend of this build in one table (name, factory, what the
# cross-validation may expect of it, its stats). Links the backends that were built, so a
# program that links it can make any of them by name. Its entries are keyed on
# PATHSAFE_HAS_<X> (pathsafe/config.hpp), set from the same targets tested here.
pathsafe_add_library(NAME pathsafe_registry EXPORT_NAME registry
  SOURCES src/registry.cpp
  PUBLIC_DEPS pathsafe::core pathsafe::closed_form pathsafe::native)
set_target_properties(pathsafe_registry PROPERTIES POSITION_INDEPENDENT_CODE ON)
foreach(backend glpk ipopt nlopt)
  if(TARGET pathsafe_${backend})
    target_link_libraries(pathsafe_registry PUBLIC pathsafe::${backend})
  endif()
endforeach()
