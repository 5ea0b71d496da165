// Human motion (human_motion.hpp, docs/human-motion.md): at the δ of the grown obstacles no
// position the person can reach within a link's stopping time enters that link's stopping
// balls; zero growth gives the paper's rows exactly; bad values are rejected by name.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "pathsafe/cycle.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/geometry.hpp"
#include "pathsafe/human_motion.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "pathsafe/solvers/native.hpp"
#include "pathsafe/solvers/registry.hpp"
#include "support/print.hpp"
#include "support/randomizer.hpp"
#include "support/robots.hpp"

namespace pathsafe {
namespace {

struct State {
  Robot robot;
  JointVector q, qdot;
  std::vector<Obstacle> obstacles;
  double age = 0.0;
};

// A random state of the IRB 140 (Table I) or the iiwa, 1–3 obstacles 0.3–1.5 m (by default) from a
// point of the arm and, where it can be found, `keep_out` from all of it, each moving at up to
// 1.6 m/s (both capsule ends independently).
State random_state(test::Randomizer& rng, double min_gap = 0.3, double max_gap = 1.5, double keep_out = 0.0) {
  static const double kIiwaBraking[7] = {0.30, 0.30, 0.25, 0.25, 0.20, 0.20, 0.15};
  State st;
  st.robot = rng.chance(0.5) ? test::irb140_table1() : test::iiwa_dh("iiwa", kIiwaBraking, true);
  const int n = st.robot.dof();
  st.q = rng.joint_vector(n, -3.0, 3.0);
  st.qdot = rng.joint_vector(n, -1.5, 1.5);
  Kinematics kin;
  forward_kinematics(st.robot, st.q, kin);
  const int count = rng.integer(1, 3);
  for (int k = 0; k < count; ++k) {
    Obstacle o = rng.obstacle_near(kin, 0.6, min_gap, max_gap);
    for (int retry = 0; retry < 50 && test::chain_clearance(kin, o) < keep_out; ++retry)
      o = rng.obstacle_near(kin, 0.6, min_gap, max_gap);
    o.v0 = rng.unit_vector() * rng.uniform(0.0, 1.6);
    o.v1 = o.is_point() ? o.v0 : Vector3(rng.unit_vector() * rng.uniform(0.0, 1.6));
    o.has_velocity = rng.chance(0.8);
    st.obstacles.push_back(o);
  }
  st.age = rng.chance(0.5) ? rng.uniform(0.0, 0.033) : 0.0;
  return st;
}

CycleOptions with_delays(CycleOptions options) {
  options.t_react = 0.1;
  options.t_comm = 0.1;
  options.max_obstacles = 4;
  return options;
}

CycleOutput run(const State& st, const CycleOptions& options, Solver& solver) {
  SafetyCycle cycle(st.robot, options, solver);
  CycleInput in;
  in.q = st.q;
  in.qdot_nom = st.qdot;
  in.obstacles = st.obstacles.data();
  in.obstacle_count = static_cast<int>(st.obstacles.size());
  in.obstacle_age = st.age;
  CycleOutput out;
  cycle.update(in, out);
  return out;
}

// The person's worst position at time τ after sensing, against the stopping ball of link point
// s: each axis end displaced toward the ball's centre by what the model allows (worst-case:
// v_h τ; measured: v_k τ and a_h τ² / 2 toward the centre), the radius grown by C + Z_d + Z_r.
// Returns the ball-form margin (exact_criterion.hpp) of that displaced capsule; +inf for a point at
// rest, whose ball is empty (eq. 2 reads 0 ≥ 0).
double worst_margin_at(const Vector3& r_a, const Vector3& r_b, const Vector3& v_a, const Vector3& v_b, double t_b,
                       const Obstacle& o, const HumanMotionOptions& h, double s, double tau) {
  const Vector3 r_s = r_a + s * (r_b - r_a), v_s = v_a + s * (v_b - v_a);
  if (v_s.norm() < 1e-12) return std::numeric_limits<double>::infinity();  // at rest: eq. (2) holds, its ball is empty
  const Vector3 centre = r_s + 0.5 * t_b * v_s;
  const bool measured = h.model == HumanMotion::Measured && o.has_velocity;
  const Vector3 d0 = measured ? Vector3(tau * o.v0) : Vector3::Zero();
  const Vector3 d1 = measured ? Vector3(tau * o.v1) : Vector3::Zero();
  const SegmentPoint near = closest_point_on_segment(o.c0 + d0, o.c1 + d1, centre);
  const Vector3 toward = near.distance > 0.0 ? Vector3((centre - near.closest) / near.distance) : Vector3::UnitX();
  const double reach = measured ? 0.5 * h.human_acceleration * tau * tau : h.human_speed * tau;
  // The person is never faster than v_h: a measured displacement stays within v_h τ.
  const auto within_speed = [&](Vector3 d) {
    d += reach * toward;
    const double limit = h.human_speed * tau;
    return d.norm() > limit ? Vector3(d * (limit / d.norm())) : d;
  };
  const Obstacle displaced = Obstacle::capsule(o.c0 + within_speed(d0), o.c1 + within_speed(d1), o.radius + h.margin());
  return exact_margin_at(r_a, r_b, v_a, v_b, t_b, displaced, s);
}

// Every link, 101 values of s, 21 of τ ∈ [0, t_b,i + age]: the smallest margin.
double reachable_margin(const State& st, const CycleOutput& out, const CycleOptions& options,
                        const HumanMotionOptions& h) {
  Kinematics kin;
  forward_kinematics(st.robot, st.q, kin);
  PointVelocities v{};
  point_velocities(kin, out.qdot, v);
  const BrakingTimes tb = braking_times(st.robot, options.t_react, options.t_comm);
  double worst = std::numeric_limits<double>::infinity();
  for (int i = 1; i <= kin.link_count(); ++i)
    for (const Obstacle& o : st.obstacles)
      for (int k = 0; k <= 20; ++k) {
        const double tau = (tb.link[i] + st.age) * k / 20.0;
        for (int j = 0; j <= 100; ++j) {
          worst = std::min(worst, worst_margin_at(kin.point[i - 1], kin.point[i], v[i - 1], v[i], tb.link[i], o, h,
                                                  j / 100.0, tau));
        }
      }
  return worst;
}

TEST(HumanMotion, GrownObstaclesKeepTheReachableSetOutOfEveryStoppingBall) {
  const int count = test::test_count(150);
  int scaled = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("HumanMotion.Sufficient", static_cast<std::uint64_t>(k));
    const State st = random_state(rng);
    for (HumanMotion model : {HumanMotion::WorstCase, HumanMotion::Measured}) {
      for (Formulation f : {Formulation::Eq14, Formulation::Exact}) {
        CycleOptions options = with_delays({});
        options.formulation = f;
        options.capsule_rule = CapsuleRule::Sound;  // every grown obstacle is a capsule
        options.human_motion.model = model;
        ClosedFormSolver closed_form;
        NativeSolver native;
        Solver& solver = f == Formulation::Eq14 ? static_cast<Solver&>(closed_form) : native;
        const CycleOutput out = run(st, options, solver);
        if (out.status != Status::Optimal || out.delta == 0.0) continue;
        scaled += out.delta < 1.0;
        const double margin = reachable_margin(st, out, options, options.human_motion);
        EXPECT_GE(margin, -1e-9) << rng.context() << " " << to_string(model) << " " << to_string(f)
                                 << " delta " << out.delta << "\n"
                                 << test::scenario_json(st.robot, st.q, st.qdot, st.obstacles.data(),
                                                        static_cast<int>(st.obstacles.size()), 0.1, 0.1);
      }
    }
  }
  EXPECT_GT(scaled, count / 4) << "too few states where the person's motion limits delta";
}

// Every backend of the build solves the grown problem: eq. 14 within its δ tolerance of the closed
// form, `exact` against the library's sampled solve_exact on obstacles the test grows per link
// (native's certified answer may lie up to its 1e-3 relative gap below).
TEST(HumanMotion, EveryBackendSolvesTheGrownProblem) {
  const int count = test::test_count(64);
  int compared = 0, scaled = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("HumanMotion.Backends", static_cast<std::uint64_t>(k));
    const State st = random_state(rng, 0.65, 1.0, 0.65);  // beyond the worst-case growth v_h t_b + Z_d
    const HumanMotion model = k % 2 == 0 ? HumanMotion::WorstCase : HumanMotion::Measured;
    CycleOptions options = with_delays({});
    options.t_react = options.t_comm = 0.0;  // growth v_h t_b ≈ 0.5–0.6 m: room for δ in (0, 1)
    options.capsule_rule = CapsuleRule::Sound;
    options.human_motion.model = model;
    Kinematics kin;
    forward_kinematics(st.robot, st.q, kin);
    PointVelocities v{};
    point_velocities(kin, st.qdot, v);
    const BrakingTimes tb = braking_times(st.robot, options.t_react, options.t_comm);
    const int m = static_cast<int>(st.obstacles.size());
    std::vector<Obstacle> per_link;
    for (int i = 1; i <= kin.link_count(); ++i)
      for (const Obstacle& o : st.obstacles) per_link.push_back(grown(o, tb.link[i] + st.age, options.human_motion));
    const ExactDelta reference = solve_exact(kin, v, tb, ObstacleView(per_link.data(), m, m), 256);
    scaled += reference.status == Status::Optimal && reference.delta > 0.0 && reference.delta < 1.0;
    ClosedFormSolver closed_form;
    const double eq14 = run(st, options, closed_form).delta;
    for (const Backend& b : backends()) {
      if (b.slow && k % 8 != 0) continue;
      for (Formulation f : {Formulation::Eq14, Formulation::Exact}) {
        std::unique_ptr<Solver> solver = b.make();
        if (!solver->supports(f, CapsuleRule::Sound)) continue;
        options.formulation = f;
        const CycleOutput out = run(st, options, *solver);
        const std::string what = rng.context() + " " + std::string(b.name) + " " + std::string(to_string(f));
        ++compared;
        if (f == Formulation::Eq14) {
          EXPECT_NEAR(out.delta, eq14, b.delta_tolerance) << what;
        } else if (reference.status != Status::Optimal) {
          EXPECT_EQ(out.delta, 0.0) << what;
        } else if (out.certificate.present) {
          EXPECT_LE(out.delta, reference.delta + 1e-5) << what;
          if (!out.certificate.budget_spent) {
            EXPECT_GE(out.delta, (1.0 - 1e-3) * reference.delta - 1e-5) << what;
          }
        } else {
          EXPECT_NEAR(out.delta, reference.delta, 1e-5) << what;
        }
      }
    }
  }
  EXPECT_GT(compared, 2 * count);
  EXPECT_GE(scaled, count / 8) << "too few states where the grown obstacles limit delta";
}

