#pragma once
// The options that choose and configure one SafetyCycle, by their command-line names: eval's
// --formulation, --solver, --capsule-rule, --criterion, --exact-tol and the human-motion
// options. One mapping to CycleOptions, shared by `pathsafe eval` and the Python module, so
// both accept the same values and reject bad ones with the same message (naming the option).

#include <string>

#include "human_motion_options.hpp"
#include "pathsafe/certified_exact.hpp"
#include "pathsafe/cycle.hpp"
#include "registry.hpp"

namespace pathsafe::cli {

struct CycleArgs {
  std::string formulation = "eq14";
  std::string solver = "closed-form";
  std::string capsule_rule = "nearest";
  std::string criterion = "rows";                             ///< rows | exact (eq11, eq12)
  double exact_tolerance = CertifiedExactOptions{}.tolerance;  ///< relative gap, in (0, 1)
  HumanMotionArgs human_motion;
};

/// The backend the names chose and the options they map to (t_react, t_comm and
/// max_obstacles are left at their defaults: they come from the scenario or the caller).
struct CycleChoice {
  Selection selection;
  CycleOptions options;
};

/// Checks every name and value; throws UsageError naming the option (--formulation, --solver,
/// --capsule-rule, --criterion, --exact-tol, --human-*), as the command line reports it.
CycleChoice choose_cycle(const CycleArgs& args);

}  // namespace pathsafe::cli
