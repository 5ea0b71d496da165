// The `ipopt` backend (solvers/ipopt/): seeded random states of the paper's IRB 140 (Table I, with
// and without its speed limits) against the closed form (eq14, eq12 under both capsule rules), eq11
// against eq12, `exact` against lib's solve_exact and dense sampling of the ball form, the hard
// cases (singular J, infeasible K ε, far obstacles, contact), the stated tolerance, determinism,
// the cycle's own re-check and silence. Ipopt is slow (milliseconds per solve: MUMPS and Ipopt's
// own per-iteration overhead dominate problems this small), so every randomized test runs 20–40
// cases by default; PATHSAFE_TEST_COUNT raises them (e.g. PATHSAFE_TEST_COUNT=300 for a soak).

#include "pathsafe/config.hpp"

// Compiled only when the ipopt backend is built (PATHSAFE_WITH_IPOPT), like its target.
#if PATHSAFE_HAS_IPOPT

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <string>
#include <vector>

#include "pathsafe/constraints.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "pathsafe/solvers/ipopt.hpp"
#include "support/print.hpp"
#include "support/randomizer.hpp"
#include "support/robots.hpp"
#include "support/scene.hpp"
#include "support/scenario_cycle.hpp"

namespace pathsafe {
namespace {

using test::deg;

// δ agreement with the closed form: the one-variable answers are polished onto the active
// row, so only rounding separates them; eq11 is an interior-point answer (no polish).
constexpr double kDeltaOneVariable = 1e-9;
constexpr double kDeltaEq11 = 1e-7;
// `exact`: Ipopt's local minima against solve_exact's golden sections, relative.
constexpr double kDeltaExactRelative = 1e-7;
// The cycle's margin tolerance for `exact` answers [m].
constexpr double kExactMargin = 1e-7;

/// One robot state with everything a Problem points to.
struct Instance {
  Robot robot;
  JointVector q, qdot_nom;
  std::vector<Obstacle> obstacles;
  CapsuleRule rule = CapsuleRule::Nearest;
  bool position_only = false;
  TaskVector feedback_value;  ///< K ε (empty: zero)

  Kinematics kin;
  BrakingTimes tb;
  ConstraintSet rows;
  PointVelocities v_nom{};
  TaskJacobian J;
  TaskVector xdot, feedback;

  void build() {
    forward_kinematics(robot, q, kin);
    tb = braking_times(robot, 0.0, 0.0);
    rows.reserve(std::max(1, rows_needed(robot.link_count(), static_cast<int>(obstacles.size()), rule)));
    assemble_rows(kin, tb, obstacles.data(), static_cast<int>(obstacles.size()), rule, rows);
    point_velocities(kin, qdot_nom, v_nom);
    task_jacobian(kin, position_only, J);
    xdot = J * qdot_nom;  // the programmed task velocity at δ = 1
    feedback = feedback_value.size() == xdot.size() ? feedback_value : TaskVector::Zero(xdot.size());
  }

  Problem problem(Formulation f) const { return test::problem_of(*this, f); }

