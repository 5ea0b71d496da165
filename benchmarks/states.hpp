#pragma once
// The recorded cycle inputs the benchmarks replay, generated
// deterministically: no random numbers, no wall clock, the same states on every run.
//
//   irb140  — the case study (section IV): the Table I IRB 140 along data/case_study/path.json at
//             δ = 1 (τ = t, one state per 4 ms cycle), with the scripted operator of
//             pathsafe::sim (15 capsules of default_body()) at its interpolated true pose.
//             q̇_nom = dq/dτ of the joint path; the pose task is the path's x'(τ) with the
//             desired pose p(τ), R and K = 5/s, the position task its first three rows.
//   iiwa14  — data/robots/kuka_iiwa14.json, no case-study path of its own: each joint follows
//             q_i(t) = q0_i + A_i sin(ω_i t + φ_i) about a non-singular pose; pose task
//             x' = J(q) q̇, x_des = FK(q) (ε = 0), K = 5/s; the same operator at the same t.
//   chainN  — a synthetic spatial chain of N joints (12, 24, 48), α alternating ±90°, a = 1.2/N
//             m, t_b = 0.2 s, |q̇| ≤ 3 rad/s, joints moving as for the iiwa; same operator.
//
// States are consecutive 4 ms cycles, so warm-started backends see what they would see in the
// loop: the previous cycle's answer is a good start. The states are open loop (the robot does
// not slow down when δ < 1): every backend times the same inputs.
//
// Crowds (capsule sweep): obstacle k of a state is operator capsule k mod 15 rotated about the
// base z axis by (k div 15) × kCrowdAngle: copies of the operator standing around the robot.

#include <string>
#include <vector>

#include "pathsafe/obstacle.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/task.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe::bench {

/// The benchmark's control cycle [s] (section IV: the paper's external PC).
inline constexpr double kCycle = 0.004;
/// The case study's operator model has 15 capsules (default_body()).
inline constexpr int kOperatorCapsules = 15;
/// Angle between consecutive operator copies of a crowd [rad] (23°: 16 copies span a turn).
inline constexpr double kCrowdAngle = 0.4;

/// One cycle's input, owning its storage (SafetyCycle reads it through CycleInput).
struct State {
  double t = 0.0;                   ///< [s]
  JointVector q;                    ///< [rad]
  JointVector qdot_nom;             ///< [rad/s]
  std::vector<Obstacle> obstacles;  ///< the operator (or a crowd)
  Task pose_task;                   ///< 6-row task
  Task position_task;               ///< its first three rows
};

struct StateSequence {
  std::string robot_label;  ///< "irb140", "iiwa14", "chain12", …
  Robot robot;
  std::vector<State> states;
  int capsules() const noexcept { return states.empty() ? 0 : static_cast<int>(states.front().obstacles.size()); }
};

struct SequenceOptions {
  std::string data_dir;  ///< the repository's data/ folder
  int count = 500;       ///< consecutive 4 ms cycles
  /// Where the window starts: the cycles are centred on the operator's closest approach to the
  /// IRB 140 (the hardest part for the solvers: binding rows), or start at the operator's
  /// entry when the window is longer than the operator's visit.
  bool centre_on_closest_approach = true;
};

/// The operator's 15 capsules at each time, and the IRB 140 states of the case study.
/// Throws pathsafe::InputError or std::runtime_error when data/ cannot be read.
StateSequence case_study_sequence(const SequenceOptions& options);

/// The same times and operator for another robot moving as described above.
StateSequence moving_robot_sequence(const StateSequence& timing, const Robot& robot, const std::string& label);

/// A synthetic chain of `joints` joints (see the header comment).
Robot synthetic_chain(int joints);

/// The first `states` states of `base` with `capsules` obstacles each (a crowd, see above).
StateSequence crowd_sequence(const StateSequence& base, int capsules, int states);

/// The smallest link–obstacle clearance of a state [m] (+inf without obstacles).
double min_clearance(const Robot& robot, const State& state);

}  // namespace pathsafe::bench
