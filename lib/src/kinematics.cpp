#include "pathsafe/kinematics.hpp"

#include <cmath>

namespace pathsafe {

static_assert(kMaxJoints <= 64, "Kinematics::prismatic holds one bit per joint");

namespace {

// The DH form: A_i = Rz(θ) Tz(d) Tx(a) Rx(α), θ = q_i + θ_offset_i, applied to (R, o).
void dh_forward(const Robot& robot, const JointVector& q, Kinematics& kin, Matrix3& R, Vector3& o) noexcept {
  R.setIdentity();
  o.setZero();
  kin.point[0] = o;
  for (int i = 0; i < robot.dof(); ++i) {
    const DhJoint& jt = robot.joints[i];
    kin.z[i] = R.col(2);
    const double theta = q[i] + jt.theta_offset;
    const double ct = std::cos(theta), st = std::sin(theta);
    const double ca = std::cos(jt.alpha), sa = std::sin(jt.alpha);
    Matrix3 A;
    A << ct, -st * ca, st * sa,
         st, ct * ca, -ct * sa,
         0.0, sa, ca;
    const Vector3 t(jt.a * ct, jt.a * st, jt.d);
    o = o + R * t;
    R = R * A;
    kin.point[i + 1] = o;
  }
}

// The URDF form (JointChain): F_i = M_{i−1} origin[i−1], M_i = F_i Rz(q_i) or F_i Tz(q_i).
void chain_forward(const Robot& robot, const JointVector& q, Kinematics& kin, Matrix3& R, Vector3& o) noexcept {
  const std::vector<RigidTransform>& origin = robot.chain->origin;
  R.setIdentity();
  o.setZero();
  for (int i = 0; i < robot.dof(); ++i) {
    o = o + R * origin[i].translation;
    R = R * origin[i].rotation;
    kin.point[i] = o;
    kin.z[i] = R.col(2);
    if (robot.joints[i].prismatic) {
      kin.prismatic |= std::uint64_t{1} << i;
      o += q[i] * R.col(2);
    } else {
      const double c = std::cos(q[i]), s = std::sin(q[i]);
      const Vector3 x = R.col(0);
      R.col(0) = c * x + s * R.col(1);
      R.col(1) = c * R.col(1) - s * x;
    }
  }
  const RigidTransform& tip = origin[static_cast<size_t>(robot.dof())];
  o = o + R * tip.translation;
  R = R * tip.rotation;
  kin.point[robot.dof()] = o;
}

}  // namespace

void forward_kinematics(const Robot& robot, const JointVector& q, Kinematics& kin) noexcept {
  const int n = robot.dof();
  kin.dof = n;
  kin.has_tool = robot.has_tool();
  kin.prismatic = 0;  // set by chain_forward: a DH robot has no prismatic joint (validate)
  Matrix3 R;
  Vector3 o;
  if (robot.chain) {
    chain_forward(robot, q, kin, R, o);
  } else {
    dh_forward(robot, q, kin, R, o);
  }
  kin.tcp_rotation = R;
  if (kin.has_tool) kin.point[n + 1] = o + R * (*robot.tool);
}

void point_jacobian(const Kinematics& kin, int link, const Vector3& p, PointJacobian& J) noexcept {
  const int n = kin.dof;
  J.resize(3, n);
  J.setZero();
  const int columns = link < n ? link : n;
  for (int j = 0; j < columns; ++j) {
    J.col(j) = kin.is_prismatic(j) ? kin.z[j] : Vector3(kin.z[j].cross(p - kin.point[j]));
  }
}

void point_velocities(const Kinematics& kin, const JointVector& qdot, PointVelocities& v) noexcept {
  const int n = kin.dof;
  Vector3 omega = Vector3::Zero();
  v[0].setZero();
  for (int k = 1; k <= n; ++k) {
    v[k] = v[k - 1];
    if (kin.is_prismatic(k - 1)) {
      v[k] += qdot[k - 1] * kin.z[k - 1];
    } else {
      omega += qdot[k - 1] * kin.z[k - 1];
    }
    v[k] += omega.cross(kin.point[k] - kin.point[k - 1]);
  }
  if (kin.has_tool) {
    v[n + 1] =
        v[n] + omega.cross(kin.point[n + 1] - kin.point[n]);
  }
}

void task_jacobian(const Kinematics& kin, bool position_only, TaskJacobian& J) noexcept {
  const int n = kin.dof;
  J.resize(position_only ? 3 : 6, n);
  const Vector3& p = kin.tcp();
  for (int j = 0; j < n; ++j) {
    const Vector3& z = kin.z[j];
    if (kin.is_prismatic(j)) {
      J.block<3, 1>(0, j) = z;
      if (!position_only) J.block<3, 1>(3, j).setZero();
    } else {
      J.block<3, 1>(0, j) = z.cross(p - kin.point[j]);
      if (!position_only) J.block<3, 1>(3, j) = z;
    }
  }
}

}  // namespace pathsafe