  std::string describe() const {
    return "\n  rule " + std::string(rule == CapsuleRule::Sound ? "sound" : "nearest") +
           (position_only ? ", position task" : ", pose task") + "\n  scenario: " +
           test::scenario_json(robot, q, qdot_nom, obstacles.data(), static_cast<int>(obstacles.size()));
  }
};

/// A random state near an obstacle or three; feedback (K ε) with probability `feedback_p`.
Instance random_instance(test::Randomizer& rng, const Robot& robot, CapsuleRule rule, double feedback_p) {
  Instance in;
  in.robot = robot;
  in.rule = rule;
  in.q = rng.joint_vector(6, -2.5, 2.5);
  in.qdot_nom.resize(6);
  for (int j = 0; j < 6; ++j) in.qdot_nom[j] = rng.uniform(-1.0, 1.0) * 0.8 * deg(200.0);
  Kinematics kin;
  forward_kinematics(robot, in.q, kin);
  const int count = rng.integer(1, 3);
  for (int o = 0; o < count; ++o) in.obstacles.push_back(rng.obstacle_near(kin, 0.5, 0.01, 0.4));
  if (rng.chance(feedback_p)) {
    in.feedback_value.resize(6);
    for (int i = 0; i < 6; ++i) in.feedback_value[i] = rng.uniform(-0.05, 0.05);
  }
  in.build();
  return in;
}

/// Largest row excess of q̇ as the cycle computes it (point velocities, ConstraintRow::lhs).
double row_violation(const Instance& in, const JointVector& qdot) {
  PointVelocities v{};
  point_velocities(in.kin, qdot, v);
  double worst = 0.0;
  for (const ConstraintRow& row : in.rows) worst = std::max(worst, row.lhs(v) - row.f);
  return worst;
}

double task_residual(const Instance& in, const Solution& s) {
  const TaskVector target = s.delta * in.xdot + in.feedback;
  return (in.J * s.qdot - target).norm() / (1.0 + target.norm());
}

Solution run(Solver& solver, const Instance& in, Formulation f) {
  Solution s;
  s.qdot = JointVector::Zero(in.robot.dof());
  solver.solve(in.problem(f), s);
  return s;
}

/// A reference that is Infeasible by less than the tolerance: a `sound` row whose norm vector
/// passes within ~1e-13 of zero has min g ≈ +1e-13 m² (closed form: empty interval), and Ipopt
/// lands on a point violating it by as little. Accepted only when Ipopt's answer passes the
/// cycle's row check.
bool knife_edge(const Instance& in, const Solution& ref, const Solution& got, double tolerance) {
  return ref.status == Status::Infeasible && got.status == Status::Optimal &&
         row_violation(in, got.qdot) <= tolerance && task_residual(in, got) <= 1e-8;
}

void expect_stop(const Solution& s, Status status, const std::string& what) {
  EXPECT_EQ(s.status, status) << what << " (reason: " << s.reason << ")";
  EXPECT_EQ(s.delta, 0.0) << what;
  EXPECT_TRUE(s.qdot.size() == 6 && s.qdot.isZero(0.0)) << what;
  EXPECT_NE(std::string(s.reason), "") << what;
}

/// got has the reference's status, and a stop is a proper stop (expect_stop); true when both
/// are optimal, so that their δ can be compared.
bool same_status(const Solution& got, Status reference, const std::string& what) {
  EXPECT_EQ(got.status, reference) << what << "\n  ipopt reason: " << got.reason;
  if (got.status != reference) return false;
  if (reference == Status::Optimal) return true;
  expect_stop(got, reference, what);
  return false;
}

class IpoptTest : public ::testing::Test {
 protected:
  void SetUp() override { ipopt.prepare(robot, 64); }
  const Robot robot = test::irb140_table1();  ///< Table I, no speed limits
  IpoptSolver ipopt;
  ClosedFormSolver closed_form;
};

// --- the interface ---------------------------------------------------------------------------

TEST_F(IpoptTest, NameSupportsAndTolerance) {
  EXPECT_EQ(ipopt.name(), "ipopt");
  for (Formulation f : {Formulation::Eq11, Formulation::Eq12, Formulation::Eq14, Formulation::Exact})
    for (CapsuleRule r : {CapsuleRule::Nearest, CapsuleRule::Sound})
      EXPECT_TRUE(ipopt.supports(f, r)) << to_string(f);
  EXPECT_DOUBLE_EQ(ipopt.tolerance(), 1e-8);
}

// --- LPs against the closed form ---------------------------------------------------------------

void compare_one_variable(IpoptSolver& ipopt, ClosedFormSolver& closed_form, Formulation f, CapsuleRule rule,
                          const std::string& stream, int default_count) {
  const Robot robot = test::irb140_table1();
  const int count = test::test_count(default_count);
  int optimal = 0, binding = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng(stream, static_cast<std::uint64_t>(k));
    const Instance in = random_instance(rng, robot, rule, f == Formulation::Eq12 ? 0.5 : 0.0);
    const std::string what = rng.context() + in.describe();
    const Solution ref = run(closed_form, in, f);
    const Solution got = run(ipopt, in, f);
    if (knife_edge(in, ref, got, ipopt.tolerance())) continue;
    if (!same_status(got, ref.status, what)) continue;
    ++optimal;
    if (ref.delta < 1.0) ++binding;
    EXPECT_NEAR(got.delta, ref.delta, kDeltaOneVariable) << what;
    EXPECT_LE(row_violation(in, got.qdot), ipopt.tolerance()) << what;
    EXPECT_LE(row_violation(in, got.qdot), 1e-12) << what << " (polished answers hold to rounding)";
    if (f == Formulation::Eq14) {
      EXPECT_LE((got.qdot - got.delta * in.qdot_nom).norm(), 1e-12) << what;
    } else {
      EXPECT_LE(task_residual(in, got), 1e-9) << what;
    }
    if (ref.delta < 1.0 && ref.binding_row >= 0) {
      // The binding row of the closed form is (one of) the active rows of the answer.
      PointVelocities v{};
      point_velocities(in.kin, got.qdot, v);
      EXPECT_NEAR(in.rows[ref.binding_row].lhs(v), in.rows[ref.binding_row].f, 1e-8) << what;
    }
  }
  EXPECT_GT(optimal, count / 2) << "the random states should mostly be solvable";
  EXPECT_GT(binding, count / 4) << "the random states should mostly bind δ < 1";
}

TEST_F(IpoptTest, Eq14MatchesClosedFormNearest) {
  compare_one_variable(ipopt, closed_form, Formulation::Eq14, CapsuleRule::Nearest, "IpoptEq14Nearest", 30);
}
TEST_F(IpoptTest, Eq14MatchesClosedFormSound) {
  compare_one_variable(ipopt, closed_form, Formulation::Eq14, CapsuleRule::Sound, "IpoptEq14Sound", 30);
}
TEST_F(IpoptTest, Eq12MatchesClosedFormNearest) {
  compare_one_variable(ipopt, closed_form, Formulation::Eq12, CapsuleRule::Nearest, "IpoptEq12Nearest", 30);
}
TEST_F(IpoptTest, Eq12MatchesClosedFormSound) {
  // Closed form solves the sound norm rows as exact convex intervals; Ipopt smooths them.
  compare_one_variable(ipopt, closed_form, Formulation::Eq12, CapsuleRule::Sound, "IpoptEq12Sound", 30);
}

// eq11 relaxes eq12 (q̇ free, J q̇ = δ x' + K ε): never lower where eq12 is optimal, equal for a
// square non-singular J without speed limits (q̇ is then a function of δ), and within the limits.
void compare_eq11(IpoptSolver& ipopt, ClosedFormSolver& closed_form, const Robot& robot, CapsuleRule rule,
                  const std::string& stream, int default_count) {
  const bool limits = robot.has_speed_limits();
  const int count = test::test_count(default_count);
  int compared = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng(stream, static_cast<std::uint64_t>(k));
    const Instance in = random_instance(rng, robot, rule, 0.5);
    const std::string what = rng.context() + in.describe();
    const Solution eq12 = run(closed_form, in, Formulation::Eq12);
    const Solution got = run(ipopt, in, Formulation::Eq11);
    if (eq12.status == Status::Singular) continue;  // eq11 takes a singular J; eq12 cannot compare
    if (knife_edge(in, eq12, got, ipopt.tolerance())) continue;
    if (!limits) {
      ASSERT_EQ(got.status, eq12.status) << what << "\n  ipopt reason: " << got.reason;
    } else if (eq12.status == Status::Optimal) {
      // Speed limits may cut eq11 below eq12's δ (eq12 ignores them), so only the check holds.
      ASSERT_NE(got.status, Status::Failed) << what << "\n  ipopt reason: " << got.reason;
    }
    if (got.status != Status::Optimal) {
      expect_stop(got, got.status, what);
      continue;
    }
    EXPECT_GE(got.delta, -1e-12) << what;
    EXPECT_LE(got.delta, 1.0) << what;
    EXPECT_LE(row_violation(in, got.qdot), ipopt.tolerance()) << what;
    EXPECT_LE(task_residual(in, got), 1e-8) << what;
    if (limits) {
      for (int j = 0; j < 6; ++j)
        EXPECT_LE(std::abs(got.qdot[j]), *robot.joints[static_cast<size_t>(j)].qdot_max * (1.0 + 1e-9)) << what;
      // eq12's q̇ within the limits is feasible for eq11.
      bool eq12_within = eq12.status == Status::Optimal;
      for (int j = 0; j < 6 && eq12_within; ++j)
        eq12_within = std::abs(eq12.qdot[j]) <= *robot.joints[static_cast<size_t>(j)].qdot_max;
      if (eq12_within) {
        EXPECT_GE(got.delta, eq12.delta - kDeltaEq11) << what;
      }
    } else if (eq12.status == Status::Optimal) {
      EXPECT_NEAR(got.delta, eq12.delta, kDeltaEq11) << what;
      ++compared;
    }
  }
  if (!limits) {
    EXPECT_GT(compared, count / 2);
  }
}

