// Eq. (14) solved in closed form, eq. (15): the one-variable LP, the sufficiency of the rows
// for eq. (2), monotonicity where it truly holds, and the cycle end to end with the
// closed-form backend and with fake failing backends (the fail-safe).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <limits>
#include <tuple>
#include <vector>

#include "pathsafe/constraints.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/eq14.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/one_variable_lp.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "pathsafe/solvers/native.hpp"
#include "pathsafe/task.hpp"
#include "support/print.hpp"
#include "support/randomizer.hpp"
#include "support/reference.hpp"
#include "support/robots.hpp"
#include "support/scenario_cycle.hpp"
#include "support/states.hpp"

namespace pathsafe {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Eq. (3) is in m²; at a binding row it holds with equality, up to rounding (~1e-15).
constexpr double kEq3Tolerance = 1e-10;

// --- helpers --------------------------------------------------------------------------

struct Eq14 {
  BrakingTimes tb;
  Kinematics kin;
  ConstraintSet rows;
  PointVelocities v_nom{};
  OneVariableLp::Result result;
};

Eq14 solve(const Robot& robot, const JointVector& q, const JointVector& qdot, const std::vector<Obstacle>& obstacles,
           CapsuleRule rule, double t_react = 0.0, double t_comm = 0.0) {
  Eq14 e;
  e.tb = braking_times(robot, t_react, t_comm);
  forward_kinematics(robot, q, e.kin);
  const int m = static_cast<int>(obstacles.size());
  e.rows.reserve(rows_needed(e.kin.link_count(), m, rule));
  assemble_rows(e.kin, e.tb, obstacles.data(), m, rule, e.rows);
  point_velocities(e.kin, qdot, e.v_nom);
  e.result = solve_eq14(e.rows, e.v_nom);
  return e;
}

Eq14 solve(const test::RandomState& st, CapsuleRule rule) {
  return solve(st.robot, st.q, st.qdot, st.obstacles, rule, st.t_react, st.t_comm);
}

double delta(const test::RandomState& st, CapsuleRule rule) { return solve(st, rule).result.delta; }

// Largest row excess lhs(q̇) − f over all rows at q̇ = δ q̇_nom.
double max_row_excess(const Eq14& e, const JointVector& qdot_nom, double d) {
  PointVelocities v;
  point_velocities(e.kin, d * qdot_nom, v);
  double worst = -kInf;
  for (const ConstraintRow& row : e.rows) worst = std::max(worst, row.lhs(v) - row.f);
  return worst;
}

// --- the one-variable LP, eq. (15) ----------------------------------------------------

// (status, δ, binding row) of a one-variable LP, compared as one.
std::tuple<Status, double, int> outcome(const OneVariableLp::Result& r) { return {r.status, r.delta, r.binding}; }

TEST(OneVariableLp, NoRowsGivesOneByTheBound) {
  const OneVariableLp::Result r = OneVariableLp{}.solve();
  EXPECT_EQ(outcome(r), std::make_tuple(Status::Optimal, 1.0, -1));
}

TEST(OneVariableLp, ZeroCoefficientWithNegativeRightHandSideIsInfeasible) {
  for (double a : {0.0, 1e-12, -1e-12, 5e-13, -0.0}) {
    OneVariableLp lp;
    lp.add(1.0, 0.5, 0);
    lp.add(a, -1e-9, 7);
    const OneVariableLp::Result r = lp.solve();
    EXPECT_EQ(outcome(r), std::make_tuple(Status::Infeasible, 0.0, 7)) << "a = " << a;
  }
}

TEST(OneVariableLp, ZeroCoefficientWithNonNegativeRightHandSideIsIgnored) {
  for (double a : {0.0, 1e-12, -1e-12, 1e-13}) {
    for (double b : {0.0, 1e-30, 2.0}) {
      OneVariableLp lp;
      lp.add(a, b, 3);
      const OneVariableLp::Result r = lp.solve();
      EXPECT_EQ(outcome(r), std::make_tuple(Status::Optimal, 1.0, -1)) << a << " " << b;
    }
  }
  // Just above the threshold the row counts: 2e-12 δ ≤ 1e-12 → δ = 0.5.
  OneVariableLp lp;
  lp.add(2e-12, 1e-12, 4);
  EXPECT_DOUBLE_EQ(lp.solve().delta, 0.5);
  EXPECT_EQ(lp.solve().binding, 4);
}

TEST(OneVariableLp, ContactWithMotionTowardStops) {
  // f = 0 and a > 0: δ = 0 is the answer (Optimal, not a failure).
  OneVariableLp lp;
  lp.add(-1.0, 0.0, 0);  // moving away
  lp.add(0.3, 0.0, 1);   // moving toward, in contact
  lp.add(0.1, 0.5, 2);
  const OneVariableLp::Result r = lp.solve();
  EXPECT_EQ(outcome(r), std::make_tuple(Status::Optimal, 0.0, 1));
}

TEST(OneVariableLp, EveryRowMovingAwayGivesOne) {
  OneVariableLp lp;
  lp.add(-1.0, 0.0, 0);
  lp.add(-0.5, 0.2, 1);
  lp.add(-3.0, 1e-6, 2);
  const OneVariableLp::Result r = lp.solve();
  EXPECT_EQ(outcome(r), std::make_tuple(Status::Optimal, 1.0, -1));
  EXPECT_EQ(lp.lower(), 0.0);  // b/a ≤ 0 for every row
}

TEST(OneVariableLp, ClampsToOne) {
  OneVariableLp lp;
  lp.add(0.5, 1.0, 0);  // δ ≤ 2
  lp.add(1.0, 1.0, 1);  // δ ≤ 1, equal to the bound: the bound is reported
  const OneVariableLp::Result r = lp.solve();
  EXPECT_EQ(outcome(r), std::make_tuple(Status::Optimal, 1.0, -1));
}

TEST(OneVariableLp, LowerAboveUpperIsInfeasible) {
  OneVariableLp lp;
  lp.add(-1.0, -0.5, 0);  // δ ≥ 0.5
  lp.add(1.0, 0.2, 1);    // δ ≤ 0.2
  OneVariableLp::Result r = lp.solve();
  EXPECT_EQ(r.status, Status::Infeasible);
  EXPECT_EQ(r.delta, 0.0);
  EXPECT_EQ(lp.lower(), 0.5);
  EXPECT_EQ(lp.upper(), 0.2);
  // A negative upper bound (a > 0, b < 0) is below the lower bound 0.
  OneVariableLp lp2;
  lp2.add(1.0, -0.1, 5);
  r = lp2.solve();
  EXPECT_EQ(r.status, Status::Infeasible);
  EXPECT_EQ(r.delta, 0.0);
  // δ ≥ 1.5 is above the bound 1.
  OneVariableLp lp3;
  lp3.add(-1.0, -1.5, 0);
  EXPECT_EQ(lp3.solve().status, Status::Infeasible);
  // lower = upper is feasible.
  OneVariableLp lp4;
  lp4.add(-1.0, -0.25, 0);
  lp4.add(4.0, 1.0, 1);
  EXPECT_EQ(lp4.solve().status, Status::Optimal);
  EXPECT_EQ(lp4.solve().delta, 0.25);
}

TEST(OneVariableLp, RoundingSizedViolationsAtContactHold) {
  // At contact f = 0, and a feedback term of rounding size leaves b ≈ −1e-15: every LP
  // solver's feasibility tolerance calls that δ = 0, not infeasible (kRowSlack).
  OneVariableLp zero_row;
  zero_row.add(0.0, -1e-15, 3);  // a ≈ 0: a rounding-size violation holds
  zero_row.add(2.0, 1.0, 4);
  EXPECT_EQ(zero_row.solve().status, Status::Optimal);
  EXPECT_EQ(zero_row.solve().delta, 0.5);
  OneVariableLp negative_upper;
  negative_upper.add(0.5, -1e-15, 5);  // δ ≤ −2e-15: δ = 0 violates it by 1e-15 m²
  const OneVariableLp::Result r = negative_upper.solve();
  EXPECT_EQ(outcome(r), std::make_tuple(Status::Optimal, 0.0, 5));
  EXPECT_LE(0.5 * r.delta - (-1e-15), kRowSlack);
  // Beyond the slack, both stay infeasible.
  OneVariableLp far;
  far.add(0.5, -1e-11, 5);
  EXPECT_EQ(far.solve().status, Status::Infeasible);
  OneVariableLp far_zero;
  far_zero.add(0.0, -1e-11, 5);
  EXPECT_EQ(far_zero.solve().status, Status::Infeasible);
  // Never above the bound δ ≤ 1, whatever the slack: δ ≥ 1 + 1e-15 is infeasible.
  OneVariableLp above;
  above.add(-1.0, -(1.0 + 1e-15), 0);
  EXPECT_EQ(above.solve().status, Status::Infeasible);
  // Lower above upper by a rounding amount: δ = lower, the upper row off by ≤ kRowSlack.
  OneVariableLp crossed;
  crossed.add(-1.0, -0.25, 0);           // δ ≥ 0.25
  crossed.add(4.0, 1.0 - 1e-14, 1);      // δ ≤ 0.25 − 2.5e-15
  const OneVariableLp::Result c = crossed.solve();
  EXPECT_EQ(c.status, Status::Optimal);
  EXPECT_EQ(c.delta, 0.25);
  // A convex row (eq. 12 `sound`) gets the same slack through the slope bound L of its upper
  // end, g(upper + Δ) ≤ L Δ; an interval without one (L = HUGE_VAL) gets none.
  OneVariableLp convex;
  convex.add(-1.0, -0.25, 0);
  convex.add(RowInterval{false, 0.0, 0.25 - 1e-15, 1.0}, 1);
  EXPECT_EQ(convex.solve().status, Status::Optimal);
  EXPECT_EQ(convex.solve().delta, 0.25);
  OneVariableLp no_slope;
  no_slope.add(-1.0, -0.25, 0);
  no_slope.add(RowInterval{false, 0.0, 0.25 - 1e-15}, 1);
  EXPECT_EQ(no_slope.solve().status, Status::Infeasible);
}

TEST(ConvexRow, MinimumWithinRoundingIsThatOnePoint) {
  // g(δ) = β + ‖δ p + r‖ with p = (1, 0, 0), r = (−0.5, 0, 0): min g = β at δ = 0.5, where the link
  // point stands still (seen at contact under eq. 12 `sound` by the cross-validation;
  // tests/data/regression/eq12_sound_contact_point.json). Within kRowSlack of 0 it holds at that
  // point; beyond, the row is empty.
  const Vector3 p(1.0, 0.0, 0.0), r(-0.5, 0.0, 0.0);
  const RowInterval at = convex_row_interval(0.0, 0.5 * kRowSlack, 1.0, p, r);
  ASSERT_FALSE(at.empty);
  EXPECT_NEAR(at.lower, 0.5, 1e-9);
  EXPECT_EQ(at.lower, at.upper);
  EXPECT_EQ(at.upper_slope, 1.0);  // α + c ‖p‖
  EXPECT_LE(0.5 * kRowSlack + (at.upper * p + r).norm(), kRowSlack);
  EXPECT_TRUE(convex_row_interval(0.0, 2.0 * kRowSlack, 1.0, p, r).empty);
  // Exactly feasible at the minimum: the usual interval around it, ends found by bisection.
  const RowInterval around = convex_row_interval(0.0, -0.1, 1.0, p, r);
  ASSERT_FALSE(around.empty);
  EXPECT_NEAR(around.lower, 0.4, 1e-12);
  EXPECT_NEAR(around.upper, 0.6, 1e-12);
}

TEST(OneVariableLp, Eq12SoundAtAStandingContactPointIsFeasible) {
  // tests/data/regression/eq12_sound_contact_point.json (found by the cross-validation): an
  // IRB 140 link 6 mm into a capsule, K ε pulling it out. Under `sound` the rows hold only near
  // δ ≈ 4.2e-5, where the link point stands still: the norm term's row has min g ≈ rounding, and
  // its upper end meets another row's lower end to rounding. GLPK's ℓ1 program (sufficient, so
  // smaller) is feasible there; closed form used to say infeasible.
  const Scenario sc = test::regression_scenario("eq12_sound_contact_point.json");
  ASSERT_TRUE(sc.task.has_value());
  ClosedFormSolver solver;
  const CycleOutput out = test::ScenarioCycle(sc, Formulation::Eq12, CapsuleRule::Sound, solver).update();
  ASSERT_EQ(out.status, Status::Optimal) << out.reason;
  EXPECT_GT(out.delta, 0.0);
  EXPECT_LT(out.delta, 1e-4);
  EXPECT_LT(out.min_clearance, 0.0) << "the state no longer penetrates: the test checks nothing";
}

TEST(OneVariableLp, NanFails) {
  const double nan = std::nan("");
  for (int which = 0; which < 3; ++which) {
    OneVariableLp lp;
    lp.add(1.0, 0.5, 0);
    if (which == 0) lp.add(nan, 1.0, 1);
    if (which == 1) lp.add(1.0, nan, 1);
    if (which == 2) lp.add(nan, nan, 1);
    lp.add(1e-13, -1.0, 2);  // also infeasible: NaN still wins, nothing can be trusted
    const OneVariableLp::Result r = lp.solve();
    EXPECT_EQ(r.status, Status::Failed) << which;
    EXPECT_EQ(r.delta, 0.0) << which;
  }
}

TEST(OneVariableLp, BindingIndexIsTheRowWithTheSmallestRatio) {
  OneVariableLp lp;
  lp.add(1.0, 0.9, 10);
  lp.add(2.0, 0.8, 11);  // 0.4: binding
  lp.add(0.0, 0.1, 12);
  lp.add(-1.0, 0.1, 13);
  lp.add(4.0, 2.0, 14);
  const OneVariableLp::Result r = lp.solve();
  EXPECT_EQ(r.status, Status::Optimal);
  EXPECT_DOUBLE_EQ(r.delta, 0.4);
  EXPECT_EQ(r.binding, 11);
}

// --- solve_eq14 against eq. (15) written out ----------------------------------------------

TEST(Eq14, MatchesEq15OnRandomStates) {
  const int count = test::test_count(300);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Eq14.MatchesEq15OnRandomStates", c);
    test::StateOptions options = test::alternating_robots(c);
    options.min_clearance = -kInf;
    options.min_gap = -0.05;
    const test::RandomState st = test::random_state(rnd, options);
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      const Eq14 e = solve(st, rule);
      // δ_i = f_i / (t_b E_i q̇) when E_i q̇ > 0, else 1; δ = min δ_i (eq. 15; b = f ≥ 0).
      double expected = 1.0;
      int binding = -1;
      for (int k = 0; k < e.rows.size(); ++k) {
        const double a = e.rows[k].lhs(e.v_nom);
        if (a > 1e-12 && e.rows[k].f / a < expected) expected = e.rows[k].f / a, binding = k;
      }
      ASSERT_EQ(e.result.status, Status::Optimal) << st.describe(rnd);
      EXPECT_EQ(e.result.delta, expected) << st.describe(rnd);
      EXPECT_EQ(e.result.binding, binding) << st.describe(rnd);
    }
  }
}

