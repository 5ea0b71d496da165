// The `nlopt` backend (SLSQP for the LPs, BOBYQA for `exact`) on seeded random ABB IRB 140
// states (Table I; the data-sheet speed limits where a test says so):
//   - eq14 and eq12 (both capsule rules) equal closed-form to 1e-10: the SLSQP answer is
//     polished on the exact rows, so only rounding separates them;
//   - eq11 equals eq12 for a square J without speed limits (both rules), is at most eq12 with
//     speed limits (equal when eq12's q̇ is within them), and a position task (redundant J)
//     gives at least the pose task's eq12;
//   - exact equals lib's solve_exact, and is at least eq14 for points and `sound` capsules;
//   - hard cases: singular or non-square J (eq12) → Singular, K ε pushing into a contact →
//     Infeasible, far obstacles → 1, contact → 0 unless every row moves away, penetration
//     (exact) → Infeasible;
//   - warm start over slowly changing states gives the cold answer; SafetyCycle accepts every
//     answer; the failure paths (evaluation limit, incomplete problem, no prepare, growth);
//     nothing is printed.
// PATHSAFE_TEST_SEED / PATHSAFE_TEST_COUNT change the seed and the number of cases. The
// agreement measured is printed once per comparison test ("[nlopt] ... max |Δδ| = ...").

#include "pathsafe/config.hpp"

// Compiled only when the nlopt backend is built (PATHSAFE_WITH_NLOPT), like its target.
#if PATHSAFE_HAS_NLOPT

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/LU>
#ifdef __GLIBC__
#include <malloc.h>  // mallopt(M_PERTURB): see Eq11PhaseOneIsInfeasibleOnlyWithACertificate
#endif

#include "pathsafe/constraints.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/scenario.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "pathsafe/solvers/nlopt.hpp"
#include "pathsafe/solvers/native.hpp"
#include "support/answers.hpp"
#include "support/randomizer.hpp"
#include "support/robots.hpp"
#include "support/scene.hpp"
#include "support/scenario_cycle.hpp"

namespace pathsafe {
namespace {

// eq14 / eq12: both sides exact to rounding (bisection on the exact rows vs. b / a).
constexpr double kSameDelta = 1e-10;
// eq11 vs eq12: SLSQP on 7 variables, then a pull-back of at most 1e-6 in δ; what it reaches
// on these states is far better (see the printed maximum).
constexpr double kSameDeltaEq11 = 1e-7;
// exact vs solve_exact: two minimisers of the same N/D (BOBYQA on (s, u) vs. closed-form u
// and golden section on s), both converged far below this.
constexpr double kSameDeltaExact = 1e-7;

using namespace test;  // the shared fixtures of tests/support

Solution solve_exact_with(Solver& solver, const Scene& scene) { return solve_with(solver, scene, Formulation::Exact); }

// Every answer well formed (support/answers.hpp); `exact`'s rows are not its criterion.
void expect_well_formed(const Solution& s, const Scene& scene, Formulation f, const std::string& where) {
  test::expect_well_formed(s, scene, f, {NloptSolver::kTolerance, false, 1e-9}, where);
}

// The largest |δ − δ_ref| over the compared cases, printed once per comparison test.
struct Agreement {
  double max_diff = 0.0;
  int compared = 0;

  void add(double delta, double reference) {
    max_diff = std::max(max_diff, std::abs(delta - reference));
    ++compared;
  }
  void report(const char* what, int cases) const {
    std::printf("[nlopt] %s: max |delta - reference| = %.3g over %d compared of %d cases\n", what, max_diff, compared,
                cases);
  }
};

// --- the interface ----------------------------------------------------------------------

TEST(Nlopt, NameSupportsAndTolerance) {
  NloptSolver solver;
  EXPECT_EQ(solver.name(), "nlopt");
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound})
    for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact})
      EXPECT_TRUE(solver.supports(f, rule)) << to_string(f);
  EXPECT_EQ(solver.tolerance(), 1e-9);
  EXPECT_LE(solver.tolerance(), 1e-7);  // the cycle's equality check is 1e-7: rows far tighter
}

// --- eq14, eq12 and eq11 against closed-form on random states --------------------------

// An IRB 140 scene with an nlopt solver prepared for it, and the agreement measured.
class NloptRandomStates : public ::testing::Test {
 protected:
  void use_robot(bool speed_limits) {
    scene = Scene(irb140(speed_limits));
    solver.prepare(scene.robot, scene.capacity());
  }
  // check(r, where) on `count` random states (test::randomize_irb140: 1–4 obstacles 0–0.4 m
  // from the arm, K ε up to `feedback`), each under both capsule rules; `vary(r)` changes a
  // state before its rules.
  template <class Check>
  void each_case(const char* stream, int count, double feedback, Check check,
                 const std::function<void(test::Randomizer&)>& vary = {}) {
    for (int k = 0; k < count; ++k) {
      test::Randomizer r(stream, static_cast<std::uint64_t>(k));
      test::randomize_irb140(scene, r, -1, 0.0, 0.4, feedback);
      if (vary) vary(r);
      for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
        scene.update(rule);
        check(r.context() + (rule == CapsuleRule::Sound ? " sound\n" : " nearest\n") + scene.print());
      }
    }
  }

  Scene scene{irb140(false)};
  NloptSolver solver;
  Agreement agreement;
};

