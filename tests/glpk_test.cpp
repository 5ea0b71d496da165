// glpk-simplex (the reference LP solver) and glpk-interior on seeded random ABB IRB 140
// states (Table I, with the data-sheet speed limits where a test says so):
//   - eq14 (both capsule rules) equals closed-form's eq. 15 to 1e-9;
//   - eq12 under `nearest` equals closed-form's eq. 12 to 1e-9; under `sound` GLPK's ℓ1 LP is
//     sandwiched between the cone program with weights × √3 and the exact cone program;
//   - eq11 equals eq12 for a square J without speed limits (both rules), is at most eq12 with
//     speed limits (equal when eq12's q̇ is within them), is at least eq14 when x' = J q̇_nom,
//     and a position task gives at least the pose task's δ;
//   - the hard cases: singular or non-square J for eq12, K ε pushing into a contact
//     (infeasible), far obstacles (δ = 1), contact (δ = 0 unless every row moves away);
//   - warm start over 200 slowly changing states equals a fresh solver per state, including
//     obstacles appearing and disappearing (rows added and deleted);
//   - glpk-interior agrees with simplex within its stated tolerance;
//   - failure paths: iteration limit, non-finite input, capacity, no prepare(); nothing is
//     printed on stdout or stderr.
// PATHSAFE_TEST_SEED / PATHSAFE_TEST_COUNT change the seed and the number of cases.

#include "pathsafe/config.hpp"

// Compiled only when the glpk backend is built (PATHSAFE_WITH_GLPK), like its target.
#if PATHSAFE_HAS_GLPK

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "pathsafe/constraints.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/dense_program.hpp"
#include "pathsafe/eq12.hpp"
#include "pathsafe/eq14.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "pathsafe/solvers/glpk.hpp"
#include "support/answers.hpp"
#include "support/print.hpp"
#include "support/randomizer.hpp"
#include "support/robots.hpp"
#include "support/scene.hpp"
#include "support/scenario_cycle.hpp"

namespace pathsafe {
namespace {

// Both LPs are solved exactly to rounding (a simplex vertex and eq. 15 / the 1-D rule).
constexpr double kSameDelta = 1e-9;
// eq11 vs eq12: the simplex solves a 7-variable basis with J inside; a few ulps of cond(J).
constexpr double kSameDeltaEq11 = 1e-8;

using namespace test;  // the shared fixtures of tests/support

// glpk-simplex and glpk-interior, both prepared for the scene.
struct BothMethods {
  explicit BothMethods(const Scene& scene) { test::prepare_all(scene, simplex, interior); }
  GlpkSimplexSolver simplex;
  GlpkInteriorSolver interior;
};

// Every answer well formed (support/answers.hpp), its rows within `tolerance`.
void expect_well_formed(const Solution& s, const Scene& scene, Formulation f, double tolerance,
                        const std::string& where) {
  test::expect_well_formed(s, scene, f, {tolerance}, where);
}

// --- the interface ----------------------------------------------------------------------

TEST(Glpk, NamesSupportsAndTolerances) {
  GlpkSimplexSolver simplex;
  GlpkInteriorSolver interior;
  EXPECT_EQ(simplex.name(), "glpk-simplex");
  EXPECT_EQ(interior.name(), "glpk-interior");
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
    for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11}) {
      EXPECT_TRUE(simplex.supports(f, rule));
      EXPECT_TRUE(interior.supports(f, rule));
    }
    EXPECT_FALSE(simplex.supports(Formulation::Exact, rule));
    EXPECT_FALSE(interior.supports(Formulation::Exact, rule));
  }
  EXPECT_EQ(simplex.tolerance(), kGlpkSimplexTolerance);
  EXPECT_EQ(interior.tolerance(), kGlpkInteriorTolerance);
  EXPECT_LE(simplex.tolerance(), 1e-9);
}

TEST(Glpk, ExactIsUnsupportedAtSolveTime) {
  Scene scene = test::regular_pose_scene(false);
  scene.update(CapsuleRule::Nearest);
  GlpkSimplexSolver simplex;
  simplex.prepare(scene.robot, scene.capacity());
  const Solution s = solve_with(simplex, scene, Formulation::Exact);
  EXPECT_EQ(s.status, Status::Unsupported);
  EXPECT_EQ(s.delta, 0.0);
  EXPECT_TRUE(s.qdot.isZero(0.0));
}

// --- eq14 -------------------------------------------------------------------------------

TEST(GlpkSimplex, Eq14EqualsClosedFormUnderBothRules) {
  const int count = test::test_count(300);
  Scene scene(irb140(false));
  GlpkSimplexSolver simplex;  // one solver for every case: warm starts across unrelated states
  simplex.prepare(scene.robot, scene.capacity());
  int limited = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer r("GlpkSimplex.Eq14", static_cast<std::uint64_t>(k));
    test::randomize_irb140(scene, r, r.integer(1, 12), r.chance(0.1) ? -0.05 : 0.0, 0.5, 0.0);
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      scene.update(rule);
      const std::string where = r.context() + (rule == CapsuleRule::Sound ? " sound\n" : " nearest\n") + scene.print();
      const Solution ref = closed_form(scene, Formulation::Eq14);
      const Solution s = solve_with(simplex, scene, Formulation::Eq14);
      ASSERT_EQ(ref.status, Status::Optimal) << where;
      ASSERT_EQ(s.status, Status::Optimal) << where << "\n" << s.reason;
      EXPECT_NEAR(s.delta, ref.delta, kSameDelta) << where;
      expect_well_formed(s, scene, Formulation::Eq14, kGlpkSimplexTolerance, where);
      if (ref.delta < 1.0) {
        ++limited;
        // The binding row is tight at the answer (ties may name another row of equal ratio).
        ASSERT_GE(s.binding_row, 0) << where;
        PointVelocities v{};
        point_velocities(scene.kin, s.qdot, v);
        EXPECT_NEAR(scene.rows[s.binding_row].lhs(v), scene.rows[s.binding_row].f, 1e-9) << where;
      } else {
        EXPECT_EQ(s.binding_row, -1) << where;
      }
    }
  }
  EXPECT_GT(limited, count / 4);  // the random states exercise the rows, not only δ = 1
}

// --- eq12 -------------------------------------------------------------------------------

TEST(GlpkSimplex, Eq12EqualsClosedFormUnderNearest) {
  const int count = test::test_count(300);
  Scene scene(irb140(false));
  GlpkSimplexSolver simplex;
  simplex.prepare(scene.robot, scene.capacity());
  int optimal = 0, singular = 0, infeasible = 0, borderline = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer r("GlpkSimplex.Eq12", static_cast<std::uint64_t>(k));
    test::randomize_irb140(scene, r, r.integer(1, 12), r.chance(0.1) ? -0.05 : 0.0, 0.5, r.chance(0.5) ? 0.05 : 0.0);
    scene.update(CapsuleRule::Nearest);
    const std::string where = r.context() + "\n" + scene.print();
    const Solution ref = closed_form(scene, Formulation::Eq12);
    const Solution s = solve_with(simplex, scene, Formulation::Eq12);
    expect_well_formed(s, scene, Formulation::Eq12, kGlpkSimplexTolerance, where);
    if (ref.status == Status::Infeasible && s.status == Status::Optimal) {
      // A tie at rounding level (seen: lower − upper = 2e-19): GLPK's answer passed the
      // row check above, closed-form's strict comparison says infeasible. Both are right.
      ++borderline;
      continue;
    }
    ASSERT_EQ(s.status, ref.status) << where << "\n" << s.reason;
    if (ref.status == Status::Optimal) {
      ++optimal;
      EXPECT_NEAR(s.delta, ref.delta, kSameDelta) << where;
    }
    singular += ref.status == Status::Singular;
    infeasible += ref.status == Status::Infeasible;
  }
  EXPECT_GT(optimal, count / 2);
  EXPECT_LE(borderline, count / 50);
  RecordProperty("borderline", borderline);
  RecordProperty("optimal", optimal);
  RecordProperty("singular", singular);
  RecordProperty("infeasible", infeasible);
}

