// The exact criterion, eq. (2) in its ball form (docs/formulations.md), and the counterexample
// showing that the `nearest` capsule rule is not sufficient for it.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "pathsafe/constraints.hpp"
#include "pathsafe/eq14.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/geometry.hpp"
#include "pathsafe/kinematics.hpp"
#include "support/print.hpp"
#include "support/randomizer.hpp"
#include "support/reference.hpp"
#include "support/robots.hpp"
#include "support/scenario_cycle.hpp"
#include "support/states.hpp"

namespace pathsafe {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct State {
  Robot robot;
  JointVector q, qdot;
  std::vector<Obstacle> obstacles;
  Kinematics kin;
  BrakingTimes tb;
  PointVelocities v_nom{};
  State(Robot r, JointVector q_, JointVector qdot_, std::vector<Obstacle> o)
      : robot(std::move(r)), q(std::move(q_)), qdot(std::move(qdot_)), obstacles(std::move(o)) {
    forward_kinematics(robot, q, kin);
    tb = braking_times(robot, 0.0, 0.0);
    point_velocities(kin, qdot, v_nom);
  }
  int m() const { return static_cast<int>(obstacles.size()); }
  double eq14_delta(CapsuleRule rule) const {
    ConstraintSet rows(rows_needed(kin.link_count(), m(), rule));
    assemble_rows(kin, tb, obstacles.data(), m(), rule, rows);
    const OneVariableLp::Result r = solve_eq14(rows, v_nom);
    EXPECT_EQ(r.status, Status::Optimal);
    return r.delta;
  }
  ExactMargin margin_at(double delta, int samples = 256) const {
    PointVelocities v;
    for (int k = 0; k < kin.point_count(); ++k) v[k] = delta * v_nom[k];
    return exact_criterion_margin(kin, v, tb, obstacles.data(), m(), samples);
  }
  // The feasible δ of eq. (2) is an interval [0, δ*] (each point's condition is linear in δ
  // and holds at δ = 0 outside the solid), so bisection on the margin finds δ*.
  double exact_delta() const {
    if (margin_at(1.0).holds()) return 1.0;
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      (margin_at(mid).holds() ? lo : hi) = mid;
    }
    return lo;
  }
};

// --- exact_margin_at ----------------------------------------------------------------------

TEST(ExactCriterion, MarginAtIsTheBallFormOfEq2) {
  // μ(s) = dist(m, axis) − ρ − R with m = r_s + t_b v_s / 2, R = t_b ‖v_s‖ / 2, r_s, v_s by eq. (1);
  // and μ ≥ 0 exactly when eq. (3) holds at every point of the obstacle.
  const int count = test::test_count(2000);
  int safe = 0, unsafe = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("ExactCriterion.MarginAtIsTheBallFormOfEq2", c);
    const Vector3 r_a = rnd.vector(-1, 1), r_b = rnd.vector(-1, 1);
    const Vector3 v_a = rnd.vector(-1, 1), v_b = rnd.vector(-1, 1);
    const double t_b = rnd.uniform(0.0, 0.6), s = rnd.uniform(0.0, 1.0);
    // Obstacles around the ball of r_s, so that both outcomes are common.
    const Vector3 r_s0 = r_a + s * (r_b - r_a), v_s0 = v_a + s * (v_b - v_a);
    const Vector3 c0 = r_s0 + 0.5 * t_b * v_s0 + rnd.vector(-0.4, 0.4);
    const bool point = rnd.chance(0.3);
    const Vector3 c1 = c0 + rnd.vector(-0.5, 0.5);
    const double radius = rnd.uniform(0, 0.3);
    const Obstacle obstacle = point ? Obstacle::point(c0) : Obstacle::capsule(c0, c1, radius);
    const double mu = exact_margin_at(r_a, r_b, v_a, v_b, t_b, obstacle, s);
    const Vector3 r_s = r_a + s * (r_b - r_a), v_s = v_a + s * (v_b - v_a);
    const Vector3 m = r_s + 0.5 * t_b * v_s;
    const double expected =
        test::reference_point_segment_distance(obstacle.c0, obstacle.c1, m) - obstacle.radius - 0.5 * t_b * v_s.norm();
    EXPECT_NEAR(mu, expected, 1e-12) << rnd.context();
    // Sign agreement with the minimum of eq. (3) over the solid (away from the boundary; a
    // stationary point inside a capsule satisfies eq. (3) trivially but has μ < 0).
    const double eq3 = test::eq3_min_over_obstacle(obstacle, r_s, v_s, t_b);
    if (mu > 1e-9) {
      ++safe;
      EXPECT_GT(eq3, 0.0) << rnd.context();
      for (const Vector3& p : test::obstacle_surface_points(obstacle, 5, 30)) {
        EXPECT_GE(test::eq3_value(p, r_s, v_s, t_b), -1e-12) << rnd.context();
      }
    } else if (mu < -1e-9 && v_s.norm() > 1e-6) {
      ++unsafe;
      EXPECT_LT(eq3, 0.0) << rnd.context();
    }
  }
  if (count >= 50) {  // not vacuous
    EXPECT_GT(safe, count / 10);
  }
  if (count >= 50) {  // not vacuous
    EXPECT_GT(unsafe, count / 10);
  }
}

