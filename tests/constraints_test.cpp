// The safety rows of eqs. (8)–(9), the capsule rules and the link–obstacle geometry
// (docs/conventions.md).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "pathsafe/constraints.hpp"
#include "pathsafe/eq12.hpp"
#include "pathsafe/eq14.hpp"
#include "pathsafe/kinematics.hpp"
#include "support/print.hpp"
#include "support/randomizer.hpp"
#include "support/reference.hpp"
#include "support/robots.hpp"
#include "support/states.hpp"

namespace pathsafe {
namespace {

// Row values are in m²; states have lengths ~1 m and speeds ~1 m/s, so rounding is ~1e-15.
constexpr double kRowTolerance = 1e-12;

// Clearance of segment [a, b] to an obstacle (negative inside a capsule) by the test's own
// geometry: ternary search of the convex point-to-axis distance along the segment.
double reference_clearance(const Vector3& a, const Vector3& b, const Obstacle& o) {
  auto dist = [&](double s) { return test::reference_point_segment_distance(o.c0, o.c1, a + s * (b - a)); };
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 100; ++it) {
    const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
    if (dist(m1) < dist(m2)) hi = m2; else lo = m1;
  }
  return std::min({dist(0.5 * (lo + hi)), dist(0.0), dist(1.0)}) - o.radius;
}

test::StateOptions mixed_options(bool irb140) {
  test::StateOptions options;
  options.irb140 = irb140;
  options.min_clearance = -std::numeric_limits<double>::infinity();  // penetration allowed here
  options.min_gap = -0.1;
  options.max_obstacles = 5;
  options.random_delays = true;
  return options;
}

// --- the rigid-link identity and the matrix form of eq. (9) -----------------------------

TEST(Constraints, EndRowEqualsRigidLinkForm) {
  // Row 2 of eq. (9): (r_obst − r_a)ᵀ J_b q̇ − (r_b − r_a)ᵀ J_a q̇ = (r_obst − r_b)ᵀ J_b q̇,
  // because (r_b − r_a)ᵀ (v_b − v_a) = 0 on a rigid link.
  const int count = test::test_count(300);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Constraints.EndRowEqualsRigidLinkForm", c);
    const test::RandomState st = test::random_state(rnd, mixed_options(c % 2 == 0));
    const BrakingTimes tb = braking_times(st.robot, st.t_react, st.t_comm);
    ConstraintSet rows = test::assembled_rows(st, tb, CapsuleRule::Nearest);
    const PointVelocities v = st.point_velocities();
    for (const ConstraintRow& row : rows) {
      if (row.kind != RowKind::End) continue;
      const Vector3& r_a = st.kin.point[row.link - 1];
      const Vector3& r_b = st.kin.point[row.link];
      const Vector3 r_obst = link_obstacle_geometry(r_a, r_b, st.obstacles[row.obstacle]).r_obst;
      PointJacobian J_b;
      point_jacobian(st.kin, row.link, r_b, J_b);
      const double rigid = row.braking_time * (r_obst - r_b).dot(J_b * st.qdot);
      EXPECT_NEAR(row.lhs(v), rigid, kRowTolerance) << st.describe(rnd) << "link " << row.link;
    }
  }
}

TEST(Constraints, RowsEqualMatrixFormOfEq9) {
  // t_b,i E_i q̇ with E_i built from J_a, J_b (point_jacobian), against the rows' point-
  // velocity form evaluated from point_velocities; and every row's bookkeeping.
  const int count = test::test_count(300);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Constraints.RowsEqualMatrixFormOfEq9", c);
    const test::RandomState st = test::random_state(rnd, mixed_options(c % 2 == 0));
    const int m = static_cast<int>(st.obstacles.size());
    const BrakingTimes tb = braking_times(st.robot, st.t_react, st.t_comm);
    ConstraintSet rows = test::assembled_rows(st, tb, CapsuleRule::Nearest);
    ASSERT_EQ(rows.size(), 2 * st.kin.link_count() * m) << st.describe(rnd);
    const PointVelocities v = st.point_velocities();
    int k = 0;
    for (int i = 1; i <= st.kin.link_count(); ++i) {
      const Vector3& r_a = st.kin.point[i - 1];
      const Vector3& r_b = st.kin.point[i];
      PointJacobian J_a, J_b;
      point_jacobian(st.kin, i, r_a, J_a);
      point_jacobian(st.kin, i, r_b, J_b);
      for (int o = 0; o < m; ++o) {
        const Vector3 r_obst = link_obstacle_geometry(r_a, r_b, st.obstacles[o]).r_obst;
        const double d = reference_clearance(r_a, r_b, st.obstacles[o]);
        const double f = d > 0 ? d * d : 0.0;
        const Eigen::RowVectorXd E1 = (r_obst - r_a).transpose() * J_a;
        const Eigen::RowVectorXd E2 = (r_obst - r_a).transpose() * J_b - (r_b - r_a).transpose() * J_a;
        for (int row_of_pair = 0; row_of_pair < 2; ++row_of_pair, ++k) {
          const ConstraintRow& row = rows[k];
          const std::string what = st.describe(rnd) + "link " + std::to_string(i) + " obstacle " + std::to_string(o);
          EXPECT_EQ(row.link, i) << what;
          EXPECT_EQ(row.obstacle, o) << what;
          EXPECT_EQ(row.kind, row_of_pair == 0 ? RowKind::Start : RowKind::End) << what;
          EXPECT_DOUBLE_EQ(row.braking_time, tb.link[i]) << what;
          EXPECT_FALSE(row.has_cone()) << what;
          EXPECT_NEAR(row.f, f, 1e-12) << what;
          const double E_qdot = (row_of_pair == 0 ? E1 : E2).dot(st.qdot.transpose());
          EXPECT_NEAR(row.lhs(v), tb.link[i] * E_qdot, kRowTolerance) << what;
        }
      }
    }
  }
}