TEST_F(IpoptTest, Eq11EqualsEq12ForSquareJacobianWithoutSpeedLimits) {
  compare_eq11(ipopt, closed_form, test::irb140_table1(), CapsuleRule::Nearest, "IpoptEq11Square", 25);
}
TEST_F(IpoptTest, Eq11EqualsEq12ForSquareJacobianWithoutSpeedLimitsSound) {
  compare_eq11(ipopt, closed_form, test::irb140_table1(), CapsuleRule::Sound, "IpoptEq11SquareSound", 25);
}
TEST_F(IpoptTest, Eq11WithSpeedLimitsIsAtLeastEq12) {
  compare_eq11(ipopt, closed_form, test::irb140(true), CapsuleRule::Nearest, "IpoptEq11Limits", 25);
}
TEST_F(IpoptTest, Eq11WithSpeedLimitsIsAtLeastEq12Sound) {
  compare_eq11(ipopt, closed_form, test::irb140(true), CapsuleRule::Sound, "IpoptEq11LimitsSound", 20);
}

TEST_F(IpoptTest, Eq11PositionTaskIsRedundantAndAtLeastEq14) {
  // A 3×6 J: eq12 is Singular, eq11 still solves; q̇ = δ q̇_nom is feasible for eq11 with
  // x' = J q̇_nom and no feedback, so eq11 ≥ eq14.
  const int count = test::test_count(20);
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("IpoptEq11Position", static_cast<std::uint64_t>(k));
    Instance in = random_instance(rng, robot, CapsuleRule::Nearest, 0.0);
    in.position_only = true;
    in.build();
    const std::string what = rng.context() + in.describe();
    expect_stop(run(ipopt, in, Formulation::Eq12), Status::Singular, what);
    const Solution eq14 = run(closed_form, in, Formulation::Eq14);
    const Solution got = run(ipopt, in, Formulation::Eq11);
    ASSERT_EQ(got.status, Status::Optimal) << what << "\n  ipopt reason: " << got.reason;
    EXPECT_LE(row_violation(in, got.qdot), ipopt.tolerance()) << what;
    EXPECT_LE(task_residual(in, got), 1e-8) << what;
    if (eq14.status == Status::Optimal) {
      EXPECT_GE(got.delta, eq14.delta - kDeltaEq11) << what;
    }
  }
}

// --- exact -----------------------------------------------------------------------------------

