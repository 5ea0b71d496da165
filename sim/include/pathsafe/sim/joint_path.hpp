#pragma once
// The case study's joint path: the Cartesian path solved by inverse kinematics on a uniform
// grid of τ, warm-started along it, every sample checked (residual, σ_min of J, no branch
// switch: JointPathOptions). Lookups are const, allocate nothing and throw nothing: q(τ) is
// the grid interpolated and refined by Newton steps onto the exact pose, so FK(q(τ)) is the
// Cartesian path to round-off; q̇(τ) = J(q(τ))⁻¹ x'(τ) at that q, so J q̇ = x' holds exactly
// where eq. (14) assumes it. Measured errors and costs: docs/case-study.md. 6 joints (J square).

#include <iosfwd>
#include <vector>

#include "pathsafe/pc/path_preview.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/sim/cartesian_path.hpp"
#include "pathsafe/sim/inverse_kinematics.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe::sim {

struct JointPathOptions {
  double grid_step = 0.004;            ///< h [s] of τ: the paper's 4 ms cycle
  double residual_tolerance = 1e-9;    ///< [m] and [rad], checked at every sample
  /// Smallest admissible σ_min of the 6×6 J. 0.02 keeps |q̇| = |J⁻¹ x'| ≤ 15 rad/s at
  /// 0.3 m/s even in the worst direction; the chosen path stays far above it.
  double sigma_min_threshold = 0.02;
  double max_joint_step = 0.1;         ///< [rad] per grid step: a larger jump is a branch switch
  IkOptions ik;                        ///< tolerances of the IK itself (tighter than the check)
};

/// What the set-up found, for the README and the report.
struct JointPathReport {
  int samples = 0;
  double min_sigma_min = 0.0;
  double tau_at_min_sigma_min = 0.0;  ///< [s]
  double max_position_error = 0.0;    ///< [m]
  double max_orientation_error = 0.0; ///< [rad]
  int max_iterations = 0;             ///< IK iterations, worst sample (k ≥ 1)
  double mean_iterations = 0.0;       ///< IK iterations, mean over k ≥ 1
  int first_iterations = 0;           ///< IK iterations at k = 0 (from q_seed)
  double ik_time_s = 0.0;             ///< wall time of all IK solves [s]
  JointVector q_lowest, q_highest;    ///< joint range used [rad]
  /// Smallest distance to a declared joint limit over the path, per joint [rad] (+inf: none).
  JointVector limit_margin;
  /// max_k |q̇_i| / q̇_max,i over the grid, and its joint (−1 without speed limits).
  double max_speed_ratio = 0.0;
  int max_speed_ratio_joint = -1;
};

class JointPath final : public pc::PathPreview {
 public:
  /// Solves and checks the whole path (see above). Throws std::invalid_argument for a robot
  /// without 6 joints, a q_seed of the wrong size or bad options; std::runtime_error when a
  /// sample fails a check.
  JointPath(const Robot& robot, CartesianPath path, const JointVector& q_seed, JointPathOptions options = {});

  int dof() const noexcept override { return robot_.dof(); }
  double duration() const noexcept override { return path_.duration(); }
  bool finished(double tau) const noexcept override { return path_.finished(tau); }

  /// q(τ) and q̇(τ) at δ = 1 [rad, rad/s], τ clamped to [0, duration]. No allocation.
  void evaluate(double tau, JointVector& q, JointVector& qdot) const noexcept override;
  /// The look-ahead times (path_preview.hpp): the grid, the window's end, and the end of every
  /// acceleration and start of every braking phase inside it, where the TCP speed, piecewise
  /// linear in τ, peaks.
  int lookahead_times(double tau, double horizon, double step, double* out, int capacity) const noexcept override;
  JointVector q(double tau) const noexcept;
  JointVector qdot(double tau) const noexcept;

  /// The grid: τ_k, q_k, q̇_k = J(q_k)⁻¹ x'(τ_k), σ_min(J(q_k)), IK iterations.
  const std::vector<double>& grid_tau() const noexcept { return tau_; }
  const std::vector<JointVector>& grid_q() const noexcept { return q_; }
  const std::vector<JointVector>& grid_qdot() const noexcept { return qdot_; }
  const std::vector<double>& grid_sigma_min() const noexcept { return sigma_min_; }
  const std::vector<int>& grid_iterations() const noexcept { return iterations_; }

  /// CSV of the grid: tau,x,y,z,vx,vy,vz,q1..qn [rad],qdot1..qdotn [rad/s],sigma_min,iterations.
  void write_csv(std::ostream& out) const;

  const JointPathReport& report() const noexcept { return report_; }
  const CartesianPath& cartesian() const noexcept { return path_; }
  const Robot& robot() const noexcept { return robot_; }
  const JointPathOptions& options() const noexcept { return options_; }

 private:
  Robot robot_;
  CartesianPath path_;
  JointPathOptions options_;
  std::vector<double> tau_;
  std::vector<JointVector> q_;
  std::vector<JointVector> qdot_;
  std::vector<double> sigma_min_;
  std::vector<int> iterations_;
  JointPathReport report_;
};

}  // namespace pathsafe::sim