TEST(Constraints, SoundRulesCornerRowsAndPointRows) {
  // `sound`: a capsule gets four rows t_b [(c_k − r_e)ᵀ v_e + ρ ‖v_e‖] (corner = 2k + e);
  // a point obstacle keeps the paper's two rows.
  const int count = test::test_count(200);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Constraints.SoundRulesCornerRowsAndPointRows", c);
    const test::RandomState st = test::random_state(rnd, mixed_options(c % 2 == 0));
    const int m = static_cast<int>(st.obstacles.size());
    const BrakingTimes tb = braking_times(st.robot, st.t_react, st.t_comm);
    ConstraintSet rows = test::assembled_rows(st, tb, CapsuleRule::Sound);
    ConstraintSet paper = test::assembled_rows(st, tb, CapsuleRule::Nearest);
    const PointVelocities v = st.point_velocities();
    int points = 0;
    for (const Obstacle& o : st.obstacles) points += o.is_point();
    ASSERT_EQ(rows.size(), st.kin.link_count() * (2 * points + 4 * (m - points))) << st.describe(rnd);
    ASSERT_FALSE(rows.overflowed());
    int k = 0, kp = 0;
    for (int i = 1; i <= st.kin.link_count(); ++i) {
      for (int o = 0; o < m; ++o) {
        const Obstacle& obs = st.obstacles[o];
        const std::string what = st.describe(rnd) + "link " + std::to_string(i) + " obstacle " + std::to_string(o);
        if (obs.is_point()) {
          for (int r = 0; r < 2; ++r, ++k, ++kp) {
            EXPECT_EQ(rows[k].kind, paper[kp].kind) << what;
            EXPECT_EQ(rows[k].lhs(v), paper[kp].lhs(v)) << what;
            EXPECT_EQ(rows[k].f, paper[kp].f) << what;
          }
          continue;
        }
        kp += 2;
        const double d = reference_clearance(st.kin.point[i - 1], st.kin.point[i], obs);
        for (int corner = 0; corner < 4; ++corner, ++k) {
          const ConstraintRow& row = rows[k];
          const int cap_end = corner / 2, link_end = corner % 2;
          const Vector3& c_k = cap_end == 0 ? obs.c0 : obs.c1;
          const Vector3& r_e = st.kin.point[i - 1 + link_end];
          const Vector3& v_e = v[i - 1 + link_end];
          EXPECT_EQ(row.kind, RowKind::Corner) << what;
          EXPECT_EQ(row.corner, corner) << what;
          EXPECT_EQ(row.link, i) << what;
          EXPECT_EQ(row.obstacle, o) << what;
          EXPECT_NEAR(row.f, d > 0 ? d * d + 2.0 * obs.radius * d : 0.0, 1e-12) << what;  // f_s = d² + 2ρd
          const double expected = tb.link[i] * ((c_k - r_e).dot(v_e) + obs.radius * v_e.norm());
          EXPECT_NEAR(row.lhs(v), v_e.norm() < 1e-12 ? 0.0 : expected, kRowTolerance) << what << " corner " << corner;
        }
      }
    }
  }
}

// min over s, u ∈ [0, 1] of ‖c(u) − r_s‖² − ρ², the left side of the ball form of eq. (2), by
// a grid that zooms in on its best node: the squared distance is convex in (s, u), and each
// window keeps ±5 cells of the last grid around its best node. No closest-point formula.
double grid_min_ball_form(const Vector3& r_a, const Vector3& r_b, const Obstacle& o) {
  auto g = [&](double s, double u) {
    return (o.c0 + u * (o.c1 - o.c0) - (r_a + s * (r_b - r_a))).squaredNorm() - o.radius * o.radius;
  };
  constexpr int kNodes = 20;
  double s0 = 0.0, u0 = 0.0, width = 1.0;
  double best = g(0.0, 0.0), s_best = 0.0, u_best = 0.0;
  for (int zoom = 0; zoom < 50; ++zoom) {
    for (int i = 0; i <= kNodes; ++i) {
      for (int j = 0; j <= kNodes; ++j) {
        const double s = std::clamp(s0 + width * i / kNodes, 0.0, 1.0);
        const double u = std::clamp(u0 + width * j / kNodes, 0.0, 1.0);
        const double value = g(s, u);
        if (value < best) best = value, s_best = s, u_best = u;
      }
    }
    width *= 0.5;
    s0 = s_best - 0.5 * width;
    u0 = u_best - 0.5 * width;
  }
  return best;
}

