// The case study's ISO/TS 15066 check (sim/include/pathsafe/sim/iso_check.hpp): with a person
// standing still it is eq. (2)'s check with every capsule grown by C + Z_d + Z_r; a person walking
// at constant speed v toward a link at rest is flagged exactly when the clearance is below
// v T + C + Z_d + Z_r; a robot at rest never counts in the loop; and the counts of the loop are
// the cycles its history shows with a negative margin, for the iso-ssm and the nominal law.

#include "pathsafe/config.hpp"

#if PATHSAFE_HAS_CERES

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/pc/scaling_law.hpp"
#include "pathsafe/pc/skeleton.hpp"
#include "pathsafe/sim/case_study.hpp"
#include "pathsafe/sim/iso_check.hpp"
#include "pathsafe/sim/operator.hpp"
#include "support/case_study_paths.hpp"

namespace pathsafe {
namespace {

constexpr int kSamples = 16;  // s samples per link, as the case study's check

// The robot of the short case-study path at path time τ, moving at δ = 1.
struct PathState {
  Kinematics kin;
  PointVelocities v{};
  PathState(const sim::JointPath& path, double tau) {
    JointVector q(path.robot().dof()), qdot(path.robot().dof());
    path.evaluate(tau, q, qdot);
    forward_kinematics(path.robot(), q, kin);
    point_velocities(kin, qdot, v);
  }
};

TEST(IsoCheck, StaticPersonIsTheCriterionWithGrownCapsules) {
  const sim::JointPath& path = test::short_case_study_path();
  const BrakingTimes windows = braking_times(path.robot(), 0.1, 0.1);
  const pc::BodyModel body = pc::default_body();
  const pc::SkeletonTrajectory person = test::static_operator({0.92, 0.0}, 1.0, {0.57, 0.0, -0.05}, 10.0);
  const HumanMotionOptions iso;
  ASSERT_GT(iso.margin(), 0.0);
  pc::SkeletonFrame frame;
  std::vector<Obstacle> grown(static_cast<size_t>(body.size()));
  int negative = 0, positive = 0;
  for (double tau = 0.0; tau <= path.duration(); tau += 0.02) {
    const double t = 0.5 + tau;  // any t: the person does not move
    const PathState s(path, tau);
    ASSERT_TRUE(person.interpolate(t, frame));
    const int count = pc::body_obstacles(body, frame, grown.data());
    for (Obstacle& o : grown) o.radius += iso.margin();
    const double expected = exact_criterion_margin(s.kin, s.v, windows, grown.data(), count, kSamples).margin;
    const sim::IsoMargin m = sim::iso_protective_margin(path.robot(), s.kin, s.v, windows, person, body, t, iso, kSamples);
    SCOPED_TRACE("tau " + std::to_string(tau));
    if (expected < 0.0) {
      ++negative;
      EXPECT_NEAR(m.margin, expected, 1e-12);
      EXPECT_GE(m.link, 1);
      EXPECT_GE(m.capsule, 0);
    } else {
      ++positive;
      EXPECT_GE(m.margin, 0.0);  // a lower bound where no pair can be negative
      EXPECT_LE(m.margin, expected + 1e-12);
    }
  }
  EXPECT_GT(negative, 0) << "the hand on the path should be reached by some stopping ball";
  EXPECT_GT(positive, 0);
}

// Before the first frame there is nobody to check against.
TEST(IsoCheck, NobodyBeforeTheFirstFrame) {
  const sim::JointPath& path = test::short_case_study_path();
  const PathState s(path, 1.0);
  const pc::SkeletonTrajectory person = test::static_operator({0.92, 0.0}, 1.0, {0.57, 0.0, -0.05}, 10.0);
  const sim::IsoMargin m = sim::iso_protective_margin(path.robot(), s.kin, s.v, braking_times(path.robot(), 0.1, 0.1), person,
                                                      pc::default_body(), person.start_time() - 0.01, {}, kSamples);
  EXPECT_FALSE(std::isfinite(m.margin));
}

// One vertical link at rest, a sphere (the head, ρ = 0.1 m) walking toward it along −x at v on
// 30 Hz frames: the margin is d − v T − m, d the clearance at t, whatever the phase of t between
// frames; flagged exactly when d < v T + m.
TEST(IsoCheck, WalkingTowardALinkAtRestIsFlaggedBelowItsTravelPlusTheMargin) {
  Robot bare;  // one link without a radius
  bare.joints.resize(1);
  Kinematics kin;
  kin.dof = 1;
  kin.point[0] = Vector3(0.0, 0.0, 0.0);
  kin.point[1] = Vector3(0.0, 0.0, 1.0);
  PointVelocities v;
  v.fill(Vector3::Zero());  // Eigen's default constructor leaves the vectors uninitialised
  BrakingTimes windows;
  windows.link[1] = 0.577;  // IRB 140: t_b,1 + t_react + t_comm
  const pc::BodyModel body{{{pc::SkeletonJoint::Head, pc::SkeletonJoint::Head, 0.1, "head"}}};
  const HumanMotionOptions iso;
  const double speed = 1.2, rho = 0.1;
  const double threshold = speed * windows.link[1] + iso.margin();
  int flagged = 0, clear = 0;
  // x0 ≥ 1.95: the head stays in front of the link over every window (else the distance turns).
  for (double x0 = 1.95; x0 <= 2.6; x0 += 0.005) {
    std::vector<pc::SkeletonFrame> frames;
    for (int k = 0; k <= 90; ++k) {
      pc::SkeletonFrame f;
      f.t = k / 30.0;
      for (Vector3& j : f.joint) j = Vector3(x0 - speed * f.t, 0.0, 0.5);
      frames.push_back(f);
    }
    const pc::SkeletonTrajectory person(frames);
    for (double t : {1.0, 1.0 + 0.4 / 30.0, 1.0 + 0.9 / 30.0}) {
      const double d = x0 - speed * t - rho;
      const sim::IsoMargin m = sim::iso_protective_margin(bare, kin, v, windows, person, body, t, iso, kSamples);
      SCOPED_TRACE("x0 " + std::to_string(x0) + ", t " + std::to_string(t) + ", d " + std::to_string(d));
      if (std::abs(d - threshold) < 1e-9) continue;
      EXPECT_EQ(m.margin < 0.0, d < threshold);
      if (d < threshold) {
        ++flagged;
        EXPECT_NEAR(m.margin, d - threshold, 1e-9);
        EXPECT_NEAR(m.tau, windows.link[1], 1e-12) << "the closest instant is the window's end";
      } else {
        ++clear;
        EXPECT_LE(m.margin, d - threshold + 1e-9);  // a lower bound
      }
    }
  }
  EXPECT_GT(flagged, 10);
  EXPECT_GT(clear, 10);
}

// A law that never lets the robot move.
class StandStill final : public pc::ScalingLaw {
 public:
  std::string name() const override { return "stand-still"; }
  void compute(const pc::LawInput&, pc::LawOutput& out) noexcept override {
    out.status = Status::Optimal;
    out.delta = 0.0;
  }
};

// The operator walks up to the standing robot and puts the hand on the tool: the check would
// flag the robot's state (its margin at rest is negative), but a robot at rest never counts.
TEST(IsoCheck, RobotAtRestNeverCounts) {
  const sim::JointPath& path = test::short_case_study_path();
  const sim::CellLayout cell;
  const PathState start(path, 0.0);
  const Vector3 tool = start.kin.tcp();
  const std::vector<sim::OperatorKey> keys = {{-1.0, {2.0, 0.0}, M_PI, 0.0, tool},
                                              {1.5, {0.85, 0.0}, M_PI, 1.0, tool},
                                              {4.0, {0.85, 0.0}, M_PI, 1.0, tool}};
  const pc::SkeletonTrajectory person = sim::animate(sim::OperatorParameters{}, cell, keys);
  sim::CaseStudyOptions o;
  o.horizon = 4.0;
  PointVelocities at_rest;
  at_rest.fill(Vector3::Zero());
  const double at_rest_margin = sim::iso_protective_margin(path.robot(), start.kin, at_rest,
                                                           braking_times(path.robot(), o.t_react, o.t_comm),
                                                           person, pc::default_body(), 1.0, o.human_motion, kSamples)
                                    .margin;
  EXPECT_LT(at_rest_margin, 0.0) << "the operator should come within reach of the standing robot";

  StandStill law;
  std::vector<sim::CaseStudySample> h;
  const sim::CaseStudySummary s = sim::simulate(path, &person, pc::default_body(), law, o, &h);
  EXPECT_FALSE(s.finished);
  EXPECT_EQ(s.iso_violations, 0);
  EXPECT_EQ(s.iso_worst_margin_m, 0.0);
  EXPECT_EQ(s.criterion_violations, 0);
  for (const sim::CaseStudySample& x : h) ASSERT_FALSE(std::isfinite(x.iso_margin)) << x.t;
}

// The scripted operator over the whole cycle: every cycle the history shows with μ_iso < 0 is one
// counted, and the worst is the summary's. iso-ssm now meets a check other than its own formula.
TEST(IsoCheck, ScriptedOperatorCountsAreTheHistorysNegativeMargins) {
  const sim::JointPath& path = test::full_case_study_path();
  const sim::CellLayout cell;
  const pc::SkeletonTrajectory person = sim::animate(sim::OperatorParameters{}, cell, sim::scripted_operator_keys(cell));
  const sim::CaseStudyOptions o;
  pc::NominalLaw nominal(path.robot());
  pc::SsmParameters ssm_parameters;
  ssm_parameters.reaction_time = o.t_react + o.t_comm;
  pc::SsmLaw ssm(path.robot(), ssm_parameters);
  std::vector<int> counts;
  for (pc::ScalingLaw* law : std::vector<pc::ScalingLaw*>{&nominal, &ssm}) {
    std::vector<sim::CaseStudySample> h;
    const sim::CaseStudySummary s = sim::simulate(path, &person, pc::default_body(), *law, o, &h);
    int counted = 0;
    double worst = 0.0;
    for (const sim::CaseStudySample& x : h)
      if (x.iso_margin < 0.0) {
        ++counted;
        worst = std::min(worst, x.iso_margin);
      }
    EXPECT_EQ(s.iso_violations, counted) << law->name();
    EXPECT_DOUBLE_EQ(s.iso_worst_margin_m, worst) << law->name();
    counts.push_back(s.iso_violations);
    std::cout << "[ report   ] scripted operator, " << law->name() << ": " << s.iso_violations
              << " ISO violations (worst " << s.iso_worst_margin_m << " m), " << s.criterion_violations
              << " eq. 2 violations\n";
    ::testing::Test::RecordProperty(law->name() + "_iso_violations", s.iso_violations);
  }
  EXPECT_GT(counts[0], counts[1]) << "the nominal robot should violate the distance far more often than iso-ssm";
}

}  // namespace
}  // namespace pathsafe

#endif  // PATHSAFE_HAS_CERES