TEST(HumanMotion, ZeroGrowthGivesThePapersRowsExactly) {
  const int count = test::test_count(100);
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("HumanMotion.Zero", static_cast<std::uint64_t>(k));
    State st = random_state(rng);
    for (Obstacle& o : st.obstacles) o.v0 = o.v1 = Vector3::Zero();  // measured: at rest
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      CycleOptions paper;
      paper.capsule_rule = rule;
      paper.t_react = paper.t_comm = 0.1;
      paper.max_obstacles = 4;
      ClosedFormSolver s0, s1;
      SafetyCycle none(st.robot, paper, s0);
      CycleOptions zero = paper;
      zero.human_motion = HumanMotionOptions{};
      zero.human_motion.human_speed = 0.0;
      zero.human_motion.human_acceleration = 0.0;
      zero.human_motion.sensing_uncertainty = 0.0;
      for (HumanMotion model : {HumanMotion::WorstCase, HumanMotion::Measured}) {
        zero.human_motion.model = model;
        SafetyCycle grown_cycle(st.robot, zero, s1);
        CycleInput in;
        in.q = st.q;
        in.qdot_nom = st.qdot;
        in.obstacles = st.obstacles.data();
        in.obstacle_count = static_cast<int>(st.obstacles.size());
        CycleOutput a, b;
        none.update(in, a);
        grown_cycle.update(in, b);
        EXPECT_EQ(a.delta, b.delta) << rng.context();
        ASSERT_EQ(none.rows().size(), grown_cycle.rows().size()) << rng.context();
        for (int r = 0; r < none.rows().size(); ++r) {
          const ConstraintRow &x = none.rows()[r], &y = grown_cycle.rows()[r];
          EXPECT_TRUE(x.g_a == y.g_a && x.g_b == y.g_b && x.f == y.f && x.cone_weight == y.cone_weight &&
                      x.kind == y.kind && x.braking_time == y.braking_time)
              << rng.context() << " row " << r;
        }
      }
    }
  }
}

