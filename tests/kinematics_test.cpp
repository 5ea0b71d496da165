// Forward kinematics and Jacobians (docs/conventions.md): hand-computed poses of the paper's Table I
// robot, an independent DH product (Eigen transforms) on random chains, and central finite
// differences of forward_kinematics for every Jacobian.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "pathsafe/kinematics.hpp"
#include "support/print.hpp"
#include "support/randomizer.hpp"
#include "support/reference.hpp"
#include "support/robots.hpp"

namespace pathsafe {
namespace {

using test::deg;

constexpr double kExact = 1e-12;  // [m] hand-computed poses: only rounding separates them
// Central differences with h = 1e-6 rad: truncation ~h² (1e-12) plus rounding ~ε|p|/h
// (1e-9 for |p| of a few metres).
constexpr double kFdStep = 1e-6;
constexpr double kFdTolerance = 2e-8;

void expect_vec_near(const Vector3& actual, const Vector3& expected, double tol, const std::string& what) {
  EXPECT_LE((actual - expected).norm(), tol) << what << "\n  actual   " << actual.transpose()
                                             << "\n  expected " << expected.transpose();
}

// --- Table I robot, by hand -------------------------------------------------------------

TEST(Kinematics, Irb140AtZeroMatchesHandComputedPose) {
  // q = 0: frame 1 = Tx(0.07) Rx(90°), so x1 = x0, y1 = z0, z1 = −y0. Link 2 extends a2 = 0.36
  // along x1; frame 3 = Rx(180°) (z3 = −z0), so d4 = 0.38 points down; frames 4, 5, 6 turn
  // by Rx(−90°), Rx(90°), Rx(0), giving z4 = −y0, z5 = −z0 and d6 = 0.065 down again.
  const Robot robot = test::irb140_table1();
  Kinematics kin;
  forward_kinematics(robot, JointVector::Zero(6), kin);
  ASSERT_EQ(kin.dof, 6);
  ASSERT_FALSE(kin.has_tool);
  ASSERT_EQ(kin.link_count(), 6);
  const Vector3 expected_points[7] = {{0, 0, 0},       {0.07, 0, 0},     {0.43, 0, 0},    {0.43, 0, 0},
                                      {0.43, 0, -0.38}, {0.43, 0, -0.38}, {0.43, 0, -0.445}};
  for (int k = 0; k < 7; ++k) expect_vec_near(kin.point[k], expected_points[k], kExact, "o_" + std::to_string(k));
  const Vector3 expected_z[6] = {{0, 0, 1}, {0, -1, 0}, {0, -1, 0}, {0, 0, -1}, {0, -1, 0}, {0, 0, -1}};
  for (int j = 0; j < 6; ++j) expect_vec_near(kin.z[j], expected_z[j], kExact, "z_" + std::to_string(j));
  Matrix3 expected_R = Matrix3::Zero();
  expected_R.diagonal() << 1, -1, -1;  // Rx(180°)
  EXPECT_LE((kin.tcp_rotation - expected_R).norm(), kExact);
  expect_vec_near(kin.tcp(), expected_points[6], kExact, "tcp");
}

TEST(Kinematics, Irb140AtFig3StateMatchesHandComputedPose) {
  // q = [20 −20 40 0 0 0]°. Joint 1 turns the arm's vertical plane to the radial direction
  // r̂ = (cos q1, sin q1, 0); in that plane (r̂, ẑ) link 2 points at angle q2, and the
  // forearm axis z3 = sin(q2+q3) r̂ − cos(q2+q3) ẑ carries d4 = 0.38 and (wrist straight at
  // q4 = q5 = 0) d6 = 0.065.
  const Robot robot = test::irb140_table1();
  const JointVector q = test::fig3_q();
  Kinematics kin;
  forward_kinematics(robot, q, kin);

  const double q1 = deg(20), q2 = deg(-20), q23 = deg(-20 + 40);
  const Vector3 r_hat(std::cos(q1), std::sin(q1), 0.0), z_hat(0, 0, 1);
  const Vector3 o1 = 0.07 * r_hat;
  const Vector3 o2 = o1 + 0.36 * (std::cos(q2) * r_hat + std::sin(q2) * z_hat);
  const Vector3 z3 = std::sin(q23) * r_hat - std::cos(q23) * z_hat;
  const Vector3 o4 = o2 + 0.38 * z3;
  const Vector3 o6 = o4 + 0.065 * z3;
  const Vector3 expected[7] = {Vector3::Zero(), o1, o2, o2, o4, o4, o6};
  for (int k = 0; k < 7; ++k) expect_vec_near(kin.point[k], expected[k], kExact, "o_" + std::to_string(k));
  // z1 = z2 is the shoulder/elbow axis, horizontal and perpendicular to r̂.
  const Vector3 z1(std::sin(q1), -std::cos(q1), 0.0);
  expect_vec_near(kin.z[0], z_hat, kExact, "z_0");
  expect_vec_near(kin.z[1], z1, kExact, "z_1");
  expect_vec_near(kin.z[2], z1, kExact, "z_2");
  expect_vec_near(kin.z[3], z3, kExact, "z_3");
  expect_vec_near(kin.z[4], z1, kExact, "z_4");
  expect_vec_near(kin.z[5], z3, kExact, "z_5");
  // The same flange position as plain numbers (Python, from the formulas above), so that a
  // wrong formula in this test would not go unnoticed either.
  expect_vec_near(kin.tcp(), Vector3(0.5266867263716847, 0.19169829118240125, -0.54129046784697), 1e-12, "tcp");
  expect_vec_near(kin.point[4], Vector3(0.5057961290568721, 0.18409473558376804, -0.480210447495886), 1e-12,
                  "o_4");
}

TEST(Kinematics, ToolAddsOneSegmentInTheFlangeFrame) {
  const Vector3 tool(0.01, -0.02, 0.15);
  const Robot robot = test::irb140_table1_with_tool(tool);
  Kinematics kin;
  forward_kinematics(robot, JointVector::Zero(6), kin);
  EXPECT_TRUE(kin.has_tool);
  EXPECT_EQ(kin.link_count(), 7);
  EXPECT_EQ(kin.point_count(), 8);
  // Flange frame at q = 0 is Rx(180°) at (0.43, 0, −0.445): (x, y, z) ↦ (x, −y, −z).
  expect_vec_near(kin.tcp(), Vector3(0.44, 0.02, -0.595), kExact, "tcp");
  expect_vec_near(kin.point[6], Vector3(0.43, 0, -0.445), kExact, "flange");
}

// --- random chains against an independent DH product --------------------------------------

TEST(Kinematics, RandomChainsMatchIndependentDhProduct) {
  const int count = test::test_count(300);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Kinematics.RandomChainsMatchIndependentDhProduct", c);
    const Robot robot = rnd.robot(1, 12, 0.5);
    const JointVector q = rnd.joint_vector(robot.dof(), -2 * test::kPi, 2 * test::kPi);
    Kinematics kin;
    forward_kinematics(robot, q, kin);
    const auto frames = test::reference_frames(robot, q);
    ASSERT_EQ(kin.point_count(), static_cast<int>(frames.size())) << rnd.context();
    for (int k = 0; k < kin.point_count(); ++k) {
      EXPECT_LE((kin.point[k] - frames[k].translation()).norm(), 1e-12)
          << rnd.context() << " point " << k << "\n" << test::scenario_json(robot, q, q, nullptr, 0);
    }
    for (int j = 0; j < robot.dof(); ++j) {
      EXPECT_LE((kin.z[j] - frames[j].linear().col(2)).norm(), 1e-12) << rnd.context() << " z_" << j;
    }
    EXPECT_LE((kin.tcp_rotation - frames[robot.dof()].linear()).norm(), 1e-12) << rnd.context();
  }
}

// --- Jacobians against finite differences ---------------------------------------------

// r_s(q) for link i at parameter s, from forward_kinematics (checked above).
Vector3 link_point(const Robot& robot, const JointVector& q, int link, double s) {
  Kinematics kin;
  forward_kinematics(robot, q, kin);
  return kin.point[link - 1] + s * (kin.point[link] - kin.point[link - 1]);
}

template <class F>
Eigen::Matrix<double, 3, Eigen::Dynamic> fd_jacobian(const JointVector& q, F&& position) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, q.size());
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    JointVector qp = q, qm = q;
    qp[j] += kFdStep;
    qm[j] -= kFdStep;
    J.col(j) = (position(qp) - position(qm)) / (2 * kFdStep);
  }
  return J;
}

