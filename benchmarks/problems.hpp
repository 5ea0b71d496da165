#pragma once
// States prepared exactly as SafetyCycle::update prepares them before it calls the backend —
// kinematics, rows (eqs. 8–9), J_P q̇_nom, the task Jacobian, x' and K ε — so that a backend's
// `solve` can be timed alone (the microbenchmarks, and the solve-only ratios of pathsafe-bench).

#include <memory>
#include <vector>

#include "pathsafe/solver.hpp"
#include "states.hpp"

namespace pathsafe::bench {

struct PreparedProblem {
  Kinematics kin;
  ConstraintSet rows;
  PointVelocities v_nom{};
  JointVector qdot_nom;
  TaskJacobian J;
  TaskVector xdot, feedback;
  Problem problem;  ///< points into this object and into the PreparedSet
};

struct PreparedSet {
  Robot robot;
  BrakingTimes braking_times;
  int max_rows = 0;  ///< the row capacity a backend must be prepared for
  std::vector<std::unique_ptr<PreparedProblem>> items;  // stable addresses
};

/// Every state of `seq` with its first `capsules` obstacles, for formulation `f` under the
/// `nearest` rule (t_react = t_comm = 0); `space` picks the pose or position task. Held by
/// pointer: the problems point into the set.
std::unique_ptr<PreparedSet> prepare_problems(const StateSequence& seq, int capsules, Formulation f, TaskSpace space);

/// Prepares `p` again from state `s` (as prepare_problems did), writing its kinematics and rows
/// as the cycle's assembly writes them just before its solve, so that a timed solve finds its
/// inputs in cache as it does inside the cycle. `p` must belong to `set`.
void refresh_problem(const PreparedSet& set, const State& s, int capsules, TaskSpace space, PreparedProblem& p);

}  // namespace pathsafe::bench
