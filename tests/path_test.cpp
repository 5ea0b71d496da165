// The case study's path (docs/case-study.md): the RAPID targets of section IV-A, the
// trapezoidal MoveL profile, the Ceres inverse kinematics (analytic Jacobian against
// central differences and against the textbook sum-of-skews form), the joint path solved
// along data/case_study/path.json, and that file's loader.

#include "pathsafe/config.hpp"

#if PATHSAFE_HAS_CERES

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "pathsafe/io.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/sim/cartesian_path.hpp"
#include "pathsafe/sim/case_study_path.hpp"
#include "pathsafe/sim/inverse_kinematics.hpp"
#include "pathsafe/sim/joint_path.hpp"
#include "support/randomizer.hpp"
#include "support/robots.hpp"

namespace pathsafe {
namespace {

using sim::CartesianPath;
using sim::PathSample;
using test::deg;

std::string root() {
#ifdef PATHSAFE_SOURCE_DIR
  return PATHSAFE_SOURCE_DIR;
#else  // this file lives in <root>/tests/
  return std::filesystem::path(__FILE__).parent_path().parent_path().string();
#endif
}
std::string case_study_file() { return root() + "/data/case_study/path.json"; }
std::string irb140_file() { return root() + "/data/robots/abb_irb140.json"; }

std::string tmp_dir() {
#ifdef PATHSAFE_TEST_TMPDIR
  return PATHSAFE_TEST_TMPDIR;
#else
  return std::filesystem::temp_directory_path().string();
#endif
}

// Round-off of positions built from sums of a few 0.01 m steps [m].
constexpr double kExact = 1e-15;
// Central differences with h = 1e-6: truncation ~h², rounding ~ε|r|/h (see kinematics_test).
constexpr double kFdStep = 1e-6;
constexpr double kFdTolerance = 2e-8;
// FK of q(τ) against the Cartesian path: the brief's 1e-9; the refinement reaches ~1e-15.
constexpr double kPathTolerance = 1e-9;

Matrix3 skew(const Vector3& v) {
  Matrix3 S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

// Rotation angle of A Bᵀ.
double angle_between(const Matrix3& A, const Matrix3& B) {
  return Eigen::AngleAxisd(Eigen::Quaterniond(A * B.transpose()).normalized()).angle();
}

Matrix3 random_rotation(test::Randomizer& rng) {
  return Eigen::AngleAxisd(rng.uniform(-3.1, 3.1), rng.unit_vector()).toRotationMatrix();
}

// --- the targets of the listing --------------------------------------------------------

// The listing run literally: Offs(p, −10·off, 0, 0) in mm, off an integer.
std::vector<Vector3> listing(const Vector3& p0, const Vector3& p1) {
  std::vector<Vector3> out;
  auto offs = [](const Vector3& p, int x_mm) { return Vector3(p.x() + x_mm / 1000.0, p.y(), p.z()); };
  int off = 0;
  for (int j = 0; j <= 15; ++j) {
    out.push_back(offs(p0, -10 * off));
    out.push_back(offs(p1, -10 * off));
    off = off + 1;
    out.push_back(offs(p1, -10 * off));
    out.push_back(offs(p0, -10 * off));
    off = off + 1;
  }
  return out;
}

TEST(RapidTargets, MatchTheListingOfSectionIVA) {
  const Vector3 p0(0.60, -0.15, -0.05), p1(0.60, 0.15, -0.05);
  const std::vector<Vector3> targets = sim::rapid_zigzag_targets(p0, p1);
  const std::vector<Vector3> expected = listing(p0, p1);
  ASSERT_EQ(targets.size(), 64u);
  ASSERT_EQ(expected.size(), 64u);
  for (size_t k = 0; k < targets.size(); ++k) {
    EXPECT_LE((targets[k] - expected[k]).norm(), kExact) << "target " << k << ": " << targets[k].transpose()
                                                         << " expected " << expected[k].transpose();
  }
  // The offsets run 0 … 310 mm along −x: the last target is Offs(p0, −310, 0, 0).
  EXPECT_LE((targets.back() - (p0 - 0.310 * Vector3::UnitX())).norm(), kExact);
  EXPECT_LE((targets[62] - (p1 - 0.310 * Vector3::UnitX())).norm(), kExact);

  // The case-study path starts at p0: 64 targets + the start, 64 MoveL segments, the first
  // of zero length (Offs(p0, 0, 0, 0) = p0), then p0 → p1, a 10 mm step, p1 → p0, …
  const CartesianPath path = sim::rapid_zigzag_path(p0, p1, Eigen::Quaterniond(0, 1, 0, 0));
  ASSERT_EQ(path.waypoints().size(), 65u);
  ASSERT_EQ(path.segments().size(), 64u);
  EXPECT_EQ(path.waypoints().front(), p0);
  EXPECT_EQ(path.segments()[0].length, 0.0);
  EXPECT_EQ(path.segments()[0].duration, 0.0);
  for (size_t k = 1; k < 64; ++k) {
    const double expected_length = k % 2 == 1 ? 0.30 : 0.01;
    EXPECT_NEAR(path.segments()[k].length, expected_length, 1e-12) << "segment " << k;
  }
}

TEST(RapidTargets, DirectionAndStepAreParameters) {
  const Vector3 p0(0, 0, 0), p1(0, 0.2, 0);
  const std::vector<Vector3> t = sim::rapid_zigzag_targets(p0, p1, 2, 0.005, Vector3(0, 0, 3));
  ASSERT_EQ(t.size(), 8u);
  const double z[8] = {0, 0, 0.005, 0.005, 0.010, 0.010, 0.015, 0.015};
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(t[k].z(), z[k], kExact) << k;
  EXPECT_THROW(sim::rapid_zigzag_targets(p0, p1, 0), std::invalid_argument);
  EXPECT_THROW(sim::rapid_zigzag_targets(p0, p1, 16, -0.01), std::invalid_argument);
  EXPECT_THROW(sim::rapid_zigzag_targets(p0, p1, 16, 0.01, Vector3::Zero()), std::invalid_argument);
  EXPECT_THROW(sim::rapid_zigzag_targets(p0, p1, 16, std::nan("")), std::invalid_argument);
}

TEST(RapidTargets, RepetitionsAddTheMoveBackToP0) {
  const Vector3 p0(0.60, -0.15, -0.05), p1(0.60, 0.15, -0.05);
  const Eigen::Quaterniond down(0, 1, 0, 0);
  const CartesianPath one = sim::rapid_zigzag_path(p0, p1, down);
  const CartesianPath two = sim::rapid_zigzag_path(p0, p1, down, 0.3, 1.0, 16, 0.010, -Vector3::UnitX(), 2);
  ASSERT_EQ(two.segments().size(), 128u);
  const sim::MoveLSegment& back = two.segments()[64];
  EXPECT_LE((back.start - (p0 - 0.310 * Vector3::UnitX())).norm(), kExact);
  EXPECT_LE((back.end - p0).norm(), kExact);
  EXPECT_NEAR(two.duration(), 2.0 * one.duration() + sim::movel_duration(0.310, 0.3, 1.0), 1e-12);
}

// --- the trapezoidal MoveL ------------------------------------------------------------

TEST(CartesianPath, SegmentTimesAreAnalytic) {
  // v = 0.3 m/s, a = 1 m/s²: ramps of 0.3 s over 0.045 m. A 0.30 m line takes
  // 0.30/0.3 + 0.3/1 = 1.3 s; a 10 mm step is a triangle, 2·√(0.01/1) = 0.2 s, peak 0.1 m/s.
  EXPECT_NEAR(sim::movel_duration(0.30, 0.3, 1.0), 1.3, 1e-15);
  EXPECT_NEAR(sim::movel_duration(0.01, 0.3, 1.0), 0.2, 1e-15);
  EXPECT_NEAR(sim::movel_duration(0.09, 0.3, 1.0), 0.6, 1e-15);  // exactly no cruise
  EXPECT_EQ(sim::movel_duration(0.0, 0.3, 1.0), 0.0);

  const CartesianPath path = sim::rapid_zigzag_path(Vector3(0.60, -0.15, -0.05), Vector3(0.60, 0.15, -0.05),
                                                    Eigen::Quaterniond(0, 1, 0, 0));
  double sum = 0.0;
  for (const sim::MoveLSegment& s : path.segments()) {
    EXPECT_NEAR(s.t_start, sum, 1e-12);
    EXPECT_NEAR(s.duration, sim::movel_duration(s.length, 0.3, 1.0), 1e-15);
    EXPECT_LE(s.peak_speed, 0.3);
    sum += s.duration;
  }
  EXPECT_DOUBLE_EQ(path.duration(), sum);
  EXPECT_NEAR(path.duration(), 32 * 1.3 + 31 * 0.2, 1e-12);  // 47.8 s
  EXPECT_NEAR(path.segments()[2].peak_speed, 0.1, 1e-15);
  EXPECT_NEAR(path.segments()[1].peak_speed, 0.3, 1e-15);
}

TEST(CartesianPath, ProfileIsContinuousBoundedAndStopsAtEveryTarget) {
  const CartesianPath path = sim::rapid_zigzag_path(Vector3(0.60, -0.15, -0.05), Vector3(0.60, 0.15, -0.05),
                                                    Eigen::Quaterniond(0, 1, 0, 0));
  const double a = path.acceleration();
  const double dt = 2e-4;
  PathSample prev = path.sample(0.0);
  for (double tau = dt; tau <= path.duration() + 0.5 * dt; tau += dt) {
    const PathSample s = path.sample(tau);
    ASSERT_LE(s.velocity.norm(), 0.3 + 1e-12) << "tau " << tau;
    ASSERT_LE(s.acceleration.norm(), a + 1e-12) << "tau " << tau;
    // Velocity continuous (|Δv| ≤ a·Δτ), position the integral of velocity (|Δp| ≤ v_max·Δτ,
    // and the trapezoid rule exact up to the a·Δτ²/8 of a phase switch).
    ASSERT_LE((s.velocity - prev.velocity).norm(), a * dt * (1 + 1e-9)) << "tau " << tau;
    ASSERT_LE((s.position - prev.position - 0.5 * dt * (s.velocity + prev.velocity)).norm(), a * dt * dt)
        << "tau " << tau;
    // The motion is along the current segment, with constant orientation.
    const sim::MoveLSegment& seg = path.segments()[s.segment];
    ASSERT_GT(seg.duration, 0.0);
    ASSERT_LE(s.velocity.cross(seg.direction).norm(), 1e-12);
    prev = s;
  }
  for (const sim::MoveLSegment& seg : path.segments()) {
    const PathSample at = path.sample(seg.t_start + seg.duration);
    EXPECT_LE((at.position - seg.end).norm(), 1e-12);
    EXPECT_LE(at.velocity.norm(), 1e-12);  // fine point: a stop at every target
  }
  const TaskVector x = path.twist(1.0);
  ASSERT_EQ(x.size(), 6);
  EXPECT_EQ(x.head<3>(), path.sample(1.0).velocity);
  EXPECT_EQ(x.tail<3>(), Vector3::Zero());
}

TEST(CartesianPath, NominalLawFinishesInExactlyTheDuration) {
  // Eq. (13) at δ = 1: τ_{k+1} = τ_k + Δt. The loop ends when finished(τ): after exactly
  // ⌈duration/Δt⌉ steps, at the last target, at rest (to round-off of the summed τ).
  const Vector3 p0(0.60, -0.15, -0.05), p1(0.60, 0.15, -0.05);
  const CartesianPath path = sim::rapid_zigzag_path(p0, p1, Eigen::Quaterniond(0, 1, 0, 0));
  const double dt = 0.004;
  const Vector3 last = p0 - 0.310 * Vector3::UnitX();
  double tau = 0.0;
  int steps = 0;
  while (!path.finished(tau)) {
    tau += dt;
    ++steps;
    ASSERT_LT(steps, 100000);
  }
  EXPECT_EQ(steps, 11950);  // 47.8 s / 4 ms
  EXPECT_NEAR(tau, path.duration(), sim::kEndOfPathTolerance);
  EXPECT_LE((path.sample(tau).position - last).norm(), 1e-12);
  EXPECT_LE(path.sample(tau).velocity.norm(), 1e-8);
  EXPECT_FALSE(path.finished(tau - dt));
  // At and past the end: the last target exactly, at rest; before the start: p0.
  EXPECT_EQ(path.sample(path.duration()).position, path.waypoints().back());
  EXPECT_EQ(path.sample(path.duration()).velocity, Vector3::Zero());
  EXPECT_EQ(path.sample(1e9).position, path.waypoints().back());
  EXPECT_EQ(path.sample(-1.0).position, p0);
}

TEST(CartesianPath, RejectsBadInput) {
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  EXPECT_THROW(CartesianPath({Vector3::Zero()}, q), std::invalid_argument);
  EXPECT_THROW(CartesianPath({Vector3::Zero(), Vector3::UnitX()}, q, 0.0), std::invalid_argument);
  EXPECT_THROW(CartesianPath({Vector3::Zero(), Vector3::UnitX()}, q, 0.3, -1.0), std::invalid_argument);
  EXPECT_THROW(CartesianPath({Vector3::Zero(), Vector3(std::nan(""), 0, 0)}, q), std::invalid_argument);
  EXPECT_THROW(CartesianPath({Vector3::Zero(), Vector3::UnitX()}, Eigen::Quaterniond(0, 0, 0, 0)),
               std::invalid_argument);
}

// --- inverse kinematics ---------------------------------------------------------------

TEST(InverseKinematics, AnalyticJacobianMatchesCentralDifferences) {
  const int count = test::test_count(100);
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("InverseKinematics.AnalyticJacobian", k);
    const Robot robot = k % 4 == 0 ? test::irb140_table1() : rng.robot(1, 9, 0.3);
    const int n = robot.dof();
    const JointVector q = rng.joint_vector(n, -3.1, 3.1);
    sim::Pose target;
    target.position = rng.vector(-1, 1);
    target.rotation = random_rotation(rng);
    sim::IkResidual r;
    sim::IkJacobian J;
    sim::ik_residual(robot, q, target, r, &J);
    ASSERT_EQ(J.cols(), n);
    for (int j = 0; j < n; ++j) {
      JointVector qp = q, qm = q;
      qp[j] += kFdStep;
      qm[j] -= kFdStep;
      sim::IkResidual rp, rm;
      sim::ik_residual(robot, qp, target, rp, nullptr);
      sim::ik_residual(robot, qm, target, rm, nullptr);
      const sim::IkResidual fd = (rp - rm) / (2 * kFdStep);
      ASSERT_LE((J.col(j) - fd).norm(), kFdTolerance) << rng.context() << " column " << j << "\n  analytic "
                                                      << J.col(j).transpose() << "\n  numeric  " << fd.transpose();
    }
    // The closed form against the textbook: e = ½ Σ r_d,i × r_i, ∂e/∂q = L J_ω with
    // L = −½ Σ S(r_d,i) S(r_i) (minus Siciliano's e_O and its ė_O = −L ω).
    Kinematics kin;
    forward_kinematics(robot, q, kin);
    TaskJacobian Jg;
    task_jacobian(kin, false, Jg);
    Vector3 e = Vector3::Zero();
    Matrix3 L = Matrix3::Zero();
    for (int i = 0; i < 3; ++i) {
      e += 0.5 * target.rotation.col(i).cross(kin.tcp_rotation.col(i));
      L += -0.5 * skew(target.rotation.col(i)) * skew(kin.tcp_rotation.col(i));
    }
    ASSERT_LE((r.tail<3>() - e).norm(), 1e-14) << rng.context();
    ASSERT_LE((r.head<3>() - (kin.tcp() - target.position)).norm(), 1e-15) << rng.context();
    const Eigen::MatrixXd J_omega = Jg.bottomRows<3>();
    const Eigen::MatrixXd expected_bottom = L * J_omega;
    const Eigen::MatrixXd bottom = J.bottomRows<3>();
    ASSERT_LE((bottom - expected_bottom).norm(), 1e-13) << rng.context();
    ASSERT_LE((J.topRows<3>() - Jg.topRows<3>()).norm(), 0.0) << rng.context();
  }
}

TEST(InverseKinematics, SolvesRandomReachablePoses) {
  const Robot robot = load_robot(irb140_file());
  sim::InverseKinematics ik(robot);
  const int count = test::test_count(60);
  int solved = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("InverseKinematics.SolvesRandomReachablePoses", k);
    JointVector q_true(6);
    for (int i = 0; i < 6; ++i) {
      q_true[i] = rng.uniform(*robot.joints[i].q_min + 0.2, *robot.joints[i].q_max - 0.2);
    }
    if (sim::jacobian_sigma_min(robot, q_true) < 0.05) continue;  // keep the start in the basin
    ++solved;
    Kinematics kin;
    forward_kinematics(robot, q_true, kin);
    const sim::Pose target{kin.tcp(), kin.tcp_rotation};
    JointVector q_init = q_true;
    for (int i = 0; i < 6; ++i) q_init[i] += rng.uniform(-0.05, 0.05);
    JointVector q;
    const sim::IkResult res = ik.solve(target, q_init, q);
    ASSERT_EQ(res.status, sim::IkStatus::Converged) << rng.context() << " " << sim::to_string(res.status);
    const sim::PoseError err = sim::pose_error(robot, q, target);
    EXPECT_LE(err.position, 1e-10) << rng.context();
    EXPECT_LE(err.orientation, 1e-10) << rng.context();
    EXPECT_NEAR(res.sigma_min, sim::jacobian_sigma_min(robot, q), 1e-15);
    EXPECT_LE(res.iterations, 10) << rng.context();
  }
  EXPECT_GT(solved, count / 2);
}

TEST(InverseKinematics, JointLimitsAreBounds) {
  // Limit joint 1 to ±10°; a pose that needs q1 = 30° is not reached, and q1 stays in bounds.
  Robot robot = load_robot(irb140_file());
  robot.joints[0].q_min = deg(-10);
  robot.joints[0].q_max = deg(10);
  sim::InverseKinematics ik(robot);
  const JointVector q_true = test::joints_deg({30, 45, 0, 0, -45, 0});
  Kinematics kin;
  forward_kinematics(robot, q_true, kin);
  JointVector q;
  const sim::IkResult res = ik.solve({kin.tcp(), kin.tcp_rotation}, test::joints_deg({0, 45, 0, 0, -45, 0}), q);
  EXPECT_EQ(res.status, sim::IkStatus::NotConverged);
  EXPECT_GT(res.error.position, 1e-3);
  EXPECT_LE(q[0], deg(10) + 1e-12);
  // Without the bounds the same solve succeeds.
  sim::IkOptions free;
  free.use_joint_limits = false;
  sim::InverseKinematics unbounded(robot, free);
  EXPECT_EQ(unbounded.solve({kin.tcp(), kin.tcp_rotation}, test::joints_deg({0, 45, 0, 0, -45, 0}), q).status,
            sim::IkStatus::Converged);
}

TEST(InverseKinematics, UnreachableOrBadInputIsAStatusNotAThrow) {
  const Robot robot = load_robot(irb140_file());
  sim::InverseKinematics ik(robot);
  JointVector q;
  const JointVector start = test::joints_deg({0, 45, 0, 0, -45, 0});
  const sim::IkResult far = ik.solve({Vector3(5, 0, 0), Matrix3::Identity()}, start, q);
  EXPECT_EQ(far.status, sim::IkStatus::NotConverged);
  EXPECT_TRUE(q.allFinite());
  const sim::IkResult bad = ik.solve({Vector3(std::nan(""), 0, 0), Matrix3::Identity()}, start, q);
  EXPECT_EQ(bad.status, sim::IkStatus::Failed);
  EXPECT_EQ(ik.solve({Vector3::Zero(), Matrix3::Identity()}, JointVector::Zero(3), q).status, sim::IkStatus::Failed);
}

// --- the joint path of data/case_study/path.json ---------------------------------------

class CaseStudyJointPath : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cs_ = new sim::CaseStudyPath(sim::load_case_study_path(case_study_file()));
    path_ = new sim::JointPath(sim::make_joint_path(*cs_));
  }
  static void TearDownTestSuite() {
    delete path_;
    delete cs_;
    path_ = nullptr;
    cs_ = nullptr;
  }
  static sim::CaseStudyPath* cs_;
  static sim::JointPath* path_;
};
sim::CaseStudyPath* CaseStudyJointPath::cs_ = nullptr;
sim::JointPath* CaseStudyJointPath::path_ = nullptr;