TEST(ExactCriterion, NoObstaclesGivesInfiniteMargin) {
  const State st(test::irb140_table1(), test::fig3_q(), test::fig3_qdot(), {});
  const ExactMargin m = st.margin_at(1.0);
  EXPECT_EQ(m.margin, kInf);
  EXPECT_TRUE(m.holds());
  EXPECT_EQ(m.obstacle, -1);
}

TEST(ExactCriterion, CriterionMarginMatchesDenseMinimum) {
  // exact_criterion_margin is a minimum over evaluated μ values, so it is ≥ the true minimum;
  // and, μ being Lipschitz in s with constant L ≤ ‖r_b − r_a‖ + t_b ‖v_b − v_a‖, its samples
  // every 1/64 put it within L/128 of the true minimum (the golden-section refinement does
  // better). A dense sweep of 4000 s per link brackets the true minimum from both sides.
  const int count = test::test_count(150);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("ExactCriterion.CriterionMarginMatchesDenseMinimum", c);
    test::StateOptions options = test::alternating_robots(c);
    options.min_clearance = -kInf;
    options.min_gap = -0.05;
    const test::RandomState rs = test::random_state(rnd, options);
    const State st(rs.robot, rs.q, rs.qdot, rs.obstacles);
    const ExactMargin got = st.margin_at(1.0, 64);
    constexpr int kDense = 4000;
    double dense = kInf, lipschitz_slack = 0.0;
    for (int i = 1; i <= st.kin.link_count(); ++i) {
      const Vector3 &r_a = st.kin.point[i - 1], &r_b = st.kin.point[i];
      const Vector3 &v_a = st.v_nom[i - 1], &v_b = st.v_nom[i];
      const double L = (r_b - r_a).norm() + st.tb.link[i] * (v_b - v_a).norm();
      for (int o = 0; o < st.m(); ++o) {
        double link_min = kInf;
        for (int k = 0; k <= kDense; ++k) {
          const double s = double(k) / kDense;
          const Vector3 r_s = r_a + s * (r_b - r_a), v_s = v_a + s * (v_b - v_a);
          const Vector3 centre = r_s + 0.5 * st.tb.link[i] * v_s;
          const Obstacle& obs = st.obstacles[static_cast<size_t>(o)];
          link_min = std::min(link_min, test::reference_point_segment_distance(obs.c0, obs.c1, centre) - obs.radius -
                                            0.5 * st.tb.link[i] * v_s.norm());
        }
        if (link_min < dense) dense = link_min, lipschitz_slack = L;
      }
    }
    const std::string what = rs.describe(rnd);
    EXPECT_GE(got.margin, dense - lipschitz_slack / (2 * kDense) - 1e-12) << what;
    EXPECT_LE(got.margin, dense + lipschitz_slack / 128 + 1e-12) << what;
    // The reported place is where the margin is.
    ASSERT_GE(got.obstacle, 0) << what;
    const double at = exact_margin_at(st.kin.point[got.link - 1], st.kin.point[got.link], st.v_nom[got.link - 1],
                                      st.v_nom[got.link], st.tb.link[got.link], st.obstacles[got.obstacle], got.s);
    EXPECT_NEAR(at, got.margin, 1e-12) << what;
  }
}