// --- sufficiency: if every row holds, eq. (2) holds at every s against every point --------

// Checks eq. (3) at q̇ = δ q̇_nom on every link at `s_samples` + 1 values of s against every
// obstacle: point obstacles directly; capsules by the closed-form minimum over the solid
// (reference.hpp) at every s and by direct surface samples at every 10th s; and through
// exact_criterion_margin. Reports the worst violation with the state as a scenario file.
void expect_eq2_holds(const test::RandomState& st, double d, const test::Randomizer& rnd, int s_samples = 200) {
  const BrakingTimes tb = braking_times(st.robot, st.t_react, st.t_comm);
  const JointVector qdot = d * st.qdot;
  std::vector<std::vector<Vector3>> surfaces;
  for (const Obstacle& o : st.obstacles) surfaces.push_back(test::obstacle_surface_points(o, 9, 40));
  double worst = kInf;
  std::string where;
  for (int i = 1; i <= st.kin.link_count(); ++i) {
    const Vector3& r_a = st.kin.point[i - 1];
    const Vector3& r_b = st.kin.point[i];
    for (int k = 0; k <= s_samples; ++k) {
      const double s = double(k) / s_samples;
      const Vector3 r_s = r_a + s * (r_b - r_a);
      PointJacobian J;
      point_jacobian(st.kin, i, r_s, J);  // v_s from the Jacobian, not from eq. (1)
      const Vector3 v_s = J * qdot;
      for (size_t o = 0; o < st.obstacles.size(); ++o) {
        const Obstacle& obs = st.obstacles[o];
        double value = obs.is_point() ? test::eq3_value(obs.c0, r_s, v_s, tb.link[i])
                                      : test::eq3_min_over_obstacle(obs, r_s, v_s, tb.link[i]);
        if (!obs.is_point() && k % 10 == 0) {
          for (const Vector3& p : surfaces[o]) value = std::min(value, test::eq3_value(p, r_s, v_s, tb.link[i]));
        }
        if (value < worst) {
          worst = value;
          where = "link " + std::to_string(i) + " s " + std::to_string(s) + " obstacle " + std::to_string(o);
        }
      }
    }
  }
  EXPECT_GE(worst, -kEq3Tolerance) << "eq. (3) violated at δ = " << d << ", " << where << "\n" << st.describe(rnd);
  PointVelocities v;
  point_velocities(st.kin, qdot, v);
  const ExactMargin margin =
      exact_criterion_margin(st.kin, v, tb, st.obstacles.data(), static_cast<int>(st.obstacles.size()));
  EXPECT_GE(margin.margin, -1e-9) << "exact criterion violated at δ = " << d << " link " << margin.link
                                  << " obstacle " << margin.obstacle << " s " << margin.s << "\n"
                                  << st.describe(rnd);
}