// A copy of the rows with every cone weight scaled (the ℓ1 bound's other side: ‖v‖₁ ≤ √3 ‖v‖₂).
ConstraintSet scaled_cones(const ConstraintSet& rows, double scale) {
  ConstraintSet out(rows.capacity());
  for (const ConstraintRow& row : rows) {
    ConstraintRow copy = row;
    copy.cone_weight *= scale;
    out.push(copy);
  }
  return out;
}

TEST(GlpkSimplex, Eq12SoundIsBetweenTheConeProgramAndItsSqrt3Version) {
  const int count = test::test_count(200);
  Scene scene(irb140(false));
  GlpkSimplexSolver simplex;
  simplex.prepare(scene.robot, scene.capacity());
  int strictly_below = 0, compared = 0, borderline = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer r("GlpkSimplex.Eq12Sound", static_cast<std::uint64_t>(k));
    test::randomize_irb140(scene, r, r.integer(1, 10), 0.0, 0.5, r.chance(0.5) ? 0.05 : 0.0);
    scene.update(CapsuleRule::Sound);
    const std::string where = r.context() + "\n" + scene.print();
    JointVector u, w;
    if (eq12_line(scene.J, scene.xdot, scene.feedback, u, w) != Status::Optimal) {
      EXPECT_EQ(solve_with(simplex, scene, Formulation::Eq12).status, Status::Singular) << where;
      continue;
    }
    PointVelocities v_u{}, v_w{};
    point_velocities(scene.kin, u, v_u);
    point_velocities(scene.kin, w, v_w);
    const OneVariableLp::Result exact = solve_eq12(scene.rows, v_u, v_w);
    const OneVariableLp::Result loose = solve_eq12(scaled_cones(scene.rows, std::sqrt(3.0)), v_u, v_w);
    const Solution s = solve_with(simplex, scene, Formulation::Eq12);
    expect_well_formed(s, scene, Formulation::Eq12, kGlpkSimplexTolerance, where);
    if (loose.status == Status::Optimal) {
      ASSERT_EQ(s.status, Status::Optimal) << where << "\n" << s.reason;
      EXPECT_GE(s.delta, loose.delta - kSameDelta) << where;
    }
    if (s.status == Status::Optimal && exact.status != Status::Optimal) {
      ++borderline;  // a rounding-level tie, as in Eq12EqualsClosedFormUnderNearest
      continue;
    }
    if (s.status == Status::Optimal) {
      EXPECT_LE(s.delta, exact.delta + kSameDelta) << where;
      ++compared;
      strictly_below += s.delta < exact.delta - 1e-6;
    }
  }
  EXPECT_GT(compared, count / 2);
  EXPECT_LE(borderline, count / 50);
  RecordProperty("l1_strictly_below_cone", strictly_below);
}

TEST(GlpkSimplex, Eq12SingularOrNonSquareJacobianIsSingular) {
  Scene scene(irb140(false));
  scene.q = test::fig3_q();  // q5 = 0: the wrist is singular
  scene.qdot_nom = test::fig3_qdot();
  scene.obstacles = {Obstacle::capsule(Vector3(0.5, 0.3, -0.2), Vector3(0.5, 0.3, 0.4), 0.1)};
  BothMethods both(scene);
  auto& [simplex, interior] = both;
  for (bool position_only : {false, true}) {
    if (position_only) scene.q = test::joints_deg({20, -20, 40, 10, 30, 0});  // regular, but J is 3×6
    scene.update(CapsuleRule::Nearest, position_only);
    for (Solver* solver : {static_cast<Solver*>(&simplex), static_cast<Solver*>(&interior)}) {
      Solution s;
      solver->solve(scene.problem(Formulation::Eq12), s);
      EXPECT_EQ(s.status, Status::Singular) << solver->name() << " position_only=" << position_only;
      expect_well_formed(s, scene, Formulation::Eq12, 0.0, std::string(solver->name()));
    }
  }
}

// --- eq11 -------------------------------------------------------------------------------

TEST(GlpkSimplex, Eq11EqualsEq12ForSquareJacobianWithoutSpeedLimits) {
  const int count = test::test_count(200);
  Scene scene(irb140(false));
  GlpkSimplexSolver eq11, eq12;
  test::prepare_all(scene, eq11, eq12);
  int compared = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer r("GlpkSimplex.Eq11Eq12", static_cast<std::uint64_t>(k));
    test::randomize_irb140(scene, r, r.integer(1, 10), r.chance(0.1) ? -0.05 : 0.0, 0.5, r.chance(0.5) ? 0.05 : 0.0);
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      scene.update(rule);
      const std::string where = r.context() + (rule == CapsuleRule::Sound ? " sound\n" : " nearest\n") + scene.print();
      const Solution s12 = solve_with(eq12, scene, Formulation::Eq12);
      if (s12.status == Status::Singular) continue;
      // Near-singular J: q̇ = J⁻¹(…) is large and the two LPs agree only to cond(J) ulps.
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(scene.J));
      if (svd.singularValues().minCoeff() < 1e-2) continue;
      const Solution s11 = solve_with(eq11, scene, Formulation::Eq11);
      expect_well_formed(s11, scene, Formulation::Eq11, kGlpkSimplexTolerance, where);
      ASSERT_EQ(s11.status, s12.status) << where << "\n" << s11.reason << " / " << s12.reason;
      if (s12.status == Status::Optimal) {
        EXPECT_NEAR(s11.delta, s12.delta, kSameDeltaEq11) << where;
        EXPECT_LE((s11.qdot - s12.qdot).norm(), 1e-6 * (1 + s12.qdot.norm())) << where;
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, count / 2);
}

TEST(GlpkSimplex, Eq11WithSpeedLimitsIsAtMostEq12AndEqualWhenEq12IsWithinThem) {
  const int count = test::test_count(200);
  Scene scene(irb140(true));
  GlpkSimplexSolver eq11, eq12;
  test::prepare_all(scene, eq11, eq12);
  int equal = 0, below = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer r("GlpkSimplex.Eq11Limits", static_cast<std::uint64_t>(k));
    test::randomize_irb140(scene, r, r.integer(1, 10), 0.0, 0.5, r.chance(0.5) ? 0.05 : 0.0);
    scene.update(CapsuleRule::Nearest);
    scene.xdot *= 2.0;  // x' = J (2 q̇_nom): eq12's q̇ leaves the speed limits for δ above ~0.5
    const std::string where = r.context() + "\n" + scene.print();
    const Solution s12 = solve_with(eq12, scene, Formulation::Eq12);
    const Solution s11 = solve_with(eq11, scene, Formulation::Eq11);
    expect_well_formed(s11, scene, Formulation::Eq11, kGlpkSimplexTolerance, where);
    if (s11.status == Status::Optimal) {
      for (int j = 0; j < 6; ++j) EXPECT_LE(std::abs(s11.qdot[j]), deg(test::kIrb140SpeedLimitsDeg[j]) * (1 + 1e-9)) << where;
    }
    if (s12.status != Status::Optimal) continue;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(scene.J));
    if (svd.singularValues().minCoeff() < 1e-2) continue;
    bool within = true;
    for (int j = 0; j < 6; ++j) within = within && std::abs(s12.qdot[j]) <= deg(test::kIrb140SpeedLimitsDeg[j]);
    if (within) {
      ASSERT_EQ(s11.status, Status::Optimal) << where << "\n" << s11.reason;
      EXPECT_NEAR(s11.delta, s12.delta, kSameDeltaEq11) << where;
      ++equal;
    } else if (s11.status == Status::Optimal) {
      EXPECT_LE(s11.delta, s12.delta + kSameDeltaEq11) << where;
      ++below;
    }
  }
  EXPECT_GT(equal, 10);
  EXPECT_GT(below, 10);
}

