#pragma once
// Pose inverse kinematics of a DH chain by nonlinear least squares (Ceres), with the analytic
// Jacobian of the residual r(q) = [p(q) − p_d; e(q)], e = ½ Σ r_d,i × r_i (derivation:
// docs/case-study.md). Joint limits, where declared, are bounds; the solve starts from the
// caller's q (a warm start along a path). A solution is accepted on the true position and
// angle errors, not on e, which also vanishes a half-turn away.

#include <memory>
#include <string_view>

#include "pathsafe/kinematics.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe::sim {

struct Pose {
  Vector3 position = Vector3::Zero();      ///< [m], base frame
  Matrix3 rotation = Matrix3::Identity();  ///< TCP orientation in the base frame
};

/// Analytic IK residual Jacobian, 6×n, row-major as Ceres takes it.
using IkJacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor, 6, kMaxJoints>;
using IkResidual = Eigen::Matrix<double, 6, 1>;

/// r(q) and, when `jacobian` is not null, ∂r/∂q. No allocation.
void ik_residual(const Robot& robot, const JointVector& q, const Pose& target, IkResidual& residual,
                 IkJacobian* jacobian) noexcept;
/// The same from forward kinematics already computed at q.
void ik_residual(const Kinematics& kin, const Pose& target, IkResidual& residual, IkJacobian* jacobian) noexcept;

/// Position error ‖p(q) − p_d‖ [m] and orientation error ∠(R_d R(q)ᵀ) [rad] at q.
struct PoseError {
  double position = 0.0;     ///< [m]
  double orientation = 0.0;  ///< [rad]
};
PoseError pose_error(const Robot& robot, const JointVector& q, const Pose& target) noexcept;

/// Smallest singular value of the 6×n geometric Jacobian at q [mixed units: m/rad, 1].
double jacobian_sigma_min(const Robot& robot, const JointVector& q);

enum class IkStatus : int {
  Converged = 0,     ///< both errors within IkOptions tolerances
  NotConverged = 1,  ///< the solver stopped with an error above tolerance (unreachable, a bound, a limit)
  Failed = 2,        ///< the solver reported a failure or a non-finite value
};

constexpr std::string_view to_string(IkStatus s) noexcept {
  switch (s) {
    case IkStatus::Converged: return "converged";
    case IkStatus::NotConverged: return "not_converged";
    case IkStatus::Failed: return "failed";
  }
  return "failed";
}

struct IkOptions {
  int max_iterations = 100;
  /// Acceptance on the true errors [m] and [rad]. Far below any physical meaning, and
  /// reached in one or two Gauss–Newton steps once the warm start is within ~1e-4.
  double position_tolerance = 1e-10;
  double orientation_tolerance = 1e-10;
  /// Bounds from the robot's joint limits (when declared).
  bool use_joint_limits = true;
};

struct IkResult {
  IkStatus status = IkStatus::Failed;
  PoseError error;          ///< at the returned q
  double sigma_min = 0.0;   ///< σ_min of the 6×n geometric Jacobian at the returned q
  int iterations = 0;       ///< Ceres steps taken (accepted or rejected), iteration 0 not counted
  double solve_time_us = 0.0;
};

/// A Ceres problem set up once for a robot (one parameter block, bounds, the analytic cost)
/// and re-solved for each target. Set-up code: solve() allocates inside Ceres.
class InverseKinematics {
 public:
  explicit InverseKinematics(const Robot& robot, IkOptions options = {});
  ~InverseKinematics();
  InverseKinematics(InverseKinematics&&) noexcept;
  InverseKinematics& operator=(InverseKinematics&&) noexcept;
  InverseKinematics(const InverseKinematics&) = delete;
  InverseKinematics& operator=(const InverseKinematics&) = delete;

  /// Solves for `target` starting from `q_init` (clamped into the bounds); the answer is
  /// written to `q` (which may alias q_init). Never throws for an unreachable target: the
  /// status says so.
  IkResult solve(const Pose& target, const JointVector& q_init, JointVector& q);

  const Robot& robot() const noexcept;
  const IkOptions& options() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pathsafe::sim
