// Robot::link_radius (link_obstacles.hpp): link i with capsule radius r_i is the bare segment
// against every obstacle grown by r_i, their Minkowski sum.
//   - every link with radius r: the same status, δ, q̇, binding row and clearances as the bare
//     robot with every obstacle's radius increased by r (a point becoming a sphere, built here),
//     on every formulation × capsule rule × backend of this build, with the exact criterion in
//     eq11 / eq12 and with human motion;
//   - only link k with a radius: link k's rows are the bare robot's against the grown obstacles,
//     every other link's those against the obstacles as they are; eq14's δ is eq. (15) over those
//     rows, min_clearance the test's own per-link distances, and `exact` agrees with lib's
//     solve_exact over a per-link list built here;
//   - validate() names `link_radius` or `link_radius[k]`.
// PATHSAFE_TEST_COUNT / PATHSAFE_TEST_SEED as every randomized test; a failure prints the case as
// a scenario file (the bare robot and obstacles) with the radius.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "pathsafe/cycle.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/link_obstacles.hpp"
#include "pathsafe/tolerances.hpp"
#include "support/backends.hpp"
#include "support/randomizer.hpp"
#include "support/robots.hpp"
#include "support/scene.hpp"

namespace pathsafe {
namespace {

using test::kPi;

/// Same answer [1, m, rad/s], relative to 1 + |value|: both runs see the same numbers, so the
/// answers should be equal to the bit; this is the slack of a backend that differs in rounding
/// from one run to the next.
constexpr double kSame = 1e-12;
/// A slow backend (ipopt) runs every kSlowStride-th case; the exact criterion in eq11 / eq12 (a
/// program solved again per refinement round) runs on every fourth case run.
constexpr int kSlowStride = 10;
/// The test's own link–obstacle distance (dense samples, ternary search) against lib's closed form [m].
constexpr double kGeometryTolerance = 1e-9;

/// The obstacle grown by r, built without the library: radius ρ + r, a point as the sphere of radius r.
Obstacle grown_by(const Obstacle& o, double r) {
  Obstacle g = o;
  g.kind = Obstacle::Kind::Capsule;
  g.c1 = o.is_point() ? o.c0 : o.c1;
  g.v1 = o.is_point() ? o.v0 : o.v1;
  g.radius = o.radius + r;
  return g;
}

struct Case {
  Robot robot;  ///< bare
  JointVector q, qdot_nom;
  std::vector<Obstacle> obstacles;
  Task task;
  std::string context;

  std::string describe(const std::vector<double>& radii) const {
    Scenario sc;
    sc.robot = robot;
    sc.robot.link_radius = radii;
    sc.q = q;
    sc.qdot = qdot_nom;
    sc.obstacles = obstacles;
    sc.task = task;
    std::ostringstream s;
    s << context << "\n" << scenario_to_json(sc);
    return s.str();
  }
};

/// The IRB 140 (pose task), a random 3- or 6-joint chain (position or pose task: J square) or a
/// random chain of 2–7 joints (either task), 1–4 obstacles (points, capsules and spheres, some with
/// measured velocities) `gap` + 3–40 cm from a link point, x' = J q̇_nom and K ε toward a pose 1 cm off.
Case make_case(test::Randomizer& rnd, double gap) {
  Case c;
  c.context = rnd.context();
  const double kind = rnd.uniform(0.0, 1.0);
  bool pose = true;
  if (kind < 0.3) {
    c.robot = test::irb140(rnd.chance(0.5));
  } else if (kind < 0.8) {
    pose = rnd.chance(0.5);
    c.robot = rnd.robot(pose ? 6 : 3, pose ? 6 : 3, 0.5);
  } else {
    pose = rnd.chance(0.5);
    c.robot = rnd.robot(2, 7, 0.5);
  }
  const int n = c.robot.dof();
  c.q = rnd.joint_vector(n, -kPi, kPi);
  c.qdot_nom = rnd.joint_vector(n, -1.0, 1.0);
  Kinematics kin;
  forward_kinematics(c.robot, c.q, kin);
  const int count = rnd.integer(1, 4);
  for (int k = 0; k < count; ++k) {
    Obstacle o = rnd.obstacle_near(kin, 0.6, gap + 0.03, gap + 0.4);
    if (rnd.chance(0.3)) {
      o.v0 = rnd.vector(-0.5, 0.5);
      o.v1 = o.is_point() ? o.v0 : Vector3(rnd.vector(-0.5, 0.5));
      o.has_velocity = true;
    }
    c.obstacles.push_back(o);
  }
  c.task.space = pose ? TaskSpace::Pose : TaskSpace::Position;
  TaskJacobian J;
  task_jacobian(kin, c.task.position_only(), J);
  c.task.xdot = J * c.qdot_nom;
  c.task.K = TaskVector::Constant(c.task.size(), 2.0);
  DesiredPose x_des;
  x_des.position = kin.tcp() + rnd.vector(-0.01, 0.01);
  x_des.orientation = Eigen::Quaterniond(kin.tcp_rotation);
  c.task.x_des = x_des;
  return c;
}

/// One configuration of the cycle.
struct Pair {
  Formulation formulation;
  CapsuleRule rule;
  Criterion criterion;
  HumanMotion motion;
  std::string name(const std::string& backend) const {
    return backend + " " + std::string(to_string(formulation)) + (rule == CapsuleRule::Sound ? " sound" : " nearest") +
           (criterion == Criterion::Exact ? " criterion exact" : "") + " human motion " +
           std::string(to_string(motion));
  }
};

std::vector<Pair> pairs() {
  std::vector<Pair> out;
  for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact})
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound})
      for (Criterion criterion : {Criterion::Rows, Criterion::Exact})
        for (HumanMotion motion : {HumanMotion::None, HumanMotion::Measured}) {
          if (criterion == Criterion::Exact && !needs_task(f)) continue;
          out.push_back({f, rule, criterion, motion});
        }
  return out;
}

