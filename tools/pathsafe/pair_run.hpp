#pragma once
// One formulation × solver pair run on a scenario's state: what `pathsafe eval` (one warm
// cycle) and `pathsafe compare` (every pair, timed over repeats) share. The cycle is the
// library's SafetyCycle (kinematics, rows of eqs. 8–9, the solve, the fail-safe re-check);
// the time of a cycle is its own `cycle_time_us` (the whole update), so the µs of both
// commands mean the same thing.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pathsafe/cycle.hpp"
#include "pathsafe/scenario.hpp"

namespace pathsafe::cli {

/// How many cycles to run. `warmup` cycles first (caches, the backend's own warm start),
/// then at least `min_repeats` and at most `repeats` timed cycles; once `budget_s` of timed
/// cycles have passed no further one starts (≤ 0: no budget, exactly `repeats`).
struct RunPlan {
  int warmup = 10;
  int repeats = 1;
  int min_repeats = 1;
  double budget_s = 0.0;  ///< [s]
  CertifiedExactOptions exact;  ///< the certified `exact` law's tolerance and budget
  Criterion criterion = Criterion::Rows;  ///< eq11, eq12: rows or the exact criterion
  HumanMotionOptions human_motion;        ///< the person's motion while the robot stops
};

/// The row that set δ (the result's `binding`, conventions.md).
struct Binding {
  int link = 0;
  int obstacle = -1;
  int row = -1;
  const char* kind = "start";  ///< start | end | corner (RowKind)
};

struct PairRun {
  Formulation formulation = Formulation::Eq14;
  CapsuleRule capsule_rule = CapsuleRule::Nearest;
  std::string solver;               ///< Solver::name()
  Criterion criterion = Criterion::Rows;
  HumanMotionOptions human_motion;
  CycleOutput out;                  ///< the last timed cycle
  std::optional<Binding> binding;   ///< of `out`, when a row set δ
  bool has_obstacles = false;
  std::vector<double> times_us;     ///< cycle_time_us of every timed cycle [µs]
  /// Timed cycles whose status or δ differed from the last one (a backend whose answer
  /// depends on its warm start); 0 for a deterministic backend.
  int unstable_repeats = 0;
  double delta_spread = 0.0;        ///< max |δ − δ_last| over the timed cycles

  double median_us() const;
};

/// Runs `formulation` on `solver` at the scenario's state. A robot or option the cycle
/// rejects is an InputError naming `scenario_file` and the field. The caller has checked
/// that the solver supports the pair and that the scenario has a task where one is needed.
PairRun run_pair(const std::string& scenario_file, const Scenario& scenario, Formulation formulation,
                 CapsuleRule capsule_rule, Solver& solver, const RunPlan& plan);

/// The row of cycle.rows() that set δ in `out` (the cycle's last update), or nullopt.
std::optional<Binding> binding_of(const SafetyCycle& cycle, const CycleOutput& out);

/// The result fields (conventions.md, Files and results) of a run, in eval's order: formulation, solver, capsule_rule,
/// status, delta, qdot, min_distance, binding, and for a certified `exact` answer exact_upper,
/// gap, bound_evaluations and budget_spent (the caller adds time and `reason`).
nlohmann::ordered_json result_json(const PairRun& run);

/// "%.*f".
std::string fixed(double x, int digits = 6);

}  // namespace pathsafe::cli