TEST(Kinematics, PointJacobiansMatchFiniteDifferences) {
  const int count = test::test_count(200);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Kinematics.PointJacobiansMatchFiniteDifferences", c);
    const Robot robot = rnd.robot(1, 12, 0.5);
    const JointVector q = rnd.joint_vector(robot.dof(), -test::kPi, test::kPi);
    Kinematics kin;
    forward_kinematics(robot, q, kin);
    const auto frames = test::reference_frames(robot, q);
    for (int link = 1; link <= kin.link_count(); ++link) {
      // A point of the link segment (as eq. 1 uses them) …
      const double s = rnd.uniform(0.0, 1.0);
      PointJacobian J;
      point_jacobian(kin, link, link_point(robot, q, link, s), J);
      const auto J_fd = fd_jacobian(q, [&](const JointVector& qq) { return link_point(robot, qq, link, s); });
      ASSERT_EQ(J.cols(), robot.dof());
      EXPECT_LE((J - J_fd).cwiseAbs().maxCoeff(), kFdTolerance)
          << rnd.context() << " link " << link << " s " << s << "\nJ =\n" << J << "\nJ_fd =\n" << J_fd;
      // … and a point rigidly attached to the link's body frame (frame i; the tool rides on
      // frame n) but off the segment.
      const int body = std::min(link, robot.dof());
      const Vector3 local = rnd.vector(-0.3, 0.3);
      const Vector3 p = frames[body] * local;
      point_jacobian(kin, link, p, J);
      const auto J_body = fd_jacobian(q, [&](const JointVector& qq) { return test::reference_frames(robot, qq)[body] * local; });
      EXPECT_LE((J - J_body).cwiseAbs().maxCoeff(), kFdTolerance) << rnd.context() << " link " << link << " body point";
    }
  }
}

