#pragma once
// Random robot states with obstacles for the property tests, printable as scenario files.

#include <string>
#include <vector>

#include "pathsafe/constraints.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/obstacle.hpp"
#include "pathsafe/robot.hpp"
#include "support/randomizer.hpp"

namespace pathsafe::test {

struct RandomState {
  Robot robot;
  JointVector q;     ///< [rad]
  JointVector qdot;  ///< q̇_nom [rad/s]
  std::vector<Obstacle> obstacles;
  double t_react = 0.0, t_comm = 0.0;
  Kinematics kin;    ///< forward_kinematics(robot, q)

  /// The state as a scenario file (print.hpp), prefixed with the randomizer context.
  std::string describe(const Randomizer& rnd) const;
  /// The state as SafetyCycle's input (no task): pointers into this state.
  CycleInput cycle_input() const;
  /// The chain points' velocities at q̇ (point_velocities).
  PointVelocities point_velocities() const;
};

struct StateOptions {
  bool irb140 = true;            ///< the Table I robot; else a random chain
  int min_dof = 1, max_dof = 12;  ///< random chains
  double tool_probability = 0.3;
  double qdot_max = 2.0;         ///< |q̇_i| ≤ qdot_max [rad/s]
  int min_obstacles = 1, max_obstacles = 4;
  double capsule_probability = 0.5;
  double min_gap = 0.02, max_gap = 0.5;  ///< [m] placement gap from a random link point
  /// Reject obstacles closer than this to the chain (reference geometry) [m]; −inf keeps all.
  double min_clearance = 1e-3;
  bool random_delays = false;    ///< t_react, t_comm ∈ [0, 0.1] s
};

/// The rows of eqs. (8)–(9) at the state under `rule` with braking times `tb`, in a set of
/// exactly the size rows_needed() gives.
ConstraintSet assembled_rows(const RandomState& st, const BrakingTimes& tb, CapsuleRule rule);

/// The default options with the IRB 140 for even cases `c` and a random chain for odd ones;
/// random t_react and t_comm with `random_delays`.
StateOptions alternating_robots(int c, bool random_delays = false);

RandomState random_state(Randomizer& rnd, const StateOptions& options);

}  // namespace pathsafe::test