TEST(Constraints, SoundRowsRightSideIsTheMinimumOfTheBallFormOverLinkAndAxis) {
  // f_s = d² + 2ρd (docs/conventions.md) re-derived as what it stands for: the smallest
  // ‖c(u) − r_s‖² − ρ² over the link and the axis when the link is outside the capsule. Not
  // above it, or the corner rows would not be sufficient; not below it, or they would be
  // looser than they need to be. Inside the capsule f_s = 0.
  const int count = test::test_count(150);
  int outside = 0, inside = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Constraints.SoundRowsRightSideIsTheMinimumOfTheBallForm", c);
    test::StateOptions options = mixed_options(c % 2 == 0);
    options.capsule_probability = 0.8;
    const test::RandomState st = test::random_state(rnd, options);
    ConstraintSet rows = test::assembled_rows(st, braking_times(st.robot, 0, 0), CapsuleRule::Sound);
    int pair_link = -1, pair_obstacle = -1;
    double grid = 0.0;
    for (const ConstraintRow& row : rows) {
      if (row.kind != RowKind::Corner) continue;
      if (row.link != pair_link || row.obstacle != pair_obstacle) {  // the four corners share f_s
        pair_link = row.link, pair_obstacle = row.obstacle;
        grid = grid_min_ball_form(st.kin.point[row.link - 1], st.kin.point[row.link], st.obstacles[row.obstacle]);
        if (grid > 1e-9) ++outside;
        if (grid < -1e-9) ++inside;
      }
      const std::string what = st.describe(rnd) + "link " + std::to_string(row.link) + " obstacle " +
                               std::to_string(row.obstacle) + " corner " + std::to_string(row.corner);
      if (grid < -1e-9) {
        EXPECT_EQ(row.f, 0.0) << what << " grid minimum " << grid;
      } else {
        EXPECT_LE(row.f, std::max(grid, 0.0) + 1e-12) << what;  // the grid can only overestimate
        EXPECT_NEAR(row.f, std::max(grid, 0.0), 1e-10) << what;
      }
    }
  }
  if (count >= 50) {  // not vacuous
    EXPECT_GT(outside, count);
  }
  if (count >= 50) {  // not vacuous
    EXPECT_GT(inside, count / 10);
  }
}

TEST(Constraints, SlowLinkPointImposesNothingInSoundRows) {
  ConstraintRow row;
  row.kind = RowKind::Corner;
  row.braking_time = 0.5;
  row.g_a = Vector3(1, 0, 0);
  row.cone_weight = 0.5 * 0.1;
  row.cone_s = 0.0;
  EXPECT_EQ(row.lhs(Vector3(5e-13, 0, 0), Vector3(1, 1, 1)), 0.0);  // below kMinPointSpeed
  EXPECT_NEAR(row.lhs(Vector3(2e-12, 0, 0), Vector3(1, 1, 1)), 0.5 * 2e-12 + 0.05 * 2e-12, 1e-25);
  EXPECT_NEAR(row.lhs(Vector3(0, 2, 0), Vector3(9, 9, 9)), 0.05 * 2, 1e-15);  // cone only
}

// --- link–obstacle geometry --------------------------------------------------------------

TEST(Constraints, PointObstacleGeometry) {
  const Vector3 r_a(0, 0, 0), r_b(1, 0, 0);
  LinkObstacleGeometry g = link_obstacle_geometry(r_a, r_b, Obstacle::point(Vector3(0.25, 0.3, 0.4)));
  EXPECT_NEAR(g.clearance, 0.5, 1e-15);
  EXPECT_EQ(g.r_obst, Vector3(0.25, 0.3, 0.4));
  EXPECT_NEAR(g.s, 0.25, 1e-15);
  g = link_obstacle_geometry(r_a, r_b, Obstacle::point(Vector3(1.3, 0.4, 0)));
  EXPECT_NEAR(g.clearance, 0.5, 1e-15);
  EXPECT_EQ(g.s, 1.0);
}