TEST_F(NloptRandomStates, Eq14EqualsClosedFormUnderBothRules) {
  const int count = test::test_count(60);
  use_robot(true);
  each_case("Nlopt.Eq14", count, 0.0, [&](const std::string& where) {
    const Solution ref = closed_form(scene, Formulation::Eq14);
    const Solution s = solve_with(solver, scene, Formulation::Eq14);
    ASSERT_EQ(ref.status, Status::Optimal) << where;
    ASSERT_EQ(s.status, Status::Optimal) << where << "\n" << s.reason;
    EXPECT_NEAR(s.delta, ref.delta, kSameDelta) << where;
    agreement.add(s.delta, ref.delta);
    expect_well_formed(s, scene, Formulation::Eq14, where);
  });
  agreement.report("eq14 vs closed-form (both rules)", 2 * count);
}

TEST_F(NloptRandomStates, Eq12EqualsClosedFormUnderBothRules) {
  const int count = test::test_count(60);
  use_robot(false);
  int infeasible = 0;
  each_case("Nlopt.Eq12", count, 0.3, [&](const std::string& where) {
    const Solution ref = closed_form(scene, Formulation::Eq12);
    const Solution s = solve_with(solver, scene, Formulation::Eq12);
    EXPECT_EQ(s.status, ref.status) << where << "\n" << s.reason << " / " << ref.reason;
    expect_well_formed(s, scene, Formulation::Eq12, where);
    if (ref.status == Status::Infeasible) ++infeasible;
    if (s.status == Status::Optimal && ref.status == Status::Optimal) {
      EXPECT_NEAR(s.delta, ref.delta, kSameDelta) << where;
      agreement.add(s.delta, ref.delta);
    }
  });
  agreement.report("eq12 vs closed-form (both rules, K eps up to 0.3)", 2 * count);
  std::printf("[nlopt] eq12: %d of %d cases infeasible (closed-form agrees on every status)\n", infeasible, 2 * count);
}

TEST(Nlopt, Eq12SingularOrNonSquareJacobianIsSingular) {
  Scene scene(irb140(false));
  scene.q = test::fig3_q();  // q5 = 0: the wrist is singular
  scene.qdot_nom = test::fig3_qdot();
  scene.obstacles = {Obstacle::capsule(Vector3(0.5, 0.3, -0.2), Vector3(0.5, 0.3, 0.4), 0.1)};
  NloptSolver solver;
  solver.prepare(scene.robot, scene.capacity());
  for (bool position_only : {false, true}) {
    if (position_only) scene.q = test::joints_deg({20, -20, 40, 10, 30, 0});  // regular, but J is 3×6
    scene.update(CapsuleRule::Nearest, position_only);
    const Solution s = solve_with(solver, scene, Formulation::Eq12);
    EXPECT_EQ(s.status, Status::Singular) << "position_only=" << position_only;
    expect_well_formed(s, scene, Formulation::Eq12, "singular");
  }
}

// --- eq11 -------------------------------------------------------------------------------

TEST_F(NloptRandomStates, Eq11EqualsEq12ForSquareJacobianWithoutSpeedLimits) {
  const int count = test::test_count(40);
  use_robot(false);
  each_case("Nlopt.Eq11Square", count, 0.2, [&](const std::string& where) {
    const Solution ref = closed_form(scene, Formulation::Eq12);
    if (ref.status == Status::Singular) return;
    const Solution s = solve_with(solver, scene, Formulation::Eq11);
    EXPECT_EQ(s.status, ref.status) << where << "\n" << s.reason;
    expect_well_formed(s, scene, Formulation::Eq11, where);
    if (s.status == Status::Optimal && ref.status == Status::Optimal) {
      EXPECT_NEAR(s.delta, ref.delta, kSameDeltaEq11) << where;
      agreement.add(s.delta, ref.delta);
    }
  });
  agreement.report("eq11 vs closed-form eq12 (square J, no speed limits, both rules)", 2 * count);
}

TEST_F(NloptRandomStates, Eq11WithSpeedLimitsIsAtMostEq12AndEqualWhenEq12IsWithinThem) {
  const int count = test::test_count(40);
  use_robot(true);
  // Push q̇_nom beyond the limits in some cases, so that the bounds bind.
  const auto push = [&](test::Randomizer& r) {
    if (r.chance(0.5)) scene.qdot_nom *= 1.6;
  };
  each_case("Nlopt.Eq11Limits", count, 0.2, [&](const std::string& where) {
    const Solution ref = closed_form(scene, Formulation::Eq12);
    if (ref.status != Status::Optimal) return;
    const Solution s = solve_with(solver, scene, Formulation::Eq11);
    expect_well_formed(s, scene, Formulation::Eq11, where);
    if (s.status != Status::Optimal) {
      // Only the speed limits can make eq11 infeasible where eq12 is not.
      EXPECT_EQ(s.status, Status::Infeasible) << where << "\n" << s.reason;
      return;
    }
    for (int j = 0; j < 6; ++j)
      EXPECT_LE(std::abs(s.qdot[j]), deg(test::kIrb140SpeedLimitsDeg[j]) * (1 + 1e-9)) << where;
    EXPECT_LE(s.delta, ref.delta + kSameDeltaEq11) << where;
    bool within = true;
    for (int j = 0; j < 6; ++j) within = within && std::abs(ref.qdot[j]) <= deg(test::kIrb140SpeedLimitsDeg[j]);
    if (within) {
      EXPECT_NEAR(s.delta, ref.delta, kSameDeltaEq11) << where;
      agreement.add(s.delta, ref.delta);
    }
  }, push);
  agreement.report("eq11 (speed limits) vs eq12 where eq12's qdot is within them", 2 * count);
}