// --- exact ≥ eq. 14 for point obstacles and for `sound` capsules -------------------------

TEST(ExactCriterion, ExactDeltaIsAtLeastEq14DeltaForSoundRows) {
  const int count = test::test_count(100);
  int strictly = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("ExactCriterion.ExactDeltaIsAtLeastEq14DeltaForSoundRows", c);
    const test::RandomState rs = test::random_state(rnd, test::alternating_robots(c));
    if (rs.obstacles.empty()) continue;
    const State st(rs.robot, rs.q, rs.qdot, rs.obstacles);
    const double eq14 = st.eq14_delta(CapsuleRule::Sound);
    const double exact = st.exact_delta();
    EXPECT_GE(exact, eq14 - 1e-9) << rs.describe(rnd);
    strictly += exact > eq14 + 1e-6;
  }
  if (count >= 50) {  // not vacuous: the rows are conservative, as expected
    EXPECT_GT(strictly, count / 4);
  }
}

// --- solve_exact (the `exact` formulation) against bisection on the margin ----------------

TEST(ExactCriterion, SolveExactMatchesBisectionOnTheMargin) {
  // solve_exact minimises N/D over s and the capsule axis; bisection on the ball-form margin
  // (exact_criterion_margin, checked above against a dense sweep) is an independent route
  // to the same δ*. At δ* the margin holds; a little above it (δ* < 1) it fails.
  const int count = test::test_count(80);
  int interior = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("ExactCriterion.SolveExactMatchesBisectionOnTheMargin", c);
    test::StateOptions options = test::alternating_robots(c);
    options.qdot_max = 2.5;
    const test::RandomState rs = test::random_state(rnd, options);
    if (rs.obstacles.empty()) continue;
    const State st(rs.robot, rs.q, rs.qdot, rs.obstacles);
    const ExactDelta solved = solve_exact(st.kin, st.v_nom, st.tb, st.obstacles.data(), st.m());
    ASSERT_EQ(solved.status, Status::Optimal) << rs.describe(rnd);
    const double bisected = st.exact_delta();
    EXPECT_NEAR(solved.delta, bisected, 1e-6) << rs.describe(rnd);
    EXPECT_GE(st.margin_at(solved.delta, 512).margin, -1e-9) << rs.describe(rnd);
    if (solved.delta < 1.0) {
      ++interior;
      EXPECT_LT(st.margin_at(std::min(1.0, solved.delta * 1.001 + 1e-6), 512).margin, 0.0) << rs.describe(rnd);
    }
    if (::testing::Test::HasFailure()) return;
  }
  if (count >= 50) {  // not vacuous
    EXPECT_GT(interior, count / 4);
  }
}

TEST(ExactCriterion, SolveExactReportsPenetrationAsInfeasible) {
  const Robot robot = test::irb140_table1();
  const JointVector q = test::fig3_q();
  Kinematics kin;
  forward_kinematics(robot, q, kin);
  const Vector3 mid = 0.5 * (kin.point[1] + kin.point[2]);
  const State st(robot, q, test::fig3_qdot(), {Obstacle::capsule(mid, mid + Vector3(0, 0, 0.3), 0.05)});
  const ExactDelta solved = solve_exact(st.kin, st.v_nom, st.tb, st.obstacles.data(), 1);
  EXPECT_EQ(solved.status, Status::Infeasible);
  EXPECT_EQ(solved.delta, 0.0);
  const ExactDelta none = solve_exact(st.kin, st.v_nom, st.tb, nullptr, 0);
  EXPECT_EQ(none.status, Status::Optimal);
  EXPECT_EQ(none.delta, 1.0);
}

// --- `nearest` is not sufficient: the counterexample ---------------------------------------