TEST_F(IpoptTest, ExactMatchesSolveExactAndDenseSampling) {
  const int count = test::test_count(30);
  int optimal = 0, binding = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("IpoptExact", static_cast<std::uint64_t>(k));
    const Instance in = random_instance(rng, robot, CapsuleRule::Nearest, 0.0);
    const std::string what = rng.context() + in.describe();
    const ExactDelta ref = solve_exact(in.kin, in.v_nom, in.tb, in.obstacles.data(),
                                       static_cast<int>(in.obstacles.size()), 256);
    const Solution got = run(ipopt, in, Formulation::Exact);
    if (!same_status(got, ref.status, what)) continue;
    ++optimal;
    if (ref.delta < 1.0) ++binding;
    EXPECT_NEAR(got.delta, ref.delta, kDeltaExactRelative * std::max(ref.delta, 1e-3)) << what;
    EXPECT_LE((got.qdot - got.delta * in.qdot_nom).norm(), 1e-12) << what;
    // Dense sampling of the ball form: safe at δ, and (when δ < 1) not safe a little above it.
    const auto margin_at = [&](double delta) {
      PointVelocities v{};
      for (int p = 0; p < in.kin.point_count(); ++p) v[p] = delta * in.v_nom[p];
      return exact_criterion_margin(in.kin, v, in.tb, in.obstacles.data(), static_cast<int>(in.obstacles.size()),
                                    2048)
          .margin;
    };
    EXPECT_GE(margin_at(got.delta), -kExactMargin) << what;
    if (got.delta < 1.0) {
      EXPECT_LT(margin_at(got.delta * (1.0 + 1e-4) + 1e-6), 0.0) << what << " (δ is tight)";
    }
  }
  EXPECT_GT(optimal, count / 2);
  EXPECT_GT(binding, count / 4);
}

TEST_F(IpoptTest, ExactIsAtLeastEq14WithPointObstacles) {
  // For point obstacles the paper's rows are sufficient for eq. (2), so exact ≥ eq14.
  const int count = test::test_count(20);
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("IpoptExactPoints", static_cast<std::uint64_t>(k));
    Instance in = random_instance(rng, robot, CapsuleRule::Nearest, 0.0);
    for (Obstacle& o : in.obstacles) o = Obstacle::point(o.c0);
    in.build();
    const std::string what = rng.context() + in.describe();
    const Solution eq14 = run(closed_form, in, Formulation::Eq14);
    const Solution got = run(ipopt, in, Formulation::Exact);
    ASSERT_EQ(got.status, Status::Optimal) << what << "\n  ipopt reason: " << got.reason;
    if (eq14.status == Status::Optimal) {
      EXPECT_GE(got.delta, eq14.delta - 1e-9) << what;
    }
  }
}

// --- hard cases ---------------------------------------------------------------------------------

// Fig. 3's joint velocity at a non-singular pose (Fig. 3's own q5 = 0 is a wrist singularity,
// where eq12 is Singular).
Instance fig3_instance(std::vector<Obstacle> obstacles, CapsuleRule rule = CapsuleRule::Nearest) {
  Instance in;
  in.robot = test::irb140_table1();
  in.q = test::joints_deg({20, -20, 40, 10, 30, 10});
  in.qdot_nom = test::fig3_qdot();
  in.obstacles = std::move(obstacles);
  in.rule = rule;
  in.build();
  return in;
}

TEST_F(IpoptTest, SingularJacobianIsSingularForEq12) {
  // q5 = 0: joints 4 and 6 align (wrist singularity), so the 6×6 J is singular.
  Instance in = fig3_instance({Obstacle::point(Vector3(0.5, 0.3, 0.2))});
  in.q = test::joints_deg({20, -20, 40, 30, 0, 10});
  in.build();
  expect_stop(run(ipopt, in, Formulation::Eq12), Status::Singular, "wrist singularity");
  in.position_only = true;  // 3×6: not square
  in.build();
  expect_stop(run(ipopt, in, Formulation::Eq12), Status::Singular, "position task");
}

TEST_F(IpoptTest, FeedbackTowardThePersonIsInfeasible) {
  // x' = 0 and K ε drives the TCP at 0.5 m/s toward a point 5 cm away: t_b v·d > d² for every
  // δ, since δ scales only x'.
  Instance in = fig3_instance({});
  const Vector3 n = Vector3(0.3, -0.5, 0.8).normalized();
  in.obstacles = {Obstacle::point(in.kin.tcp() + 0.05 * n)};
  in.qdot_nom.setZero(6);
  in.feedback_value = TaskVector::Zero(6);
  in.feedback_value.head<3>() = 0.5 * n;
  in.build();
  ASSERT_EQ(run(closed_form, in, Formulation::Eq12).status, Status::Infeasible);
  expect_stop(run(ipopt, in, Formulation::Eq12), Status::Infeasible, "eq12");
  expect_stop(run(ipopt, in, Formulation::Eq11), Status::Infeasible, "eq11");
  in.rule = CapsuleRule::Sound;
  in.obstacles = {Obstacle::capsule(in.kin.tcp() + 0.1 * n, in.kin.tcp() + 0.1 * n + Vector3(0, 0, 0.3), 0.05)};
  in.build();
  ASSERT_EQ(run(closed_form, in, Formulation::Eq12).status, Status::Infeasible);
  expect_stop(run(ipopt, in, Formulation::Eq12), Status::Infeasible, "eq12 sound");
  expect_stop(run(ipopt, in, Formulation::Eq11), Status::Infeasible, "eq11 sound");
}

TEST_F(IpoptTest, FarObstaclesGiveFullSpeed) {
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
    const Instance in = fig3_instance(
        {Obstacle::point(Vector3(50, 40, 3)), Obstacle::capsule(Vector3(-40, 60, 0), Vector3(-40, 60, 2), 0.3)}, rule);
    for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact}) {
      const Solution s = run(ipopt, in, f);
      ASSERT_EQ(s.status, Status::Optimal) << to_string(f) << ": " << s.reason;
      EXPECT_NEAR(s.delta, 1.0, f == Formulation::Eq11 ? 1e-8 : 0.0) << to_string(f);
      EXPECT_EQ(s.binding_row, -1) << to_string(f);
    }
    // No obstacles at all.
    const Instance empty = fig3_instance({}, rule);
    for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact}) {
      const Solution s = run(ipopt, empty, f);
      ASSERT_EQ(s.status, Status::Optimal) << to_string(f) << ": " << s.reason;
      EXPECT_NEAR(s.delta, 1.0, f == Formulation::Eq11 ? 1e-8 : 0.0) << to_string(f);
    }
  }
}