TEST_F(CaseStudyJointPath, ForwardKinematicsOfQIsTheCartesianPath) {
  const sim::JointPath& jp = *path_;
  const CartesianPath& cp = jp.cartesian();
  const int count = test::test_count(500);
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("CaseStudyJointPath.ForwardKinematics", k);
    const double tau = k == 0 ? 0.0 : k == 1 ? jp.duration() : rng.uniform(0.0, jp.duration());
    const JointVector q = jp.q(tau);
    Kinematics kin;
    forward_kinematics(jp.robot(), q, kin);
    const PathSample s = cp.sample(tau);
    ASSERT_LE((kin.tcp() - s.position).norm(), kPathTolerance) << rng.context() << " tau " << tau;
    ASSERT_LE(angle_between(cp.rotation(), kin.tcp_rotation), kPathTolerance) << rng.context() << " tau " << tau;
  }
}

TEST_F(CaseStudyJointPath, QdotSolvesJQdotEqualsXprime) {
  const sim::JointPath& jp = *path_;
  const int count = test::test_count(500);
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("CaseStudyJointPath.Qdot", k);
    const double tau = rng.uniform(0.0, jp.duration());
    JointVector q, qdot;
    jp.evaluate(tau, q, qdot);
    EXPECT_EQ(jp.q(tau), q);
    EXPECT_EQ(jp.qdot(tau), qdot);
    Kinematics kin;
    forward_kinematics(jp.robot(), q, kin);
    TaskJacobian J;
    task_jacobian(kin, false, J);
    const TaskVector x = jp.cartesian().twist(tau);
    ASSERT_LE((J * qdot - x).norm(), 1e-12) << rng.context() << " tau " << tau;
    // q̇ is dq/dτ: central differences of q(τ) (a phase switch inside ±ε costs ~ε·Δq̈).
    const double eps = 1e-5;
    if (tau > eps && tau < jp.duration() - eps) {
      const JointVector fd = (jp.q(tau + eps) - jp.q(tau - eps)) / (2 * eps);
      ASSERT_LE((fd - qdot).lpNorm<Eigen::Infinity>(), 1e-4) << rng.context() << " tau " << tau;
    }
  }
}