TEST(Nlopt, Eq11PositionTaskIsAtLeastThePoseTasksEq12) {
  // The pose task's q̇ satisfies the position task's equality (its first three rows), so the
  // redundant position program can only do better.
  const int count = test::test_count(30);
  Scene pose(irb140(false)), position(irb140(false));
  NloptSolver solver;
  solver.prepare(position.robot, position.capacity());
  int compared = 0, better = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer r("Nlopt.Eq11Position", static_cast<std::uint64_t>(k));
    test::randomize_irb140(pose, r, -1, 0.0, 0.4, 0.2);
    position.q = pose.q;
    position.qdot_nom = pose.qdot_nom;
    position.obstacles = pose.obstacles;
    position.feedback6 = pose.feedback6;
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      pose.update(rule);
      position.update(rule, true);
      const std::string where = r.context() + (rule == CapsuleRule::Sound ? " sound\n" : " nearest\n") + position.print();
      const Solution ref = closed_form(pose, Formulation::Eq12);
      if (ref.status != Status::Optimal) continue;
      const Solution s = solve_with(solver, position, Formulation::Eq11);
      ASSERT_EQ(s.status, Status::Optimal) << where << "\n" << s.reason;
      expect_well_formed(s, position, Formulation::Eq11, where);
      EXPECT_GE(s.delta, ref.delta - kSameDeltaEq11) << where;
      ++compared;
      if (s.delta > ref.delta + 1e-6) ++better;
    }
  }
  std::printf("[nlopt] eq11 position task >= pose-task eq12 in %d of %d compared cases (strictly better in %d)\n",
              compared, compared, better);
}

TEST(Nlopt, Eq11WithARedundantJacobianEqualsNativeUnderNearest) {
  // A position task (J 3×6) leaves four variables: the several-variable path (SLSQP on the
  // cut program; under `nearest` the rows are linear, so it is the LP itself), checked
  // against the native exact LP solver, with and without speed limits. (glpk-simplex is the
  // reference, but at the time of writing its position-task answers did not pass the checks.)
  const int count = test::test_count(30);
  Agreement agreement;
  int cases = 0, undecided = 0;
  for (bool limits : {false, true}) {
    Scene scene(irb140(limits));
    NloptSolver solver;
    NativeSolver simplex;
    solver.prepare(scene.robot, scene.capacity());
    simplex.prepare(scene.robot, scene.capacity());
    for (int k = 0; k < count; ++k) {
      test::Randomizer r("Nlopt.Eq11Native", static_cast<std::uint64_t>(k));
      test::randomize_irb140(scene, r, -1, 0.0, 0.4, 0.2);
      if (limits && r.chance(0.5)) scene.qdot_nom *= 1.6;
      scene.update(CapsuleRule::Nearest, true);
      const std::string where = r.context() + (limits ? " limits\n" : "\n") + scene.print();
      const Solution ref = solve_with(simplex, scene, Formulation::Eq11);
      const Solution s = solve_with(solver, scene, Formulation::Eq11);
      ++cases;
      expect_well_formed(s, scene, Formulation::Eq11, where);
      if (ref.status == Status::Infeasible && s.status == Status::Failed) {
        // NLopt cannot prove infeasibility; where SLSQP's phase 1 does not settle on these
        // degenerate linear programs, the backend says it could not decide (a stop).
        EXPECT_NE(std::string(s.reason).find("could not decide"), std::string::npos) << where << "\n" << s.reason;
        ++undecided;
        continue;
      }
      EXPECT_EQ(s.status, ref.status) << where << "\n" << s.reason << " / " << ref.reason;
      if (s.status == Status::Optimal && ref.status == Status::Optimal) {
        EXPECT_NEAR(s.delta, ref.delta, kSameDeltaEq11) << where;
        agreement.add(s.delta, ref.delta);
      }
    }
  }
  agreement.report("eq11 position task (4 variables) vs native (nearest)", cases);
  std::printf("[nlopt] eq11 position task: %d infeasible case(s) left undecided (Failed) by phase 1\n", undecided);
}
TEST(Nlopt, Eq11OptimumOnAFaceAtFullSpeedIsOptimal) {
  // tests/data/regression/nlopt_eq11_optimal_face.json: δ = 1 is attained on a face of the LP;
  // SLSQP, restarted at the optimum to confirm it, used to wander along the face until the
  // evaluation limit (Failed). δ ≤ 1 bounds the program, so a point at δ = 1 is the optimum.
  const Scenario sc = test::regression_scenario("nlopt_eq11_optimal_face.json");
  ASSERT_TRUE(sc.task.has_value());
  NloptSolver solver;
  NativeSolver reference;
  test::ScenarioCycle cycle(sc, Formulation::Eq11, CapsuleRule::Nearest, solver);
  const CycleOutput ref = test::ScenarioCycle(sc, Formulation::Eq11, CapsuleRule::Nearest, reference).update();
  ASSERT_EQ(ref.status, Status::Optimal);
  for (int k = 0; k < 3; ++k) {  // cold, then warm-started from its own answer
    const CycleOutput out = cycle.update();
    EXPECT_EQ(out.status, Status::Optimal) << "update " << k << ": " << out.reason;
    EXPECT_NEAR(out.delta, ref.delta, kSameDeltaEq11) << "update " << k;
  }
}