struct SufficiencyCase {
  const char* name;
  bool irb140;
  double capsule_probability;
  CapsuleRule rule;
};

void PrintTo(const SufficiencyCase& c, std::ostream* os) { *os << c.name; }

class Sufficiency : public ::testing::TestWithParam<SufficiencyCase> {};

TEST_P(Sufficiency, RowsImplyEq2EverywhereAndAreTight) {
  const SufficiencyCase& param = GetParam();
  const int count = test::test_count(250);
  int binding = 0, interior = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd(std::string("Eq14.Sufficiency.") + param.name, c);
    test::StateOptions options;
    options.irb140 = param.irb140;
    options.capsule_probability = param.capsule_probability;
    options.random_delays = c % 3 == 0;
    options.qdot_max = 2.5;
    const test::RandomState st = test::random_state(rnd, options);
    if (st.obstacles.empty()) continue;
    const Eq14 e = solve(st, param.rule);
    ASSERT_EQ(e.result.status, Status::Optimal) << st.describe(rnd);
    const double d = e.result.delta;
    ASSERT_GE(d, 0.0);
    ASSERT_LE(d, 1.0);
    expect_eq2_holds(st, d, rnd);
    EXPECT_LE(max_row_excess(e, st.qdot, d), 1e-12) << st.describe(rnd);
    if (d < 1.0) {
      ++binding;
      interior += d > 0.0;
      // Reverse: a little faster than δ and the binding row is violated.
      const double above = std::min(1.0, d * (1 + 1e-6) + 1e-9);
      EXPECT_GT(max_row_excess(e, st.qdot, above), 0.0) << "δ = " << d << " is not tight\n" << st.describe(rnd);
      ASSERT_GE(e.result.binding, 0);
      const ConstraintRow& row = e.rows[e.result.binding];
      EXPECT_NEAR(row.lhs(e.v_nom) * d, row.f, 1e-12 * (1 + row.f)) << st.describe(rnd);
    }
    if (::testing::Test::HasFailure()) return;  // one printed case is enough
  }
  // Not vacuous: most states are constrained.
  if (count >= 50) {  // not vacuous
    EXPECT_GT(binding, count / 3) << "too few states with δ < 1";
  }
  if (count >= 50) {  // not vacuous
    EXPECT_GT(interior, count / 4) << "too few states with 0 < δ < 1";
  }
}