TEST(HumanMotion, WorstCaseGrowsEveryObstacleByTheDistanceCoveredWhileTheLinkStops) {
  HumanMotionOptions h;
  h.model = HumanMotion::WorstCase;
  const Obstacle point = Obstacle::point(Vector3(1, 2, 3));
  const Obstacle g = grown(point, 0.5, h);
  EXPECT_FALSE(g.is_point());
  EXPECT_EQ(g.c0, point.c0);
  EXPECT_EQ(g.c1, point.c0);
  EXPECT_DOUBLE_EQ(g.radius, 1.6 * 0.5 + 0.05);
  // Measured: the axis swept along its velocity, shifted half way, the radius by half the travel.
  h.model = HumanMotion::Measured;
  h.human_acceleration = 0.0;
  const Obstacle moving = Obstacle::capsule(Vector3(0, 0, 0), Vector3(0, 0, 1), 0.1, Vector3(1, 0, 0), Vector3(0.5, 0, 0));
  const Obstacle m = grown(moving, 0.4, h);
  EXPECT_TRUE(m.c0.isApprox(Vector3(0.2, 0, 0)));
  EXPECT_TRUE(m.c1.isApprox(Vector3(0.1, 0, 1)));
  EXPECT_DOUBLE_EQ(m.radius, 0.1 + 1.0 * 0.4 / 2.0 + 0.05);
  // A velocity estimate L old: the drift a_h (T² / 2 + L T), here with a_h = 1.
  h.human_acceleration = 1.0;
  EXPECT_DOUBLE_EQ(grown(moving, 0.4, h, 0.05).radius, 0.1 + 0.2 + 1.0 * 0.4 * (0.2 + 0.05) + 0.05);
  h.human_acceleration = 0.0;
  // Without a measured velocity the measured model is the worst case.
  const Obstacle unknown = grown(Obstacle::capsule(Vector3(0, 0, 0), Vector3(0, 0, 1), 0.1), 0.4, h);
  EXPECT_DOUBLE_EQ(unknown.radius, 0.1 + 1.6 * 0.4 + 0.05);
  // A sweep larger than the worst-case sphere gives the sphere (the person is no faster than v_h).
  const Obstacle fast = grown(Obstacle::point(Vector3::Zero(), Vector3(5, 0, 0)), 0.4, h);
  EXPECT_DOUBLE_EQ(fast.radius, 1.6 * 0.4 + 0.05);
  EXPECT_EQ(fast.c0, Vector3::Zero());
}