TEST(GlpkSimplex, Eq11IsAtLeastEq14AndAPositionTaskAtLeastThePoseTask) {
  // With x' = J q̇_nom and K ε = 0, q̇ = δ q̇_nom is feasible in eq11 (q̇_nom within the speed
  // limits), so eq11 ≥ eq14; dropping the orientation rows (position task) only adds freedom.
  const int count = test::test_count(200);
  Scene scene(irb140(true));
  GlpkSimplexSolver simplex;
  simplex.prepare(scene.robot, scene.capacity());
  int above = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer r("GlpkSimplex.Eq11Eq14", static_cast<std::uint64_t>(k));
    test::randomize_irb140(scene, r, r.integer(1, 10), 0.0, 0.5, 0.0);
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      scene.update(rule);
      const std::string where = r.context() + (rule == CapsuleRule::Sound ? " sound\n" : " nearest\n") + scene.print();
      const Solution s14 = solve_with(simplex, scene, Formulation::Eq14);
      const Solution pose = solve_with(simplex, scene, Formulation::Eq11);
      scene.update(rule, /*position_only=*/true);
      const Solution position = solve_with(simplex, scene, Formulation::Eq11);
      ASSERT_EQ(s14.status, Status::Optimal) << where;
      ASSERT_EQ(pose.status, Status::Optimal) << where << "\n" << pose.reason;
      ASSERT_EQ(position.status, Status::Optimal) << where << "\n" << position.reason;
      expect_well_formed(position, scene, Formulation::Eq11, kGlpkSimplexTolerance, where);
      if (rule == CapsuleRule::Nearest) {
        // Under `sound`, eq14 folds the exact norm while eq11 takes its ℓ1 bound: no order.
        EXPECT_GE(pose.delta, s14.delta - kSameDeltaEq11) << where;
      }
      EXPECT_GE(position.delta, pose.delta - kSameDeltaEq11) << where;
      above += position.delta > pose.delta + 1e-6;
    }
  }
  EXPECT_GT(above, 0);  // the redundancy of a position task is used
}

TEST(GlpkSimplex, Eq11SoundEqualsEq12SoundForSquareJacobianWithoutSpeedLimits) {
  // Both take the ℓ1 bound: the same LP after q̇ = δ u + w is substituted.
  const int count = test::test_count(100);
  Scene scene(irb140(false));
  GlpkSimplexSolver simplex;
  simplex.prepare(scene.robot, scene.capacity());
  for (int k = 0; k < count; ++k) {
    test::Randomizer r("GlpkSimplex.Eq11SoundEq12Sound", static_cast<std::uint64_t>(k));
    test::randomize_irb140(scene, r, r.integer(1, 8), 0.0, 0.5, r.chance(0.5) ? 0.05 : 0.0);
    scene.update(CapsuleRule::Sound);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(scene.J));
    if (svd.singularValues().minCoeff() < 1e-2) continue;
    const std::string where = r.context() + "\n" + scene.print();
    const Solution s12 = solve_with(simplex, scene, Formulation::Eq12);
    const Solution s11 = solve_with(simplex, scene, Formulation::Eq11);
    ASSERT_EQ(s11.status, s12.status) << where;
    if (s12.status == Status::Optimal) {
      EXPECT_NEAR(s11.delta, s12.delta, kSameDeltaEq11) << where;
    }
  }
}

// The IRB 140's tool point lies on joint 6's axis, so in a position task J's column 6 and every
// chain point's velocity through q̇_6 are zero; computed, they are ~1e-17. DenseProgram stores
// them as exactly 0 (kCoefficientRoundoff), else a simplex pivots on them (‖q̇‖ ~ 1e17 rad/s).
TEST(DenseProgram, Eq11StoresRoundingSizedCoefficientsAsZero) {
  const int count = test::test_count(200);
  Scene scene(irb140(false));
  DenseProgram dp;
  dp.reserve(scene.capacity(), 6, scene.robot.point_count());
  int rounding_seen = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer r("DenseProgram.RoundingColumns", static_cast<std::uint64_t>(k));
    test::randomize_irb140(scene, r, 3, 0.02, 0.3, 0.01);
    scene.update(CapsuleRule::Sound, true);
    const std::string where = r.context() + "\n" + scene.print();
    ASSERT_EQ(dp.build(scene.problem(Formulation::Eq11)), Status::Optimal) << where;
    ASSERT_LE(scene.J.col(5).cwiseAbs().maxCoeff(), 1e-14) << "column 6 is not rounding here\n" << where;
    rounding_seen += scene.J.col(5).cwiseAbs().maxCoeff() > 0.0;
    EXPECT_TRUE(dp.A_eq().col(6).isZero(0.0)) << where;
    for (int e = 0; e < scene.robot.point_count(); ++e) EXPECT_TRUE(dp.P(e).col(6).isZero(0.0)) << "point " << e << where;
    for (int row = 0; row < dp.rows(); ++row) EXPECT_EQ(dp.A()(row, 6), 0.0) << "row " << row << where;
    // Entries with motion behind them stay: joints 1–5 move the tool point.
    for (int j = 1; j <= 5; ++j) EXPECT_GT(dp.A_eq().col(j).cwiseAbs().maxCoeff(), 1e-6) << "joint " << j << where;
  }
  EXPECT_GT(rounding_seen, 0) << "no state had a nonzero rounding entry: the test checks nothing";
}

// verifiable(): an answer is checkable only while the rounding of its evaluation stays within
// the tolerance; q̇ ~ 1e17 rad/s (what GLPK returned before the zeroing) is not.
TEST(DenseProgram, AnswersTooLargeToCheckAreNotVerifiable) {
  Scene scene = test::regular_pose_scene(false);
  scene.obstacles = {Obstacle::point(Vector3(0.4, 0.3, 0.5)), Obstacle::capsule(Vector3(0.5, 0.2, 0.0), Vector3(0.5, 0.2, 0.6), 0.1)};
  scene.update(CapsuleRule::Sound);
  DenseProgram dp;
  dp.reserve(scene.capacity(), 6, scene.robot.point_count());
  ASSERT_EQ(dp.build(scene.problem(Formulation::Eq11)), Status::Optimal);
  Eigen::VectorXd x(7);
  x[0] = 0.5;
  x.tail(6) = 0.5 * scene.qdot_nom;
  EXPECT_TRUE(dp.verifiable(x, kGlpkSimplexTolerance, 1e-9));
  x[3] = 1e4;  // large, still checkable: 1e-13 · ‖x‖₁ · s_k ≪ 1e-9 m²
  EXPECT_TRUE(dp.verifiable(x, kGlpkSimplexTolerance, 1e-9));
  x[6] = 5e17;
  EXPECT_FALSE(dp.verifiable(x, kGlpkSimplexTolerance, 1e-9));
  x[6] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(dp.verifiable(x, kGlpkSimplexTolerance, 1e-9));
}

