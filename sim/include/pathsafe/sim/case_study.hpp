#pragma once
// The case study of section IV as a closed-loop simulation (docs/case-study.md).
//
// Every dt (4 ms) the external PC reads the joint state and the latest skeleton frame (30 Hz,
// zero-order hold), computes δ with a scaling law, and applies the hysteresis. Fig. 5 laws send
// δ to the controller as `SpeedRefresh p` at 10 Hz, arriving t_comm later; the controller
// advances the path time by eq. (13), τ_{k+1} = τ_k + Δt δ_applied, and follows the joint path
// q(τ) with q̇ = δ_applied q̇_nom(τ). Fig. 4 laws (eq. 11, 12) command q̇ themselves: the PC
// integrates q_{k+1} = q_k + Δt q̇_k, τ by eq. (13), and tracks the path with K ε; it streams
// q to the controller every cycle over the same link, so the robot is where the PC's q was
// t_comm earlier (rounded to whole cycles) and finishes t_comm after the PC's τ does.
// The end of the path is JointPath::finished(τ) (eq. 13's sum lands ~1e-11 s short of T).
//
// The PC's cycle — the law, its look-ahead over the path, the hysteresis and the SpeedRefresh
// sender — is pc::PcStep (pathsafe/pc/pc_step.hpp), the same one the bridge runs. On each new
// frame the PC updates its estimate of the joints' velocities (pc::SkeletonVelocity, as the
// bridge does); the law gets the capsules with them and the frame's age t − t_frame.
//
// Safety is checked against the person's TRUE pose (interpolated between frames) at every
// cycle: the paper's criterion, eq. (2) at every s of every link in its ball form with the
// braking time in force t_b,i + t_react + t_comm (the time from the PC's decision to
// standstill, section III end), and the ISO/TS 15066 protective separation distance with the
// robot's own stopping model over that same window and the person's true travel in it
// (iso_check.hpp, with C + Z_d + Z_r of `human_motion`). Both count only while the robot moves: a person touching a
// stopped robot is the paper's "soft contact", not a violation. A law built with a smaller
// braking time than the options' (t_comm left out) is judged against the same checks.

#include <string>
#include <vector>

#include "pathsafe/pc/scaling_law.hpp"
#include "pathsafe/pc/skeleton.hpp"
#include "pathsafe/pc/skeleton_velocity.hpp"
#include "pathsafe/sim/iso_check.hpp"
#include "pathsafe/sim/joint_path.hpp"

namespace pathsafe::sim {

struct CaseStudyOptions {
  double dt = 0.004;             ///< PC cycle [s] (paper: 4 ms on a Xenomai PC)
  double message_rate_hz = 10.0; ///< SpeedRefresh messages per second (paper: 10 Hz)
  double t_comm = 0.1;           ///< link delay [s] (paper: 100 ms); also in the laws' braking time
  double t_react = 0.1;          ///< reaction allowance in the laws' braking time [s]: one message
                                 ///< period, since a drop may wait that long to be sent
  double resume_distance = 0.25; ///< hysteresis: resume once the min clearance ≥ this [m]
  double horizon = 600.0;        ///< give up after this simulated time [s]
  double feedback_gain = 5.0;    ///< K of the Fig. 4 laws [1/s]
  int check_samples = 16;        ///< s samples per link in the criterion and ISO checks
  double lookahead = -1.0;       ///< Fig. 5 look-ahead H [s]; negative: t_comm + 2/message_rate; 0: none
  /// h [s] of the look-ahead's coarse grid; the ends of every ramp inside the horizon are
  /// sampled too, where the programmed speed peaks (q̇_nom from the 4 ms IK grid).
  double lookahead_step = 0.1;
  /// v_h, a_h, C, Z_d, Z_r of the laws with human motion; C + Z_d + Z_r also of the ISO check.
  HumanMotionOptions human_motion;
  pc::SkeletonVelocityOptions skeleton_velocity;  ///< the PC's estimate of the joints' velocities
  bool record_history = true;
};

struct CaseStudySample {
  double t = 0.0, tau = 0.0;
  /// δ the PC offers (the law with its look-ahead, then the hysteresis; Fig. 5 laws: already
  /// floored to a SpeedRefresh percent), and δ the robot runs at.
  double delta_computed = 0.0, delta_applied = 0.0;
  double min_clearance = 0.0;   ///< true clearance [m] (+inf: nobody there)
  double criterion_margin = 0.0;  ///< ball-form margin at the actual state [m]
  double iso_margin = 0.0;        ///< μ_iso at the actual state [m] (iso_check.hpp; +inf: not moving, nobody)
  Vector3 tcp = Vector3::Zero();
  JointVector q;
};

struct CaseStudySummary {
  std::string law;
  bool finished = false;
  double completion_time_s = 0.0;  ///< time to finish the path (horizon when not finished)
  double productivity = 0.0;       ///< nominal completion time / this one (set by the caller)
  int stops = 0;                   ///< transitions of the applied δ to 0
  double time_stopped_s = 0.0;
  double min_clearance_m = 0.0;
  int criterion_violations = 0;    ///< cycles at which eq. (2) fails while moving
  double criterion_worst_margin_m = 0.0;  ///< most negative ball-form margin (0: none)
  int iso_violations = 0;          ///< cycles at which μ_iso < 0 (d < S_p) while moving
  double iso_worst_margin_m = 0.0; ///< most negative μ_iso (0: none)
  int law_stops = 0;               ///< cycles at which the law returned a non-optimal status
  double compute_us_median = 0.0, compute_us_p99 = 0.0, compute_us_max = 0.0;
  int cycles = 0;
};

/// Runs one law over the path with one operator (nullptr or empty: nobody in the cell).
CaseStudySummary simulate(const JointPath& path, const pc::SkeletonTrajectory* person, const pc::BodyModel& body,
                          pc::ScalingLaw& law, const CaseStudyOptions& options,
                          std::vector<CaseStudySample>* history = nullptr);

}  // namespace pathsafe::sim