// --- exact --------------------------------------------------------------------------------

TEST(Nlopt, ExactEqualsSolveExactAndIsAtLeastEq14WhereTheRowsAreSufficient) {
  const int count = test::test_count(60);
  Scene scene(irb140(true));
  NloptSolver solver;
  solver.prepare(scene.robot, scene.capacity());
  Agreement agreement;
  int infeasible = 0, shallow = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer r("Nlopt.Exact", static_cast<std::uint64_t>(k));
    test::randomize_irb140(scene, r, -1, 0.0, 0.4, 0.0);
    scene.update(CapsuleRule::Sound);
    const std::string where = r.context() + "\n" + scene.print();
    const ExactDelta ref = solve_exact(scene.kin, scene.v_nom, scene.tb, scene.obstacles.data(),
                                       static_cast<int>(scene.obstacles.size()));
    const Solution s = solve_exact_with(solver, scene);
    expect_well_formed(s, scene, Formulation::Exact, where);
    if (s.status != ref.status) {
      // solve_exact sees a penetration only at its samples of s; this backend uses the exact
      // segment distance, so a shallow penetration between samples is Infeasible here.
      double clearance = std::numeric_limits<double>::infinity();
      for (const Obstacle& o : scene.obstacles) clearance = std::min(clearance, test::chain_clearance(scene.kin, o));
      EXPECT_TRUE(s.status == Status::Infeasible && ref.status == Status::Optimal && clearance < 0.0)
          << where << "\n" << s.reason << " clearance " << clearance << " solve_exact delta " << ref.delta;
      ++shallow;
      continue;
    }
    if (ref.status == Status::Infeasible) ++infeasible;
    if (s.status != Status::Optimal || ref.status != Status::Optimal) continue;
    EXPECT_NEAR(s.delta, ref.delta, kSameDeltaExact) << where;
    agreement.add(s.delta, ref.delta);
    // Points and `sound` capsules: the rows are sufficient, so exact allows at least eq14.
    const Solution e14 = closed_form(scene, Formulation::Eq14);
    EXPECT_GE(s.delta, e14.delta - kSameDeltaExact) << where;
    // The answer passes the ball-form check the cycle applies.
    PointVelocities v{};
    point_velocities(scene.kin, s.qdot, v);
    const ExactMargin m = exact_criterion_margin(scene.kin, v, scene.tb, scene.obstacles.data(),
                                                 static_cast<int>(scene.obstacles.size()));
    EXPECT_GE(m.margin, -1e-7) << where;
  }
  agreement.report("exact vs solve_exact", count);
  std::printf("[nlopt] exact: %d of %d cases penetrating (Infeasible, as solve_exact), %d shallow ones that "
              "solve_exact's samples miss\n", infeasible, count, shallow);
}

TEST(Nlopt, ExactPenetrationIsInfeasibleAndNoObstaclesGiveOne) {
  Scene scene = test::regular_pose_scene(false);
  forward_kinematics(scene.robot, scene.q, scene.kin);
  const Vector3 mid = 0.5 * (scene.kin.point[1] + scene.kin.point[2]);
  scene.obstacles = {Obstacle::capsule(mid - Vector3(0, 0, 0.1), mid + Vector3(0, 0, 0.1), 0.05)};
  scene.update(CapsuleRule::Sound);
  NloptSolver solver;
  solver.prepare(scene.robot, scene.capacity());
  Solution s = solve_with(solver, scene, Formulation::Exact);
  EXPECT_EQ(s.status, Status::Infeasible);
  expect_well_formed(s, scene, Formulation::Exact, "penetration");
  scene.obstacles.clear();
  scene.update(CapsuleRule::Sound);
  s = solve_with(solver, scene, Formulation::Exact);
  EXPECT_EQ(s.status, Status::Optimal);
  EXPECT_EQ(s.delta, 1.0);
}

// --- hard cases ---------------------------------------------------------------------------

// The TCP 1 cm inside a capsule whose axis is 5 cm away; K ε drives the TCP toward the axis.
Scene contact_scene(double xdot_scale) {
  Scene scene(irb140(false));
  scene.q = test::joints_deg({20, -20, 40, 10, 30, 0});
  forward_kinematics(scene.robot, scene.q, scene.kin);
  const Vector3 tcp = scene.kin.tcp();
  const Vector3 n = Vector3(1, 1, 0.5).normalized();  // from the TCP toward the axis
  const Vector3 axis = n.cross(Vector3(0, 0, 1)).normalized();
  const Vector3 c = tcp + 0.05 * n;
  scene.obstacles = {Obstacle::capsule(c - 0.2 * axis, c + 0.2 * axis, 0.06)};
  scene.qdot_nom = xdot_scale * test::fig3_qdot();
  scene.feedback6.setZero();
  scene.feedback6.head<3>() = 0.3 * n;  // K ε toward the axis [m/s]
  return scene;
}

