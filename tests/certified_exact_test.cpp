// The certified exact δ (docs/formulations.md, "The certified exact δ"): never above a dense (s, u)
// brute force of eq. (2)'s N/D, within its tolerance of it, at least the `sound` rows' δ, the
// budget path, contact and penetration, and the native backend's answer through the cycle.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "pathsafe/certified_exact.hpp"
#include "pathsafe/constraints.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/eq14.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/solvers/native.hpp"
#include "support/randomizer.hpp"
#include "support/robots.hpp"
#include "support/states.hpp"

namespace pathsafe {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Case {
  Robot robot;
  Kinematics kin;
  BrakingTimes tb;
  PointVelocities v{};
  JointVector qdot;
  std::vector<Obstacle> obstacles;
  std::string describe;
  int m() const { return static_cast<int>(obstacles.size()); }
};

Robot iiwa() { return load_robot(std::string(PATHSAFE_SOURCE_DIR) + "/data/robots/kuka_iiwa14.json"); }

// Seeded random state: the IRB 140 of Table I (even k) or the iiwa (odd k), 1–4 obstacles near
// the chain, points or capsules, some of them binding.
Case random_case(const char* stream, int k) {
  test::Randomizer rnd(stream, static_cast<std::uint64_t>(k));
  Case c;
  test::StateOptions opt;
  opt.capsule_probability = k % 4 < 2 ? 0.0 : 1.0;  // points and capsules, each on both robots
  opt.random_delays = true;
  if (k % 2 == 0) {
    const test::RandomState st = test::random_state(rnd, opt);
    c.robot = st.robot;
    c.kin = st.kin;
    c.qdot = st.qdot;
    c.obstacles = st.obstacles;
    c.tb = braking_times(c.robot, st.t_react, st.t_comm);
    c.describe = st.describe(rnd);
  } else {
    c.robot = iiwa();
    const JointVector q = rnd.joint_vector(c.robot.dof(), -3.0, 3.0);
    c.qdot = rnd.joint_vector(c.robot.dof(), -1.5, 1.5);
    forward_kinematics(c.robot, q, c.kin);
    const int count = rnd.integer(1, 4);
    while (static_cast<int>(c.obstacles.size()) < count) {
      const Obstacle ob = rnd.obstacle_near(c.kin, opt.capsule_probability, 0.02, 0.5);
      if (test::chain_clearance(c.kin, ob) > 1e-3) c.obstacles.push_back(ob);
    }
    c.tb = braking_times(c.robot, 0.0, 0.1);
    c.describe = "iiwa case " + std::to_string(k);
  }
  point_velocities(c.kin, c.qdot, c.v);
  return c;
}

// min N/D over a grid of (s, u) per link and obstacle, from the ball form's own terms (eq. 2),
// refined on a finer grid around the grid's minimiser. Every value is attained, so the result
// is never below the exact δ*; 1 when nothing moves toward an obstacle.
double brute_force(const Case& c) {
  constexpr int kS = 400, kU = 60, kFine = 40;
  double best = 1.0;
  for (int i = 1; i <= c.kin.link_count(); ++i) {
    const Vector3 &r_a = c.kin.point[i - 1], &r_b = c.kin.point[i], &v_a = c.v[i - 1], &v_b = c.v[i];
    for (const Obstacle& ob : c.obstacles) {
      const int nu = ob.is_point() ? 0 : kU;
      const auto ratio = [&](double s, double u) {
        const Vector3 r = r_a + s * (r_b - r_a), v = v_a + s * (v_b - v_a);
        const Vector3 p = ob.c0 + u * (ob.c1 - ob.c0) - r;
        const double N = p.squaredNorm() - ob.radius * ob.radius;
        const double D = c.tb.link[i] * (p.dot(v) + ob.radius * v.norm());
        return D > 1e-13 ? std::max(N, 0.0) / D : kInf;
      };
      double pair = kInf, s_at = 0.0, u_at = 0.0;
      for (int a = 0; a <= kS; ++a)
        for (int b = 0; b <= nu; ++b) {
          const double s = double(a) / kS, u = nu ? double(b) / nu : 0.0, r = ratio(s, u);
          if (r < pair) pair = r, s_at = s, u_at = u;
        }
      if (pair == kInf) continue;
      for (int a = -kFine; a <= kFine; ++a)
        for (int b = -kFine; b <= kFine; ++b) {
          const double s = std::clamp(s_at + a / (double(kFine) * kS), 0.0, 1.0);
          const double u = nu ? std::clamp(u_at + b / (double(kFine) * nu), 0.0, 1.0) : 0.0;
          pair = std::min(pair, ratio(s, u));
        }
      best = std::min(best, pair);
    }
  }
  return best;
}

double eq14_sound(const Case& c) {
  ConstraintSet rows(rows_needed(c.kin.link_count(), c.m(), CapsuleRule::Sound));
  assemble_rows(c.kin, c.tb, c.obstacles.data(), c.m(), CapsuleRule::Sound, rows);
  const OneVariableLp::Result r = solve_eq14(rows, c.v);
  return r.status == Status::Optimal ? r.delta : 0.0;
}

bool penetrates(const Case& c) {
  for (int i = 1; i <= c.kin.link_count(); ++i)
    for (const Obstacle& ob : c.obstacles) {
      double s = 0.0;
      if (link_penetrates(c.kin.point[i - 1], c.kin.point[i], ob, s)) return true;
    }
  return false;
}

TEST(CertifiedExact, NeverAboveBruteForceAndWithinTolerance) {
  const int count = test::test_count(1000), first = test::test_first();
  const CertifiedExactOptions options;
  CertifiedExact solver(64 * kMaxLinks);
  int binding = 0, budget = 0, gained = 0, unsafe = 0;
  double worst_gap = 0.0;
  for (int k = first; k < first + count; ++k) {
    const Case c = random_case("CertifiedExact.NeverAboveBruteForce", k);
    const CertifiedExactResult r = solver.solve(c.kin, c.v, c.tb, c.obstacles.data(), c.m(), options);
    if (penetrates(c)) {
      EXPECT_EQ(r.status, Status::Infeasible) << c.describe;
      continue;
    }
    ASSERT_EQ(r.status, Status::Optimal) << c.describe;
    const double brute = brute_force(c);
    // Sufficient: never above an attained N/D (1e-12: the rounding of the ratio itself).
    const bool above = r.delta > brute + 1e-12 * (1.0 + brute);
    unsafe += above ? 1 : 0;
    EXPECT_FALSE(above) << "δ = " << r.delta << " above the brute force's " << brute << "\n" << c.describe;
    EXPECT_LE(r.delta, r.upper) << c.describe;
    // Tight: δ* ≤ min(brute, U), and δ within the tolerance of it; U, an attained value, within
    // the tolerance of the brute force's minimum (which may miss δ* between its grid points).
    if (!r.budget_spent) {
      EXPECT_LE(r.gap, options.tolerance) << c.describe;
      EXPECT_GE(r.delta, (1.0 - options.tolerance) * std::min(brute, r.upper) - 1e-12) << c.describe;
      EXPECT_LE(r.upper, brute * (1.0 + options.tolerance) + 1e-9) << c.describe;
    } else {
      ++budget;
    }
    // At least the `sound` rows' δ: the root pieces are those rows.
    const double sound = eq14_sound(c);
    EXPECT_GE(r.delta, sound - 1e-9) << c.describe;
    if (brute < 1.0) ++binding;
    if (r.delta > sound + 1e-6) ++gained;
    worst_gap = std::max(worst_gap, brute > 0.0 ? (brute - r.delta) / brute : 0.0);
  }
  std::printf("[ info ] certified exact: %d states from %d, %d binding, %d above the sound rows, %d budget-limited, "
              "%d above the brute force (unsafe), worst relative gap to brute force %.2e\n",
              count, first, binding, gained, budget, unsafe, worst_gap);
  EXPECT_GT(binding, count / 4);
  EXPECT_GT(gained, count / 10);
}

TEST(CertifiedExact, BudgetStopsEarlyAndStaysSufficient) {
  // A tolerance no search closes (1e-12) with a budget of a few pieces beyond the roots: the
  // search stops on the budget, and its δ is still below every attained N/D.
  CertifiedExact solver(64 * kMaxLinks);
  int spent = 0;
  for (int k = 0; k < 200; ++k) {
    const Case c = random_case("CertifiedExact.Budget", k);
    if (penetrates(c)) continue;
    const CertifiedExactResult full = solver.solve(c.kin, c.v, c.tb, c.obstacles.data(), c.m(), {});
    const double brute = brute_force(c);
    const int roots = c.kin.link_count() * c.m();
    for (int budget : {roots, roots + 6, roots + 40}) {
      const CertifiedExactResult r = solver.solve(c.kin, c.v, c.tb, c.obstacles.data(), c.m(), {1e-12, budget});
      ASSERT_EQ(r.status, Status::Optimal) << c.describe;
      EXPECT_LE(r.evaluations, std::max(budget, roots)) << c.describe;
      EXPECT_LE(r.delta, brute + 1e-12 * (1.0 + brute)) << c.describe;
      EXPECT_LE(r.delta, full.upper + 1e-12) << c.describe;
      EXPECT_GE(r.delta, eq14_sound(c) - 1e-9) << c.describe << " (the roots are at least the sound rows)";
      if (r.budget_spent) {
        ++spent;
        EXPECT_NEAR(r.gap, r.upper > 0.0 ? (r.upper - r.delta) / r.upper : 0.0, 1e-12) << c.describe;
      }
    }
  }
  EXPECT_GT(spent, 50);
}

// One link along x from the origin, moving along +y at 1 m/s, and a capsule beside it.
struct OneLink {
  Robot robot;
  Kinematics kin;
  BrakingTimes tb;
  PointVelocities v{};
  OneLink(double speed) {
    robot.name = "one link";
    DhJoint j;
    j.a = 1.0;
    j.braking_time = 0.5;
    robot.joints = {j};
    forward_kinematics(robot, JointVector::Zero(1), kin);
    tb = braking_times(robot, 0.0, 0.0);
    JointVector qdot(1);
    qdot << speed;  // the tip moves along +y at `speed` m/s
    point_velocities(kin, qdot, v);
  }
  CertifiedExactResult solve(const Obstacle& ob) {
    CertifiedExact solver(4);
    return solver.solve(kin, v, tb, &ob, 1, {});
  }
};

TEST(CertifiedExact, PenetrationIsInfeasibleMovingOrNot) {
  const Obstacle inside = Obstacle::capsule({0.5, 0.05, -0.2}, {0.5, 0.05, 0.2}, 0.1);
  for (double speed : {0.0, 1.0, -1.0}) {
    const CertifiedExactResult r = OneLink(speed).solve(inside);
    EXPECT_EQ(r.status, Status::Infeasible) << "speed " << speed;
    EXPECT_EQ(r.delta, 0.0);
    EXPECT_EQ(r.link, 1);
  }
}

TEST(CertifiedExact, ContactMovingTowardIsAStopMovingAwayIsNot) {
  // The capsule's surface touches the link at x = 0.5 (axis 0.1 m above it, ρ = 0.1).
  const Obstacle touching = Obstacle::capsule({0.5, 0.1, -0.2}, {0.5, 0.1, 0.2}, 0.1);
  const CertifiedExactResult toward = OneLink(1.0).solve(touching);
  ASSERT_EQ(toward.status, Status::Optimal);
  EXPECT_EQ(toward.delta, 0.0);
  EXPECT_LE(toward.upper, 1e-9);
  const CertifiedExactResult away = OneLink(-1.0).solve(touching);
  ASSERT_EQ(away.status, Status::Optimal);
  EXPECT_EQ(away.delta, 1.0);
  const CertifiedExactResult still = OneLink(0.0).solve(touching);
  ASSERT_EQ(still.status, Status::Optimal);
  EXPECT_EQ(still.delta, 1.0);
}

TEST(CertifiedExact, AClosedFormCaseToTheTolerance) {
  // A point obstacle at (x, h, 0) beside the link, whose points move along +y at s m/s:
  //   φ(s) = ((x − s)² + h²) / (t_b h s)   (r_s = (s, 0, 0), v_s = (0, s, 0)),
  // smallest at s* = √(x² + h²) inside the link for x = 0.6.
  constexpr double x = 0.6, t_b = 0.5;
  for (double h : {0.1, 0.2, 0.3}) {
    OneLink link(1.0);
    const double s_star = std::sqrt(x * x + h * h);
    const double expected = std::min(1.0, ((x - s_star) * (x - s_star) + h * h) / (t_b * h * s_star));
    const CertifiedExactResult r = link.solve(Obstacle::point({x, h, 0.0}));
    ASSERT_EQ(r.status, Status::Optimal);
    EXPECT_LT(expected, 1.0);
    EXPECT_LE(r.delta, expected + 1e-12) << "h " << h;
    EXPECT_GE(r.delta, (1.0 - 1e-3) * expected - 1e-12) << "h " << h;
    EXPECT_GE(r.upper, expected - 1e-12) << "h " << h;
    EXPECT_FALSE(r.budget_spent);
  }
}

// The cycle hands the solve and its re-check the pair geometry of its own clearance
// (min_clearance's `each`): the answers must be those each computes for itself.
TEST(CertifiedExact, SharedPairGeometryGivesTheSameAnswers) {
  CertifiedExact solver(64 * kMaxLinks);
  std::vector<LinkObstacleGeometry> geometry;
  int infeasible = 0, sampled = 0;
  for (int k = 0; k < 400; ++k) {
    Case c = random_case("CertifiedExact.SharedGeometry", k);
    if (k % 8 == 0) {  // an arm through a link's middle, last in the list: a penetration
      const int i = 1 + (k / 8) % c.kin.link_count();
      const Vector3 mid = 0.5 * (c.kin.point[i - 1] + c.kin.point[i]);
      c.obstacles.push_back(Obstacle::capsule(mid - Vector3(0.0, 0.0, 0.1), mid + Vector3(0.0, 0.0, 0.1), 0.05));
    }
    const ObstacleView view(c.obstacles.data(), c.m());
    geometry.assign(static_cast<size_t>(c.kin.link_count() * c.m()), LinkObstacleGeometry{});
    const Clearance cl = min_clearance(c.kin, view, geometry.data());
    EXPECT_EQ(cl.min_clearance, min_clearance(c.kin, view).min_clearance);
    const CertifiedExactResult own = solver.solve(c.kin, c.v, c.tb, view);
    const CertifiedExactResult shared = solver.solve(c.kin, c.v, c.tb, view, {}, geometry.data());
    ASSERT_EQ(shared.status, own.status) << c.describe;
    EXPECT_EQ(shared.delta, own.delta) << c.describe;
    EXPECT_EQ(shared.upper, own.upper) << c.describe;
    EXPECT_EQ(shared.evaluations, own.evaluations) << c.describe;
    EXPECT_EQ(shared.link, own.link) << c.describe;
    EXPECT_EQ(shared.obstacle, own.obstacle) << c.describe;
    EXPECT_EQ(shared.s, own.s) << c.describe;
    if (own.status == Status::Infeasible) ++infeasible;
    // The re-check at a δ above the answer, so that some pairs are sampled, not proven.
    PointVelocities fast{};
    for (int i = 0; i <= c.kin.link_count(); ++i) fast[i] = 3.0 * c.v[i];
    const ExactMargin m_own = exact_criterion_check(c.kin, fast, c.tb, view);
    const ExactMargin m_shared = exact_criterion_check(c.kin, fast, c.tb, view, 64, geometry.data());
    EXPECT_EQ(m_shared.margin, m_own.margin) << c.describe;
    EXPECT_EQ(m_shared.link, m_own.link) << c.describe;
    EXPECT_EQ(m_shared.obstacle, m_own.obstacle) << c.describe;
    if (std::isfinite(m_own.margin)) ++sampled;
  }
  EXPECT_GT(infeasible, 0);  // the penetration test ran on shared distances
  EXPECT_GT(sampled, 100);   // and the re-check sampled pairs it could not prove
}

TEST(CertifiedExact, NativeBackendReportsTheCertificateThroughTheCycle) {
  NativeSolver solver;
  CycleOptions options;
  options.formulation = Formulation::Exact;
  options.max_obstacles = 4;
  CertifiedExact direct(64 * kMaxLinks);
  int certified = 0;
  for (int k = 0; k < 200; ++k) {
    test::Randomizer rnd("CertifiedExact.Native", static_cast<std::uint64_t>(k));
    test::StateOptions opt;
    opt.capsule_probability = 0.5;
    const test::RandomState st = test::random_state(rnd, opt);
    SafetyCycle cycle(st.robot, options, solver);
    const CycleInput in = st.cycle_input();
    CycleOutput out;
    cycle.update(in, out);
    const PointVelocities v = st.point_velocities();
    const CertifiedExactResult r =
        direct.solve(st.kin, v, cycle.braking_times(), st.obstacles.data(), in.obstacle_count, {});
    ASSERT_EQ(out.status, r.status) << st.describe(rnd);
    if (out.status != Status::Optimal) continue;
    ASSERT_TRUE(out.certificate.present);
    EXPECT_EQ(out.delta, r.delta) << st.describe(rnd);
    EXPECT_EQ(out.certificate.upper, r.upper);
    EXPECT_EQ(out.certificate.evaluations, r.evaluations);
    ++certified;
  }
  EXPECT_GT(certified, 150);
}

}  // namespace
}  // namespace pathsafe