TEST_F(IpoptTest, ContactStopsUnlessMovingAway) {
  // A point obstacle at the TCP, the end of the last link (o_5–o_6): f = 0 there, and the
  // row t_b (r_obst − r_a)ᵀ v_a ≤ 0 allows only motion that retracts the link along its axis.
  // Fig. 3's joint velocity pushes it toward the point (e_6ᵀ v_5 > 0): a stop.
  Instance in = fig3_instance({});
  in.obstacles = {Obstacle::point(in.kin.tcp())};
  in.build();
  ASSERT_EQ(in.rows.clearance.min_clearance, 0.0);
  ASSERT_GT((in.kin.point[6] - in.kin.point[5]).dot(in.v_nom[5]), 1e-3);
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
    in.rule = rule;
    in.build();
    const Solution ref = run(closed_form, in, Formulation::Eq14);
    ASSERT_EQ(ref.status, Status::Optimal);
    ASSERT_EQ(ref.delta, 0.0);
    for (Formulation f : {Formulation::Eq14, Formulation::Eq12}) {
      const Solution s = run(ipopt, in, f);
      ASSERT_EQ(s.status, Status::Optimal) << to_string(f) << ": " << s.reason;
      EXPECT_EQ(s.delta, 0.0) << to_string(f);
      EXPECT_TRUE(s.qdot.isZero(0.0)) << to_string(f);
    }
    const Solution eq11 = run(ipopt, in, Formulation::Eq11);
    ASSERT_EQ(eq11.status, Status::Optimal) << eq11.reason;
    EXPECT_NEAR(eq11.delta, 0.0, 1e-8);
    EXPECT_LE(row_violation(in, eq11.qdot), ipopt.tolerance());
  }
  // exact: N/D ~ (1 − s) L² / (t_b e_6ᵀ v_5) → 0 as s → 1, as solve_exact finds.
  const ExactDelta ref_exact = solve_exact(in.kin, in.v_nom, in.tb, in.obstacles.data(), 1, 256);
  ASSERT_EQ(ref_exact.status, Status::Optimal);
  const Solution exact = run(ipopt, in, Formulation::Exact);
  ASSERT_EQ(exact.status, Status::Optimal) << exact.reason;
  EXPECT_LE(exact.delta, std::max(1e-6, ref_exact.delta));
  // Moving away (q̇_nom reversed): the contact row allows the motion, and δ is what the other
  // links' rows allow, as the closed form finds.
  in.qdot_nom = -in.qdot_nom;
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
    in.rule = rule;
    in.build();
    for (Formulation f : {Formulation::Eq14, Formulation::Eq12}) {
      const Solution ref = run(closed_form, in, f);
      ASSERT_EQ(ref.status, Status::Optimal);
      EXPECT_GT(ref.delta, 0.1);
      const Solution away = run(ipopt, in, f);
      ASSERT_EQ(away.status, Status::Optimal) << away.reason;
      EXPECT_NEAR(away.delta, ref.delta, kDeltaOneVariable) << to_string(f);
      const Solution eq11 = run(ipopt, in, Formulation::Eq11);
      ASSERT_EQ(eq11.status, Status::Optimal) << eq11.reason;
      EXPECT_NEAR(eq11.delta, ref.delta, kDeltaEq11);
    }
  }
}

TEST_F(IpoptTest, PenetratingCapsuleIsInfeasibleForExact) {
  Instance in = fig3_instance({});
  const Vector3 mid = 0.5 * (in.kin.point[1] + in.kin.point[2]);
  in.obstacles = {Obstacle::capsule(mid + Vector3(0, 0, 0.02), mid + Vector3(0.1, 0.1, 0.3), 0.05)};
  in.build();
  ASSERT_LT(in.rows.clearance.min_clearance, 0.0);
  ASSERT_EQ(solve_exact(in.kin, in.v_nom, in.tb, in.obstacles.data(), 1).status, Status::Infeasible);
  expect_stop(run(ipopt, in, Formulation::Exact), Status::Infeasible, "penetration");
}

// --- behaviour -------------------------------------------------------------------------------

TEST_F(IpoptTest, SameAnswerWhateverCameBefore) {
  // Every solve is a cold start: a sequence of states solved twice, in opposite orders and with
  // other formulations in between, gives bit-identical answers.
  std::vector<Instance> states;
  test::Randomizer rng("IpoptSequence", 0);
  Instance base = random_instance(rng, robot, CapsuleRule::Sound, 1.0);
  for (int k = 0; k < 5; ++k) {
    Instance in = base;
    in.q = base.q + JointVector::Constant(6, 0.01 * k);
    in.build();
    states.push_back(in);
  }
  for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact}) {
    std::vector<Solution> forward, backward(states.size());
    for (const Instance& in : states) forward.push_back(run(ipopt, in, f));
    for (size_t k = states.size(); k-- > 0;) {
      run(ipopt, states[k], Formulation::Eq11);  // something else in between
      backward[k] = run(ipopt, states[k], f);
    }
    for (size_t k = 0; k < states.size(); ++k) {
      EXPECT_EQ(forward[k].status, backward[k].status) << to_string(f) << " state " << k;
      EXPECT_EQ(forward[k].delta, backward[k].delta) << to_string(f) << " state " << k;
      EXPECT_TRUE(forward[k].qdot == backward[k].qdot) << to_string(f) << " state " << k;
    }
  }
}