TEST(Nlopt, FeedbackIntoAContactIsInfeasible) {
  for (double xdot_scale : {0.0, 0.01}) {
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      Scene scene = contact_scene(xdot_scale);
      scene.update(rule);
      ASSERT_LT(scene.rows.clearance.min_clearance, 0.0);
      const std::string where = "x' scale " + std::to_string(xdot_scale) +
                                (rule == CapsuleRule::Sound ? " sound\n" : " nearest\n") + scene.print();
      EXPECT_EQ(closed_form(scene, Formulation::Eq12).status, Status::Infeasible) << where;
      NloptSolver solver;
      solver.prepare(scene.robot, scene.capacity());
      for (Formulation f : {Formulation::Eq12, Formulation::Eq11}) {
        const Solution s = solve_with(solver, scene, f);
        EXPECT_EQ(s.status, Status::Infeasible) << to_string(f) << " " << where << "\n" << s.reason;
        EXPECT_TRUE(solver.last_stats().phase1) << to_string(f);
        expect_well_formed(s, scene, f, where);
      }
    }
  }
}

TEST(Nlopt, ContactGivesZeroUnlessEveryRowMovesAway) {
  for (double direction : {1.0, -1.0}) {
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      Scene scene = contact_scene(0.0);
      scene.move_along_feedback(direction);  // toward (+1) or away from (−1) the capsule's axis
      scene.update(rule);
      const std::string where = std::string(direction > 0 ? "toward" : "away") +
                                (rule == CapsuleRule::Sound ? " sound\n" : " nearest\n") + scene.print();
      NloptSolver solver;
      solver.prepare(scene.robot, scene.capacity());
      for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11}) {
        const Solution ref = closed_form(scene, f == Formulation::Eq14 ? Formulation::Eq14 : Formulation::Eq12);
        const Solution s = solve_with(solver, scene, f);
        ASSERT_EQ(s.status, Status::Optimal) << to_string(f) << " " << where << "\n" << s.reason;
        if (direction > 0) {
          EXPECT_LE(s.delta, 1e-9) << to_string(f) << " " << where;
        } else if (rule == CapsuleRule::Nearest) {
          // `nearest` rows at the axis point allow motion away; `sound` corner rows with the
          // TCP inside the capsule never hold for a moving TCP (‖c_k − r_e‖ < ρ), as closed-form.
          EXPECT_GT(s.delta, 0.01) << to_string(f) << " " << where;
        }
        EXPECT_NEAR(s.delta, ref.delta, f == Formulation::Eq11 ? kSameDeltaEq11 : kSameDelta) << to_string(f) << where;
        expect_well_formed(s, scene, f, where);
      }
    }
  }
  // exact: a point on the forearm (link 4), whose points move along it (toward the point on
  // one side of it) → 0, as solve_exact. (A point on link 2 would not do: link 2 only
  // rotates about axes across it, so no point of it moves toward a point on it.)
  Scene scene = test::regular_pose_scene(false);
  forward_kinematics(scene.robot, scene.q, scene.kin);
  scene.obstacles = {Obstacle::point(0.5 * (scene.kin.point[3] + scene.kin.point[4]))};
  scene.update(CapsuleRule::Sound);
  const Vector3 axis = (scene.kin.point[4] - scene.kin.point[3]).normalized();
  ASSERT_GT(std::abs(axis.dot(scene.v_nom[3])), 1e-3);  // the forearm moves along itself
  NloptSolver solver;
  const Solution s = solve_with(solver, scene, Formulation::Exact);
  ASSERT_EQ(s.status, Status::Optimal) << s.reason;
  const ExactDelta ref = solve_exact(scene.kin, scene.v_nom, scene.tb, scene.obstacles.data(), 1);
  EXPECT_LE(s.delta, 1e-6);
  EXPECT_LE(ref.delta, 1e-6);
}

// The solver's answer to f at the scene, which must be δ = 1 (Optimal).
Solution expect_full_speed(NloptSolver& solver, const Scene& scene, Formulation f) {
  const Solution s = solve_with(solver, scene, f);
  EXPECT_EQ(s.status, Status::Optimal) << to_string(f) << s.reason;
  EXPECT_EQ(s.delta, 1.0) << to_string(f);
  return s;
}

TEST(Nlopt, FarObstaclesGiveFullSpeed) {
  for (bool speed_limits : {false, true}) {
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      Scene scene = test::far_obstacles_scene(speed_limits);
      scene.update(rule);
      NloptSolver solver;
      solver.prepare(scene.robot, scene.capacity());
      for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact}) {
        const Solution s = expect_full_speed(solver, scene, f);
        EXPECT_EQ(s.binding_row, -1) << to_string(f);
        expect_well_formed(s, scene, f, std::string(to_string(f)));
      }
    }
  }
}

TEST(Nlopt, NoObstaclesGiveFullSpeedUnlessTheSpeedLimitsBind) {
  Scene scene = test::regular_pose_scene(true);
  scene.update(CapsuleRule::Nearest);
  NloptSolver solver;
  solver.prepare(scene.robot, scene.capacity());
  for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact})
    expect_full_speed(solver, scene, f);
  // eq11: q̇_nom at twice the limit of joint 1 → δ = 0.5 by the bound alone.
  scene.qdot_nom.setZero();
  scene.qdot_nom[0] = 2.0 * deg(test::kIrb140SpeedLimitsDeg[0]);
  scene.update(CapsuleRule::Nearest);
  const Solution s = solve_with(solver, scene, Formulation::Eq11);
  ASSERT_EQ(s.status, Status::Optimal) << s.reason;
  EXPECT_NEAR(s.delta, 0.5, 1e-9);
  EXPECT_EQ(s.binding_row, -1);
}

// --- warm start, cycle, failure paths -----------------------------------------------------