INSTANTIATE_TEST_SUITE_P(Eq14, Sufficiency,
                         ::testing::Values(SufficiencyCase{"Irb140Points", true, 0.0, CapsuleRule::Nearest},
                                           SufficiencyCase{"RandomChainPoints", false, 0.0, CapsuleRule::Nearest},
                                           SufficiencyCase{"Irb140CapsulesSound", true, 0.7, CapsuleRule::Sound},
                                           SufficiencyCase{"RandomChainCapsulesSound", false, 0.7, CapsuleRule::Sound}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Eq14, SoundRowsStopAtContactWithACapsule) {
  // A moving link inside a capsule: f = 0, and the sound rows admit only δ = 0 (eq. 2 is
  // violated for any motion of a point inside the solid).
  test::Randomizer rnd("Eq14.SoundRowsStopAtContactWithACapsule", 0);
  const Robot robot = test::irb140_table1();
  const JointVector q = test::fig3_q(), qdot = test::fig3_qdot();
  Kinematics kin;
  forward_kinematics(robot, q, kin);
  const Vector3 mid = 0.5 * (kin.point[1] + kin.point[2]);  // on the upper arm
  const std::vector<Obstacle> obstacles{Obstacle::capsule(mid + Vector3(0, 0, 0.02), mid + Vector3(0, 0, 0.3), 0.05)};
  const Eq14 e = solve(robot, q, qdot, obstacles, CapsuleRule::Sound);
  EXPECT_EQ(e.result.status, Status::Optimal);
  EXPECT_EQ(e.result.delta, 0.0);
  EXPECT_LT(e.rows.clearance.min_clearance, 0.0);
}

// --- monotonicity where it truly holds ----------------------------------------------------

TEST(Eq14, AddingAnObstacleNeverRaisesDelta) {
  const int count = test::test_count(300);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Eq14.AddingAnObstacleNeverRaisesDelta", c);
    test::StateOptions options = test::alternating_robots(c);
    options.min_obstacles = 2;
    options.max_obstacles = 5;
    const test::RandomState st = test::random_state(rnd, options);
    test::RandomState fewer = st;
    fewer.obstacles.erase(fewer.obstacles.begin() + rnd.integer(0, static_cast<int>(st.obstacles.size()) - 1));
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      EXPECT_LE(delta(st, rule), delta(fewer, rule)) << st.describe(rnd);
    }
  }
}

TEST(Eq14, LongerBrakingTimeNeverRaisesDelta) {
  const int count = test::test_count(300);
  int lowered = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Eq14.LongerBrakingTimeNeverRaisesDelta", c);
    const test::RandomState st = test::random_state(rnd, test::alternating_robots(c, true));
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      const double base = delta(st, rule);
      // One joint brakes more slowly.
      test::RandomState slower = st;
      slower.robot.joints[static_cast<size_t>(rnd.integer(0, st.robot.dof() - 1))].braking_time += rnd.uniform(0.0, 0.3);
      const double d1 = delta(slower, rule);
      EXPECT_LE(d1, base) << st.describe(rnd);
      // Larger reaction time or communication delay.
      test::RandomState delayed = st;
      (rnd.chance(0.5) ? delayed.t_react : delayed.t_comm) += rnd.uniform(0.0, 0.2);
      const double d2 = delta(delayed, rule);
      EXPECT_LE(d2, base) << st.describe(rnd);
      lowered += (d1 < base) + (d2 < base);
    }
  }
  if (count >= 50) {  // not vacuous
    EXPECT_GT(lowered, count / 2);
  }
}

TEST(Eq14, ScalingNominalVelocityDividesDelta) {
  // Every row is linear (or positively homogeneous, the norm term) in q̇: δ(k q̇) = δ(q̇)/k
  // whenever δ(q̇) < 1, and δ(k q̇) ≥ 1/k otherwise.
  const int count = test::test_count(300);
  int checked = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Eq14.ScalingNominalVelocityDividesDelta", c);
    const test::RandomState st = test::random_state(rnd, test::alternating_robots(c));
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      const double base = delta(st, rule);
      for (double k : {2.0, 1.7, 3.3, 10.0}) {
        test::RandomState faster = st;
        faster.qdot *= k;
        const double scaled = delta(faster, rule);
        if (base < 1.0) {
          EXPECT_NEAR(scaled, base / k, 1e-12 * base / k) << "k = " << k << "\n" << st.describe(rnd);
          ++checked;
        } else {
          EXPECT_GE(scaled, 1.0 / k * (1 - 1e-12)) << "k = " << k << "\n" << st.describe(rnd);
        }
      }
    }
  }
  if (count >= 50) {  // not vacuous
    EXPECT_GT(checked, count);
  }
}

TEST(Eq14, MovingAnObstacleCloserCanRaiseDelta) {
  // NOT a property: δ of eq. (14) is not monotone in the distance. The rows weigh the
  // obstacle's position through the levers (r_obst − r_a) and (r_obst − r_b) against the
  // link ends' velocities, so moving the obstacle toward the link can turn it out of the
  // direction of motion and raise δ although the clearance drops. Do not add "moving an
  // obstacle closer never raises δ" as an invariant of these rows.
  //
  // Constructed: one link of 1 m along x turning about z at 1 rad/s (tip velocity +y),
  // t_b = 0.5 s, so only the s = 1 row counts: t_b (p − r_a)ᵀ v_b = 0.5 p_y ≤ f. An obstacle
  // at (1.05, 0.35, 0) — ahead of the tip's motion, clearance √0.125 = 0.354 m — allows
  // δ = 0.125 / 0.175 = 5/7; moved to (1.25, 0.1, 0) — beyond the tip, clearance
  // √0.0725 = 0.269 m, closer — it allows 0.0725 / 0.05 = 1.45, i.e. δ = 1.
  Robot robot;
  DhJoint joint;
  joint.a = 1.0;
  joint.braking_time = 0.5;
  robot.joints.push_back(joint);
  const JointVector q = JointVector::Zero(1), qdot = JointVector::Constant(1, 1.0);
  const Eq14 ahead = solve(robot, q, qdot, {Obstacle::point(Vector3(1.05, 0.35, 0))}, CapsuleRule::Nearest);
  const Eq14 beyond = solve(robot, q, qdot, {Obstacle::point(Vector3(1.25, 0.1, 0))}, CapsuleRule::Nearest);
  EXPECT_NEAR(ahead.rows.clearance.min_clearance, std::sqrt(0.125), 1e-15);
  EXPECT_NEAR(beyond.rows.clearance.min_clearance, std::sqrt(0.0725), 1e-15);
  EXPECT_NEAR(ahead.result.delta, 5.0 / 7.0, 1e-12);
  EXPECT_EQ(beyond.result.delta, 1.0);

  // And found by seeded search on the IRB 140: an obstacle moved straight toward its
  // nearest link point (clearance drops) that raises δ.
  const int count = std::max(3000, test::test_count(3000));  // a search budget: never lowered
  bool found = false;
  for (int c = 0; c < count && !found; ++c) {
    test::Randomizer rnd("Eq14.MovingAnObstacleCloserCanRaiseDelta", c);
    test::StateOptions options;
    options.irb140 = true;
    options.tool_probability = 0.0;
    options.capsule_probability = 0.0;
    options.min_obstacles = options.max_obstacles = 1;
    options.min_gap = 0.05;
    options.max_gap = 0.4;
    options.min_clearance = 0.01;
    const test::RandomState st = test::random_state(rnd, options);
    if (st.obstacles.empty()) continue;
    const Eq14 before = solve(st, CapsuleRule::Nearest);
    const int link = before.rows.clearance.link;
    const Vector3 &r_a = st.kin.point[link - 1], &r_b = st.kin.point[link];
    const double s = link_obstacle_geometry(r_a, r_b, st.obstacles[0]).s;
    const Vector3 nearest = r_a + s * (r_b - r_a);
    for (double lambda : {0.2, 0.4, 0.6, 0.8}) {
      test::RandomState closer = st;
      closer.obstacles[0] = Obstacle::point(st.obstacles[0].c0 + lambda * (nearest - st.obstacles[0].c0));
      const Eq14 after = solve(closer, CapsuleRule::Nearest);
      const double c0 = before.rows.clearance.min_clearance, c1 = after.rows.clearance.min_clearance;
      if (c1 < c0 - 1e-3 && after.result.delta > before.result.delta + 1e-2) {
        found = true;
        std::printf("[ info ] moving the obstacle closer raised delta from %.6f to %.6f (clearance %.4f m -> %.4f m)\n"
                    "before: %safter: %s",
                    before.result.delta, after.result.delta, c0, c1, st.describe(rnd).c_str(),
                    closer.describe(rnd).c_str());
        break;
      }
    }
  }
  EXPECT_TRUE(found) << "no case found where moving an obstacle closer raises δ";
}