TEST(IpoptSolverSetup, ReusingTheAlgorithmGivesTheAnswersOfFreshBuilds) {
  // ReOptimizeTNLP (same structure as the previous solve) against OptimizeTNLP every time, over
  // a sequence of nearby states of every formulation: the same statuses and δ.
  IpoptSolver reuse;  // default: reuse_algorithm = true
  IpoptSolver::Options fresh_options;
  fresh_options.reuse_algorithm = false;
  IpoptSolver fresh(fresh_options);
  const Robot robot = test::irb140(true);
  test::Randomizer rng("IpoptReuse", 0);
  Instance in = random_instance(rng, robot, CapsuleRule::Sound, 1.0);
  const JointVector q0 = in.q;
  int reoptimized = 0;
  for (int k = 0; k < 6; ++k) {
    in.q = q0 + JointVector::Constant(6, 0.02 * k);
    in.rule = k % 2 ? CapsuleRule::Sound : CapsuleRule::Nearest;
    in.build();
    for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact}) {
      const Solution a = run(reuse, in, f);
      const Solution b = run(fresh, in, f);
      const std::string what = std::string(to_string(f)) + " state " + std::to_string(k);
      ASSERT_EQ(a.status, b.status) << what << ": " << a.reason << " / " << b.reason;
      EXPECT_NEAR(a.delta, b.delta, 1e-12) << what;
      EXPECT_LE((a.qdot - b.qdot).norm(), 1e-10) << what;
      reoptimized += reuse.last_stats().reused;
      EXPECT_EQ(fresh.last_stats().reused, 0) << what;
    }
  }
  EXPECT_GT(reoptimized, 10);
}

TEST(IpoptSolverSetup, SolvesWithoutPrepareAndGrowsItsCapacity) {
  IpoptSolver ipopt;  // no prepare(): set up on the first solve
  Instance in = fig3_instance({Obstacle::point(Vector3(0.5, 0.3, 0.2))});
  ClosedFormSolver closed_form;
  Solution s = run(ipopt, in, Formulation::Eq14);
  ASSERT_EQ(s.status, Status::Optimal) << s.reason;
  EXPECT_NEAR(s.delta, run(closed_form, in, Formulation::Eq14).delta, kDeltaOneVariable);
  // More rows than prepared for.
  ipopt.prepare(in.robot, 2);
  in.obstacles.push_back(Obstacle::capsule(Vector3(0.4, -0.3, 0.3), Vector3(0.5, -0.2, 0.6), 0.1));
  in.obstacles.push_back(Obstacle::point(Vector3(0.2, 0.4, 0.5)));
  in.rule = CapsuleRule::Sound;
  in.build();
  s = run(ipopt, in, Formulation::Eq14);
  ASSERT_EQ(s.status, Status::Optimal) << s.reason;
  EXPECT_NEAR(s.delta, run(closed_form, in, Formulation::Eq14).delta, kDeltaOneVariable);
}

TEST(IpoptSolverCycle, SafetyCyclePassesItsOwnReCheck) {
  // The cycle re-checks every answer with tolerance(): along a short motion past a person,
  // every formulation stays Optimal (never Failed) and eq14 matches the closed form.
  const Robot robot = test::irb140(true);
  // Clearance 7–20 cm along the motion (never penetrating: `exact` would be Infeasible).
  const Obstacle person[2] = {Obstacle::capsule(Vector3(0.6, 0.3, -0.3), Vector3(0.6, 0.3, 0.5), 0.12),
                              Obstacle::point(Vector3(0.3, 0.45, 0.35))};
  Task task;
  task.space = TaskSpace::Pose;
  task.K = TaskVector::Constant(6, 5.0);
  for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact}) {
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      IpoptSolver ipopt;
      ClosedFormSolver closed_form;
      CycleOptions options;
      options.formulation = f;
      options.capsule_rule = rule;
      options.t_comm = 0.1;
      options.max_obstacles = 4;
      SafetyCycle cycle(robot, options, ipopt);
      std::unique_ptr<SafetyCycle> reference;
      if (f != Formulation::Eq11 && f != Formulation::Exact)
        reference = std::make_unique<SafetyCycle>(robot, options, closed_form);
      int solved = 0;
      for (int k = 0; k < 12; ++k) {
        CycleInput in;
        in.q = test::joints_deg({20.0 + 3.0 * k, -20, 40, 10, 30, 0});
        in.qdot_nom = test::joints_deg({60, 20, 30, 10, 10, 10});
        in.obstacles = person;
        in.obstacle_count = 2;
        Kinematics kin;
        forward_kinematics(robot, in.q, kin);
        TaskJacobian J;
        task_jacobian(kin, false, J);
        task.xdot = J * in.qdot_nom;
        task.x_des = DesiredPose{kin.tcp() + Vector3(0.002, -0.001, 0.001), Eigen::Quaterniond(kin.tcp_rotation)};
        in.task = &task;
        CycleOutput out;
        cycle.update(in, out);
        const std::string what = std::string(to_string(f)) + (rule == CapsuleRule::Sound ? " sound" : " nearest") +
                                 " step " + std::to_string(k) + ": " + out.reason;
        ASSERT_GT(out.min_clearance, 0.0) << what;
        EXPECT_NE(out.status, Status::Failed) << what;
        if (out.status != Status::Optimal) continue;
        ++solved;
        EXPECT_LE(out.max_row_violation, ipopt.tolerance()) << what;
        if (reference) {
          CycleOutput ref;
          reference->update(in, ref);
          ASSERT_EQ(ref.status, out.status) << what;
          EXPECT_NEAR(out.delta, ref.delta, kDeltaOneVariable) << what;
        }
      }
      EXPECT_GT(solved, 6) << to_string(f);
    }
  }
}

