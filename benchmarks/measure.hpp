#pragma once
// Timing one formulation × solver over a state sequence: the whole SafetyCycle::update
// (input checks, kinematics, distances, row assembly, solve, fail-safe re-check), after an
// explicit warm-up on the states before the timed ones, one steady_clock reading per cycle,
// heap allocations counted per cycle (allocation_counter.hpp).
//
// The kernel floor of a robot and capsule count is the same states with nothing but the
// distances and Jacobians the rows need: forward kinematics, the chain's point velocities
// J_P q̇_nom, and link_obstacle_geometry for every link × obstacle. measure_cycle times it too,
// on the same states just before the cycles, so that a target's two medians share the moment.

#include <optional>
#include <string>
#include <vector>

#include "pathsafe/constraints.hpp"
#include "pathsafe/exact_rows.hpp"
#include "pathsafe/formulation.hpp"
#include "pathsafe/status.hpp"
#include "statistics.hpp"
#include "states.hpp"

namespace pathsafe::bench {

/// How long one case may run.
struct Budget {
  int warmup = 20;          ///< cycles run before timing (fewer if the warm-up hits time_cap/4)
  int max_samples = 250;    ///< timed cycles at most
  double time_cap_s = 0.25; ///< wall time of the timed loop at most (at least kMinSamples cycles)
};
inline constexpr int kMinSamples = 5;

/// Which task an eq. 11/12 case uses; eq14 and exact read q̇_nom ("joint").
enum class TaskKind { Joint, Pose, Position };
const char* to_string(TaskKind t) noexcept;

struct CaseSpec {
  Formulation formulation = Formulation::Eq14;
  CapsuleRule capsule_rule = CapsuleRule::Nearest;
  std::string solver;
  TaskKind task = TaskKind::Joint;
  Criterion criterion = Criterion::Rows;  ///< eq11, eq12: the rows or the exact criterion
  /// "eq11", or "eq11-exact" under the exact criterion.
  std::string label() const {
    return std::string(to_string(formulation)) + (criterion == Criterion::Exact ? "-exact" : "");
  }
};

struct CaseResult {
  std::string robot;
  int dof = 0;
  TaskKind task = TaskKind::Joint;
  int capsules = 0;
  CaseSpec spec;
  Summary time;                      ///< per-cycle wall time [µs]
  double allocations_per_cycle = 0;  ///< heap allocations per timed cycle
  int optimal = 0;                   ///< timed cycles with status Optimal
  int first_state = 0;               ///< index of the first timed state
  std::vector<double> deltas;        ///< δ of each timed cycle (0 on a stop)
  std::vector<double> state_times;   ///< t of every state of the sequence [s]
  Status first_stop = Status::Optimal;  ///< status of the first stop, if any
  double kernel_floor_us = 0.0;      ///< median kernel floor on the same states, timed just before the cycles
  /// Bound evaluations per timed cycle of a certified `exact` backend (samples = 0 otherwise).
  Summary bound_evaluations;
  int budget_spent = 0;              ///< timed cycles whose certified search ended by its budget
};

/// Times `spec` on `seq` with the first `capsules` obstacles of each state. Returns false
/// (and leaves `out` untouched) when the backend is not built or cannot represent the
/// formulation or capsule rule.
bool measure_cycle(const StateSequence& seq, int capsules, const CaseSpec& spec, const Budget& budget,
                   CaseResult& out);

/// A backend's `solve` alone (problems.hpp), on the same states, warm-up and budget.
struct SolveResult {
  std::string robot;
  TaskKind task = TaskKind::Joint;
  int capsules = 0;
  CaseSpec spec;
  Summary time;                       ///< per-solve wall time [µs]
  double allocations_per_cycle = 0.0;
  int optimal = 0;
  std::optional<double> warm_share;   ///< share of timed solves that were warm-started
};
bool measure_solve(const StateSequence& seq, int capsules, const CaseSpec& spec, const Budget& budget,
                   SolveResult& out);

/// The kernel floor's per-cycle time [µs] over the same states (warm-up and budget as above).
Summary measure_kernel_floor(const StateSequence& seq, int capsules, const Budget& budget);

}  // namespace pathsafe::bench