// --- the cycle end to end with the closed-form backend ---------------------------------

struct CycleFixture {
  Robot robot = test::irb140_table1();
  ClosedFormSolver solver;
  CycleOptions options;
  CycleInput in;
  CycleOutput out;
  std::vector<Obstacle> obstacles;

  explicit CycleFixture(CapsuleRule rule = CapsuleRule::Nearest) {
    options.capsule_rule = rule;
    in.q = test::fig3_q();
    in.qdot_nom = test::fig3_qdot();
    out.qdot = JointVector::Constant(6, 42.0);  // garbage that every update must overwrite
    out.delta = 0.5;
  }
  void run(SafetyCycle& cycle) {
    in.obstacles = obstacles.data();
    in.obstacle_count = static_cast<int>(obstacles.size());
    cycle.update(in, out);
  }
  // The last output is `status` with δ = 0 and q̇ = 0.
  void expect_stop(Status status) const {
    EXPECT_EQ(out.status, status);
    EXPECT_EQ(out.delta, 0.0);
    EXPECT_EQ(out.qdot, JointVector::Zero(6));
  }
};

TEST(Eq14Cycle, FreeSpaceRunsAtFullSpeed) {
  CycleFixture fx;
  fx.obstacles = {Obstacle::point(Vector3(10, 10, 10)), Obstacle::capsule(Vector3(-8, 0, 0), Vector3(-8, 0, 2), 0.2)};
  SafetyCycle cycle(fx.robot, fx.options, fx.solver);
  fx.run(cycle);
  EXPECT_EQ(fx.out.status, Status::Optimal);
  EXPECT_EQ(fx.out.delta, 1.0);
  EXPECT_EQ(fx.out.binding_row, -1);
  EXPECT_EQ(fx.out.binding_link, 0);
  EXPECT_EQ(fx.out.binding_obstacle, -1);
  EXPECT_EQ(fx.out.qdot, fx.in.qdot_nom);
  EXPECT_STREQ(fx.out.reason, "");
  double expected = kInf;
  for (const Obstacle& o : fx.obstacles) expected = std::min(expected, test::chain_clearance(cycle.kinematics(), o));
  EXPECT_NEAR(fx.out.min_clearance, expected, 1e-9);
  EXPECT_GE(fx.out.cycle_time_us, 0.0);
}

TEST(Eq14Cycle, NoObstaclesRunsAtFullSpeedWithInfiniteClearance) {
  CycleFixture fx;
  SafetyCycle cycle(fx.robot, fx.options, fx.solver);
  fx.run(cycle);
  EXPECT_EQ(fx.out.status, Status::Optimal);
  EXPECT_EQ(fx.out.delta, 1.0);
  EXPECT_EQ(fx.out.binding_row, -1);
  EXPECT_EQ(fx.out.min_clearance, kInf);
  EXPECT_EQ(fx.out.qdot, fx.in.qdot_nom);
  EXPECT_EQ(cycle.rows().size(), 0);
}

TEST(Eq14Cycle, PointObstacleInContactWithAMovingLinkStops) {
  // The obstacle sits exactly at o_3, the start of the forearm (link 4), and the forearm
  // slides along its own axis into it: f = 0 with a > 0 → δ = 0, status Optimal.
  CycleFixture fx;
  Kinematics kin;
  forward_kinematics(fx.robot, fx.in.q, kin);
  PointVelocities v;
  point_velocities(kin, fx.in.qdot_nom, v);
  if ((kin.point[4] - kin.point[3]).dot(v[3]) > 0) fx.in.qdot_nom = -fx.in.qdot_nom;
  point_velocities(kin, fx.in.qdot_nom, v);
  ASSERT_LT((kin.point[4] - kin.point[3]).dot(v[3]), -1e-3);
  fx.obstacles = {Obstacle::point(Vector3(5, 5, 5)), Obstacle::point(kin.point[3])};
  SafetyCycle cycle(fx.robot, fx.options, fx.solver);
  fx.run(cycle);
  fx.expect_stop(Status::Optimal);
  EXPECT_EQ(fx.out.min_clearance, 0.0);
  ASSERT_GE(fx.out.binding_row, 0);
  const ConstraintRow& row = cycle.rows()[fx.out.binding_row];
  EXPECT_EQ(row.f, 0.0);
  EXPECT_GT(row.lhs(cycle.nominal_point_velocities()), 0.0);
  EXPECT_EQ(fx.out.binding_obstacle, 1);
  EXPECT_EQ(fx.out.binding_link, row.link);
}

TEST(Eq14Cycle, PenetratingCapsuleStopsUnderBothRules) {
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
    CycleFixture fx(rule);
    Kinematics kin;
    forward_kinematics(fx.robot, fx.in.q, kin);
    const Vector3 mid = 0.5 * (kin.point[1] + kin.point[2]);
    fx.obstacles = {Obstacle::capsule(mid - Vector3(0, 0, 0.2), mid + Vector3(0, 0.01, 0.2), 0.04)};
    SafetyCycle cycle(fx.robot, fx.options, fx.solver);
    fx.run(cycle);
    fx.expect_stop(Status::Optimal);
    EXPECT_LT(fx.out.min_clearance, 0.0);
    EXPECT_EQ(fx.out.binding_obstacle, 0);
  }
}