TEST_F(IpoptTest, PrintsNothing) {
  // Successful, infeasible, singular and exact solves, on stdout and stderr alike.
  std::vector<Instance> cases;
  for (int k = 0; k < 4; ++k) {
    test::Randomizer rng("IpoptSilence", static_cast<std::uint64_t>(k));
    cases.push_back(random_instance(rng, robot, k % 2 ? CapsuleRule::Sound : CapsuleRule::Nearest, 0.5));
  }
  Instance infeasible = fig3_instance({});
  infeasible.obstacles = {Obstacle::point(infeasible.kin.tcp() + Vector3(0, 0, 0.05))};
  infeasible.qdot_nom.setZero(6);
  infeasible.feedback_value = TaskVector::Zero(6);
  infeasible.feedback_value[2] = 0.5;
  infeasible.build();
  cases.push_back(infeasible);
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  IpoptSolver fresh;
  fresh.prepare(robot, 64);
  for (const Instance& in : cases)
    for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact}) {
      run(fresh, in, f);
      run(ipopt, in, f);
    }
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
}

TEST_F(IpoptTest, RecordsMicrosecondsPerSolve) {
  // Wall-clock µs per solve (median of 7, after 1 warm-up solve) on one representative state:
  // the Table I robot at a Fig. 3-like pose, a torso capsule, an arm capsule and a point.
  // Recorded as test properties (--gtest_output=json shows them); nothing is asserted on speed.
  Instance in = fig3_instance({Obstacle::capsule(Vector3(0.6, 0.3, -0.3), Vector3(0.6, 0.3, 0.5), 0.12),
                               Obstacle::capsule(Vector3(0.55, 0.05, 0.1), Vector3(0.65, -0.05, 0.4), 0.06),
                               Obstacle::point(Vector3(0.3, 0.45, 0.35))});
  in.robot = test::irb140(true);
  in.feedback_value = TaskVector::Constant(6, 0.003);
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
    in.rule = rule;
    in.build();
    for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact}) {
      std::vector<double> us;
      for (int k = 0; k < 8; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        const Solution s = run(ipopt, in, f);
        const double t = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
        ASSERT_EQ(s.status, Status::Optimal) << to_string(f) << ": " << s.reason;
        if (k >= 1) us.push_back(t);
      }
      std::sort(us.begin(), us.end());
      RecordProperty(std::string(to_string(f)) + (rule == CapsuleRule::Sound ? "_sound" : "_nearest") + "_median_us",
                     static_cast<int>(us[us.size() / 2]));
    }
  }
}

TEST_F(IpoptTest, StatsCountIpoptCalls) {
  const Instance in = fig3_instance({Obstacle::point(Vector3(0.5, 0.3, 0.2))});
  run(ipopt, in, Formulation::Eq14);
  EXPECT_EQ(ipopt.last_stats().ipopt_calls, 1);
  EXPECT_GT(ipopt.last_stats().iterations, 0);
  run(ipopt, in, Formulation::Exact);
  EXPECT_GE(ipopt.last_stats().ipopt_calls, 0);
  EXPECT_LE(ipopt.last_stats().max_row_excess, 0.0);
}

// --- regressions (tests/data/regression/) ----------------------------------------------------

/// One cycle of `f` with the ipopt backend at a committed scenario, as the file is.
CycleOutput ipopt_cycle(const Scenario& sc, Formulation f, CapsuleRule rule) {
  IpoptSolver ipopt;
  return test::ScenarioCycle(sc, f, rule, ipopt).update();
}

/// The same at the scenario's state with `task` in place of the file's.
CycleOutput ipopt_cycle_at(const Scenario& sc, Formulation f, CapsuleRule rule, const Task* task) {
  IpoptSolver ipopt;
  CycleOptions options;
  options.formulation = f;
  options.capsule_rule = rule;
  options.t_react = sc.t_react;
  options.t_comm = sc.t_comm;
  options.max_obstacles = static_cast<int>(sc.obstacles.size());
  SafetyCycle cycle(sc.robot, options, ipopt);
  CycleInput in;
  in.q = sc.q;
  in.qdot_nom = sc.qdot;
  in.obstacles = sc.obstacles.data();
  in.obstacle_count = static_cast<int>(sc.obstacles.size());
  in.task = task;
  CycleOutput out;
  cycle.update(in, out);
  return out;
}

