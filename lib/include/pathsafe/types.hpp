#pragma once
// Fixed-maximum-size Eigen types used on the per-cycle path, and the bounds they imply.
//
// Sizes are bounded at compile time so that kinematics, Jacobians and joint vectors live
// inside the caller's workspace and never touch the heap during a cycle.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pathsafe {

/// Largest chain the library accepts (the benchmarks sweep synthetic chains up to 48 joints).
inline constexpr int kMaxJoints = 48;
/// Points of the chain: origins o_0..o_n and the optional TCP.
inline constexpr int kMaxPoints = kMaxJoints + 2;
/// Links: n DH links and the optional tool segment.
inline constexpr int kMaxLinks = kMaxJoints + 1;

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

/// Joint-space vector [rad] or [rad/s], size n ≤ kMaxJoints.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;
/// Task-space vector: 6 for a pose task ([v; ω]), 3 for a position task.
using TaskVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
/// Jacobian of one point, 3×n [m/rad].
using PointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints>;
/// Task Jacobian, 6×n (pose) or 3×n (position).
using TaskJacobian = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, kMaxJoints>;

}  // namespace pathsafe
