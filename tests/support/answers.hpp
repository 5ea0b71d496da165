#pragma once
// What every backend test does with a Scene (scene.hpp): fill it with a random IRB 140 state,
// solve it on a backend, solve it on closed-form for the reference, and check that the
// answer is well formed (a stop is a stop; an optimum keeps the rows and its q̇ relation).

#include <string>

#include "pathsafe/solver.hpp"
#include "support/randomizer.hpp"
#include "support/scene.hpp"

namespace pathsafe::test {

/// A random state of a 6-joint Scene: q ∈ [−π, π]⁶, q̇_nom within 90 % of the IRB 140's
/// speed limits (kIrb140SpeedLimitsDeg, whether or not the robot declares them), obstacles
/// near random link points (capsules with probability 0.7) at a gap in [min_gap, max_gap]
/// [m], K ε with entries up to `feedback`. `obstacles` < 0 draws their count in [1, 4].
void randomize_irb140(Scene& s, Randomizer& r, int obstacles, double min_gap, double max_gap, double feedback);

/// The solver's answer to formulation f at `state` (a Scene, or anything with `robot` and
/// `problem(f)`), starting from an output that the solver must overwrite.
template <class State>
Solution solve_with(Solver& solver, const State& state, Formulation f) {
  Solution out;
  out.qdot = JointVector::Constant(state.robot.dof(), 123.0);  // must be overwritten
  out.delta = -7.0;
  solver.solve(state.problem(f), out);
  return out;
}

/// closed-form's answer (eq. 15 for eq14, the 1-D rule for eq12 and exact), freshly prepared.
Solution closed_form(const Scene& scene, Formulation f);

/// What expect_well_formed checks of an optimum besides δ ∈ [0, 1].
struct AnswerChecks {
  double row_tolerance;           ///< scene.violation(q̇) ≤ this [m²]
  bool rows_in_exact = true;      ///< check the rows for `exact` too
  double task_tolerance = 1e-7;   ///< |J q̇ − (δ x' + K ε)| ≤ this · (1 + |δ x' + K ε|)
  bool eq11_l1_and_limits = false;  ///< eq11 also within its ℓ1 rows and the speed limits (1e-9)
};

/// A stop has δ = 0, q̇ = 0 and a reason; an optimum has δ ∈ [0, 1], q̇ within the rows, the
/// formulation's q̇ relation (q̇ = δ q̇_nom for eq14 and exact, the task equality otherwise)
/// and a binding row inside the row set.
void expect_well_formed(const Solution& s, const Scene& scene, Formulation f, const AnswerChecks& checks,
                        const std::string& where);

}  // namespace pathsafe::test