TEST(ExactCriterion, NearestRuleCounterexampleConstructed) {
  // One link of 1 m along x turning about z at 1 rad/s: the tip moves at 1 m/s along +y;
  // t_b = 0.5 s. A capsule beyond the tip, axis x = 1.3 from y = −0.1 to y = 0.5, ρ = 0.1.
  // Its surface point nearest the link is (1.2, 0, 0), straight beyond the tip and
  // perpendicular to the tip's motion, so both `nearest` rows have E q̇ = 0: δ = 1.
  // But the tip's ball at δ has centre (1, 0.25 δ, 0) and radius 0.25 δ; the axis is
  // 0.3 m from the centre, so eq. (2) needs 0.3 ≥ 0.1 + 0.25 δ: δ ≤ 0.8 (the worst s is 1).
  // The `sound` rows give δ = f_s / (t_b [(c1 − r_b)ᵀ v_b + ρ ‖v_b‖]) with d = 0.2 m,
  // f_s = d² + 2ρd = 0.08 m² and t_b (0.5 + 0.1) = 0.3 m²: δ = 0.267, below exact.
  Robot robot;
  robot.name = "one-link counterexample";
  DhJoint joint;
  joint.a = 1.0;
  joint.braking_time = 0.5;
  robot.joints.push_back(joint);
  const Obstacle capsule = Obstacle::capsule(Vector3(1.3, -0.1, 0), Vector3(1.3, 0.5, 0), 0.1);
  const State st(robot, JointVector::Zero(1), JointVector::Constant(1, 1.0), {capsule});
  ASSERT_LE((st.v_nom[1] - Vector3(0, 1, 0)).norm(), 1e-15);

  const double nearest = st.eq14_delta(CapsuleRule::Nearest);
  const ExactMargin at_one = st.margin_at(1.0);
  const double exact = st.exact_delta();
  const double sound = st.eq14_delta(CapsuleRule::Sound);
  std::printf("[ info ] nearest-rule counterexample (constructed): nearest delta %.6f, exact margin at delta = 1: "
              "%.6f m (link %d, s %.4f), exact delta %.6f, sound delta %.6f\n%s",
              nearest, at_one.margin, at_one.link, at_one.s, exact, sound,
              test::scenario_json(st.robot, st.q, st.qdot, st.obstacles.data(), 1).c_str());
  EXPECT_EQ(nearest, 1.0);
  EXPECT_LT(at_one.margin, 0.0);
  EXPECT_NEAR(at_one.margin, -0.05, 1e-9);  // 0.3 − 0.1 − 0.25 at s = 1
  EXPECT_NEAR(at_one.s, 1.0, 1e-9);
  EXPECT_NEAR(exact, 0.8, 1e-9);
  EXPECT_NEAR(sound, (0.2 * 0.2 + 2 * 0.1 * 0.2) / 0.3, 1e-12);
  EXPECT_LT(sound, exact);
  EXPECT_TRUE(st.margin_at(sound).holds());
  // The `exact` formulation's own solver agrees.
  const ExactDelta solved = solve_exact(st.kin, st.v_nom, st.tb, st.obstacles.data(), 1);
  EXPECT_EQ(solved.status, Status::Optimal);
  EXPECT_NEAR(solved.delta, 0.8, 1e-9);
  EXPECT_EQ(solved.link, 1);
  EXPECT_EQ(solved.obstacle, 0);
  EXPECT_NEAR(solved.s, 1.0, 1e-6);
  // Directly: at δ = 1 the capsule surface point (1.2, 0.25, 0) violates eq. (3) at the tip.
  const Vector3 p(1.2, 0.25, 0);
  EXPECT_NEAR(test::reference_point_segment_distance(capsule.c0, capsule.c1, p), capsule.radius, 1e-15);
  EXPECT_LT(test::eq3_value(p, st.kin.point[1], st.v_nom[1], 0.5), 0.0);  // 0.1025 − 0.125
}

