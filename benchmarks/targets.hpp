#pragma once
// The targets of the issues, each a ratio (or a count) measured in the same run on the
// same states, with PASS or MISS. Ratios are of medians. They are printed, never asserted:
// timing never fails a build or a test.
//   1. native eq. 11 ≥ 20× faster than warm-started glpk-simplex eq. 11: IRB 140 pose task,
//      iiwa (7-DOF) pose task, IRB 140 position task;
//   2. closed-form eq. 14 ≥ 100× faster than warm-started glpk-simplex eq. 14 (IRB 140);
//   3. closed-form eq. 14 cycle (IRB 140, 15 capsules) ≤ 3× the kernel floor (aim 1.5×);
//   4. zero heap allocations per cycle for closed-form and native (every case measured);
//   5. closed-form p99 < 1 % of the 4 ms budget (every closed-form case of the main table);
//   6. the certified exact law (native): median cycle ≤ 3× and p99 ≤ 20× the kernel floor
//      (IRB 140 and iiwa); eq. 11 under the exact criterion: median ≤ 5× the kernel floor.
// A speed-up is decided on the whole cycle (item 1's measure); the same ratio of the solves
// alone is printed beside it, since the cycle's shared work (kinematics, distances, rows,
// the re-check) bounds a whole-cycle ratio by median(slow cycle) / that shared work.

#include <optional>
#include <string>
#include <vector>

#include "measure.hpp"

namespace pathsafe::bench {

struct Target {
  std::string name;
  std::string measured_as;  ///< what `measured` is, e.g. "median(glpk-simplex) / median(native)"
  double measured = 0.0;
  std::string comparison;   ///< ">=", "<=", "==", "<"
  double required = 0.0;
  std::optional<double> aim;  ///< a stricter goal, where the issue names one
  std::optional<bool> pass;   ///< nullopt: not measurable in this build (a backend missing)
  std::string detail;
  /// Speed-ups only: the same ratio for the backends' `solve` alone (diagnostic; PASS / MISS
  /// is decided on the whole cycle, docs/benchmarks.md).
  std::optional<double> solve_only_ratio;
};

/// `solves` may be empty (no solve-only diagnostics then).
std::vector<Target> evaluate_targets(const std::vector<CaseResult>& results, const std::vector<SolveResult>& solves);

}  // namespace pathsafe::bench