TEST(HumanMotion, MotionAwayFromTheArmAllowsMoreThanTheWorstCaseAndStaleDataLess) {
  State st;
  st.robot = test::irb140_table1();
  st.q = test::fig3_q();
  st.qdot = test::fig3_qdot();
  const Vector3 hand(0.5, 0.48, -0.48);  // fig3.json's binding hand, 0.29 m ahead of the wrist
  Kinematics kin;
  forward_kinematics(st.robot, st.q, kin);
  const Vector3 away = (hand - kin.point[5]).normalized();
  st.obstacles = {Obstacle::point(hand + 0.8 * away, 1.2 * away)};
  CycleOptions options = with_delays({});
  options.capsule_rule = CapsuleRule::Sound;
  ClosedFormSolver solver;
  const double paper = run(st, options, solver).delta;
  options.human_motion.model = HumanMotion::WorstCase;
  const double worst = run(st, options, solver).delta;
  options.human_motion.model = HumanMotion::Measured;
  const double measured = run(st, options, solver).delta;
  EXPECT_LT(worst, paper);
  EXPECT_GT(measured, worst);
  EXPECT_LE(measured, paper);
  st.age = 0.1;
  EXPECT_LT(run(st, options, solver).delta, measured) << "the person moved while the data aged";
}

TEST(HumanMotion, BadValuesAreRejectedNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    double HumanMotionOptions::*field;
    const char* name;
  };
  for (const Case& c : {Case{&HumanMotionOptions::human_speed, "human_speed"},
                        Case{&HumanMotionOptions::human_acceleration, "human_acceleration"},
                        Case{&HumanMotionOptions::intrusion, "intrusion"},
                        Case{&HumanMotionOptions::sensing_uncertainty, "sensing_uncertainty"},
                        Case{&HumanMotionOptions::robot_uncertainty, "robot_uncertainty"}}) {
    for (double bad : {-0.1, nan, std::numeric_limits<double>::infinity()}) {
      CycleOptions options;
      options.human_motion.model = HumanMotion::WorstCase;
      options.human_motion.*c.field = bad;
      ClosedFormSolver solver;
      try {
        SafetyCycle cycle(test::irb140_table1(), options, solver);
        ADD_FAILURE() << c.name << " = " << bad << " was accepted";
      } catch (const std::invalid_argument& e) {
        EXPECT_EQ(std::string(e.what()).rfind(c.name, 0), 0u) << e.what();
      }
    }
  }
}

TEST(HumanMotion, NonFiniteVelocityOrNegativeAgeIsAStop) {
  State st;
  st.robot = test::irb140_table1();
  st.q = test::fig3_q();
  st.qdot = test::fig3_qdot();
  st.obstacles = {Obstacle::point(Vector3(0.5, 0.48, -0.48), Vector3(0, std::nan(""), 0))};
  CycleOptions options = with_delays({});
  options.human_motion.model = HumanMotion::Measured;
  ClosedFormSolver solver;
  CycleOutput out = run(st, options, solver);
  EXPECT_EQ(out.status, Status::InvalidInput);
  EXPECT_EQ(out.delta, 0.0);
  st.obstacles[0].v0 = st.obstacles[0].v1 = Vector3::Zero();
  st.age = -0.01;
  out = run(st, options, solver);
  EXPECT_EQ(out.status, Status::InvalidInput);
  EXPECT_EQ(out.delta, 0.0);
}

}  // namespace
}  // namespace pathsafe
