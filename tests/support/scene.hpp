#pragma once
// One robot state assembled directly — forward kinematics, the rows of eqs. (8)–(9), the point
// velocities of q̇_nom, the task Jacobian — so that a backend's tests control q̇_nom, x' and K ε
// and hand the backend a Problem (pathsafe/solver.hpp) without a SafetyCycle.

#include <string>
#include <vector>

#include "pathsafe/constraints.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/solver.hpp"

namespace pathsafe::test {

/// The IRB 140's data-sheet joint speed limits [deg/s] (data/robots/abb_irb140.json).
inline constexpr double kIrb140SpeedLimitsDeg[6] = {200, 200, 260, 360, 360, 450};

/// The IRB 140 of Table I, with kIrb140SpeedLimitsDeg when `speed_limits`.
Robot irb140(bool speed_limits);

/// The Problem of formulation f over a state that holds the pieces under the names Scene uses
/// (robot, kin, tb, rows, obstacles, qdot_nom, v_nom, J, xdot, feedback, rule): pointers into it.
template <class State>
Problem problem_of(const State& s, Formulation f) {
  Problem p;
  p.formulation = f;
  p.capsule_rule = s.rule;
  p.robot = &s.robot;
  p.kin = &s.kin;
  p.braking_times = &s.tb;
  p.rows = &s.rows;
  p.obstacles = ObstacleView(s.obstacles.data(), static_cast<int>(s.obstacles.size()));
  p.qdot_nom = &s.qdot_nom;
  p.v_nom = &s.v_nom;
  p.J = &s.J;
  p.xdot = &s.xdot;
  p.feedback = &s.feedback;
  return p;
}

struct Scene {
  explicit Scene(Robot r, int max_obstacles = 16);
  /// Rows for max_obstacles under the rule that needs the most (`sound`).
  int capacity() const;

  /// Kinematics, rows, v_nom, J, x' = J q̇_nom (unless `keep_xdot`), K ε = feedback6's head.
  void update(CapsuleRule r, bool position_only = false, bool keep_xdot = false);
  /// The Problem of formulation f at this state (pointers into the scene).
  Problem problem(Formulation f) const { return problem_of(*this, f); }

  /// q̇_nom := J⁻¹ (direction · K ε) with the pose J at q, then K ε := 0: the TCP moves along
  /// K ε (direction +1) or against it (−1), without rotation. Call update() afterwards.
  void move_along_feedback(double direction);

  /// A pose task at q whose x' is J q̇_nom, with gain K on every row (no x_des: ε = 0).
  Task pose_task(double K);
  /// The state as SafetyCycle's input: pointers into this scene and `task`.
  CycleInput cycle_input(const Task* task) const;

  /// Largest row excess at `qdot` [m²] (0 without rows): the true norm in a `sound` row, or
  /// with `l1` its bound ‖·‖₁ (the program of glpk's auxiliary columns and native's eq11).
  double violation(const JointVector& qdot, bool l1 = false) const;
  /// Largest |q̇_j| − q̇_max,j over the joints with a declared limit [rad/s] (0 without).
  double speed_violation(const JointVector& qdot) const;
  /// J's smallest singular value (0 for a tall J).
  double sigma_min() const;
  /// The state as a scenario file, plus x' and K ε.
  std::string print() const;

  Robot robot;
  int max_obstacles;
  BrakingTimes tb;
  Kinematics kin;
  ConstraintSet rows;
  std::vector<Obstacle> obstacles;
  JointVector q, qdot_nom;
  PointVelocities v_nom{};
  TaskJacobian J;
  TaskVector xdot, feedback, feedback6;
  CapsuleRule rule = CapsuleRule::Nearest;
};

/// Each solver prepared for the scene's robot and row capacity.
template <class... Solvers>
void prepare_all(const Scene& scene, Solvers&... solvers) {
  (solvers.prepare(scene.robot, scene.capacity()), ...);
}

/// The IRB 140 at q = [20 −20 40 10 30 0] deg (regular: q5 ≠ 0), Fig. 3's q̇_nom, no
/// obstacles (call update() for the rule).
Scene regular_pose_scene(bool speed_limits);
/// regular_pose_scene with two capsules and a point 8–10 m away: every backend gives δ = 1.
Scene far_obstacles_scene(bool speed_limits);

}  // namespace pathsafe::test