CycleOutput run_cycle(const Scenario& sc, Formulation f, CapsuleRule rule, Solver& solver) {
  return test::ScenarioCycle(sc, f, rule, solver).update();
}

TEST(GlpkSimplex, Eq11RoundingColumnGivesTheLpVerdict) {
  // tests/data/regression/glpk_eq11_rounding_column.json (crossval case 221): IRB 140, position
  // task; under `sound` with f = d² the rows could not be met. Native, NLopt and Ipopt said
  // infeasible; GLPK used to return `optimal` δ = 0.118 with q̇_6 = 5.2e17 rad/s through J's
  // rounding-sized column 6. With f_s = d² + 2ρd (docs/conventions.md) the rows can be met:
  // native's ℓ1 program, the same LP, gives δ = 0.0570807837 (`pathsafe eval
  // tests/data/regression/glpk_eq11_rounding_column.json --formulation eq11 --solver native
  // --capsule-rule sound`; NLopt and Ipopt on the cone rows 0.0615), with |q̇| ≤ 2.6 rad/s.
  const Scenario sc = test::regression_scenario("glpk_eq11_rounding_column.json");
  ASSERT_TRUE(sc.task.has_value());
  GlpkSimplexSolver glpk;
  const CycleOutput sound = run_cycle(sc, Formulation::Eq11, CapsuleRule::Sound, glpk);
  ASSERT_EQ(sound.status, Status::Optimal) << sound.reason;
  EXPECT_NEAR(sound.delta, 0.0570807837, 1e-9);
  EXPECT_LE(sound.qdot.cwiseAbs().maxCoeff(), 1e3);
  // Under `nearest` the LP is feasible, and the answer carries no rounding-driven q̇.
  const CycleOutput nearest = run_cycle(sc, Formulation::Eq11, CapsuleRule::Nearest, glpk);
  ASSERT_EQ(nearest.status, Status::Optimal) << nearest.reason;
  EXPECT_LE(nearest.qdot.cwiseAbs().maxCoeff(), 1e3);
}

TEST(GlpkSimplex, ADegenerateContactThatStallsBothMethodsIsSolvedScaled) {
  // tests/data/regression/glpk_degenerate_contact_stall.json (found by the cross-validation,
  // 'CrossVal.square'): a 6-joint chain at contact, rows like 9.8e-8 δ ≤ 3.3e-33 beside rows of
  // size 0.1. GLPK's primal and dual simplex both cycled to the iteration limit, even on the
  // one-variable eq12 (failed); on the scaled problem the primal simplex ends at once. δ* is the
  // exact one-variable answer (closed form), 3.3e-26.
  const Scenario sc = test::regression_scenario("glpk_degenerate_contact_stall.json");
  ASSERT_TRUE(sc.task.has_value());
  for (Formulation f : {Formulation::Eq12, Formulation::Eq11}) {
    GlpkSimplexSolver glpk;
    ClosedFormSolver closed_form;
    const CycleOutput out = test::ScenarioCycle(sc, f, CapsuleRule::Nearest, glpk).update();
    const CycleOutput ref = test::ScenarioCycle(sc, Formulation::Eq12, CapsuleRule::Nearest, closed_form).update();
    ASSERT_EQ(ref.status, Status::Optimal);
    EXPECT_EQ(out.status, Status::Optimal) << out.reason;
    EXPECT_NEAR(out.delta, ref.delta, 1e-15);
    EXPECT_GE(glpk.last_stats().restarts, 1) << "no restart: the state no longer stalls, the test checks nothing";
  }
}

TEST(GlpkSimplex, Eq11AtASingularJacobianStillAnswersSafely) {
  // eq11 needs no inverse: at the wrist singularity it is an LP with dependent equalities.
  Scene scene(irb140(true));
  scene.q = test::fig3_q();
  scene.qdot_nom = test::fig3_qdot();
  scene.obstacles = {Obstacle::capsule(Vector3(0.5, 0.3, -0.2), Vector3(0.5, 0.3, 0.4), 0.1)};
  scene.update(CapsuleRule::Nearest);
  GlpkSimplexSolver simplex;
  simplex.prepare(scene.robot, scene.capacity());
  const Solution s = solve_with(simplex, scene, Formulation::Eq11);
  EXPECT_EQ(s.status, Status::Optimal) << s.reason;
  expect_well_formed(s, scene, Formulation::Eq11, kGlpkSimplexTolerance, "singular J, eq11");
}

// --- the hard cases ---------------------------------------------------------------------

// The TCP link (o_5–o_6) penetrates a capsule whose axis passes 2 cm beside the TCP, and
// K ε drives the TCP toward the axis: the s = 1 row reads t_b (c − r_b)ᵀ v_b ≤ f = 0 with
// v_b = K ε, positive for every δ.
Scene contact_scene(bool speed_limits, double xdot_scale) {
  Scene scene(irb140(speed_limits));
  scene.q = test::joints_deg({20, -20, 40, 10, 30, 0});
  forward_kinematics(scene.robot, scene.q, scene.kin);
  const Vector3 r_b = scene.kin.point[6];
  const Vector3 l = (r_b - scene.kin.point[5]).normalized();
  const Vector3 e = l.unitOrthogonal();
  const Vector3 axis = l.cross(e);
  const Vector3 c = r_b + 0.02 * e;
  scene.obstacles = {Obstacle::capsule(c - 0.1 * axis, c + 0.1 * axis, 0.05),
                     Obstacle::point(Vector3(2.0, 2.0, 2.0))};
  scene.qdot_nom = xdot_scale * test::fig3_qdot();
  scene.feedback6 << 0.2 * e, Vector3::Zero();  // K ε: 0.2 m/s toward the axis
  return scene;
}

TEST(Glpk, FeedbackIntoAContactIsInfeasible) {
  for (double xdot_scale : {0.0, 0.01}) {
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      Scene scene = contact_scene(false, xdot_scale);
      scene.update(rule);
      ASSERT_LT(scene.rows.clearance.min_clearance, 0.0);
      const std::string where = "x' scale " + std::to_string(xdot_scale) +
                                (rule == CapsuleRule::Sound ? " sound\n" : " nearest\n") + scene.print();
      EXPECT_EQ(closed_form(scene, Formulation::Eq12).status, Status::Infeasible) << where;
      BothMethods both(scene);
      auto& [simplex, interior] = both;
      for (Formulation f : {Formulation::Eq12, Formulation::Eq11}) {
        for (Solver* solver : {static_cast<Solver*>(&simplex), static_cast<Solver*>(&interior)}) {
          Solution s;
          solver->solve(scene.problem(f), s);
          EXPECT_EQ(s.status, Status::Infeasible) << solver->name() << " " << to_string(f) << " " << where << "\n"
                                                  << s.reason;
          expect_well_formed(s, scene, f, 0.0, where);
        }
      }
    }
  }
}