struct CycleRun {
  CycleOutput out;
  ConstraintSet rows;
};

/// One update of a fresh cycle on `robot` at the case's state against `obstacles`.
CycleRun run_cycle(const Case& c, const Robot& robot, const std::vector<Obstacle>& obstacles, const Pair& p,
                   Solver& solver) {
  CycleOptions options;
  options.formulation = p.formulation;
  options.capsule_rule = p.rule;
  options.criterion = p.criterion;
  options.human_motion.model = p.motion;
  // A slow person (0.2 m/s, 1 cm): grown obstacles that still let the robot move in most cases.
  options.human_motion.human_speed = 0.2;
  options.human_motion.human_acceleration = 0.5;
  options.human_motion.sensing_uncertainty = 0.01;
  options.t_comm = 0.1;
  options.max_obstacles = static_cast<int>(obstacles.size());
  SafetyCycle cycle(robot, options, solver);
  CycleInput in;
  in.q = c.q;
  in.qdot_nom = c.qdot_nom;
  in.obstacles = obstacles.data();
  in.obstacle_count = static_cast<int>(obstacles.size());
  in.task = &c.task;
  in.obstacle_age = 0.02;
  CycleRun r;
  cycle.update(in, r.out);
  r.rows = cycle.rows();
  return r;
}

void expect_same_output(const CycleOutput& a, const CycleOutput& b, int dof) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_NEAR(a.delta, b.delta, kSame);
  for (int j = 0; j < dof; ++j) EXPECT_NEAR(a.qdot[j], b.qdot[j], kSame * (1.0 + std::abs(b.qdot[j]))) << "joint " << j;
  EXPECT_EQ(a.binding_row, b.binding_row);
  EXPECT_EQ(a.binding_link, b.binding_link);
  EXPECT_EQ(a.binding_obstacle, b.binding_obstacle);
  EXPECT_NEAR(a.min_clearance, b.min_clearance, kSame);
  EXPECT_NEAR(a.row_clearance, b.row_clearance, kSame);
}

// --- inflated() and the view --------------------------------------------------------------