TEST(Eq14Cycle, OutputIsDeltaTimesNominalAndBindingRowSetsDelta) {
  const int count = test::test_count(300);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Eq14Cycle.OutputIsDeltaTimesNominalAndBindingRowSetsDelta", c);
    const test::RandomState st = test::random_state(rnd, test::alternating_robots(c, true));
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      ClosedFormSolver solver;
      CycleOptions cycle_options;
      cycle_options.capsule_rule = rule;
      cycle_options.t_react = st.t_react;
      cycle_options.t_comm = st.t_comm;
      SafetyCycle cycle(st.robot, cycle_options, solver);
      const CycleInput in = st.cycle_input();
      CycleOutput out;
      cycle.update(in, out);
      const Eq14 e = solve(st, rule);
      ASSERT_EQ(out.status, Status::Optimal) << st.describe(rnd);
      EXPECT_EQ(out.delta, e.result.delta) << st.describe(rnd);
      EXPECT_EQ(out.qdot, out.delta * st.qdot) << st.describe(rnd);
      EXPECT_EQ(out.binding_row, e.result.binding) << st.describe(rnd);
      EXPECT_NEAR(out.min_clearance, e.rows.clearance.min_clearance, 0.0);
      EXPECT_LE(out.max_row_violation, 1e-12);
      if (out.delta < 1.0) {
        ASSERT_GE(out.binding_row, 0) << st.describe(rnd);
        const ConstraintRow& row = cycle.rows()[out.binding_row];
        EXPECT_EQ(out.binding_link, row.link);
        EXPECT_EQ(out.binding_obstacle, row.obstacle);
        EXPECT_NEAR(row.f / row.lhs(cycle.nominal_point_velocities()), out.delta, 1e-15) << st.describe(rnd);
        // and no other row allows less
        for (const ConstraintRow& other : cycle.rows()) {
          const double a = other.lhs(cycle.nominal_point_velocities());
          if (a > 1e-12) {
            EXPECT_GE(other.f / a, out.delta) << st.describe(rnd);
          }
        }
      } else {
        EXPECT_EQ(out.binding_row, -1);
        EXPECT_EQ(out.binding_link, 0);
        EXPECT_EQ(out.binding_obstacle, -1);
      }
    }
  }
}

// A backend declaring that it reads the rows: the cycle then stores them at each update.
template <class Backend>
class RowReading final : public Solver {
 public:
  std::string_view name() const noexcept override { return "reading rows"; }
  bool supports(Formulation f, CapsuleRule rule) const noexcept override { return inner_.supports(f, rule); }
  void prepare(const Robot& robot, int max_rows) override { inner_.prepare(robot, max_rows); }
  void solve(const Problem& problem, Solution& out) noexcept override { inner_.solve(problem, out); }

 private:
  Backend inner_;
};

// A backend that solves from the rows on the formulation's line (closed-form: eq14, and eq12
// under `nearest`; native: eq11 under `nearest` too; Solver::reads_rows) gets them without the
// rows being stored when the line exists (eq12, eq11: J square and regular); rows() then
// assembles them on request. Both are the rows of the update, even after the caller has reused
// its obstacle storage, and every output is the one of a cycle that stores its rows.
TEST(CycleOnALine, RowsOnRequestAreTheRowsOfTheUpdate) {
  const int count = test::test_count(150);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("CycleOnALine.RowsOnRequestAreTheRowsOfTheUpdate", c);
    const test::RandomState st = test::random_state(rnd, test::alternating_robots(c, true));
    const int variant = c % 3;  // the input list, per-link lists from link radii, or from human motion
    // eq12's task: x' = J q̇_nom and a desired pose 1 cm off (J singular or not square on some chains).
    Task task;
    task.K = TaskVector::Constant(6, 5.0);
    task.x_des = DesiredPose{st.kin.tcp() + Vector3(0.01, 0.0, 0.0), Eigen::Quaterniond(st.kin.tcp_rotation)};
    TaskJacobian J;
    task_jacobian(st.kin, false, J);
    task.xdot = J * st.qdot;
    for (Formulation formulation : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11})
      for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
        Robot robot = st.robot;
        if (variant == 1) robot.link_radius.assign(static_cast<size_t>(robot.link_count()), 0.03);
        CycleOptions options;
        options.formulation = formulation;
        options.capsule_rule = rule;
        options.t_react = st.t_react;
        options.t_comm = st.t_comm;
        if (variant == 2) options.human_motion.model = HumanMotion::WorstCase;
        const bool eq11 = formulation == Formulation::Eq11;  // native's; closed-form has no eq11
        ClosedFormSolver closed_form;
        RowReading<ClosedFormSolver> closed_form_storing;
        NativeSolver native;
        RowReading<NativeSolver> native_storing;
        Solver& values_only = eq11 ? static_cast<Solver&>(native) : closed_form;
        Solver& storing = eq11 ? static_cast<Solver&>(native_storing) : closed_form_storing;
        ASSERT_EQ(values_only.reads_rows(formulation, rule),
                  formulation != Formulation::Eq14 && rule == CapsuleRule::Sound);
        ASSERT_TRUE(storing.reads_rows(formulation, rule));
        SafetyCycle lazy(robot, options, values_only), stored(robot, options, storing);
        std::vector<Obstacle> obstacles = st.obstacles;
        CycleInput in = st.cycle_input();
        in.obstacles = obstacles.data();
        if (formulation != Formulation::Eq14) in.task = &task;
        CycleOutput a, b;
        lazy.update(in, a);
        stored.update(in, b);
        for (Obstacle& o : obstacles) o.c0.x() += 1.0, o.c1.x() += 1.0;  // the caller reuses its storage
        const std::string where = st.describe(rnd) + " " + std::string(to_string(formulation)) +
                                  (variant == 1 ? " link radii" : variant == 2 ? " worst-case" : "");
        ASSERT_EQ(a.status, b.status) << where;
        EXPECT_EQ(a.delta, b.delta) << where;
        EXPECT_EQ(a.qdot, b.qdot) << where;
        EXPECT_EQ(a.binding_row, b.binding_row) << where;
        EXPECT_EQ(a.binding_link, b.binding_link) << where;
        EXPECT_EQ(a.binding_obstacle, b.binding_obstacle) << where;
        // eq12's and eq11's stored rows are re-checked at q̇ itself, their line rows as δ a − b:
        // equal to rounding.
        EXPECT_NEAR(a.max_row_violation, b.max_row_violation, formulation != Formulation::Eq14 ? 1e-12 : 0.0) << where;
        EXPECT_EQ(a.min_clearance, b.min_clearance) << where;
        EXPECT_EQ(a.row_clearance, b.row_clearance) << where;
        const ConstraintSet &x = lazy.rows(), &y = stored.rows();
        ASSERT_EQ(x.size(), y.size()) << where;
        EXPECT_EQ(x.clearance.min_clearance, y.clearance.min_clearance) << where;
        for (int k = 0; k < x.size(); ++k) {
          EXPECT_EQ(x[k].link, y[k].link) << "row " << k << where;
          EXPECT_EQ(x[k].obstacle, y[k].obstacle) << "row " << k << where;
          EXPECT_EQ(x[k].kind, y[k].kind) << "row " << k << where;
          EXPECT_EQ(x[k].corner, y[k].corner) << "row " << k << where;
          EXPECT_EQ(x[k].g_a, y[k].g_a) << "row " << k << where;
          EXPECT_EQ(x[k].g_b, y[k].g_b) << "row " << k << where;
          EXPECT_EQ(x[k].cone_weight, y[k].cone_weight) << "row " << k << where;
          EXPECT_EQ(x[k].f, y[k].f) << "row " << k << where;
        }
        if (a.binding_row >= 0) {
          EXPECT_EQ(x[a.binding_row].link, a.binding_link) << where;
          EXPECT_EQ(x[a.binding_row].obstacle, a.binding_obstacle) << where;
        }
      }
  }
}

