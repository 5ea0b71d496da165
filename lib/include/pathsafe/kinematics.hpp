#pragma once
// Forward kinematics and Jacobians of a serial chain, DH (Table I) or URDF (robot.hpp).
//
// Chain points are numbered P_0, …, P_n and, with a tool, P_{n+1} = TCP; joint j+1's axis
// z_j passes through P_j. Link i runs from P_{i−1} to P_i. A point p carried by link i has
// the point Jacobian
//   J_p = [ c_0  …  c_{i−1}  0 … 0 ],  c_j = z_j × (p − P_j) (revolute) or z_j (prismatic),
// and the task Jacobian is the TCP's geometric Jacobian [v; ω] = [J_p; w_0 … w_{n−1}] q̇
// with w_j = z_j (revolute) or 0 (prismatic).

#include <array>
#include <cstdint>

#include "pathsafe/robot.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe {

/// Result of forward kinematics at one configuration; a value type sized at compile time.
struct Kinematics {
  int dof = 0;
  bool has_tool = false;
  std::array<Vector3, kMaxPoints> point{};  ///< P_k in the base frame [m]
  std::array<Vector3, kMaxJoints> z{};      ///< z[j] = axis of joint j+1 (through P_j), j = 0..n−1
  Matrix3 tcp_rotation = Matrix3::Identity();  ///< orientation of the TCP (flange) frame
  std::uint64_t prismatic = 0;               ///< bit j: joint j+1 is prismatic

  bool is_prismatic(int j) const noexcept { return ((prismatic >> j) & 1U) != 0; }
  int link_count() const noexcept { return dof + (has_tool ? 1 : 0); }
  int point_count() const noexcept { return dof + 1 + (has_tool ? 1 : 0); }
  const Vector3& tcp() const noexcept { return point[link_count()]; }
};

/// Point velocities v(P_k) = J_{P_k} q̇ for every chain point [m/s].
using PointVelocities = std::array<Vector3, kMaxPoints>;

/// Forward kinematics. `q` has robot.dof() entries [rad]. No allocation, no throw.
void forward_kinematics(const Robot& robot, const JointVector& q, Kinematics& kin) noexcept;

/// Point Jacobian (3×n) of a point p carried by link i (1 ≤ i ≤ link_count).
void point_jacobian(const Kinematics& kin, int link, const Vector3& p, PointJacobian& J) noexcept;

/// Velocity of every chain point for the joint velocity q̇, by the O(n) recursion
/// v(P_k) = v(P_{k−1}) + [q̇_k z_{k−1} if prismatic] + ω_k × (P_k − P_{k−1}),
/// ω_k = Σ_{revolute j ≤ k} q̇_j z_{j−1}.
void point_velocities(const Kinematics& kin, const JointVector& qdot, PointVelocities& v) noexcept;

/// Geometric Jacobian of the TCP: 6×n with rows [v; ω], or its first 3 rows when
/// `position_only`. J is resized within its fixed maximum (no allocation).
void task_jacobian(const Kinematics& kin, bool position_only, TaskJacobian& J) noexcept;

}  // namespace pathsafe