TEST(Glpk, ContactGivesZeroUnlessEveryRowMovesAway) {
  for (double direction : {1.0, -1.0}) {
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      Scene scene = contact_scene(false, 0.0);
      scene.move_along_feedback(direction);  // toward (+1) or away from (−1) the capsule's axis
      scene.update(rule);
      const std::string where = std::string(direction > 0 ? "toward" : "away") +
                                (rule == CapsuleRule::Sound ? " sound\n" : " nearest\n") + scene.print();
      bool every_contact_row_moves_away = true;
      for (const ConstraintRow& row : scene.rows)
        if (row.f == 0.0 && row.lhs(scene.v_nom) > 0.0) every_contact_row_moves_away = false;
      // `nearest` allows motion away from the axis point; the `sound` corner rows at a
      // penetration (‖c_k − r_e‖ < ρ) forbid every motion of that link end.
      if (rule == CapsuleRule::Nearest) {
        ASSERT_EQ(every_contact_row_moves_away, direction < 0) << where;
      } else {
        ASSERT_FALSE(every_contact_row_moves_away) << where;
      }
      const bool stopped = !every_contact_row_moves_away;
      const Solution ref = closed_form(scene, Formulation::Eq14);
      BothMethods both(scene);
      auto& [simplex, interior] = both;
      for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11}) {
        const Solution s = solve_with(simplex, scene, f);
        const Solution si = solve_with(interior, scene, f);
        ASSERT_EQ(s.status, Status::Optimal) << to_string(f) << " " << where << "\n" << s.reason;
        ASSERT_EQ(si.status, Status::Optimal) << to_string(f) << " " << where << "\n" << si.reason;
        if (stopped) {
          EXPECT_EQ(s.delta, 0.0) << to_string(f) << " " << where;
          EXPECT_TRUE(s.qdot.isZero(1e-12)) << to_string(f) << " " << where;
          EXPECT_NEAR(si.delta, 0.0, 1e-6) << to_string(f) << " " << where;
        } else {
          EXPECT_GT(s.delta, 0.0) << to_string(f) << " " << where;
          if (f == Formulation::Eq14) {
            EXPECT_NEAR(s.delta, ref.delta, kSameDelta) << where;
          }
        }
        expect_well_formed(s, scene, f, kGlpkSimplexTolerance, where);
        expect_well_formed(si, scene, f, kGlpkInteriorTolerance, where);
      }
    }
  }
}

TEST(Glpk, FarObstaclesGiveFullSpeed) {
  for (bool speed_limits : {false, true}) {
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      Scene scene = test::far_obstacles_scene(speed_limits);
      scene.update(rule);
      BothMethods both(scene);
      auto& [simplex, interior] = both;
      for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11}) {
        const Solution s = solve_with(simplex, scene, f);
        EXPECT_EQ(s.status, Status::Optimal) << to_string(f) << s.reason;
        EXPECT_EQ(s.delta, 1.0) << to_string(f);
        EXPECT_EQ(s.binding_row, -1) << to_string(f);
        expect_well_formed(s, scene, f, kGlpkSimplexTolerance, std::string(to_string(f)));
        const Solution si = solve_with(interior, scene, f);
        EXPECT_EQ(si.status, Status::Optimal) << to_string(f) << si.reason;
        EXPECT_NEAR(si.delta, 1.0, 1e-7) << to_string(f);
        expect_well_formed(si, scene, f, kGlpkInteriorTolerance, std::string(to_string(f)));
      }
    }
  }
}

TEST(Glpk, NoObstaclesGiveFullSpeed) {
  // No safety rows: eq14 and eq12 are max δ over [0, 1] alone (a problem with no rows), eq11
  // keeps its equalities and speed limits.
  Scene scene = test::regular_pose_scene(true);
  scene.update(CapsuleRule::Nearest);
  ASSERT_TRUE(scene.rows.empty());
  BothMethods both(scene);
  auto& [simplex, interior] = both;
  for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11}) {
    const Solution s = solve_with(simplex, scene, f);
    const Solution si = solve_with(interior, scene, f);
    ASSERT_EQ(s.status, Status::Optimal) << to_string(f) << s.reason;
    ASSERT_EQ(si.status, Status::Optimal) << to_string(f) << si.reason;
    EXPECT_EQ(s.delta, 1.0) << to_string(f);
    EXPECT_NEAR(si.delta, 1.0, 1e-7) << to_string(f);
    expect_well_formed(s, scene, f, kGlpkSimplexTolerance, std::string(to_string(f)));
    expect_well_formed(si, scene, f, kGlpkInteriorTolerance, std::string(to_string(f)));
  }
  // eq11 with x' beyond the speed limits: δ is set by the bounds alone.
  scene.qdot_nom = 3.0 * test::fig3_qdot();
  scene.update(CapsuleRule::Nearest);
  const Solution s = solve_with(simplex, scene, Formulation::Eq11);
  ASSERT_EQ(s.status, Status::Optimal) << s.reason;
  double ratio = 1.0;
  for (int j = 0; j < 6; ++j) ratio = std::min(ratio, deg(test::kIrb140SpeedLimitsDeg[j]) / std::abs(scene.qdot_nom[j]));
  EXPECT_NEAR(s.delta, ratio, 1e-9);  // J square: q̇ = δ q̇_nom, limited by the fastest joint
  EXPECT_EQ(s.binding_row, -1);
}

// --- warm start -------------------------------------------------------------------------