// A backend that reads no rows but answers without its line (here eq12 on the 7-joint iiwa,
// whose 6 × 7 J has no eq. 12 line: q̇ = J⁺(x' + K ε) at δ = 1) is re-checked against the rows
// themselves, assembled for the check: the answer drives a link into an obstacle and is a stop.
class LineIgnoringBackend final : public Solver {
 public:
  std::string_view name() const noexcept override { return "ignores its line"; }
  bool supports(Formulation, CapsuleRule) const noexcept override { return true; }
  bool reads_rows(Formulation, CapsuleRule) const noexcept override { return false; }
  void solve(const Problem& problem, Solution& out) noexcept override {
    const Eigen::MatrixXd J = *problem.J;
    const Eigen::VectorXd target = *problem.xdot + *problem.feedback;
    out.qdot = J.completeOrthogonalDecomposition().solve(target);
    out.delta = 1.0;
    out.status = Status::Optimal;
  }
};

TEST(CycleOnALine, AnAnswerWithoutItsLineIsCheckedAgainstTheRows) {
  const double tb[7] = {0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3};
  const Robot robot = test::iiwa_dh("iiwa", tb, false);
  CycleOptions options;
  options.formulation = Formulation::Eq12;
  LineIgnoringBackend backend;
  SafetyCycle cycle(robot, options, backend);
  CycleInput in;
  in.q = test::joints_deg({10, 30, 0, -60, 0, 40, 0});
  in.qdot_nom = JointVector::Zero(7);
  Kinematics kin;
  forward_kinematics(robot, in.q, kin);
  TaskJacobian J;
  task_jacobian(kin, false, J);
  Task task;
  task.xdot = TaskVector::Zero(6);
  task.xdot.head(3) = Vector3(0.0, 0.0, -1.0);  // the flange down at 1 m/s, onto the obstacle below it
  task.K = TaskVector::Zero(6);
  in.task = &task;
  const std::vector<Obstacle> obstacles{Obstacle::point(kin.tcp() + Vector3(0.0, 0.0, -0.05))};
  in.obstacles = obstacles.data();
  in.obstacle_count = 1;
  CycleOutput out;
  cycle.update(in, out);
  EXPECT_EQ(out.status, Status::Failed) << out.reason;
  EXPECT_EQ(out.delta, 0.0);
  EXPECT_GT(out.max_row_violation, 1e-3);
  EXPECT_GT(cycle.rows().size(), 0);
}

TEST(Eq14Cycle, Fig3StateMatchesIndependentReference) {
  // data/scenarios/fig3.json, rebuilt in code. Its notes record values computed while
  // authoring with an independent Python script (nearest rule, eq. 15): min clearance
  // 0.294 m, δ = 0.687; per obstacle δ = 0.687, 1, 1, 0.869, 1 (printed to 3 decimals).
  const std::vector<Obstacle> all{
      Obstacle::point(Vector3(0.5, 0.48, -0.48)),
      Obstacle::point(Vector3(0.3, 0.55, -0.05)),
      Obstacle::point(Vector3(0.2, -0.35, -0.3)),
      Obstacle::capsule(Vector3(0.75, 0.45, -0.35), Vector3(0.55, 0.55, -0.15), 0.05),
      Obstacle::capsule(Vector3(0.45, 0.85, -0.6), Vector3(0.45, 0.85, 0.1), 0.15),
  };
  const double per_obstacle[5] = {0.687, 1.0, 1.0, 0.869, 1.0};
  const double clearance[5] = {0.294, 0.425, 0.488, 0.334, 0.513};
  CycleFixture fx;
  fx.obstacles = all;
  SafetyCycle cycle(fx.robot, fx.options, fx.solver);
  fx.run(cycle);
  EXPECT_EQ(fx.out.status, Status::Optimal);
  EXPECT_NEAR(fx.out.delta, 0.687, 5e-4);
  EXPECT_NEAR(fx.out.min_clearance, 0.294, 5e-4);
  EXPECT_EQ(fx.out.binding_obstacle, 0);
  for (int o = 0; o < 5; ++o) {
    fx.obstacles = {all[static_cast<size_t>(o)]};
    fx.run(cycle);
    EXPECT_NEAR(fx.out.delta, per_obstacle[o], 5e-4) << "obstacle " << o;
    EXPECT_NEAR(fx.out.min_clearance, clearance[o], 5e-4) << "obstacle " << o;
  }
}

// --- the fail-safe: fake backends whose answers must not pass --------------------------

class FakeSolver final : public Solver {
 public:
  enum class Mode { ViolatesRows, NanDelta, NanQdot, Fails, Infeasible, DeltaAboveOne, NotPathConsistent, OffByRounding };
  explicit FakeSolver(Mode mode) : mode_(mode) {}
  std::string_view name() const noexcept override { return "fake"; }
  bool supports(Formulation, CapsuleRule) const noexcept override { return true; }
  void solve(const Problem& p, Solution& out) noexcept override {
    const JointVector& qdot_nom = *p.qdot_nom;
    out.status = Status::Optimal;
    out.binding_row = -1;
    switch (mode_) {
      case Mode::ViolatesRows:  // full speed regardless of the rows
        out.delta = 1.0;
        out.qdot = qdot_nom;
        break;
      case Mode::NanDelta:
        out.delta = std::nan("");
        out.qdot = qdot_nom;
        break;
      case Mode::NanQdot:
        out.delta = 0.0;
        out.qdot = JointVector::Constant(qdot_nom.size(), std::nan(""));
        break;
      case Mode::Fails:
        out.status = Status::Failed;
        out.delta = 0.3;  // must be ignored
        out.qdot = 0.3 * qdot_nom;
        out.reason = "fake backend failed";
        break;
      case Mode::Infeasible:
        out.status = Status::Infeasible;
        out.delta = 0.3;
        out.qdot = 0.3 * qdot_nom;
        out.reason = "fake backend: infeasible";
        break;
      case Mode::DeltaAboveOne:
        out.delta = 1.5;
        out.qdot = 1.5 * qdot_nom;
        break;
      case Mode::NotPathConsistent:  // safe (slower) but off the path: q̇ ≠ δ q̇_nom
        out.delta = 0.01;
        out.qdot = JointVector::Zero(qdot_nom.size());
        out.qdot[0] = 0.01 * qdot_nom[0] + 0.05;
        break;
      case Mode::OffByRounding:  // the closed form's δ with q̇ off δ q̇_nom by 1e-9 (within the equality check)
        out.delta = solve_eq14(*p.rows, *p.v_nom).delta;
        out.qdot = out.delta * qdot_nom + JointVector::Constant(qdot_nom.size(), 1e-9);
        break;
    }
  }

 private:
  Mode mode_;
};

