#pragma once
// The targets of the issues, each a ratio (or a count) measured in the same run on the
// same states, with PASS or MISS. Ratios are of medians. They are printed, never asserted:
// timing never fails a build or a test. The kernel floor (measure.hpp) is the work every
// cycle shares, so a cycle is judged against it (docs/benchmarks.md, "Targets"):
//   1. whole cycles vs the kernel floor (IRB 140, 15 capsules unless named): closed-form eq14
//      ≤ 1.3×; native eq11 ≤ 2× (IRB 140 pose and position, iiwa pose); closed-form eq12 ≤ 2×;
//   2. native eq11's solve ≥ 20× faster than warm-started glpk-simplex's, on the same states;
//   3. cost linear in capsules: the fitted exponent from 16 capsules up ≤ 1.1;
//   4. zero heap allocations per cycle for closed-form and native; their p99 < 1 % of 4 ms;
//   5. the certified exact law (native): median ≤ 3× and p99 ≤ 20× the kernel floor (IRB 140,
//      iiwa); eq11 under the exact criterion: median ≤ 5× the kernel floor.

#include <optional>
#include <string>
#include <vector>

#include "measure.hpp"
#include "sweeps.hpp"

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
};

/// `solves` and `sweeps` may be empty (their targets are then "not measured").
std::vector<Target> evaluate_targets(const std::vector<CaseResult>& results, const std::vector<SolveResult>& solves,
                                     const std::vector<SweepSeries>& sweeps);

}  // namespace pathsafe::bench
