#pragma once
// What pathsafe-bench prints: the results table, the sweeps with their fitted exponents,
// the targets with PASS / MISS, and the same as JSON for the notebooks.
//
// JSON (--json FILE), top level:
//   tool, version, mode ("quick" | "full"), machine {cpu_model, logical_cpus, load_average_start,
//   load_average_end, compiler, build_type, malloc_counted}, budget_us, settings {…},
//   results [ {formulation, solver, robot, dof, task, capsules, capsule_rule, median_us, p99_us,
//              max_us, mean_us, samples, budget_share_median, budget_share_p99,
//              allocations_per_cycle, optimal_share, first_stop_status, kernel_floor_us,
//              max_abs_delta_diff_vs_glpk_simplex, worst_delta_diff {state, t_s, delta,
//              delta_glpk_simplex}} ],
//   solve_only [ {formulation, solver, robot, task, capsules, median_us, p99_us, max_us, samples,
//                 allocations_per_cycle, optimal_share, warm_start_share} ],
//   kernel_floors [ {robot, dof, capsules, median_us, p99_us, max_us, samples} ],
//   sweeps [ {kind, formulation, solver, task, points [{size, median_us, p99_us, max_us, samples,
//             allocations_per_cycle, optimal_share}], fitted_exponent, fitted_coefficient_us,
//             first_size_over_budget_median, first_size_over_budget_p99, fitted_size_at_budget,
//             stopped_after} ],
//   targets [ {name, measured_as, measured, comparison, required, aim, pass, detail} ],
//   elapsed_s
// Absent values are null.

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "machine.hpp"
#include "measure.hpp"
#include "sweeps.hpp"
#include "targets.hpp"

namespace pathsafe::bench {

struct KernelFloor {
  std::string robot;
  int dof = 0;
  int capsules = 0;
  Summary time;
};

struct Run {
  std::string mode;
  Machine machine;
  std::string load_average_end;
  Budget main_budget, sweep_budget;
  std::vector<CaseResult> results;
  std::vector<SolveResult> solves;
  std::vector<KernelFloor> kernel_floors;
  std::vector<SweepSeries> sweeps;
  std::vector<Target> targets;
  double elapsed_s = 0.0;
};

/// Largest |δ − δ_ref| over the timed states both cases share, and where it is.
struct DeltaDifference {
  double max_abs = 0.0;
  int state = 0;             ///< index into the sequence (see states.hpp)
  double delta = 0.0, delta_reference = 0.0;
};
/// nullopt when the cases share no timed state.
std::optional<DeltaDifference> max_delta_difference(const CaseResult& a, const CaseResult& reference);
/// The glpk-simplex case on the same robot, task, capsules, formulation and rule, if any.
const CaseResult* reference_case(const std::vector<CaseResult>& results, const CaseResult& r);

void print_machine(std::ostream& out, const Run& run);
void print_results(std::ostream& out, const std::vector<CaseResult>& results);
void print_solves(std::ostream& out, const std::vector<SolveResult>& solves);
void print_sweeps(std::ostream& out, const std::vector<SweepSeries>& sweeps);
void print_targets(std::ostream& out, const std::vector<Target>& targets);

nlohmann::json to_json(const Run& run);

}  // namespace pathsafe::bench