TEST(ExactCriterion, NearestRuleCounterexampleFoundOnIrb140) {
  // Seeded search on the Table I robot: one capsule near the arm; among the first 25 cases
  // where the `nearest` rows allow δ = 1 and eq. (2) fails at δ = 1, print the one whose exact
  // δ (bisection on the margin, and solve_exact) is smallest.
  const int count = std::max(3000, test::test_count(3000));  // a search budget: never lowered
  bool found = false;
  double best_exact = 2.0;
  std::string best_case;
  double best_margin = 0.0, best_sound = 0.0;
  int found_count = 0;
  for (int c = 0; c < count && found_count < 25; ++c) {
    test::Randomizer rnd("ExactCriterion.NearestRuleCounterexampleFoundOnIrb140", c);
    test::StateOptions options;
    options.irb140 = true;
    options.tool_probability = 0.0;
    options.capsule_probability = 1.0;
    options.min_obstacles = options.max_obstacles = 1;
    options.min_gap = 0.02;
    options.max_gap = 0.3;
    options.min_clearance = 0.01;
    options.qdot_max = 2.5;
    const test::RandomState rs = test::random_state(rnd, options);
    if (rs.obstacles.empty()) continue;
    const State st(rs.robot, rs.q, rs.qdot, rs.obstacles);
    if (st.eq14_delta(CapsuleRule::Nearest) != 1.0) continue;
    const ExactMargin m = st.margin_at(1.0, 64);
    if (m.margin >= -1e-4) continue;
    // Independently of exact_criterion_margin: eq. (3) minimised over the solid
    // (reference.hpp) along the worst link is negative at δ = 1.
    double worst_eq3 = kInf;
    for (int k = 0; k <= 1000; ++k) {
      const double s = k / 1000.0;
      const Vector3 r_s = st.kin.point[m.link - 1] + s * (st.kin.point[m.link] - st.kin.point[m.link - 1]);
      const Vector3 v_s = st.v_nom[m.link - 1] + s * (st.v_nom[m.link] - st.v_nom[m.link - 1]);
      worst_eq3 = std::min(worst_eq3, test::eq3_min_over_obstacle(st.obstacles[0], r_s, v_s, st.tb.link[m.link]));
    }
    EXPECT_LT(worst_eq3, 0.0) << rs.describe(rnd);
    found = true;
    ++found_count;
    const double exact = st.exact_delta();
    const ExactDelta solved = solve_exact(st.kin, st.v_nom, st.tb, st.obstacles.data(), 1);
    EXPECT_NEAR(solved.delta, exact, 1e-6) << rs.describe(rnd);
    if (exact < best_exact) {
      best_exact = exact;
      best_margin = m.margin;
      best_sound = st.eq14_delta(CapsuleRule::Sound);
      best_case = rs.describe(rnd);
    }
  }
  ASSERT_TRUE(found) << "no IRB 140 state found where `nearest` allows δ = 1 and eq. (2) fails at δ = 1";
  std::printf("[ info ] nearest-rule counterexample on the IRB 140: nearest delta 1, exact margin at delta = 1: "
              "%.6f m, exact delta %.6f, sound delta %.6f\n%s",
              best_margin, best_exact, best_sound, best_case.c_str());
  EXPECT_LT(best_exact, 1.0);
}

}  // namespace
}  // namespace pathsafe