TEST_F(CaseStudyJointPath, GridIsCheckedAndWithinJointLimits) {
  const sim::JointPath& jp = *path_;
  const Robot& robot = jp.robot();
  const std::vector<double>& tau = jp.grid_tau();
  ASSERT_EQ(tau.size(), static_cast<size_t>(std::ceil(jp.duration() / 0.004 - 1e-9)) + 1);
  EXPECT_EQ(tau.front(), 0.0);
  EXPECT_EQ(tau.back(), jp.duration());
  const sim::JointPathReport& rep = jp.report();
  EXPECT_EQ(rep.samples, static_cast<int>(tau.size()));
  EXPECT_LT(rep.max_position_error, 1e-9);
  EXPECT_LT(rep.max_orientation_error, 1e-9);
  EXPECT_GE(rep.min_sigma_min, jp.options().sigma_min_threshold);
  EXPECT_GT(rep.min_sigma_min, 0.1);  // the documented choice keeps well clear of singularities
  for (size_t k = 0; k < tau.size(); ++k) {
    const JointVector& q = jp.grid_q()[k];
    for (int i = 0; i < 6; ++i) {
      ASSERT_GE(q[i], *robot.joints[i].q_min) << "k " << k << " joint " << i;
      ASSERT_LE(q[i], *robot.joints[i].q_max) << "k " << k << " joint " << i;
    }
    ASSERT_GE(jp.grid_sigma_min()[k], rep.min_sigma_min);
    // The lookup at a grid point is the grid point (every 7th: the lookups cost in Debug).
    if (k % 7 == 0) {
      ASSERT_LE((jp.q(tau[k]) - q).norm(), 1e-9) << "k " << k;
    }
  }
  // Random τ between the samples: limits hold there too.
  for (int k = 0; k < 200; ++k) {
    test::Randomizer rng("CaseStudyJointPath.Limits", k);
    const JointVector q = jp.q(rng.uniform(0.0, jp.duration()));
    for (int i = 0; i < 6; ++i) {
      ASSERT_GE(q[i], *robot.joints[i].q_min);
      ASSERT_LE(q[i], *robot.joints[i].q_max);
    }
  }
  for (int i = 0; i < 6; ++i) EXPECT_GT(rep.limit_margin[i], deg(20)) << "joint " << i;
  EXPECT_LT(rep.max_speed_ratio, 1.0);  // v300 needs no joint beyond its speed limit
}