TEST(GlpkSimplex, WarmStartOverSlowlyChangingStatesEqualsAFreshSolver) {
  const int steps = 200;
  const double dt = 0.004;  // [s], the paper's cycle
  for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11}) {
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      // A start state where eq12 (hence eq11) is solvable, so that the run sees optima.
      Scene scene(irb140(f == Formulation::Eq11));
      const std::uint64_t combo = static_cast<std::uint64_t>(static_cast<int>(f) * 2 + (rule == CapsuleRule::Sound));
      std::uint64_t attempt = 0;
      for (;; ++attempt) {
        test::Randomizer probe("GlpkSimplex.WarmStart", 100 * combo + attempt);
        test::randomize_irb140(scene, probe, 6, 0.05, 0.4, f == Formulation::Eq14 ? 0.0 : 0.01);
        scene.update(rule);
        if (closed_form(scene, Formulation::Eq12).status == Status::Optimal || attempt == 50) break;
      }
      test::Randomizer r("GlpkSimplex.WarmStart", 100 * combo + attempt);
      test::randomize_irb140(scene, r, 6, 0.05, 0.4, f == Formulation::Eq14 ? 0.0 : 0.01);
      const JointVector q0 = scene.q;
      std::vector<Obstacle> base = scene.obstacles;
      std::vector<Vector3> drift;
      for (size_t o = 0; o < base.size(); ++o) drift.push_back(r.vector(-0.2, 0.2));  // [m/s]
      const Obstacle extra = r.obstacle_near(scene.kin, 1.0, 0.05, 0.2);
      GlpkSimplexSolver warm;
      warm.prepare(scene.robot, scene.capacity());
      int warm_starts = 0, warm_iterations = 0, cold_iterations = 0, optimal = 0;
      std::string statuses;
      for (int step = 0; step < steps; ++step) {
        const double t = step * dt;
        scene.q = q0 + t * scene.qdot_nom;
        scene.obstacles.clear();
        for (size_t o = 0; o < base.size(); ++o) {
          Obstacle ob = base[o];
          ob.c0 += t * drift[o];
          ob.c1 += t * drift[o];
          scene.obstacles.push_back(ob);
        }
        // Rows appear (step 80) and disappear (step 140): rows added and deleted at the end.
        if (step >= 80 && step < 140) scene.obstacles.push_back(extra);
        if (step >= 170) scene.obstacles.pop_back();
        scene.update(rule);
        const std::string where = r.context() + " " + std::string(to_string(f)) +
                                  (rule == CapsuleRule::Sound ? " sound" : " nearest") + " step " +
                                  std::to_string(step) + "\n" + scene.print();
        const Solution a = solve_with(warm, scene, f);
        const GlpkStats warm_stats = warm.last_stats();
        GlpkSimplexSolver fresh;
        fresh.prepare(scene.robot, scene.capacity());
        const Solution b = solve_with(fresh, scene, f);
        ASSERT_EQ(a.status, b.status) << where << "\n" << a.reason << " / " << b.reason;
        statuses += std::to_string(static_cast<int>(a.status));
        if (a.status == Status::Optimal) {
          ++optimal;
          EXPECT_NEAR(a.delta, b.delta, f == Formulation::Eq11 ? kSameDeltaEq11 : kSameDelta) << where;
          expect_well_formed(a, scene, f, kGlpkSimplexTolerance, where);
        }
        EXPECT_FALSE(fresh.last_stats().warm_start);
        warm_starts += warm_stats.warm_start;
        warm_iterations += warm_stats.iterations;
        cold_iterations += fresh.last_stats().iterations;
      }
      // Statuses may change along the way (an obstacle drifting in makes K ε infeasible).
      EXPECT_GE(optimal, 1) << to_string(f) << " " << r.context() << " statuses: " << statuses;
      EXPECT_GE(warm_starts, steps - 5) << to_string(f);
      EXPECT_LE(warm_iterations, cold_iterations) << to_string(f);
      RecordProperty(std::string(to_string(f)) + (rule == CapsuleRule::Sound ? "_sound" : "_nearest") + "_iterations",
                     std::to_string(warm_iterations) + " warm / " + std::to_string(cold_iterations) + " cold");
    }
  }
}

TEST(GlpkSimplex, ChangingTheFormulationRebuildsAndStaysCorrect) {
  Scene scene(irb140(false));
  GlpkSimplexSolver simplex;
  simplex.prepare(scene.robot, scene.capacity());
  const Formulation order[] = {Formulation::Eq14, Formulation::Eq11, Formulation::Eq12, Formulation::Eq14,
                               Formulation::Eq12, Formulation::Eq11};
  for (int k = 0; k < 60; ++k) {
    test::Randomizer r("GlpkSimplex.Rebuild", static_cast<std::uint64_t>(k));
    test::randomize_irb140(scene, r, r.integer(0, 6), 0.0, 0.5, 0.0);
    const CapsuleRule rule = r.chance(0.5) ? CapsuleRule::Sound : CapsuleRule::Nearest;
    scene.update(rule);
    const Formulation f = order[k % 6];
    const std::string where = r.context() + " " + std::string(to_string(f)) + "\n" + scene.print();
    const Solution a = solve_with(simplex, scene, f);
    GlpkSimplexSolver fresh;
    fresh.prepare(scene.robot, scene.capacity());
    const Solution b = solve_with(fresh, scene, f);
    ASSERT_EQ(a.status, b.status) << where;
    if (a.status == Status::Optimal) {
      EXPECT_NEAR(a.delta, b.delta, kSameDeltaEq11) << where;
    }
  }
}

// --- glpk-interior ----------------------------------------------------------------------

TEST(GlpkInterior, Eq11ProjectionKeepsTheSpeedLimits) {
  // tests/data/regression/glpk_interior_eq11_speed_limit.json (crossval case 370): a 6-joint
  // chain, position task, with speed limits; the optimum has q̇_5 on its limit. The least-norm
  // correction of the interior point's q̇ used to push it past the limit (here by 2.2e-9 rad/s;
  // by more than 1e-9 in the cross-validation's assembly of the same state).
  const Scenario sc = test::regression_scenario("glpk_interior_eq11_speed_limit.json");
  ASSERT_TRUE(sc.task.has_value());
  GlpkSimplexSolver simplex;
  GlpkInteriorSolver interior;
  const CycleOutput ref = run_cycle(sc, Formulation::Eq11, CapsuleRule::Nearest, simplex);
  const CycleOutput out = run_cycle(sc, Formulation::Eq11, CapsuleRule::Nearest, interior);
  ASSERT_EQ(ref.status, Status::Optimal) << ref.reason;
  ASSERT_EQ(out.status, Status::Optimal) << out.reason;
  EXPECT_NEAR(out.delta, ref.delta, 1e-5);  // the interior point's δ tolerance (crossval)
  int on_limit = 0;
  for (int j = 0; j < sc.robot.dof(); ++j) {
    const double limit = *sc.robot.joints[static_cast<size_t>(j)].qdot_max;
    // A joint the correction pushed past its limit is put back on it: to rounding, not to 1e-9.
    EXPECT_LE(std::abs(out.qdot[j]), limit * (1.0 + 1e-14)) << "joint " << j + 1;
    on_limit += std::abs(std::abs(ref.qdot[j]) - limit) <= 1e-9;
  }
  EXPECT_GE(on_limit, 1) << "no joint on its limit at the optimum: the state tests nothing";
}

TEST(GlpkInterior, AgreesWithSimplexWithinItsTolerance) {
  const int count = test::test_count(120);
  Scene scene(irb140(true));
  BothMethods both(scene);
  auto& [simplex, interior] = both;
  double worst_violation = 0.0, worst_delta = 0.0;
  int compared = 0, fallbacks = 0, sensitive = 0, borderline = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer r("GlpkInterior.AgreesWithSimplex", static_cast<std::uint64_t>(k));
    test::randomize_irb140(scene, r, r.integer(1, 12), r.chance(0.1) ? -0.05 : 0.0, 0.5, r.chance(0.5) ? 0.05 : 0.0);
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      scene.update(rule);
      for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11}) {
        const std::string where = r.context() + " " + std::string(to_string(f)) +
                                  (rule == CapsuleRule::Sound ? " sound\n" : " nearest\n") + scene.print();
        const Solution s = solve_with(simplex, scene, f);
        const Solution si = solve_with(interior, scene, f);
        expect_well_formed(si, scene, f, kGlpkInteriorTolerance, where);
        if (s.status != Status::Optimal) {
          // Borderline infeasible: interior point may find a point within its tolerance (checked
          // by expect_well_formed above) where the exact simplex finds none.
          if (si.status == Status::Optimal) {
            ++borderline;
          } else {
            EXPECT_EQ(si.status, s.status) << where << "\n" << si.reason;
          }
          continue;
        }
        ASSERT_EQ(si.status, Status::Optimal) << where << "\n" << si.reason;
        if (interior.last_stats().fallback) {
          ++fallbacks;
          EXPECT_NEAR(si.delta, s.delta, kSameDeltaEq11) << where;
          continue;
        }
        const double violation = scene.violation(si.qdot);
        worst_violation = std::max(worst_violation, violation);
        worst_delta = std::max(worst_delta, std::abs(si.delta - s.delta));
        // Interior point stops near the optimum: never far below it …
        EXPECT_GE(si.delta, s.delta - 1e-6) << where;
        if (si.delta > s.delta + 1e-6) {
          // … but an ill-conditioned LP lets a violation within tolerance buy a visibly larger
          // δ (one case: 5e-9 m² → δ 3.4e-4 where glp_exact says 0). The answer must then be
          // no better than the simplex optimum of the LP rows (ℓ1 norm terms under `sound`,
          // except eq14, which folds the exact norm) relaxed by the answer's own excess.
          ++sensitive;
          const double lp_violation =
              f == Formulation::Eq14 ? violation : std::max(violation, scene.violation(si.qdot, true));
          Scene relaxed = scene;
          relaxed.rows.clear();
          for (const ConstraintRow& row : scene.rows) {
            ConstraintRow copy = row;
            copy.f += std::max(lp_violation, 0.0) + 1e-15;
            relaxed.rows.push(copy);
          }
          GlpkSimplexSolver reference;
          reference.prepare(relaxed.robot, relaxed.capacity());
          const Solution bound = solve_with(reference, relaxed, f);
          ASSERT_EQ(bound.status, Status::Optimal) << where;
          EXPECT_LE(si.delta, bound.delta + 1e-9) << where;
        }
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, count);
  EXPECT_LE(worst_violation, kGlpkInteriorTolerance);
  EXPECT_LE(fallbacks, compared / 10);  // the interior point method answers almost everything itself
  RecordProperty("simplex_fallbacks", fallbacks);
  RecordProperty("ill_conditioned_cases", sensitive);
  RecordProperty("borderline_infeasible", borderline);
  EXPECT_LE(borderline, compared / 50);
  char text[64];
  std::snprintf(text, sizeof text, "%.3g", worst_violation);
  RecordProperty("worst_interior_violation_m2", text);
  std::snprintf(text, sizeof text, "%.3g", worst_delta);
  RecordProperty("worst_interior_delta_difference", text);
}