namespace pathsafe {
namespace {

TEST(ExactCriterion, TouchingALinkThatMovesTangentiallyIsNotAStop) {
  // tests/data/regression/exact_tangential_contact.json: a point exactly on link 1, whose
  // points move perpendicular to it, so at the touching point D = t_b (p − r_s)ᵀ v_s is 0 up to
  // rounding and eq. (2) holds with equality (N = 0 ≥ 0). δ must be what the other obstacles
  // allow — the same as with that point lifted 1 µm off the link — not the ≈ 1e-9 that
  // rounding in D used to give (found by the cross-validation, case 628).
  const Scenario sc = test::regression_scenario("exact_tangential_contact.json");
  ASSERT_EQ(sc.obstacles.size(), 4u);
  Kinematics kin;
  forward_kinematics(sc.robot, sc.q, kin);
  PointVelocities v;
  point_velocities(kin, sc.qdot, v);
  const BrakingTimes tb = braking_times(sc.robot, sc.t_react, sc.t_comm);
  std::vector<Obstacle> lifted = sc.obstacles;
  lifted[3] = Obstacle::point(lifted[3].c0 + Vector3(0, 0, 1e-6));
  const ExactDelta a = solve_exact(kin, v, tb, sc.obstacles.data(), 4);
  const ExactDelta b = solve_exact(kin, v, tb, lifted.data(), 4);
  ASSERT_EQ(a.status, Status::Optimal);
  ASSERT_EQ(b.status, Status::Optimal);
  EXPECT_GT(b.delta, 0.1);
  EXPECT_NEAR(a.delta, b.delta, 1e-3) << "touching " << a.delta << " (link " << a.link << "), lifted " << b.delta;
}

TEST(ExactCriterion, ContactAtRoundingIsNotPenetration) {
  // tests/data/regression/exact_contact_rounding_iiwa.json (crossval case 723): a capsule touches
  // a link of the iiwa, its clearance computed as −2.8e-17 m. At contact δ = 0 satisfies eq. (2)
  // (0 ≥ 0), so this is not infeasible: δ is the limit of what the capsule allows when it is
  // thinner (δ grows as the square root of the gap; 1 pm here), and 1 pm thicker it does
  // penetrate (Infeasible). solve_exact used to read N ≈ −1e-17 m² as penetration.
  const Scenario sc = test::regression_scenario("exact_contact_rounding_iiwa.json");
  Kinematics kin;
  forward_kinematics(sc.robot, sc.q, kin);
  PointVelocities v;
  point_velocities(kin, sc.qdot, v);
  const BrakingTimes tb = braking_times(sc.robot, sc.t_react, sc.t_comm);
  // The touching obstacle: the smallest clearance to any link.
  int touching = -1;
  double clearance = std::numeric_limits<double>::infinity();
  for (size_t o = 0; o < sc.obstacles.size(); ++o)
    for (int i = 1; i < kin.point_count(); ++i) {
      const Obstacle& ob = sc.obstacles[o];
      const double d = closest_points_segments(kin.point[i - 1], kin.point[i], ob.c0, ob.c1).distance - ob.radius;
      if (d < clearance) clearance = d, touching = static_cast<int>(o);
    }
  ASSERT_GE(touching, 0);
  ASSERT_LT(std::abs(clearance), 1e-15) << "the state no longer touches: the test checks nothing";
  std::vector<Obstacle> thinner = sc.obstacles, thicker = sc.obstacles;
  thinner[static_cast<size_t>(touching)].radius -= 1e-12;
  thicker[static_cast<size_t>(touching)].radius += 1e-12;
  const int count = static_cast<int>(sc.obstacles.size());
  const ExactDelta a = solve_exact(kin, v, tb, sc.obstacles.data(), count);
  const ExactDelta b = solve_exact(kin, v, tb, thinner.data(), count);
  const ExactDelta c = solve_exact(kin, v, tb, thicker.data(), count);
  ASSERT_EQ(a.status, Status::Optimal);
  ASSERT_EQ(b.status, Status::Optimal);
  EXPECT_EQ(c.status, Status::Infeasible);
  EXPECT_GT(b.delta, 0.1);
  EXPECT_GE(b.delta, a.delta);
  EXPECT_NEAR(a.delta, b.delta, 1e-4) << "touching " << a.delta << ", 1 pm thinner " << b.delta;
}

TEST(ExactCriterion, PenetrationBetweenSamplesIsInfeasible) {
  // A sphere 0.1 µm into link 2 halfway between two of the 64 samples of s: at every sample the
  // link point lies outside it, so sampling alone missed the penetration (found by the
  // cross-validation: −6.4e-7 m, which NLopt and Ipopt called infeasible). 0.1 µm out, it is
  // contact no longer, and δ is whatever the motion allows.
  const Robot robot = test::irb140_table1();
  Kinematics kin;
  forward_kinematics(robot, test::fig3_q(), kin);
  PointVelocities v;
  point_velocities(kin, test::fig3_qdot(), v);
  const BrakingTimes tb = braking_times(robot, 0.0, 0.0);
  const Vector3 &r_a = kin.point[1], &r_b = kin.point[2];
  const Vector3 n = (r_b - r_a).unitOrthogonal();
  const double rho = 0.01, s = 1.5 / 64.0;
  for (double gap : {-1e-7, 1e-7}) {
    const Vector3 c = r_a + s * (r_b - r_a) + (rho + gap) * n;
    const Obstacle sphere = Obstacle::capsule(c, c, rho);
    for (int k = 0; k <= 64; ++k)  // the samples see no penetration
      ASSERT_GT((r_a + (k / 64.0) * (r_b - r_a) - c).norm(), rho) << "sample " << k;
    const ExactDelta e = solve_exact(kin, v, tb, &sphere, 1);
    if (gap < 0.0) {
      EXPECT_EQ(e.status, Status::Infeasible) << "delta " << e.delta;
      EXPECT_EQ(e.link, 2);
    } else {
      EXPECT_EQ(e.status, Status::Optimal);
    }
  }
}

}  // namespace
}  // namespace pathsafe