TEST_F(CaseStudyJointPath, WarmStartKeepsIkIterationsSmall) {
  const sim::JointPathReport& rep = path_->report();
  // The predictor q_{k−1} + h q̇_{k−1} starts ~1e-5 rad off: two Gauss–Newton steps.
  EXPECT_LE(rep.max_iterations, 4);
  EXPECT_LT(rep.mean_iterations, 3.0);
  EXPECT_LE(rep.first_iterations, 10);
  const std::vector<int>& it = path_->grid_iterations();
  ASSERT_EQ(it.size(), path_->grid_tau().size());
}

TEST_F(CaseStudyJointPath, CsvHasOneRowPerSample) {
  std::ostringstream os;
  path_->write_csv(os);
  const std::string text = os.str();
  const size_t rows = static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
  EXPECT_EQ(rows, path_->grid_tau().size() + 1);
  EXPECT_EQ(text.rfind("tau,x,y,z,vx,vy,vz,q1", 0), 0u);
}

TEST(JointPath, LookupsAreExactWhenPhaseSwitchesFallBetweenGridPoints) {
  // a = 0.7 m/s² and a 7 mm step: ramp and segment times are not multiples of 4 ms, so the
  // Hermite start is O(h²) off inside those steps; the Newton refinement still lands on p(τ).
  const Robot robot = load_robot(irb140_file());
  const CartesianPath path({Vector3(0.60, -0.15, -0.05), Vector3(0.60, 0.05, -0.05), Vector3(0.593, 0.05, -0.05)},
                           Eigen::Quaterniond(0, 1, 0, 0), 0.3, 0.7);
  const sim::JointPath jp(robot, path, test::joints_deg({-14, 45, 6, 0, -51, -14}));
  for (int k = 0; k < 300; ++k) {
    test::Randomizer rng("JointPath.LookupsAreExact", k);
    const double tau = rng.uniform(0.0, jp.duration());
    JointVector q, qdot;
    jp.evaluate(tau, q, qdot);
    Kinematics kin;
    forward_kinematics(robot, q, kin);
    ASSERT_LE((kin.tcp() - path.sample(tau).position).norm(), kPathTolerance) << rng.context() << " tau " << tau;
    ASSERT_LE(angle_between(path.rotation(), kin.tcp_rotation), kPathTolerance) << rng.context();
    TaskJacobian J;
    task_jacobian(kin, false, J);
    ASSERT_LE((J * qdot - path.twist(tau)).norm(), 1e-12) << rng.context();
  }
}