TEST(GlpkInterior, WithoutTheFallbackDegenerateCasesAreStops) {
  // Contact pins δ = 0 (no interior) and K ε into a contact is infeasible: without the
  // simplex fall-back, glp_interior's own verdict is reported — never a wrong optimum.
  GlpkOptions options;
  options.interior_simplex_fallback = false;
  for (double direction : {0.0, 1.0}) {
    Scene scene = contact_scene(false, 0.0);
    if (direction > 0) {  // toward the capsule through q̇_nom instead of K ε: δ = 0
      forward_kinematics(scene.robot, scene.q, scene.kin);
      TaskJacobian J;
      task_jacobian(scene.kin, false, J);
      scene.qdot_nom = Eigen::MatrixXd(J).fullPivLu().solve(Eigen::VectorXd(scene.feedback6));
      scene.feedback6.setZero();
    }
    scene.update(CapsuleRule::Nearest);
    GlpkInteriorSolver interior(options);
    interior.prepare(scene.robot, scene.capacity());
    for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11}) {
      const Solution s = solve_with(interior, scene, f);
      EXPECT_FALSE(interior.last_stats().fallback);
      expect_well_formed(s, scene, f, kGlpkInteriorTolerance, std::string(to_string(f)));
      if (direction == 0.0 && f == Formulation::Eq14) {  // q̇_nom = 0: nothing moves, δ = 1
        ASSERT_EQ(s.status, Status::Optimal) << s.reason;
        EXPECT_NEAR(s.delta, 1.0, 1e-7);
      } else if (direction == 0.0) {
        EXPECT_NE(s.status, Status::Optimal) << to_string(f);
      } else if (s.status == Status::Optimal) {
        EXPECT_NEAR(s.delta, 0.0, 1e-6) << to_string(f);
      } else {
        EXPECT_EQ(s.status, Status::Failed) << to_string(f);
        EXPECT_NE(std::string(interior.last_stats().interior_failure), "") << to_string(f);
      }
    }
  }
}

// --- the safety cycle -------------------------------------------------------------------

TEST(Glpk, SafetyCycleAcceptsEveryAnswer) {
  // Through SafetyCycle the answers pass the cycle's own re-check (rows at the answer's q̇
  // within tolerance(), the task equality) and equal closed-form's eq. 14.
  const int count = test::test_count(60);
  for (Formulation f : {Formulation::Eq14, Formulation::Eq11}) {
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      CycleOptions options;
      options.formulation = f;
      options.capsule_rule = rule;
      options.max_obstacles = 16;
      GlpkSimplexSolver simplex;
      GlpkInteriorSolver interior;
      ClosedFormSolver cf;
      SafetyCycle cycle_s(irb140(true), options, simplex);
      SafetyCycle cycle_i(irb140(true), options, interior);
      CycleOptions options14 = options;
      options14.formulation = Formulation::Eq14;
      SafetyCycle cycle_cf(irb140(true), options14, cf);
      Scene scene(irb140(true));
      for (int k = 0; k < count; ++k) {
        test::Randomizer r("Glpk.SafetyCycle", static_cast<std::uint64_t>(k));
        test::randomize_irb140(scene, r, r.integer(1, 16), 0.0, 0.5, 0.0);
        Task task = scene.pose_task(5.0);
        const CycleInput in = scene.cycle_input(&task);
        CycleOutput out_s, out_i, out_cf;
        cycle_s.update(in, out_s);
        cycle_i.update(in, out_i);
        cycle_cf.update(in, out_cf);
        const std::string where = r.context() + " " + std::string(to_string(f)) + "\n" + scene.print();
        ASSERT_EQ(out_s.status, Status::Optimal) << where << "\n" << out_s.reason;
        ASSERT_EQ(out_i.status, Status::Optimal) << where << "\n" << out_i.reason;
        EXPECT_LE(out_s.max_row_violation, kGlpkSimplexTolerance) << where;
        EXPECT_LE(out_i.max_row_violation, kGlpkInteriorTolerance) << where;
        // Interior point may end slightly above the optimum on ill-conditioned rows (within its
        // tolerance; AgreesWithSimplexWithinItsTolerance bounds it rigorously), never far below.
        EXPECT_GE(out_i.delta, out_s.delta - 1e-6) << where;
        EXPECT_LE(out_i.delta, out_s.delta + 1e-4) << where;
        if (f == Formulation::Eq14) {
          EXPECT_NEAR(out_s.delta, out_cf.delta, kSameDelta) << where;
          // Equal ratios are common (zero-length links repeat a neighbour's rows), so the
          // binding row may differ from closed-form's first one; it must be tight.
          EXPECT_EQ(out_s.binding_row < 0, out_cf.binding_row < 0) << where;
          if (out_s.binding_row >= 0) {
            PointVelocities v{};
            point_velocities(cycle_s.kinematics(), out_s.qdot, v);
            const ConstraintRow& row = cycle_s.rows()[out_s.binding_row];
            EXPECT_NEAR(row.lhs(v), row.f, 1e-9) << where;
          }
        } else if (rule == CapsuleRule::Nearest) {
          EXPECT_GE(out_s.delta, out_cf.delta - kSameDeltaEq11) << where;
        }
      }
    }
  }
}

// --- failure paths ----------------------------------------------------------------------