TEST(Constraints, PenetratingCapsuleGivesNegativeClearanceZeroFAndAxisPoint) {
  // Link along x; capsule axis crossing it 0.05 m above, radius 0.1: penetration 0.05 m.
  const Vector3 r_a(0, 0, 0), r_b(1, 0, 0);
  const Obstacle capsule = Obstacle::capsule(Vector3(0.4, -1, 0.05), Vector3(0.4, 1, 0.05), 0.1);
  const LinkObstacleGeometry g = link_obstacle_geometry(r_a, r_b, capsule);
  EXPECT_NEAR(g.clearance, -0.05, 1e-15);
  EXPECT_LE((g.r_obst - Vector3(0.4, 0, 0.05)).norm(), 1e-15);  // c* on the axis
  EXPECT_NEAR(test::reference_point_segment_distance(capsule.c0, capsule.c1, g.r_obst), 0.0, 1e-15);
  EXPECT_NEAR(g.s, 0.4, 1e-15);

  // Through assemble_rows: f = 0 and the smallest clearance reported negative.
  Robot robot;
  DhJoint joint;
  joint.a = 1.0;
  joint.braking_time = 0.3;
  robot.joints.push_back(joint);
  Kinematics kin;
  forward_kinematics(robot, JointVector::Zero(1), kin);
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
    ConstraintSet rows(rows_needed(1, 1, rule));
    assemble_rows(kin, braking_times(robot, 0, 0), &capsule, 1, rule, rows);
    ASSERT_EQ(rows.size(), rule == CapsuleRule::Sound ? 4 : 2);
    for (const ConstraintRow& row : rows) EXPECT_EQ(row.f, 0.0);
    EXPECT_NEAR(rows.clearance.min_clearance, -0.05, 1e-15);
    EXPECT_EQ(rows.clearance.link, 1);
    EXPECT_EQ(rows.clearance.obstacle, 0);
  }
}

TEST(Constraints, TouchingCapsuleUsesAxisPoint) {
  const Vector3 r_a(0, 0, 0), r_b(1, 0, 0);
  const Obstacle capsule = Obstacle::capsule(Vector3(0.5, 0, 0.25), Vector3(0.5, 0, 1.0), 0.25);
  const LinkObstacleGeometry g = link_obstacle_geometry(r_a, r_b, capsule);
  EXPECT_EQ(g.clearance, 0.0);
  EXPECT_LE((g.r_obst - Vector3(0.5, 0, 0.25)).norm(), 1e-15);
}

TEST(Constraints, NearestRuleObstaclePointLiesOnCapsuleSurface) {
  // d > 0: r_obst = c* + ρ (r_s* − c*)/‖r_s* − c*‖ is on the surface (distance ρ from the
  // axis), at distance d from the link, and the link point at the returned s is the one
  // nearest to it. d ≤ 0: r_obst is on the axis.
  const int count = test::test_count(500);
  int positive = 0, penetrating = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Constraints.NearestRuleObstaclePointLiesOnCapsuleSurface", c);
    const Vector3 r_a = rnd.vector(-1, 1);
    const Vector3 r_b = rnd.chance(0.1) ? r_a : Vector3(rnd.vector(-1, 1));
    const Vector3 c0 = rnd.vector(-1, 1);
    const Vector3 c1 = rnd.chance(0.1) ? c0 : Vector3(rnd.vector(-1, 1));
    const Obstacle capsule = Obstacle::capsule(c0, c1, rnd.uniform(0.0, 0.6));
    const LinkObstacleGeometry g = link_obstacle_geometry(r_a, r_b, capsule);
    const std::string what = rnd.context() + " link " + test::to_json(r_a) + "–" + test::to_json(r_b) + " capsule " +
                             test::to_json(capsule);
    const double d = reference_clearance(r_a, r_b, capsule);
    EXPECT_NEAR(g.clearance, d, 1e-9) << what;
    ASSERT_GE(g.s, 0.0) << what;
    ASSERT_LE(g.s, 1.0) << what;
    const Vector3 r_s = r_a + g.s * (r_b - r_a);
    const double axis_distance = test::reference_point_segment_distance(c0, c1, g.r_obst);
    if (g.clearance > 0) {
      ++positive;
      EXPECT_NEAR(axis_distance, capsule.radius, 1e-12) << what;
      EXPECT_NEAR((g.r_obst - r_s).norm(), g.clearance, 1e-12) << what;
      EXPECT_NEAR(test::reference_point_segment_distance(r_a, r_b, g.r_obst), g.clearance, 1e-9) << what;
    } else {
      ++penetrating;
      EXPECT_NEAR(axis_distance, 0.0, 1e-12) << what;
      EXPECT_NEAR((g.r_obst - r_s).norm(), g.clearance + capsule.radius, 1e-12) << what;
    }
  }
  if (count >= 50) {  // not vacuous
    EXPECT_GT(positive, count / 10);
  }
  if (count >= 50) {  // not vacuous
    EXPECT_GT(penetrating, count / 20);
  }
}

