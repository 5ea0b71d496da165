# `ipopt` backend (COIN-OR Ipopt, EPL-2.0): LPs eq14/eq12/eq11 and `exact` as TNLPs.
# Ipopt is a private dependency: the public header carries no Ipopt type (pimpl).
pathsafe_add_library(NAME pathsafe_ipopt EXPORT_NAME ipopt
  SOURCES
    src/ipopt_solver.cpp
    src/equality_presolve.cpp
    src/lp_tnlp.cpp
    src/pair_tnlp.cpp
    src/dense_tnlp.cpp
  PUBLIC_DEPS pathsafe::core
  PRIVATE_DEPS Ipopt::Ipopt)
set_target_properties(pathsafe_ipopt PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the Python module