TEST(GlpkSimplex, IterationLimitIsAFailedStop) {
  Scene scene(irb140(true));
  test::Randomizer r("GlpkSimplex.IterationLimit", 0);
  for (int attempt = 0; attempt < 50; ++attempt) {
    test::randomize_irb140(scene, r, 12, 0.0, 0.3, 0.0);
    scene.update(CapsuleRule::Sound);
    GlpkSimplexSolver unlimited;
    unlimited.prepare(scene.robot, scene.capacity());
    const Solution ok = solve_with(unlimited, scene, Formulation::Eq11);
    if (ok.status != Status::Optimal || unlimited.last_stats().iterations < 3) continue;
    GlpkOptions options;
    options.iteration_limit = 1;
    GlpkSimplexSolver limited(options);
    limited.prepare(scene.robot, scene.capacity());
    const Solution s = solve_with(limited, scene, Formulation::Eq11);
    EXPECT_EQ(s.status, Status::Failed);
    EXPECT_NE(std::string(s.reason).find("iteration limit"), std::string::npos) << s.reason;
    expect_well_formed(s, scene, Formulation::Eq11, 0.0, "iteration limit");
    return;
  }
  FAIL() << "no random state needed more than two simplex iterations";
}

TEST(Glpk, NonFiniteInputCapacityAndMissingPrepareAreFailedStops) {
  Scene scene(irb140(false), 2);
  scene.q = test::joints_deg({20, -20, 40, 10, 30, 0});
  scene.qdot_nom = test::fig3_qdot();
  scene.obstacles = {Obstacle::capsule(Vector3(0.5, 0.3, -0.2), Vector3(0.5, 0.3, 0.4), 0.1)};
  scene.update(CapsuleRule::Nearest);
  for (int which = 0; which < 2; ++which) {
    std::unique_ptr<Solver> solver;
    if (which == 0) solver = std::make_unique<GlpkSimplexSolver>();
    else solver = std::make_unique<GlpkInteriorSolver>();
    Solution s;
    solver->solve(scene.problem(Formulation::Eq14), s);  // no prepare()
    EXPECT_EQ(s.status, Status::Failed) << solver->name();
    expect_well_formed(s, scene, Formulation::Eq14, 0.0, "no prepare");

    solver->prepare(scene.robot, 2);  // room for 2 rows, 12 in the problem
    solver->solve(scene.problem(Formulation::Eq14), s);
    EXPECT_EQ(s.status, Status::Failed) << solver->name();
    expect_well_formed(s, scene, Formulation::Eq14, 0.0, "capacity");

    solver->prepare(scene.robot, scene.capacity());
    Scene bad = scene;
    bad.qdot_nom[2] = std::numeric_limits<double>::quiet_NaN();
    bad.update(CapsuleRule::Nearest);
    bad.qdot_nom[2] = 0.0;  // the row data carry the NaN; the check reads q̇_nom
    solver->solve(bad.problem(Formulation::Eq14), s);
    EXPECT_EQ(s.status, Status::Failed) << solver->name();
    expect_well_formed(s, scene, Formulation::Eq14, 0.0, "NaN");

    // The solver recovers on the next valid problem.
    solver->solve(scene.problem(Formulation::Eq14), s);
    EXPECT_EQ(s.status, Status::Optimal) << solver->name() << s.reason;
    EXPECT_NEAR(s.delta, closed_form(scene, Formulation::Eq14).delta, 1e-7);
  }
}

TEST(Glpk, PrintsNothing) {
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  {
    GlpkSimplexSolver simplex;
    GlpkInteriorSolver interior;
    GlpkOptions limited_options;
    limited_options.iteration_limit = 1;
    GlpkSimplexSolver limited(limited_options);
    Scene scene(irb140(true));
    test::prepare_all(scene, simplex, interior);
    limited.prepare(scene.robot, scene.capacity());
    for (int k = 0; k < 10; ++k) {
      test::Randomizer r("Glpk.PrintsNothing", static_cast<std::uint64_t>(k));
      test::randomize_irb140(scene, r, r.integer(0, 8), -0.05, 0.4, 0.05);
      for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
        scene.update(rule);
        for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact}) {
          solve_with(simplex, scene, f);
          solve_with(interior, scene, f);
          solve_with(limited, scene, f);
        }
      }
    }
    Scene infeasible = contact_scene(false, 0.0);
    infeasible.update(CapsuleRule::Nearest);
    EXPECT_EQ(solve_with(simplex, infeasible, Formulation::Eq11).status, Status::Infeasible);
    EXPECT_EQ(solve_with(interior, infeasible, Formulation::Eq12).status, Status::Infeasible);
  }
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
}

// --- timing (not run by default) --------------------------------------------------------
// Warm solves on the IRB 140 with 15 capsules along a slow motion: run in a Release build with
//   pathsafe_tests --gtest_also_run_disabled_tests --gtest_filter='GlpkTiming.*'
// Thread CPU time is printed beside wall time, since a shared machine inflates the latter.

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

TEST(GlpkTiming, DISABLED_WarmSolveTimeWith15Capsules) {
  const int steps = test::test_count(1000), warmup = 100;
  for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11}) {
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      for (int method = 0; method < 3; ++method) {
        if (method == 2 && f == Formulation::Eq11) continue;  // closed-form: eq14 and eq12 only
        test::Randomizer r("GlpkTiming", 1);
        Scene scene(irb140(true), 15);
        test::randomize_irb140(scene, r, 0, 0.0, 0.0, 0.0);
        scene.q = test::joints_deg({20, -20, 40, 10, 30, 0});
        scene.qdot_nom = 0.5 * test::fig3_qdot();
        forward_kinematics(scene.robot, scene.q, scene.kin);
        scene.obstacles.clear();
        for (int o = 0; o < 15; ++o) scene.obstacles.push_back(r.obstacle_near(scene.kin, 1.0, 0.05, 0.5));
        const JointVector q0 = scene.q;
        std::unique_ptr<Solver> solver;
        if (method == 0) solver = std::make_unique<GlpkSimplexSolver>();
        else if (method == 1) solver = std::make_unique<GlpkInteriorSolver>();
        else solver = std::make_unique<ClosedFormSolver>();
        solver->prepare(scene.robot, scene.capacity());
        std::vector<double> wall, cpu;
        int optimal = 0;
        for (int step = 0; step < steps; ++step) {
          scene.q = q0 + 0.004 * step * scene.qdot_nom;  // 12 s of motion at 4 ms
          scene.update(rule);
          const Problem p = scene.problem(f);
          Solution s;
          const double c0 = thread_cpu_us();
          const auto t0 = std::chrono::steady_clock::now();
          solver->solve(p, s);
          const auto t1 = std::chrono::steady_clock::now();
          const double c1 = thread_cpu_us();
          if (step >= warmup) {
            wall.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
            cpu.push_back(c1 - c0);
          }
          optimal += s.status == Status::Optimal;
        }
        std::sort(wall.begin(), wall.end());
        std::sort(cpu.begin(), cpu.end());
        const size_t m = wall.size();
        std::printf("%-13s %-4s %-7s rows %3d: cpu median %7.1f p99 %7.1f max %8.1f us | wall median %7.1f p99 %7.1f us"
                    " | optimal %d/%d\n",
                    std::string(solver->name()).c_str(), std::string(to_string(f)).c_str(),
                    rule == CapsuleRule::Sound ? "sound" : "nearest", scene.rows.size(), cpu[m / 2], cpu[m * 99 / 100],
                    cpu.back(), wall[m / 2], wall[m * 99 / 100], optimal, steps);
        std::fflush(stdout);
      }
    }
  }
}

}  // namespace
}  // namespace pathsafe

#endif  // PATHSAFE_HAS_GLPK