TEST(Kinematics, TaskJacobianMatchesFiniteDifferencesOfPoseAndRotation) {
  const int count = test::test_count(200);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Kinematics.TaskJacobianMatchesFiniteDifferencesOfPoseAndRotation", c);
    const Robot robot = rnd.robot(1, 12, 0.5);
    const int n = robot.dof();
    const JointVector q = rnd.joint_vector(n, -test::kPi, test::kPi);
    Kinematics kin;
    forward_kinematics(robot, q, kin);
    TaskJacobian J;
    task_jacobian(kin, false, J);
    ASSERT_EQ(J.rows(), 6);
    ASSERT_EQ(J.cols(), n);
    for (int j = 0; j < n; ++j) {
      JointVector qp = q, qm = q;
      qp[j] += kFdStep;
      qm[j] -= kFdStep;
      Kinematics kp, km;
      forward_kinematics(robot, qp, kp);
      forward_kinematics(robot, qm, km);
      const Vector3 v_fd = (kp.tcp() - km.tcp()) / (2 * kFdStep);
      // ω̂ = Ṙ Rᵀ (skew-symmetric); ω is its axial vector.
      const Matrix3 W = (kp.tcp_rotation - km.tcp_rotation) / (2 * kFdStep) * kin.tcp_rotation.transpose();
      EXPECT_LE((W + W.transpose()).cwiseAbs().maxCoeff(), 1e-8) << rnd.context();
      const Vector3 w_fd(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
      EXPECT_LE((J.block<3, 1>(0, j) - v_fd).norm(), kFdTolerance) << rnd.context() << " column " << j << " (v)";
      EXPECT_LE((J.block<3, 1>(3, j) - w_fd).norm(), kFdTolerance) << rnd.context() << " column " << j << " (ω)";
    }
    TaskJacobian Jp;
    task_jacobian(kin, true, Jp);
    ASSERT_EQ(Jp.rows(), 3);
    EXPECT_EQ(Jp, J.topRows(3)) << rnd.context();
  }
}

TEST(Kinematics, PointVelocitiesEqualPointJacobianTimesQdot) {
  const int count = test::test_count(300);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Kinematics.PointVelocitiesEqualPointJacobianTimesQdot", c);
    const Robot robot = c % 4 == 0 ? test::irb140_table1() : rnd.robot(1, 12, 0.5);
    const int n = robot.dof();
    const JointVector q = rnd.joint_vector(n, -test::kPi, test::kPi);
    const JointVector qdot = rnd.joint_vector(n, -2.0, 2.0);
    Kinematics kin;
    forward_kinematics(robot, q, kin);
    PointVelocities v;
    for (auto& x : v) x.setConstant(std::nan(""));  // every point must be written
    point_velocities(kin, qdot, v);
    EXPECT_EQ(v[0], Vector3::Zero()) << rnd.context();
    for (int k = 1; k < kin.point_count(); ++k) {
      PointJacobian J;
      point_jacobian(kin, k, kin.point[k], J);
      EXPECT_LE((v[k] - J * qdot).norm(), 1e-12 * (1 + qdot.norm())) << rnd.context() << " point " << k;
      // And as the time derivative along q + t q̇, independently of the Jacobian.
      const double h = 1e-6;
      const Vector3 fd = (link_point(robot, q + h * qdot, k, 1.0) - link_point(robot, q - h * qdot, k, 1.0)) / (2 * h);
      EXPECT_LE((v[k] - fd).norm(), kFdTolerance * (1 + qdot.norm())) << rnd.context() << " point " << k;
    }
  }
}

}  // namespace
}  // namespace pathsafe
