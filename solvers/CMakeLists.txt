# One folder per backend, each its own target behind the interface in lib (pathsafe/solver.hpp),
# compiled in or out by its PATHSAFE_WITH_<X> option (top-level CMakeLists.txt).
add_subdirectory(closed_form)
add_subdirectory(native)
if(PATHSAFE_WITH_GLPK)
  add_subdirectory(glpk)
endif()
if(PATHSAFE_WITH_IPOPT)
  add_subdirectory(ipopt)
endif()
if(PATHSAFE_WITH_NLOPT)
  add_subdirectory(nlopt)
endif()
# Last: the one table of the backends built above (pathsafe/solvers/registry.hpp).
add_subdirectory(registry)