TEST(Constraints, ClearanceBookkeepingIsTheSmallestOverLinksAndObstacles) {
  const int count = test::test_count(200);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Constraints.ClearanceBookkeepingIsTheSmallestOverLinksAndObstacles", c);
    test::StateOptions options = mixed_options(c % 2 == 0);
    options.min_obstacles = 0;
    const test::RandomState st = test::random_state(rnd, options);
    const int m = static_cast<int>(st.obstacles.size());
    ConstraintSet rows = test::assembled_rows(st, braking_times(st.robot, 0, 0), CapsuleRule::Sound);
    double best = std::numeric_limits<double>::infinity();
    int best_link = 0, best_obstacle = -1;
    for (int i = 1; i <= st.kin.link_count(); ++i) {
      for (int o = 0; o < m; ++o) {
        const double d = reference_clearance(st.kin.point[i - 1], st.kin.point[i], st.obstacles[o]);
        if (d < best) best = d, best_link = i, best_obstacle = o;
      }
    }
    if (m == 0) {
      EXPECT_EQ(rows.clearance.min_clearance, std::numeric_limits<double>::infinity()) << st.describe(rnd);
      EXPECT_EQ(rows.size(), 0);
      continue;
    }
    EXPECT_NEAR(rows.clearance.min_clearance, best, 1e-9) << st.describe(rnd);
    // The smallest pair by reference; ties within rounding may pick another pair.
    const Obstacle& chosen = st.obstacles[rows.clearance.obstacle];
    EXPECT_NEAR(reference_clearance(st.kin.point[rows.clearance.link - 1], st.kin.point[rows.clearance.link], chosen),
                best, 1e-9)
        << st.describe(rnd) << " expected link " << best_link << " obstacle " << best_obstacle;
  }
}

// --- braking times and workspace size -----------------------------------------------------

TEST(Constraints, BrakingTimeIsRunningMaximumPlusDelays) {
  Robot robot;
  for (double tb : {0.1, 0.3, 0.2, 0.5, 0.4}) {
    DhJoint j;
    j.a = 0.2;
    j.braking_time = tb;
    robot.joints.push_back(j);
  }
  robot.tool = Vector3(0, 0, 0.1);
  const BrakingTimes none = braking_times(robot, 0.0, 0.0);
  const double expected[6] = {0.1, 0.3, 0.3, 0.5, 0.5, 0.5};  // tool (link 6) takes t_b,n
  for (int i = 1; i <= 6; ++i) EXPECT_DOUBLE_EQ(none.link[i], expected[i - 1]) << "link " << i;
  const BrakingTimes delayed = braking_times(robot, 0.02, 0.1);
  for (int i = 1; i <= 6; ++i) EXPECT_DOUBLE_EQ(delayed.link[i], expected[i - 1] + 0.12) << "link " << i;

  // Table I: t_b,1 = 377 ms is the largest, so every link brakes in 0.377 s.
  const BrakingTimes irb = braking_times(test::irb140_table1(), 0.0, 0.1);
  for (int i = 1; i <= 6; ++i) EXPECT_DOUBLE_EQ(irb.link[i], 0.477) << "link " << i;

  // Rows carry the braking time of their link.
  Kinematics kin;
  forward_kinematics(robot, JointVector::Constant(5, 0.3), kin);
  const Obstacle obstacle = Obstacle::point(Vector3(0.3, 0.4, 0.5));
  ConstraintSet rows(rows_needed(kin.link_count(), 1, CapsuleRule::Nearest));
  assemble_rows(kin, delayed, &obstacle, 1, CapsuleRule::Nearest, rows);
  ASSERT_EQ(rows.size(), 12);
  for (const ConstraintRow& row : rows) EXPECT_DOUBLE_EQ(row.braking_time, expected[row.link - 1] + 0.12);
}

TEST(Constraints, RowsNeededBoundsEveryAssemblyAndOverflowIsReported) {
  EXPECT_EQ(rows_needed(6, 10, CapsuleRule::Nearest), 120);
  EXPECT_EQ(rows_needed(7, 10, CapsuleRule::Sound), 280);
  EXPECT_EQ(rows_needed(6, 0, CapsuleRule::Sound), 0);
  const int count = test::test_count(100);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Constraints.RowsNeededBoundsEveryAssemblyAndOverflowIsReported", c);
    test::StateOptions options = mixed_options(c % 2 == 0);
    options.max_obstacles = 8;
    const test::RandomState st = test::random_state(rnd, options);
    const int m = static_cast<int>(st.obstacles.size());
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      const int needed = rows_needed(st.kin.link_count(), m, rule);
      ConstraintSet rows(needed);
      assemble_rows(st.kin, braking_times(st.robot, 0, 0), st.obstacles.data(), m, rule, rows);
      EXPECT_FALSE(rows.overflowed()) << st.describe(rnd);
      EXPECT_LE(rows.size(), needed) << st.describe(rnd);
      // One row short of what this assembly needs → overflowed, never out of bounds.
      if (rows.empty()) continue;
      ConstraintSet small(rows.size() - 1);
      assemble_rows(st.kin, braking_times(st.robot, 0, 0), st.obstacles.data(), m, rule, small);
      EXPECT_TRUE(small.overflowed()) << st.describe(rnd);
      EXPECT_EQ(small.size(), rows.size() - 1);
      // Re-assembling into the same set clears the flag.
      assemble_rows(st.kin, braking_times(st.robot, 0, 0), st.obstacles.data(), m, rule, rows);
      EXPECT_FALSE(rows.overflowed());
    }
  }
}