TEST(Nlopt, WarmStartOverSlowlyChangingStatesEqualsAColdSolver) {
  const int steps = test::test_count(40);
  // eq11 twice: a pose task (one variable) and a position task (four: the cut program).
  for (int variant = 0; variant < 4; ++variant) {
    const Formulation f = variant == 0 ? Formulation::Eq14 : variant == 1 ? Formulation::Eq12 : Formulation::Eq11;
    const bool position = variant == 3;
    const std::string name = std::string(to_string(f)) + (position ? " (position task)" : "");
    Scene scene(irb140(f == Formulation::Eq11));
    test::Randomizer r(std::string("Nlopt.WarmStart.") + std::string(to_string(f)), 0);
    // K ε only for eq12: on this stream an obstacle touches a second link, and any K ε into
    // it makes eq11 (with its speed limits) infeasible at every step.
    test::randomize_irb140(scene, r, -1, 0.05, 0.2, f == Formulation::Eq12 ? 0.01 : 0.0);
    const JointVector q0 = scene.q, dq = r.joint_vector(6, -0.01, 0.01);
    const std::vector<Obstacle> base = scene.obstacles;
    NloptSolver warm, cold(NloptOptions{false, 1000});
    warm.prepare(scene.robot, scene.capacity());
    cold.prepare(scene.robot, scene.capacity());
    // A warm start needs a previous Optimal answer: steps after a stop cannot have one (on some
    // seeds' scenes eq12 is infeasible at every step), so only the others are counted.
    int warm_started = 0, warm_evals = 0, cold_evals = 0, after_optimal = 0;
    bool previous_optimal = false;
    for (int k = 0; k < steps; ++k) {
      scene.q = q0 + k * dq;
      scene.obstacles = base;
      if (k % 10 >= 5) scene.obstacles.pop_back();  // an obstacle leaves and comes back
      for (Obstacle& o : scene.obstacles) {
        o.c0 += Vector3(0.001, -0.0005, 0.0) * k;
        o.c1 += Vector3(0.001, -0.0005, 0.0) * k;
      }
      scene.update(CapsuleRule::Sound, position);
      const std::string where = name + " step " + std::to_string(k) + "\n" + scene.print();
      const Solution a = solve_with(warm, scene, f);
      warm_started += warm.last_stats().warm_started;
      after_optimal += previous_optimal;
      previous_optimal = a.status == Status::Optimal;
      warm_evals += warm.last_stats().evaluations;
      const Solution b = solve_with(cold, scene, f);
      EXPECT_FALSE(cold.last_stats().warm_started);
      cold_evals += cold.last_stats().evaluations;
      ASSERT_EQ(a.status, b.status) << where << "\n" << a.reason << " / " << b.reason;
      EXPECT_NEAR(a.delta, b.delta, f == Formulation::Eq11 ? kSameDeltaEq11 : kSameDelta) << where;
      expect_well_formed(a, scene, f, where);
    }
    EXPECT_GE(warm_started, after_optimal / 2) << name;
    std::printf("[nlopt] %s warm start over %d states: %d warm-started of %d after an optimum, evaluations warm %d / cold %d\n",
                name.c_str(), steps, warm_started, after_optimal, warm_evals, cold_evals);
  }
}

TEST(Nlopt, SafetyCycleAcceptsEveryAnswer) {
  const int count = test::test_count(15);
  for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact}) {
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      NloptSolver solver;
      CycleOptions options;
      options.formulation = f;
      options.capsule_rule = rule;
      options.max_obstacles = 8;
      SafetyCycle cycle(irb140(true), options, solver);
      for (int k = 0; k < count; ++k) {
        test::Randomizer r("Nlopt.Cycle", static_cast<std::uint64_t>(k));
        Scene scene(irb140(true));
        test::randomize_irb140(scene, r, -1, 0.01, 0.4, 0.0);
        Task task = scene.pose_task(2.0);
        DesiredPose pose;
        pose.position = scene.kin.tcp() + r.vector(-0.01, 0.01);
        pose.orientation = Eigen::Quaterniond(scene.kin.tcp_rotation);
        task.x_des = pose;
        const CycleInput in = scene.cycle_input(&task);
        CycleOutput out;
        cycle.update(in, out);
        const std::string where = std::string(to_string(f)) + (rule == CapsuleRule::Sound ? " sound " : " nearest ") +
                                  r.context() + "\n" + scene.print();
        // A stop may be right (infeasible, singular); a Failed stop never is on these states.
        EXPECT_NE(out.status, Status::Failed) << where << "\n" << out.reason;
        EXPECT_LE(out.max_row_violation, solver.tolerance()) << where;
      }
    }
  }
}

TEST(Nlopt, EvaluationLimitIsAFailedStop) {
  Scene scene(irb140(true));
  test::Randomizer r("Nlopt.Limit", 0);
  test::randomize_irb140(scene, r, -1, 0.05, 0.1, 0.0);
  scene.update(CapsuleRule::Sound);
  NloptSolver solver(NloptOptions{true, 1});
  solver.prepare(scene.robot, scene.capacity());
  for (Formulation f : {Formulation::Eq11, Formulation::Exact}) {
    const Solution s = solve_with(solver, scene, f);
    EXPECT_EQ(s.status, Status::Failed) << to_string(f) << " " << s.reason;
    expect_well_formed(s, scene, f, "limit");
  }
}