TEST(IpoptRegression, Eq11WithMoreTaskRowsThanVariablesIsDecidedNotFailed) {
  // tests/data/regression/ipopt_eq11_overdetermined_pose.json: a 6-D pose task on a 4-joint
  // chain gives 6 equalities in x = [δ; q̇] ∈ R⁵, which Ipopt refuses ("not enough degrees of
  // freedom"). x' = J q̇_nom there, so [−x' J] has rank 4, and the equality presolve
  //   - proves the rows inconsistent with the scenario's K ε (Infeasible, as GLPK, native and
  //     NLopt say);
  //   - with K ε = 0 (x_des = the current TCP pose) passes 4 independent rows to Ipopt, whose
  //     answer is then q̇ = δ q̇_nom: eq14's δ (closed form);
  //   - with K ε = 0 and x' moved off the range of J finds that the rows fix x = 0 (rank 5):
  //     Optimal, δ = 0, evaluated without Ipopt.
  const Scenario sc = test::regression_scenario("ipopt_eq11_overdetermined_pose.json");
  ASSERT_TRUE(sc.task.has_value());
  ASSERT_EQ(sc.robot.dof(), 4);
  ASSERT_EQ(sc.task->size(), 6);
  Task at_pose = *sc.task;
  Kinematics kin;
  forward_kinematics(sc.robot, sc.q, kin);
  DesiredPose here;
  here.position = kin.tcp();
  here.orientation = Eigen::Quaterniond(kin.tcp_rotation);
  at_pose.x_des = here;
  Task off_range = at_pose;
  off_range.xdot[0] += 0.1;  // [m/s]; a generic x' is outside the 4-D range of J
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
    SCOPED_TRACE(rule == CapsuleRule::Nearest ? "nearest" : "sound");
    const CycleOutput inconsistent = ipopt_cycle(sc, Formulation::Eq11, rule);
    EXPECT_EQ(inconsistent.status, Status::Infeasible) << inconsistent.reason;
    EXPECT_EQ(inconsistent.delta, 0.0);

    ClosedFormSolver closed_form;
    const CycleOutput ref = test::ScenarioCycle(sc, Formulation::Eq14, rule, closed_form).update();
    ASSERT_EQ(ref.status, Status::Optimal);
    const CycleOutput reduced = ipopt_cycle_at(sc, Formulation::Eq11, rule, &at_pose);
    EXPECT_EQ(reduced.status, Status::Optimal) << reduced.reason;
    EXPECT_NEAR(reduced.delta, ref.delta, 1e-9);

    const CycleOutput fixed = ipopt_cycle_at(sc, Formulation::Eq11, rule, &off_range);
    EXPECT_EQ(fixed.status, Status::Optimal) << fixed.reason;
    EXPECT_NEAR(fixed.delta, 0.0, 1e-12);
    EXPECT_LE(fixed.qdot.norm(), 1e-12);
  }
}

TEST(IpoptRegression, ExactAtAContactKinkIsOptimalNotFailed) {
  // data/reference/scenarios/irb140_contact_forearm.json: a point obstacle on the forearm,
  // where φ → 0 at the edge D → 0 of the pair's domain (a kink): Ipopt ends at its iteration
  // limit beside the minimum, and `exact` used to be Failed. Every evaluated φ bounds the
  // pair's δ from above and φ ≥ 0, so a final point with φ ≤ 1e-10 is an answer: Optimal,
  // δ ≈ 0 (committed reference, native: 4.4e-12).
  const Scenario sc =
      load_scenario(std::string(PATHSAFE_SOURCE_DIR) + "/data/reference/scenarios/irb140_contact_forearm.json");
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
    const CycleOutput out = ipopt_cycle(sc, Formulation::Exact, rule);
    EXPECT_EQ(out.status, Status::Optimal) << out.reason;
    EXPECT_GE(out.delta, 0.0);
    EXPECT_LE(out.delta, 1e-9);
  }
}

TEST(IpoptRegression, ExactAtContactIsOptimalNotInfeasible) {
  // tests/data/regression/exact_contact_rounding.json: a point obstacle touching a link end
  // (distance − ρ = −1.4e-17 m, rounding). δ = 0 satisfies eq. (2) there, so `exact` is
  // Optimal with δ ≈ 0 (solve_exact: 1.5e-14), not a penetration.
  const Scenario sc = test::regression_scenario("exact_contact_rounding.json");
  const CycleOutput out = ipopt_cycle(sc, Formulation::Exact, CapsuleRule::Nearest);
  EXPECT_EQ(out.status, Status::Optimal) << out.reason;
  EXPECT_NEAR(out.delta, 0.0, 1e-9);
}

TEST(IpoptRegression, ExactAtAStillContactPointIgnoresRoundingMotion) {
  // tests/data/regression/exact_contact_rounding_iiwa.json (crossval case 723): a capsule
  // touches a link of the iiwa at a point that does not move (clearance −2.8e-17 m). There
  // φ = N / D is rounding over rounding (N ~ 1e-17 m², D ~ 1e-17 m²), which Ipopt's pair solve
  // took for a minimum, δ = 0. A D within its rounding of 0 is no motion toward the obstacle
  // (as in lib's exact_delta_at): δ is then the limit of φ beside that point, solve_exact's
  // 0.566, to the 1e-5 crossval allows `exact` backends at contact (Ipopt stops 1e-6 above it,
  // where D reaches its rounding).
  const Scenario sc = test::regression_scenario("exact_contact_rounding_iiwa.json");
  const ExactDelta ref = test::solve_exact_at(sc);
  ASSERT_EQ(ref.status, Status::Optimal);
  ASSERT_GT(ref.delta, 0.1) << "the reference no longer moves off the contact: the test checks nothing";
  const CycleOutput out = ipopt_cycle(sc, Formulation::Exact, CapsuleRule::Nearest);
  EXPECT_EQ(out.status, Status::Optimal) << out.reason;
  EXPECT_NEAR(out.delta, ref.delta, 1e-5);
}

}  // namespace
}  // namespace pathsafe

#endif  // PATHSAFE_HAS_IPOPT