// evaluate_rows (and assemble_rows' values) fold each pair's rows into one: re-derived here
// from the stored rows, row by row.
TEST(Constraints, EvaluatedPairsAreTheLargestOfTheirRows) {
  const int count = test::test_count(200);
  int dropped = 0, dropped_corners = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Constraints.EvaluatedPairsAreTheLargestOfTheirRows", c);
    const test::RandomState st = test::random_state(rnd, mixed_options(c % 2 == 0));
    const int m = static_cast<int>(st.obstacles.size()), pairs = st.kin.link_count() * m;
    const BrakingTimes tb = braking_times(st.robot, 0.01, 0.02);
    PointVelocities v = st.point_velocities();
    const int nan_link = c % 5 == 4 ? rnd.integer(1, st.kin.link_count()) : 0;  // a NaN point velocity
    if (nan_link > 0) v[static_cast<size_t>(nan_link)].x() = std::numeric_limits<double>::quiet_NaN();
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      ConstraintSet rows(rows_needed(st.kin.link_count(), m, rule));
      std::vector<EvaluatedRow> stored(static_cast<size_t>(pairs)), evaluated(static_cast<size_t>(pairs));
      const RowEvaluation s = assemble_rows(st.kin, tb, ObstacleView(st.obstacles.data(), m), rule, rows,
                                            RowValues{&v, stored.data(), pairs});
      const RowEvaluation e =
          evaluate_rows(st.kin, tb, ObstacleView(st.obstacles.data(), m), rule, v, evaluated.data(), pairs);
      EXPECT_FALSE(e.overflowed);
      EXPECT_FALSE(s.overflowed);
      EXPECT_EQ(e.clearance.min_clearance, rows.clearance.min_clearance);
      EXPECT_EQ(e.clearance.link, rows.clearance.link);
      EXPECT_EQ(e.clearance.obstacle, rows.clearance.obstacle);
      ASSERT_EQ(s.count, e.count) << "stored and evaluated rows keep the same pairs";
      int k = 0, kept = 0;
      for (int p = 0; p < pairs; ++p) {
        const int link = p / m + 1, obstacle = p % m;
        double largest = -std::numeric_limits<double>::infinity();
        int first = k, at = -1;
        bool nan = false;
        for (; k < rows.size() && rows[k].link == link && rows[k].obstacle == obstacle; ++k) {
          const double lhs = rows[k].lhs(v);
          EXPECT_EQ(rows[k].f, rows[first].f) << "the rows of a pair share f";
          if (std::isnan(lhs)) nan = true;
          if (lhs > largest || at < 0) largest = lhs, at = k;
        }
        ASSERT_GT(k, first) << "pair " << p << " has rows";
        // A pair that holds at δ = 0 and at δ = 1 (so on all of [0, 1], its rows being
        // homogeneous in δ) may be left out; every other pair must be there.
        if (!nan && 0.0 <= rows[first].f && largest <= rows[first].f &&
            (kept == e.count || evaluated[static_cast<size_t>(kept)].link != link ||
             evaluated[static_cast<size_t>(kept)].obstacle != obstacle)) {
          ++dropped;
          dropped_corners += rows[first].kind == RowKind::Corner ? 1 : 0;
          continue;
        }
        ASSERT_LT(kept, e.count) << "pair " << p << " can bind and is missing\n" << st.describe(rnd);
        for (const EvaluatedRow* r_at : {&stored[static_cast<size_t>(kept)], &evaluated[static_cast<size_t>(kept)]}) {
          const EvaluatedRow& r = *r_at;
          EXPECT_EQ(r.link, link);
          EXPECT_EQ(r.obstacle, obstacle);
          EXPECT_EQ(r.b, rows[first].f);
          if (nan) {
            EXPECT_TRUE(std::isnan(r.a)) << "pair " << p << ": a NaN row must reach the pair\n" << st.describe(rnd);
            continue;
          }
          EXPECT_EQ(r.a, largest) << "pair " << p << "\n" << st.describe(rnd);
          ASSERT_GE(r.row, first);
          ASSERT_LT(r.row, k);
          EXPECT_EQ(rows[r.row].lhs(v), largest);
        }
        ++kept;
      }
      EXPECT_EQ(k, rows.size());
      EXPECT_EQ(kept, e.count);
      // δ of the pairs is δ of the rows.
      if (nan_link == 0) {
        const OneVariableLp::Result from_rows = solve_eq14(rows, v),
                                    from_pairs = solve_line(EvaluatedRows{evaluated.data(), e.count}),
                                    from_stored = solve_line(EvaluatedRows{stored.data(), s.count});
        EXPECT_EQ(from_pairs.status, from_rows.status) << st.describe(rnd);
        EXPECT_EQ(from_pairs.delta, from_rows.delta) << st.describe(rnd);
        EXPECT_EQ(from_pairs.binding, from_stored.binding) << st.describe(rnd);
      }
      // Fewer entries than it needs: overflowed, never out of bounds.
      if (e.count > 0) {
        const RowEvaluation small =
            evaluate_rows(st.kin, tb, ObstacleView(st.obstacles.data(), m), rule, v, evaluated.data(), e.count - 1);
        EXPECT_TRUE(small.overflowed);
        EXPECT_EQ(small.count, e.count - 1);
        const RowEvaluation small_stored = assemble_rows(st.kin, tb, ObstacleView(st.obstacles.data(), m), rule,
                                                         rows, RowValues{&v, stored.data(), e.count - 1});
        EXPECT_TRUE(small_stored.overflowed);
        EXPECT_EQ(small_stored.count, e.count - 1);
      }
    }
  }
  EXPECT_GT(dropped, 0) << "pairs that hold on all of [0, 1] are left out";
  EXPECT_GT(dropped_corners, 0) << "so are pairs of `sound` corner rows";
}