TEST(LinkRadius, InflatedIsTheMinkowskiSum) {
  const Obstacle p = Obstacle::point(Vector3(1, 2, 3), Vector3(0.1, 0, 0));
  const Obstacle sphere = inflated(p, 0.05);
  EXPECT_FALSE(sphere.is_point());
  EXPECT_EQ(sphere.c0, p.c0);
  EXPECT_EQ(sphere.c1, p.c0);
  EXPECT_EQ(sphere.v1, p.v0);
  EXPECT_TRUE(sphere.has_velocity);
  EXPECT_EQ(sphere.radius, 0.05);
  EXPECT_TRUE(inflated(p, 0.0).is_point()) << "r = 0 keeps the paper's point";
  const Obstacle capsule = Obstacle::capsule(Vector3(0, 0, 0), Vector3(1, 0, 0), 0.1);
  EXPECT_EQ(inflated(capsule, 0.05).radius, 0.1 + 0.05);
  // Clearance from the link's surface: the segment–axis distance − ρ − r.
  const Vector3 a(0, 1, 0), b(1, 1, 0);
  EXPECT_NEAR(link_obstacle_geometry(a, b, inflated(capsule, 0.05)).clearance, 1.0 - 0.1 - 0.05, 1e-15);
}

TEST(LinkRadius, ViewIsTheSharedListWithoutRadii) {
  const Robot bare = test::irb140_table1();
  const std::vector<Obstacle> obstacles = {Obstacle::point(Vector3(0.5, 0, 0)),
                                           Obstacle::capsule(Vector3(0, 0.5, 0), Vector3(0, 0.6, 0), 0.1)};
  const ObstacleView shared = link_obstacles(bare, obstacles.data(), 2, nullptr);
  EXPECT_FALSE(shared.per_link());
  EXPECT_EQ(&shared(3, 1), &obstacles[1]);

  Robot capsules = bare;
  capsules.link_radius = {0.0, 0.1, 0.2, 0.0, 0.0, 0.05};
  std::vector<Obstacle> seen(static_cast<size_t>(capsules.link_count()) * obstacles.size());
  const ObstacleView per_link = link_obstacles(capsules, obstacles.data(), 2, seen.data());
  ASSERT_TRUE(per_link.per_link());
  for (int i = 1; i <= capsules.link_count(); ++i) {
    const double r = capsules.link_radius[static_cast<size_t>(i - 1)];
    EXPECT_EQ(per_link(i, 0).radius, r);
    EXPECT_EQ(per_link(i, 0).is_point(), r == 0.0);
    EXPECT_EQ(per_link(i, 1).radius, 0.1 + r);
  }
}

// --- the property over every backend --------------------------------------------------------

class LinkRadiusBackend : public ::testing::TestWithParam<std::string> {};

TEST_P(LinkRadiusBackend, UniformRadiusEqualsGrownObstacles) {
  const test::Backend& backend = *test::find_backend(GetParam());
  const int count = test::test_count(40);
  const int stride = backend.slow ? kSlowStride : 1;
  int compared = 0, optimal = 0;
  for (int k = 0; k < count; k += stride) {
    test::Randomizer rnd("LinkRadius.uniform", static_cast<std::uint64_t>(k));
    const double r = rnd.uniform(0.005, 0.08);
    const Case c = make_case(rnd, r);
    Robot capsules = c.robot;
    capsules.link_radius.assign(static_cast<size_t>(c.robot.link_count()), r);
    std::vector<Obstacle> grown;
    for (const Obstacle& o : c.obstacles) grown.push_back(grown_by(o, r));
    for (const Pair& p : pairs()) {
      std::unique_ptr<Solver> a = backend.make(), b = backend.make();
      if (!a->supports(p.formulation, p.rule)) continue;
      if (p.criterion == Criterion::Exact && k % (4 * stride) != 0) continue;  // many solves per cycle
      SCOPED_TRACE(p.name(GetParam()) + ", r = " + std::to_string(r) + "\n" + c.describe(capsules.link_radius));
      const CycleRun with_radius = run_cycle(c, capsules, c.obstacles, p, *a);
      const CycleRun bare = run_cycle(c, c.robot, grown, p, *b);
      expect_same_output(with_radius.out, bare.out, c.robot.dof());
      ++compared;
      optimal += with_radius.out.status == Status::Optimal && with_radius.out.delta > 0.0;
      if (::testing::Test::HasFailure()) return;
    }
  }
  std::printf("[ info ] %s: %d runs compared, %d moving\n", GetParam().c_str(), compared, optimal);
  EXPECT_GT(compared, 0);
  EXPECT_GT(optimal, compared / 4) << "the cases should mostly let the robot move";
}