TEST(Eq14Cycle, FakeBackendsAreCaughtByTheFailSafe) {
  using Mode = FakeSolver::Mode;
  const struct {
    Mode mode;
    Status expected;
  } cases[] = {{Mode::ViolatesRows, Status::Failed},       {Mode::NanDelta, Status::Failed},
               {Mode::NanQdot, Status::Failed},            {Mode::Fails, Status::Failed},
               {Mode::Infeasible, Status::Infeasible},     {Mode::DeltaAboveOne, Status::Failed},
               {Mode::NotPathConsistent, Status::Failed}};
  for (const auto& tc : cases) {
    FakeSolver solver(tc.mode);
    CycleFixture fx;
    fx.obstacles = {Obstacle::point(Vector3(0.5, 0.48, -0.48))};  // fig. 3 hand: true δ ≈ 0.687
    SafetyCycle cycle(fx.robot, fx.options, solver);
    fx.out.status = Status::Optimal;
    fx.run(cycle);
    const int m = static_cast<int>(tc.mode);
    EXPECT_EQ(fx.out.status, tc.expected) << "mode " << m;
    EXPECT_EQ(fx.out.delta, 0.0) << "mode " << m;
    EXPECT_EQ(fx.out.qdot, JointVector::Zero(6)) << "mode " << m;
    EXPECT_STRNE(fx.out.reason, "") << "mode " << m;
    if (tc.mode == Mode::ViolatesRows) {
      EXPECT_GT(fx.out.max_row_violation, 1e-3);
    }
    if (tc.mode == Mode::Fails) {
      EXPECT_STREQ(fx.out.reason, "fake backend failed");
    }
  }
}

TEST(Eq14Cycle, TheCycleCommandsDeltaTimesTheNominalVelocity) {
  // eq14's q̇ is δ q̇_nom by definition: the cycle commands exactly that (the q̇ its re-check
  // judged, row(δ q̇_nom) = δ row(q̇_nom)), not a backend's q̇ that is only close to it.
  FakeSolver solver(FakeSolver::Mode::OffByRounding);
  CycleFixture fx;
  fx.obstacles = {Obstacle::point(Vector3(0.5, 0.48, -0.48))};  // binding: δ ≈ 0.687
  SafetyCycle cycle(fx.robot, fx.options, solver);
  fx.run(cycle);
  ASSERT_EQ(fx.out.status, Status::Optimal) << fx.out.reason;
  EXPECT_GT(fx.out.delta, 0.5);
  EXPECT_LT(fx.out.delta, 0.9);
  EXPECT_EQ(fx.out.qdot, JointVector(fx.out.delta * fx.in.qdot_nom));
  EXPECT_LE(fx.out.max_row_violation, 1e-12);
}

TEST(Eq14Cycle, TheSameFakeAnswerPassesWhenItIsSafe) {
  // Control for the test above: in free space δ = 1 violates nothing, so the fake
  // full-speed answer is accepted — the fail-safe rejects answers for their content.
  FakeSolver solver(FakeSolver::Mode::ViolatesRows);
  CycleFixture fx;
  fx.obstacles = {Obstacle::point(Vector3(10, 10, 10))};
  SafetyCycle cycle(fx.robot, fx.options, solver);
  fx.run(cycle);
  EXPECT_EQ(fx.out.status, Status::Optimal);
  EXPECT_EQ(fx.out.delta, 1.0);
  EXPECT_EQ(fx.out.qdot, fx.in.qdot_nom);
}

TEST(Eq14Cycle, InvalidInputStops) {
  CycleFixture fx;
  fx.options.max_obstacles = 2;
  SafetyCycle cycle(fx.robot, fx.options, fx.solver);
  fx.in.q = JointVector::Zero(5);
  fx.run(cycle);
  fx.expect_stop(Status::InvalidInput);
  fx.in.q = test::fig3_q();
  fx.obstacles.assign(3, Obstacle::point(Vector3(5, 5, 5)));  // more than max_obstacles
  fx.out.delta = 1.0;
  fx.run(cycle);
  EXPECT_EQ(fx.out.status, Status::InvalidInput);
  EXPECT_EQ(fx.out.delta, 0.0);
}

TEST(Eq14Cycle, NonFiniteInputStops) {
  // Fail-safe: a problem that is non-finite yields δ = 0 and q̇ = 0 with a status
  // that says why. Every number of the input, one at a time, under both capsule rules.
  const double nan = std::nan(""), inf = kInf;
  const Vector3 hand(0.5, 0.48, -0.48);  // fig. 3: binding, δ ≈ 0.687
  const Obstacle capsule = Obstacle::capsule(Vector3(0.75, 0.45, -0.35), Vector3(0.55, 0.55, -0.15), 0.05);
  struct Case {
    std::string name;
    std::function<void(CycleFixture&)> spoil;
  };
  std::vector<Case> cases;
  for (double bad : {nan, inf, -inf}) {
    const std::string b = std::isnan(bad) ? "nan" : (bad > 0 ? "+inf" : "-inf");
    for (int j = 0; j < 6; ++j) {
      cases.push_back({"q[" + std::to_string(j) + "] = " + b, [=](CycleFixture& fx) { fx.in.q[j] = bad; }});
      cases.push_back({"qdot_nom[" + std::to_string(j) + "] = " + b, [=](CycleFixture& fx) { fx.in.qdot_nom[j] = bad; }});
    }
    for (int k = 0; k < 3; ++k) {
      cases.push_back({"point[" + std::to_string(k) + "] = " + b, [=](CycleFixture& fx) { fx.obstacles[0].c0[k] = bad, fx.obstacles[0].c1[k] = bad; }});
      cases.push_back({"capsule.a[" + std::to_string(k) + "] = " + b, [=](CycleFixture& fx) { fx.obstacles[1].c0[k] = bad; }});
    }
    cases.push_back({"capsule.radius = " + b, [=](CycleFixture& fx) { fx.obstacles[1].radius = bad; }});
    cases.push_back({"capsule.v1[2] = " + b, [=](CycleFixture& fx) {
                       fx.obstacles[1].has_velocity = true;
                       fx.obstacles[1].v1[2] = bad;
                     }});
  }
  cases.push_back({"capsule.radius = -0.01", [=](CycleFixture& fx) { fx.obstacles[1].radius = -0.01; }});
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
    for (const Case& c : cases) {
      CycleFixture fx(rule);
      fx.obstacles = {Obstacle::point(hand), capsule};
      SafetyCycle cycle(fx.robot, fx.options, fx.solver);
      c.spoil(fx);
      fx.run(cycle);
      const std::string what = c.name + (rule == CapsuleRule::Sound ? " (sound)" : " (nearest)");
      EXPECT_NE(fx.out.status, Status::Optimal) << what << ": δ = " << fx.out.delta;
      EXPECT_EQ(fx.out.delta, 0.0) << what;
      EXPECT_TRUE(fx.out.qdot.allFinite() && fx.out.qdot.isZero(0.0)) << what << ": q̇ = " << fx.out.qdot.transpose();
    }
  }
}

TEST(Eq14Cycle, ConstructionValidatesAtTheEdge) {
  ClosedFormSolver solver;
  CycleOptions options;
  Robot bad = test::irb140_table1();
  bad.joints[2].braking_time = -0.1;
  EXPECT_THROW(SafetyCycle(bad, options, solver), std::invalid_argument);
  options.t_comm = -1.0;
  EXPECT_THROW(SafetyCycle(test::irb140_table1(), options, solver), std::invalid_argument);
  options = CycleOptions{};
  options.formulation = Formulation::Exact;  // closed-form solves eq14 only
  EXPECT_THROW(SafetyCycle(test::irb140_table1(), options, solver), std::invalid_argument);
}

}  // namespace
}  // namespace pathsafe