// evaluate_rows_on_line gives each linear row on the line δ u + w: re-derived here row by row.
TEST(Constraints, RowsOnALineAreTheRowsAtItsTwoVelocities) {
  const int count = test::test_count(200);
  int dropped = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Constraints.RowsOnALineAreTheRowsAtItsTwoVelocities", c);
    const test::RandomState st = test::random_state(rnd, mixed_options(c % 2 == 0));
    const int m = static_cast<int>(st.obstacles.size());
    const BrakingTimes tb = braking_times(st.robot, 0.01, 0.02);
    JointVector u(st.robot.dof()), w(st.robot.dof());
    for (int j = 0; j < st.robot.dof(); ++j) u[j] = rnd.uniform(-2.0, 2.0), w[j] = rnd.uniform(-0.5, 0.5);
    PointVelocities v_u{}, v_w{};
    point_velocities(st.kin, u, v_u);
    point_velocities(st.kin, w, v_w);
    ConstraintSet rows(rows_needed(st.kin.link_count(), m, CapsuleRule::Nearest));
    assemble_rows(st.kin, tb, ObstacleView(st.obstacles.data(), m), CapsuleRule::Nearest, rows);
    std::vector<EvaluatedRow> line(static_cast<size_t>(rows.size()));
    const ObstacleView view(st.obstacles.data(), m);
    const RowEvaluation e = evaluate_rows_on_line(st.kin, tb, view, CapsuleRule::Nearest, v_u, v_w, line.data(), rows.size());
    EXPECT_FALSE(e.overflowed);
    EXPECT_EQ(e.clearance.min_clearance, rows.clearance.min_clearance);
    int kept = 0;
    for (int k = 0; k < rows.size(); ++k) {
      const ConstraintRow& row = rows[k];
      const Vector3 &ua = v_u[row.link - 1], &ub = v_u[row.link], &wa = v_w[row.link - 1], &wb = v_w[row.link];
      const double a = row.linear(ua, ub), b = row.f - row.linear(wa, wb);
      // A row that holds at δ = 0 and at δ = 1 holds on all of [0, 1]: it may be left out.
      if (0.0 <= b && a <= b) {
        ++dropped;
        if (kept < e.count) {
          EXPECT_NE(line[static_cast<size_t>(kept)].row, k) << "row " << k;
        }
        continue;
      }
      ASSERT_LT(kept, e.count) << "row " << k << " can bind and is missing\n" << st.describe(rnd);
      const EvaluatedRow& r = line[static_cast<size_t>(kept++)];
      EXPECT_EQ(r.a, a) << "row " << k << "\n" << st.describe(rnd);
      EXPECT_EQ(r.b, b) << "row " << k << "\n" << st.describe(rnd);
      EXPECT_EQ(r.row, k);
      EXPECT_EQ(r.link, row.link);
      EXPECT_EQ(r.obstacle, row.obstacle);
    }
    EXPECT_EQ(kept, e.count);
    // δ on the line is eq. (12)'s δ from the rows.
    const OneVariableLp::Result from_rows = solve_eq12(rows, v_u, v_w), from_line = solve_line(EvaluatedRows{line.data(), e.count});
    EXPECT_EQ(from_line.status, from_rows.status) << st.describe(rnd);
    EXPECT_EQ(from_line.delta, from_rows.delta) << st.describe(rnd);
    EXPECT_EQ(from_line.binding, from_rows.binding) << st.describe(rnd);
    // Norm rows are not linear in δ; too little room: both refused, never out of bounds.
    EXPECT_TRUE(evaluate_rows_on_line(st.kin, tb, view, CapsuleRule::Sound, v_u, v_w, line.data(), rows.size()).overflowed);
    if (e.count > 0) {
      const RowEvaluation small =
          evaluate_rows_on_line(st.kin, tb, view, CapsuleRule::Nearest, v_u, v_w, line.data(), e.count - 1);
      EXPECT_TRUE(small.overflowed);
      EXPECT_LE(small.count, e.count - 1);
    }
  }
  EXPECT_GT(dropped, 0) << "rows that hold on all of [0, 1] are left out";
}