TEST(Nlopt, IncompleteProblemNoPrepareAndGrowthAreHandled) {
  Scene scene(irb140(false), 2);
  test::Randomizer r("Nlopt.Setup", 0);
  test::randomize_irb140(scene, r, -1, 0.01, 0.3, 0.0);
  scene.update(CapsuleRule::Nearest);
  NloptSolver solver;  // no prepare: the first solve prepares
  Problem p = scene.problem(Formulation::Eq14);
  p.v_nom = nullptr;
  Solution s;
  solver.solve(p, s);
  EXPECT_EQ(s.status, Status::Failed);
  EXPECT_NE(std::string(s.reason), "");
  s = solve_with(solver, scene, Formulation::Eq14);
  EXPECT_EQ(s.status, Status::Optimal) << s.reason;
  EXPECT_NEAR(s.delta, closed_form(scene, Formulation::Eq14).delta, kSameDelta);
  // More rows than prepared for: the backend grows.
  solver.prepare(scene.robot, 1);
  s = solve_with(solver, scene, Formulation::Eq14);
  EXPECT_EQ(s.status, Status::Optimal) << s.reason;
  EXPECT_NEAR(s.delta, closed_form(scene, Formulation::Eq14).delta, kSameDelta);
  // Non-finite input: a Failed stop.
  scene.qdot_nom[2] = std::numeric_limits<double>::quiet_NaN();
  scene.update(CapsuleRule::Nearest);
  for (Formulation f : {Formulation::Eq14, Formulation::Exact}) {
    s = solve_with(solver, scene, f);
    EXPECT_EQ(s.status, Status::Failed) << to_string(f);
    expect_well_formed(s, scene, f, "nan");
  }
}

TEST(Nlopt, PrintsNothing) {
  Scene scene(irb140(true));
  test::Randomizer r("Nlopt.Quiet", 0);
  test::randomize_irb140(scene, r, -1, 0.0, 0.2, 0.1);
  scene.update(CapsuleRule::Sound);
  NloptSolver solver;
  solver.prepare(scene.robot, scene.capacity());
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact})
    (void)solve_with(solver, scene, f);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

// Run with --gtest_also_run_disabled_tests --gtest_filter='NloptTiming*' for the numbers in
// the report: µs per solve at the Fig. 3-like state q = [20 −20 40 10 30 0]° with 4 capsules
// and 2 points (0.05–0.3 m away), warm (the same state again: SLSQP starts at the answer)
// and cold (reset_warm_start() before every solve); eq11 also with a position task (J 3×6,
// the several-variable path).
TEST(NloptTiming, DISABLED_MicrosecondsPerSolve) {
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
    for (int variant = 0; variant < 5; ++variant) {
      const Formulation f = variant == 0 ? Formulation::Eq14
                            : variant == 1 ? Formulation::Eq12
                            : variant <= 3 ? Formulation::Eq11
                                           : Formulation::Exact;
      const bool position = variant == 3;
      Scene scene = test::regular_pose_scene(true);
      forward_kinematics(scene.robot, scene.q, scene.kin);
      test::Randomizer r("Nlopt.Timing", 0);
      for (int o = 0; o < 6; ++o) scene.obstacles.push_back(r.obstacle_near(scene.kin, o < 4 ? 1.0 : 0.0, 0.05, 0.3));
      scene.update(rule, position);
      NloptSolver solver;
      solver.prepare(scene.robot, scene.capacity());
      for (bool warm : {true, false}) {
        const int reps = 200;
        Solution s = solve_with(solver, scene, f);  // warm-up
        std::vector<double> us;
        int evaluations = 0;
        for (int k = 0; k < reps; ++k) {
          if (!warm) solver.reset_warm_start();
          const auto t0 = std::chrono::steady_clock::now();
          solver.solve(scene.problem(f), s);
          us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
          evaluations += solver.last_stats().evaluations;
        }
        std::sort(us.begin(), us.end());
        std::printf("[nlopt] %-5s%-9s %-7s %-4s rows %3d  %-7s delta %.9f  median %7.1f us  p99 %7.1f us  evals/solve %d\n",
                    std::string(to_string(f)).c_str(), position ? " (pos)" : "", rule == CapsuleRule::Sound ? "sound" : "nearest",
                    warm ? "warm" : "cold", scene.rows.size(), std::string(to_string(s.status)).c_str(), s.delta,
                    us[us.size() / 2], us[us.size() * 99 / 100], evaluations / reps);
        if (s.status != Status::Optimal) std::printf("[nlopt]   reason: %s\n", s.reason);
      }
    }
  }
}

TEST(Nlopt, ExactAtContactAgreesWithSolveExact) {
  // tests/data/regression/exact_contact_rounding.json: a point obstacle touching a link end;
  // the segment distance minus ρ computes as −1.4e-17 m (rounding), which the penetration test
  // used to read as a penetration (Infeasible). δ = 0 satisfies eq. (2) at contact.
  const Scenario sc = test::regression_scenario("exact_contact_rounding.json");
  const ExactDelta ref = test::solve_exact_at(sc);
  ASSERT_EQ(ref.status, Status::Optimal);
  NloptSolver solver;
  const CycleOutput out = test::ScenarioCycle(sc, Formulation::Exact, CapsuleRule::Nearest, solver).update();
  EXPECT_EQ(out.status, Status::Optimal) << out.reason;
  EXPECT_NEAR(out.delta, ref.delta, 1e-9);
}