INSTANTIATE_TEST_SUITE_P(LinkRadius, LinkRadiusBackend, ::testing::ValuesIn(test::backend_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return test::backend_test_name(info.param);
                         });

// --- one link with a radius -----------------------------------------------------------------

using RowKey = std::tuple<int, int, int, int>;  // link, obstacle, kind, corner
std::map<RowKey, ConstraintRow> by_key(const ConstraintSet& rows) {
  std::map<RowKey, ConstraintRow> out;
  for (const ConstraintRow& row : rows) out[{row.link, row.obstacle, static_cast<int>(row.kind), row.corner}] = row;
  return out;
}

void expect_same_row(const ConstraintRow& x, const ConstraintRow& y) {
  EXPECT_EQ(x.braking_time, y.braking_time);
  EXPECT_NEAR((x.g_a - y.g_a).norm(), 0.0, kSame);
  EXPECT_NEAR((x.g_b - y.g_b).norm(), 0.0, kSame);
  EXPECT_NEAR(x.cone_weight, y.cone_weight, kSame);
  EXPECT_EQ(x.cone_s, y.cone_s);
  EXPECT_NEAR(x.f, y.f, kSame);
}

/// eq. (15) over `rows` at q̇_nom: min(1, min over a_k > 0 of f_k / a_k), with a_k = row(q̇_nom).
double eq15(const std::vector<ConstraintRow>& rows, const PointVelocities& v_nom) {
  double delta = 1.0;
  for (const ConstraintRow& row : rows) {
    const double a = row.lhs(v_nom);
    if (a > kZeroRowCoefficient) delta = std::min(delta, row.f / a);
  }
  return std::max(delta, 0.0);
}

/// Link i of the chain as a chain of its own, for the test's own distance.
Kinematics one_link(const Kinematics& kin, int i) {
  Kinematics one;
  one.dof = 1;
  one.point[0] = kin.point[i - 1];
  one.point[1] = kin.point[i];
  return one;
}

/// `exact` on the robot with only link k's radius: every fast exact backend against lib's solve_exact
/// over a per-link list built here (link-major, link k's entries grown), within the certified
/// tolerance (1e-3) below and the sampled reference's own 1e-5.
void expect_exact_is_the_per_link_one(const Case& c, const Robot& one, int k, const std::vector<Obstacle>& grown,
                                      const Kinematics& kin, const PointVelocities& v_nom) {
  const int m = static_cast<int>(c.obstacles.size());
  std::vector<Obstacle> per_link;
  for (int i = 1; i <= c.robot.link_count(); ++i)
    for (size_t o = 0; o < c.obstacles.size(); ++o) per_link.push_back(i == k ? grown[o] : c.obstacles[o]);
  const BrakingTimes tb = braking_times(c.robot, 0.0, 0.1);
  const ExactDelta reference = solve_exact(kin, v_nom, tb, ObstacleView(per_link.data(), m, m));
  const Pair exact{Formulation::Exact, CapsuleRule::Sound, Criterion::Rows, HumanMotion::None};
  for (const test::Backend& b : test::backends()) {
    std::unique_ptr<Solver> solver = b.make();
    if (b.slow || !solver->supports(Formulation::Exact, CapsuleRule::Sound)) continue;
    const CycleRun run = run_cycle(c, one, c.obstacles, exact, *solver);
    SCOPED_TRACE(std::string(b.name) + " exact");
    ASSERT_EQ(run.out.status == Status::Infeasible, reference.status == Status::Infeasible) << run.out.reason;
    if (reference.status != Status::Optimal || run.out.status != Status::Optimal) continue;
    EXPECT_LE(run.out.delta, reference.delta + 1e-5);
    EXPECT_GE(run.out.delta, reference.delta * (1.0 - 2e-3) - 1e-5);
  }
}

