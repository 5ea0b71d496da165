#include "cycle_args.hpp"

#include <optional>

#include "common.hpp"

namespace pathsafe::cli {

CycleChoice choose_cycle(const CycleArgs& a) {
  CycleChoice c;
  c.selection = select(a.formulation, a.solver, a.capsule_rule);
  if (!(a.exact_tolerance > 0.0 && a.exact_tolerance < 1.0)) {
    throw UsageError("--exact-tol: must be in (0, 1), got " + std::to_string(a.exact_tolerance));
  }
  const std::optional<Criterion> criterion = parse_criterion(a.criterion);
  if (!criterion) throw UsageError("--criterion: unknown criterion '" + a.criterion + "'; valid: rows, exact");
  if (*criterion == Criterion::Exact && !needs_task(c.selection.formulation)) {
    throw UsageError("--criterion: exact applies to eq11 and eq12 (for eq14 use --formulation exact)");
  }
  c.options.formulation = c.selection.formulation;
  c.options.capsule_rule = c.selection.capsule_rule;
  c.options.exact.tolerance = a.exact_tolerance;
  c.options.criterion = *criterion;
  c.options.human_motion = human_motion_options(a.human_motion);
  return c;
}

}  // namespace pathsafe::cli
