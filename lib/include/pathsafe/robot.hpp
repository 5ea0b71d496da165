#pragma once
// A serial arm, in one of two forms of its geometry (docs/conventions.md, "Robot files"):
//  - DH (the paper's Table I): standard (distal) Denavit–Hartenberg, frame i from frame i−1 by
//    Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i), θ_i = q_i + θ_offset_i; chain points P_k = o_k.
//  - URDF (`chain`): the serial chain of a URDF between two links, fixed joints folded in;
//    chain points are the joint origins and the tip frame (see JointChain).
//
// Links: link i (1 ≤ i ≤ n) is the segment P_{i−1}–P_i; an optional tool adds link n+1,
// the segment P_n–TCP. Braking time of link i (section II, eq. 8 and section III, end):
//   t_b,i = max_{j ≤ i} t_b,j + t_react + t_comm;  the tool segment uses t_b,n.
// A link may carry a capsule radius r_i: the link is then the segment swept by a ball of radius
// r_i, and every check treats it as the bare segment against each obstacle grown by r_i (the
// Minkowski sum, link_obstacles.hpp).

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "pathsafe/types.hpp"

namespace pathsafe {

/// One joint. a, d, α and θ_offset are the DH form's geometry (unused when Robot::chain is set).
struct DhJoint {
  double a = 0.0;              ///< [m]
  double d = 0.0;              ///< [m]
  double alpha = 0.0;          ///< [rad]
  double theta_offset = 0.0;   ///< [rad]
  double braking_time = 0.0;   ///< t_b of this joint [s]
  std::optional<double> qdot_max;  ///< speed limit [rad/s] ([m/s] if prismatic), symmetric
  std::optional<double> q_min;     ///< [rad] ([m] if prismatic)
  std::optional<double> q_max;     ///< [rad] ([m] if prismatic)
  bool prismatic = false;          ///< moves along its axis (URDF form only)
};

/// A rigid transform x ↦ rotation · x + translation.
struct RigidTransform {
  Matrix3 rotation = Matrix3::Identity();
  Vector3 translation = Vector3::Zero();
};

/// The URDF form of the geometry. With M_0 the base link's frame, joint i's frame is
/// F_i = M_{i−1} · origin[i−1] and moves about (revolute) or along (prismatic) its own z axis,
/// M_i = F_i · Rz(q_i) or F_i · Tz(q_i); the tip frame is M_n · origin[n]. Chain point P_{i−1}
/// is F_i's origin (on joint i's axis) and P_n the tip's origin. The URDF reader turns each
/// joint's axis onto z, so this is the URDF's kinematics exactly.
struct JointChain {
  std::vector<RigidTransform> origin;  ///< n + 1 transforms
  std::string urdf;                    ///< the URDF file it was read from (absolute path)
  std::string base, tip;               ///< the chain's first and last link in that file
};

struct Robot {
  std::string name;
  std::vector<DhJoint> joints;
  std::optional<Vector3> tool;  ///< TCP offset in the flange (tip) frame [m]
  std::optional<JointChain> chain;  ///< the URDF form; absent: the DH form
  /// Capsule radius r_i of link i at [i − 1], tool segment included [m]: empty (every r_i = 0)
  /// or link_count() values, each finite and ≥ 0.
  std::vector<double> link_radius;

  int dof() const noexcept { return static_cast<int>(joints.size()); }
  bool has_tool() const noexcept { return tool.has_value(); }
  /// Number of link segments: n, plus one for the tool.
  int link_count() const noexcept { return dof() + (has_tool() ? 1 : 0); }
  /// Number of chain points o_0..o_n (and the TCP).
  int point_count() const noexcept { return dof() + 1 + (has_tool() ? 1 : 0); }
  /// True when every joint declares a speed limit.
  bool has_speed_limits() const noexcept;
  /// r_i of link i (1 ≤ i ≤ link_count) [m]; 0 when the robot declares no radii.
  double radius_of_link(int link) const noexcept {
    return link_radius.empty() ? 0.0 : link_radius[static_cast<size_t>(link - 1)];
  }
};

/// Braking time per link, 1-based as in the paper: times[i] for link i, 1 ≤ i ≤ link_count.
struct BrakingTimes {
  std::array<double, kMaxLinks + 1> link{};  ///< [s]; link[0] unused
};

/// t_b,i = max_{j ≤ i} t_b,j + t_react + t_comm (the tool segment takes t_b,n).
BrakingTimes braking_times(const Robot& robot, double t_react, double t_comm);

}  // namespace pathsafe