TEST(LinkRadius, OneLinkSeesTheGrownObstaclesAndTheOthersDoNot) {
  const int count = test::test_count(100);
  const test::Backend* closed_form = test::find_backend("closed-form");
  ASSERT_NE(closed_form, nullptr);
  int checked = 0;
  for (int n = 0; n < count; ++n) {
    test::Randomizer rnd("LinkRadius.one_link", static_cast<std::uint64_t>(n));
    const double r = rnd.uniform(0.005, 0.08);
    const Case c = make_case(rnd, r);
    const int k = rnd.integer(1, c.robot.link_count());
    Robot one = c.robot;
    one.link_radius.assign(static_cast<size_t>(c.robot.link_count()), 0.0);
    one.link_radius[static_cast<size_t>(k - 1)] = r;
    std::vector<Obstacle> grown;
    for (const Obstacle& o : c.obstacles) grown.push_back(grown_by(o, r));
    SCOPED_TRACE("link " + std::to_string(k) + ", r = " + std::to_string(r) + "\n" + c.describe(one.link_radius));

    Kinematics kin;
    forward_kinematics(c.robot, c.q, kin);
    PointVelocities v_nom;
    point_velocities(kin, c.qdot_nom, v_nom);
    // The test's own clearance: link k to the grown obstacles, every other link to the obstacles.
    double expected_clearance = std::numeric_limits<double>::infinity();
    for (int i = 1; i <= c.robot.link_count(); ++i)
      for (size_t o = 0; o < c.obstacles.size(); ++o)
        expected_clearance = std::min(expected_clearance,
                                      test::chain_clearance(one_link(kin, i), i == k ? grown[o] : c.obstacles[o]));

    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      const Pair eq14{Formulation::Eq14, rule, Criterion::Rows, HumanMotion::None};
      std::unique_ptr<Solver> s1 = closed_form->make(), s2 = closed_form->make(), s3 = closed_form->make();
      const CycleRun with_radius = run_cycle(c, one, c.obstacles, eq14, *s1);
      const CycleRun bare = run_cycle(c, c.robot, c.obstacles, eq14, *s2);
      const CycleRun all_grown = run_cycle(c, c.robot, grown, eq14, *s3);
      const std::map<RowKey, ConstraintRow> rows = by_key(with_radius.rows), others = by_key(bare.rows),
                                            link_k = by_key(all_grown.rows);
      std::vector<ConstraintRow> expected_rows;
      for (const auto& [key, row] : others)
        if (std::get<0>(key) != k) expected_rows.push_back(row);
      for (const auto& [key, row] : link_k)
        if (std::get<0>(key) == k) expected_rows.push_back(row);
      ASSERT_EQ(rows.size(), expected_rows.size());
      for (const ConstraintRow& want : expected_rows) {
        const auto got = rows.find({want.link, want.obstacle, static_cast<int>(want.kind), want.corner});
        ASSERT_NE(got, rows.end()) << "no row for link " << want.link << ", obstacle " << want.obstacle;
        expect_same_row(got->second, want);
      }
      EXPECT_NEAR(with_radius.out.min_clearance, expected_clearance, kGeometryTolerance);
      ASSERT_EQ(with_radius.out.status, Status::Optimal) << with_radius.out.reason;
      EXPECT_NEAR(with_radius.out.delta, eq15(expected_rows, v_nom), kSame);
    }

    expect_exact_is_the_per_link_one(c, one, k, grown, kin, v_nom);
    ++checked;
    if (::testing::Test::HasFailure()) return;
  }
  EXPECT_EQ(checked, count);
}

// --- validation -----------------------------------------------------------------------------

void expect_invalid(const Robot& robot, const std::string& field) {
  try {
    validate(robot);
    ADD_FAILURE() << "no error; expected one for '" << field << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind(field + ": ", 0), 0u) << e.what();
  }
}

TEST(LinkRadius, ValidateNamesTheField) {
  Robot robot = test::irb140_table1_with_tool(Vector3(0, 0, 0.1));  // seven links
  robot.link_radius.assign(7, 0.05);
  EXPECT_NO_THROW(validate(robot));
  robot.link_radius.assign(6, 0.05);
  expect_invalid(robot, "link_radius");
  robot.link_radius.assign(7, 0.05);
  robot.link_radius[2] = -0.01;
  expect_invalid(robot, "link_radius[2]");
  robot.link_radius[2] = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(robot, "link_radius[2]");
  robot.link_radius[2] = std::numeric_limits<double>::infinity();
  expect_invalid(robot, "link_radius[2]");
}

}  // namespace
}  // namespace pathsafe
