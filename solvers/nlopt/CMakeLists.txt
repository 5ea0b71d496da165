# pathsafe::nlopt — every formulation through NLopt (SLSQP for the LPs, BOBYQA for `exact`).
# NLopt's types stay in src/ (pimpl): the public header includes only pathsafe's own.
pathsafe_add_library(NAME pathsafe_nlopt EXPORT_NAME nlopt
  SOURCES src/nlopt_solver.cpp src/lp.cpp src/phase_bound.cpp src/exact.cpp
  PUBLIC_DEPS pathsafe::core
  PRIVATE_DEPS NLopt::nlopt)
set_target_properties(pathsafe_nlopt PROPERTIES POSITION_INDEPENDENT_CODE ON)