TEST(Nlopt, Eq11CutRoundThatDoesNotConfirmStillCuts) {
  // tests/data/regression/nlopt_eq11_unconfirmed_cut_round.json (crossval case 432, iiwa pose
  // task, `sound`): in the second round of cuts SLSQP's runs on the cut program kept improving
  // δ and never confirmed an answer; the backend then gave up and pulled the first round's
  // answer (row excess 3e-4 m²) back to the feasible set, losing far more than 1e-6: Failed.
  // The unconfirmed point still shows where the cuts are loose: cut there, and two rounds
  // later the cut program converges on a feasible answer. Reference: Ipopt on the same
  // true-norm program (solvers/ipopt, interior point), δ = 0.1694364841; GLPK's ℓ1 program,
  // which is sufficient, gives 0.1427377705, a lower bound (`pathsafe eval` of the file,
  // eq11, sound; with the older right side f = d² they were 0.0278724862 and 0.0100616).
  const Scenario sc = test::regression_scenario("nlopt_eq11_unconfirmed_cut_round.json");
  ASSERT_TRUE(sc.task.has_value());
  NloptSolver solver;
  // cold: the path of the crossval case
  const CycleOutput out = test::ScenarioCycle(sc, Formulation::Eq11, CapsuleRule::Sound, solver).update();
  EXPECT_EQ(out.status, Status::Optimal) << out.reason;
  EXPECT_NEAR(out.delta, 0.1694364841, 1e-6);
  EXPECT_LE(out.max_row_violation, NloptSolver::kTolerance);
}

TEST(Nlopt, Eq11OnASinglePointIntervalIsPolishedNotFailed) {
  // tests/data/regression/nlopt_eq11_contact_single_point.json (crossval square case 630 at
  // PATHSAFE_TEST_SEED=7: a 6-joint chain, square J, speed limits, `sound`, at contact): eq11
  // has one variable and its feasible interval is (almost) the single point δ = 0. SLSQP, run
  // from there, wandered to its evaluation limit: Failed. The bisection on the exact rows
  // finds the interval's end without it; closed-form eq12 (the same program without speed
  // limits, which do not bind at δ = 0) is the reference.
  const Scenario sc = test::regression_scenario("nlopt_eq11_contact_single_point.json");
  ASSERT_TRUE(sc.task.has_value());
  NloptSolver nlopt;
  ClosedFormSolver closed_form;
  const CycleOutput out[2] = {test::ScenarioCycle(sc, Formulation::Eq11, CapsuleRule::Sound, nlopt).update(),
                              test::ScenarioCycle(sc, Formulation::Eq12, CapsuleRule::Sound, closed_form).update()};
  ASSERT_EQ(out[1].status, Status::Optimal) << out[1].reason;
  EXPECT_EQ(out[0].status, Status::Optimal) << out[0].reason;
  EXPECT_NEAR(out[0].delta, out[1].delta, kSameDelta);
}

TEST(Nlopt, Eq11PhaseOneIsInfeasibleOnlyWithACertificate) {
  // NLopt's SLSQP reads part of its work memory before writing it (valgrind: "conditional jump
  // depends on uninitialised value", allocated in nlopt_slsqp), so where its phase-1 runs stop
  // depends on what the heap held. On these two states (crossval cases 227, iiwa pose task,
  // `sound`, and 57 at PATHSAFE_TEST_SEED=7, IRB 140 position task, `nearest`) some heap
  // contents made phase 1 stall at t > 0 far from its optimum, which was then read as a proof:
  // Infeasible, where GLPK finds δ = 0.404 (its ℓ1 program, sufficient) and 0.427. Infeasible
  // now needs a dual certificate, and a stalled phase 1 is replaced by least-distance
  // programming on the cut rows. glibc's M_PERTURB fills new allocations with a given byte,
  // which stands in for the heap contents of a long run.
  struct Case {
    const char* file;
    CapsuleRule rule;
    double delta;  // the optimum of the program nlopt solves (see below)
  };
  // nearest: no cone rows, so GLPK solves the same LP (δ = 0.42695558722944355); sound: Ipopt
  // on the same true-norm program gives 0.8647257540 (GLPK's ℓ1 program 0.8433765165 ≤ it;
  // `pathsafe eval` of the file, eq11, sound; 0.7985311630 and 0.4037453476 with f = d²).
  const Case cases[] = {{"nlopt_eq11_stalled_phase1_sound.json", CapsuleRule::Sound, 0.8647257540},
                        {"nlopt_eq11_stalled_phase1_nearest.json", CapsuleRule::Nearest, 0.42695558722944355}};
  for (const Case& c : cases) {
    const Scenario sc = test::regression_scenario(c.file);
    ASSERT_TRUE(sc.task.has_value());
    for (int perturb : {0, 1, 2, 3, 0x55, 0xaa}) {
#ifdef __GLIBC__
      mallopt(M_PERTURB, perturb);
#endif
      NloptSolver solver;
      const CycleOutput out = test::ScenarioCycle(sc, Formulation::Eq11, c.rule, solver).update();
#ifdef __GLIBC__
      mallopt(M_PERTURB, 0);
#endif
      EXPECT_EQ(out.status, Status::Optimal) << c.file << ", heap byte " << perturb << ": " << out.reason;
      EXPECT_NEAR(out.delta, c.delta, 1e-6) << c.file << ", heap byte " << perturb;
    }
  }
}

}  // namespace
}  // namespace pathsafe

#endif  // PATHSAFE_HAS_NLOPT