TEST(JointPath, ChecksFailWithTheTauAndTheReason) {
  const Robot robot = load_robot(irb140_file());
  const Eigen::Quaterniond down(0, 1, 0, 0);
  const JointVector seed = test::joints_deg({-14, 45, 6, 0, -51, -14});
  const CartesianPath short_path({Vector3(0.60, -0.15, -0.05), Vector3(0.60, -0.14, -0.05)}, down);
  sim::JointPathOptions strict;
  strict.sigma_min_threshold = 0.5;  // above any σ_min of this robot
  try {
    sim::JointPath jp(robot, short_path, seed, strict);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("tau = 0 s"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sigma_min"), std::string::npos) << e.what();
  }
  const CartesianPath out_of_reach({Vector3(0.60, -0.15, -0.05), Vector3(1.60, -0.15, -0.05)}, down);
  try {
    sim::JointPath jp(robot, out_of_reach, seed);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("residual"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tau = "), std::string::npos) << e.what();
  }
  EXPECT_THROW(sim::JointPath(robot, short_path, JointVector::Zero(5)), std::invalid_argument);
  Robot seven = robot;
  seven.joints.push_back(seven.joints.back());
  EXPECT_THROW(sim::JointPath(seven, short_path, JointVector::Zero(7)), std::invalid_argument);
}

// --- the loader -------------------------------------------------------------------------

TEST(CaseStudyPathFile, LoadsTheCommittedFile) {
  const sim::CaseStudyPath cs = sim::load_case_study_path(case_study_file());
  EXPECT_EQ(cs.robot.dof(), 6);
  EXPECT_EQ(std::filesystem::path(cs.robot_file).filename(), "abb_irb140.json");
  EXPECT_EQ(cs.speed, 0.3);
  EXPECT_EQ(cs.iterations, 16);
  EXPECT_EQ(cs.step, 0.010);
  EXPECT_EQ(cs.direction, -Vector3::UnitX());
  EXPECT_EQ(cs.repetitions, 1);
  EXPECT_NEAR(cs.orientation.norm(), 1.0, 1e-15);
  EXPECT_NEAR((cs.p1 - cs.p0).norm(), 0.30, 1e-12);
  EXPECT_EQ(cs.q_seed.size(), 6);
  EXPECT_EQ(cs.joint_path.grid_step, 0.004);
  const CartesianPath path = sim::make_cartesian_path(cs);
  EXPECT_NEAR(path.duration(), 47.8, 1e-12);
}

class CaseStudyPathErrors : public ::testing::Test {
 protected:
  // A valid file with `replace` substituted for the line that starts with `key`.
  static std::string write(const std::string& key, const std::string& replacement) {
    const std::vector<std::pair<std::string, std::string>> fields = {
        {"robot", "\"robot\": \"" + irb140_file() + "\""},
        {"p0", "\"p0\": [0.60, -0.15, -0.05]"},
        {"p1", "\"p1\": [0.60, 0.15, -0.05]"},
        {"quaternion_wxyz", "\"quaternion_wxyz\": [0, 1, 0, 0]"},
        {"speed", "\"speed\": 0.3"},
        {"acceleration", "\"acceleration\": 1.0"},
        {"iterations", "\"iterations\": 16"},
        {"step", "\"step\": 0.010"},
        {"direction", "\"direction\": [-1, 0, 0]"},
        {"q_seed_deg", "\"q_seed_deg\": [-14, 45, 6, 0, -51, -14]"},
    };
    std::string text = "{\n";
    bool first = true;
    for (const auto& [name, line] : fields) {
      const std::string l = name == key ? replacement : line;
      if (l.empty()) continue;
      text += (first ? "  " : ",\n  ") + l;
      first = false;
    }
    if (key == "+") text += ",\n  " + replacement;
    text += "\n}\n";
    const std::string file = tmp_dir() + "/path_test_" + std::to_string(counter_++) + ".json";
    std::ofstream(file) << text;
    return file;
  }
  static void expect_error(const std::string& file, const std::string& field) {
    try {
      sim::load_case_study_path(file);
      ADD_FAILURE() << "expected InputError on " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), file) << e.what();
      EXPECT_EQ(e.field(), field) << e.what();
    }
  }
  static inline int counter_ = 0;
};