// The pairs are the stored `nearest` rows, pair p as rows 2p and 2p + 1, and their excess at any
// velocity field is each stored row's lhs − f, bit for bit.
TEST(Constraints, PairsAreThePaperRowsAndTheirExcessIsTheRowsExcess) {
  const int count = test::test_count(200);
  int positive = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Constraints.PairsAreThePaperRowsAndTheirExcessIsTheRowsExcess", c);
    const test::RandomState st = test::random_state(rnd, mixed_options(c % 2 == 0));
    const int m = static_cast<int>(st.obstacles.size());
    const BrakingTimes tb = braking_times(st.robot, 0.01, 0.02);
    const ObstacleView view(st.obstacles.data(), m);
    ConstraintSet rows(rows_needed(st.kin.link_count(), m, CapsuleRule::Nearest));
    assemble_rows(st.kin, tb, view, CapsuleRule::Nearest, rows);
    PairStorage storage(st.kin.link_count() * m);
    const RowEvaluation e = assemble_pairs(st.kin, tb, view, CapsuleRule::Nearest, storage);
    ASSERT_FALSE(e.overflowed);
    EXPECT_EQ(e.clearance.min_clearance, rows.clearance.min_clearance);
    EXPECT_EQ(e.clearance.link, rows.clearance.link);
    EXPECT_EQ(e.clearance.obstacle, rows.clearance.obstacle);
    const PaperPairs pairs = storage.view(e.count, m);
    ASSERT_EQ(pairs.rows(), rows.size()) << st.describe(rnd);
    JointVector qdot(st.robot.dof());
    for (int j = 0; j < st.robot.dof(); ++j) qdot[j] = rnd.uniform(-3.0, 3.0);
    PointVelocities v{};
    point_velocities(st.kin, qdot, v);
    std::vector<double> excess(static_cast<size_t>(rows.size()), -1.0);
    const double largest = paper_excess(st.kin, tb, pairs, v, excess.data());
    double expected = 0.0;
    for (int k = 0; k < rows.size(); ++k) {
      const ConstraintRow &row = rows[k], built = paper_row(st.kin, tb, pairs, k);
      EXPECT_EQ(built.link, row.link) << "row " << k;
      EXPECT_EQ(built.obstacle, row.obstacle) << "row " << k;
      EXPECT_EQ(built.kind, row.kind) << "row " << k;
      EXPECT_EQ(built.braking_time, row.braking_time) << "row " << k;
      EXPECT_EQ(built.g_a, row.g_a) << "row " << k;
      EXPECT_EQ(built.g_b, row.g_b) << "row " << k;
      EXPECT_EQ(built.cone_weight, 0.0) << "row " << k;
      EXPECT_EQ(built.f, row.f) << "row " << k;
      EXPECT_EQ(excess[static_cast<size_t>(k)], row.lhs(v) - row.f) << "row " << k << "\n" << st.describe(rnd);
      expected = std::max(expected, row.lhs(v) - row.f);
    }
    EXPECT_EQ(largest, expected) << st.describe(rnd);
    EXPECT_EQ(paper_excess(st.kin, tb, pairs, v), largest);
    positive += largest > 0.0 ? 1 : 0;
    // A NaN anywhere is a NaN; `sound` rows are no pairs; too little room is reported.
    if (m > 0) {
      PointVelocities bad = v;
      bad[static_cast<size_t>(st.kin.link_count())].x() = std::numeric_limits<double>::quiet_NaN();
      EXPECT_TRUE(std::isnan(paper_excess(st.kin, tb, pairs, bad)));
      PairStorage other(e.count), small_storage(e.count - 1);
      EXPECT_TRUE(assemble_pairs(st.kin, tb, view, CapsuleRule::Sound, other).overflowed);
      const RowEvaluation small = assemble_pairs(st.kin, tb, view, CapsuleRule::Nearest, small_storage);
      EXPECT_TRUE(small.overflowed);
      EXPECT_EQ(small.count, e.count - 1);
    }
  }
  EXPECT_GT(positive, 0) << "some velocity fields violate a row";
}

}  // namespace
}  // namespace pathsafe