TEST_F(CaseStudyPathErrors, NameTheFileAndTheField) {
  EXPECT_NO_THROW(sim::load_case_study_path(write("", "")));
  expect_error(write("p0", ""), "p0");
  expect_error(write("p0", "\"p0\": [0.6, 0.1]"), "p0");
  expect_error(write("p1", "\"p1\": [0.6, \"a\", 0]"), "p1[1]");
  expect_error(write("p1", "\"p1\": [0.60, -0.15, -0.05]"), "p1");  // p1 = p0
  expect_error(write("quaternion_wxyz", "\"quaternion_wxyz\": [0, 0, 0, 0]"), "quaternion_wxyz");
  expect_error(write("speed", "\"speed\": -0.3"), "speed");
  expect_error(write("acceleration", "\"acceleration\": 0"), "acceleration");
  expect_error(write("iterations", "\"iterations\": 1.5"), "iterations");
  expect_error(write("iterations", "\"iterations\": 0"), "iterations");
  expect_error(write("step", "\"step\": 0"), "step");
  expect_error(write("direction", "\"direction\": [0, 0, 0]"), "direction");
  expect_error(write("q_seed_deg", "\"q_seed_deg\": [0, 0, 0, 0, 0]"), "q_seed_deg");
  expect_error(write("q_seed_deg", "\"q_seed_deg\": [0, 120, 0, 0, 0, 0]"), "q_seed_deg[1]");
  expect_error(write("+", "\"spede\": 0.3"), "spede");
  expect_error(write("+", "\"speed\": 0.2"), "speed");  // duplicate key
  expect_error(write("+", "\"repetitions\": 0"), "repetitions");
  expect_error(write("+", "\"grid_step\": -1"), "grid_step");
  expect_error(write("+", "\"sigma_min_threshold\": -1"), "sigma_min_threshold");
  expect_error(tmp_dir() + "/path_test_missing.json", "file");
  // A robot file that does not exist: load_robot's InputError names the robot file.
  try {
    sim::load_case_study_path(write("robot", "\"robot\": \"no_such_robot.json\""));
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(e.file().find("no_such_robot.json"), std::string::npos) << e.what();
  }
  // Documentary keys are ignored.
  EXPECT_NO_THROW(sim::load_case_study_path(write("+", "\"notes\": \"anything\", \"_x\": 1")));
}

}  // namespace
}  // namespace pathsafe

#endif  // PATHSAFE_HAS_CERES
