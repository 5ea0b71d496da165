// native: the project's own exact solver (solvers/native/). On seeded random states of the
// ABB IRB 140 (Table I, with the data-sheet speed limits where a test says so), a 7-DOF arm
// (KUKA iiwa DH), and random synthetic chains of 12 and 24 joints:
//   - eq11 answers carry an independent optimality certificate: feasibility against the
//     DenseProgram's rows (lib's model, not native's reduction), and a KKT check (NNLS:
//     e_δ is a non-negative combination of the active rows, modulo the task equality);
//     for two LP variables (7-DOF pose task) the optimum also equals a brute-force vertex
//     enumeration, and where the GLPK backend is built it equals glpk-simplex (nearest);
//   - eq11 equals eq12 (closed-form) for a square J without speed limits, is at most eq12
//     with limits, and a redundant arm's eq11 is at least the δ of q̇ = J⁺(δ x' + K ε);
//   - hard cases: infeasible through K ε, far obstacles (δ = 1), contact (δ = 0 unless every
//     row moves away), singular and near-singular J (σ_min just above 1e-6 solved as regular);
//   - warm start equals cold start (δ to 1e-12) over 500 slowly changing states, with fewer
//     pivots;
//   - eq14, eq12 and exact equal lib's one-variable solvers; failure paths; supports().
// Allocation: tests/allocation_test.cpp owns the global allocation counter (operator new and
// malloc); the native solve is checked there, not here (no second operator new).
// PATHSAFE_TEST_SEED / PATHSAFE_TEST_COUNT change the seed and the number of cases.

// GCC 12 reports -Wmaybe-uninitialized inside Eigen 3.4's blocked Householder code
// (TriangularMatrixVector.h) wherever JacobiSVD of a non-square matrix is instantiated at
// -O2: a false positive in a third-party header, silenced for this test file only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "pathsafe/constraints.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/dense_program.hpp"
#include "pathsafe/eq12.hpp"
#include "pathsafe/eq14.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/one_variable_lp.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "pathsafe/solvers/native.hpp"
#include "support/answers.hpp"
#include "support/print.hpp"
#include "support/randomizer.hpp"
#include "support/robots.hpp"
#include "support/scene.hpp"

#include "pathsafe/config.hpp"
#if PATHSAFE_HAS_GLPK
#include "pathsafe/solvers/glpk.hpp"
#endif

namespace pathsafe {
namespace {

// Both sides solve the same LP exactly (to rounding).
constexpr double kSameDelta = 1e-10;
constexpr double kSameDeltaGlpk = 1e-8;  // glpk-simplex: a vertex, its own feasibility tolerance 1e-11
constexpr double kWarmCold = 1e-12;      // warm and cold start: the same δ to rounding
// KKT residual of the certificate (unit objective vector, rows normalised).
constexpr double kKktResidual = 1e-7;
// A row counts as active in the certificate at this slack per (1 + |b|) (normalised rows).
constexpr double kActiveSlack = 1e-9;

using namespace test;  // the shared fixtures of tests/support

// --- robots ---------------------------------------------------------------------------

// The iiwa with braking times decreasing from base to flange.
Robot iiwa(bool speed_limits) {
  constexpr double kBrakingTimes[7] = {0.35, 0.33, 0.30, 0.27, 0.24, 0.21, 0.18};
  return test::iiwa_dh("iiwa (DH, tests)", kBrakingTimes, speed_limits);
}

Robot chain(test::Randomizer& rnd, int n, bool speed_limits) {
  Robot robot = rnd.robot(n, n, 0.3);
  if (speed_limits)
    for (DhJoint& j : robot.joints) j.qdot_max = rnd.uniform(1.5, 3.0);
  return robot;
}


// q ∈ [−π, π]ⁿ, q̇_nom within 80 % of the limits (or ±1.5 rad/s), obstacles near random link
// points, K ε of size `feedback` per task row.
void randomize(Scene& s, test::Randomizer& r, int obstacles, double min_gap, double max_gap, double feedback) {
  const int n = s.robot.dof();
  s.q = r.joint_vector(n, -kPi, kPi);
  for (int i = 0; i < n; ++i) {
    const auto& limit = s.robot.joints[static_cast<size_t>(i)].qdot_max;
    s.qdot_nom[i] = r.uniform(-0.8, 0.8) * (limit ? *limit : 1.9);
  }
  forward_kinematics(s.robot, s.q, s.kin);
  s.obstacles.clear();
  for (int o = 0; o < obstacles; ++o) s.obstacles.push_back(r.obstacle_near(s.kin, 0.6, min_gap, max_gap));
  for (int i = 0; i < 6; ++i) s.feedback6[i] = feedback * r.uniform(-1.0, 1.0);
}

Solution solve_native(const Scene& scene, Formulation f, bool warm = false, NativeStats* stats = nullptr) {
  NativeSolver native;
  native.prepare(scene.robot, scene.capacity());
  native.set_warm_start(warm);
  const Solution s = solve_with(native, scene, f);
  if (stats != nullptr) *stats = native.last_stats();
  return s;
}

// Every answer well formed (support/answers.hpp), eq11 also within native's ℓ1 rows and the
// speed limits.
void expect_well_formed(const Solution& s, const Scene& scene, Formulation f, const std::string& where) {
  test::expect_well_formed(s, scene, f, {kRowCheckTolerance, true, 1e-7, true}, where);
}

// --- the independent optimality certificate -------------------------------------------------

// Lawson–Hanson non-negative least squares: min ‖C x − b‖, x ≥ 0.
Eigen::VectorXd nnls(const Eigen::MatrixXd& C, const Eigen::VectorXd& b) {
  const int k = static_cast<int>(C.cols());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(k);
  std::vector<bool> passive(static_cast<size_t>(k), false);
  for (int outer = 0; outer < 3 * k + 10; ++outer) {
    const Eigen::VectorXd w = C.transpose() * (b - C * x);
    int j = -1;
    double best = 1e-14;
    for (int i = 0; i < k; ++i)
      if (!passive[static_cast<size_t>(i)] && w[i] > best) best = w[i], j = i;
    if (j < 0) break;
    passive[static_cast<size_t>(j)] = true;
    for (int inner = 0; inner < 3 * k + 10; ++inner) {
      std::vector<int> P;
      for (int i = 0; i < k; ++i)
        if (passive[static_cast<size_t>(i)]) P.push_back(i);
      Eigen::MatrixXd CP(C.rows(), static_cast<Eigen::Index>(P.size()));
      for (size_t c = 0; c < P.size(); ++c) CP.col(static_cast<Eigen::Index>(c)) = C.col(P[c]);
      const Eigen::VectorXd zP = CP.colPivHouseholderQr().solve(b);
      Eigen::VectorXd z = Eigen::VectorXd::Zero(k);
      for (size_t c = 0; c < P.size(); ++c) z[P[c]] = zP[static_cast<Eigen::Index>(c)];
      bool positive = true;
      for (int i : P) positive = positive && z[i] > 0.0;
      if (positive) {
        x = z;
        break;
      }
      double alpha = 1.0;
      for (int i : P)
        if (z[i] <= 0.0) alpha = std::min(alpha, x[i] / (x[i] - z[i]));
      x += alpha * (z - x);
      for (int i : P)
        if (x[i] <= 1e-15) passive[static_cast<size_t>(i)] = false, x[i] = 0.0;
    }
  }
  return x;
}

struct Certificate {
  double primal_violation = 0.0;  ///< worst normalised row excess of x = (δ, q̇)
  double kkt_residual = 0.0;      ///< distance of e_δ from the cone of the active rows
  int active = 0;
};

// eq11 in lib's DenseProgram variables x = (δ, q̇): rows A x ≤ b (ℓ1 corner rows as their 8
// linear rows), δ ∈ [0, 1], the speed limits, and A_eq x = b_eq. At native's answer, the
// objective e_δ must lie in the cone of the active rows' normals plus the row space of A_eq.
Certificate certify(const Scene& scene, const Solution& s) {
  DenseProgram dp;
  dp.reserve(scene.capacity(), scene.robot.dof(), scene.robot.point_count());
  const Problem pb = scene.problem(Formulation::Eq11);
  EXPECT_EQ(dp.build(pb), Status::Optimal);
  const int nx = dp.variables(), n = scene.robot.dof();
  Eigen::VectorXd x(nx);
  x[0] = s.delta;
  x.tail(n) = s.qdot;
  std::vector<Eigen::VectorXd> normals;
  std::vector<double> rhs;
  const auto add = [&](const Eigen::VectorXd& a, double b) {
    const double norm = a.norm();
    if (norm <= 1e-12) return;
    normals.push_back(a / norm);
    rhs.push_back(b / norm);
  };
  for (int k = 0; k < dp.rows(); ++k) {
    const Eigen::VectorXd a = dp.A().row(k).transpose();
    if (dp.cone_weight(k) <= 0.0) {
      add(a, dp.b()[k]);
      continue;
    }
    const int e = dp.cone_point(k);
    for (int pattern = 0; pattern < 8; ++pattern) {
      Eigen::VectorXd ap = a;
      double bp = dp.b()[k];
      for (int c = 0; c < 3; ++c) {
        const double ws = dp.cone_weight(k) * (((pattern >> c) & 1) ? -1.0 : 1.0);
        ap += ws * dp.P(e).row(c).transpose();
        bp -= ws * dp.p(e)[c];
      }
      add(ap, bp);
    }
  }
  for (int j = 0; j < nx; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(nx);
    e[j] = 1.0;
    if (std::isfinite(dp.upper()[j])) add(e, dp.upper()[j]);
    if (std::isfinite(dp.lower()[j])) add(-e, -dp.lower()[j]);
  }
  Certificate cert;
  std::vector<int> active;
  for (size_t i = 0; i < normals.size(); ++i) {
    const double excess = normals[i].dot(x) - rhs[i];
    cert.primal_violation = std::max(cert.primal_violation, excess);
    if (excess >= -kActiveSlack * (1.0 + std::abs(rhs[i]))) active.push_back(static_cast<int>(i));
  }
  // Project onto the complement of A_eq's row space (the equality multipliers are free).
  const Eigen::MatrixXd Aeq = dp.A_eq();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Aeq, Eigen::ComputeFullV);
  int rank = 0;
  while (rank < svd.singularValues().size() && svd.singularValues()[rank] > 1e-12 * svd.singularValues()[0]) ++rank;
  const Eigen::MatrixXd null = svd.matrixV().rightCols(nx - rank);
  const Eigen::MatrixXd proj = null * null.transpose();
  Eigen::MatrixXd C(nx, static_cast<Eigen::Index>(active.size()));
  for (size_t c = 0; c < active.size(); ++c) C.col(static_cast<Eigen::Index>(c)) = proj * normals[static_cast<size_t>(active[c])];
  Eigen::VectorXd objective = Eigen::VectorXd::Zero(nx);
  objective[0] = 1.0;
  objective = proj * objective;
  cert.active = static_cast<int>(active.size());
  cert.kkt_residual = active.empty() ? objective.norm() : (C * nnls(C, objective) - objective).norm();
  return cert;
}

#if PATHSAFE_HAS_GLPK
// glpk-simplex, the reference, on the same scene. Native's answer is certified on its own
// (feasible, KKT), so a disagreement is judged by GLPK's own answer: an Optimal GLPK answer
// is feasible (its backend re-checks it), hence native's δ must be at least GLPK's; GLPK
// reporting a stop or a smaller δ where native is certified is counted as GLPK's miss.
struct GlpkComparison {
  int compared = 0, agreed = 0, glpk_missed = 0;
};
void compare_with_glpk(const Scene& scene, const Solution& s, const std::string& where, GlpkComparison& c) {
  GlpkSimplexSolver glpk;
  glpk.prepare(scene.robot, scene.capacity());
  const Solution g = solve_with(glpk, scene, Formulation::Eq11);
  if (g.status == Status::Failed) return;
  ++c.compared;
  if (g.status == Status::Optimal) {
    ASSERT_EQ(s.status, Status::Optimal) << "glpk-simplex found delta " << g.delta << "\n" << where;
    EXPECT_GE(s.delta, g.delta - kSameDeltaGlpk) << where;
  }
  if (s.status == g.status && (s.status != Status::Optimal || std::abs(s.delta - g.delta) <= kSameDeltaGlpk)) {
    ++c.agreed;
  } else {
    ++c.glpk_missed;
    std::printf("[ info ] glpk-simplex %s (delta %.17g) where native is certified %s (delta %.17g): %s\n",
                std::string(to_string(g.status)).c_str(), g.delta, std::string(to_string(s.status)).c_str(), s.delta,
                where.substr(0, where.find('\n')).c_str());
  }
}
#endif

// --- the interface ------------------------------------------------------------------------

TEST(Native, NameSupportsAndTolerance) {
  NativeSolver native;
  EXPECT_EQ(native.name(), "native");
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound})
    for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact})
      EXPECT_TRUE(native.supports(f, rule));
  EXPECT_EQ(native.tolerance(), kRowCheckTolerance);
  static_assert(noexcept(native.solve(std::declval<const Problem&>(), std::declval<Solution&>())));
}

TEST(Native, FailurePathsStopWithAReason) {
  test::Randomizer rnd("Native.FailurePathsStopWithAReason", 0);
  Scene scene(irb140(true), 4);
  randomize(scene, rnd, 3, 0.05, 0.3, 0.0);
  scene.update(CapsuleRule::Nearest);
  {
    NativeSolver unprepared;  // no prepare(): a stop, not a crash
    const Solution s = solve_with(unprepared, scene, Formulation::Eq11);
    EXPECT_EQ(s.status, Status::Failed);
    expect_well_formed(s, scene, Formulation::Eq11, "unprepared");
  }
  {
    NativeSolver small;
    small.prepare(scene.robot, 2);  // fewer rows than the scene has
    const Solution s = solve_with(small, scene, Formulation::Eq11);
    EXPECT_EQ(s.status, Status::Failed);
    expect_well_formed(s, scene, Formulation::Eq11, "capacity");
  }
  {
    Scene bad = scene;
    bad.J(0, 0) = std::numeric_limits<double>::quiet_NaN();
    const Solution s = solve_native(bad, Formulation::Eq11);
    EXPECT_EQ(s.status, Status::Failed);
    EXPECT_EQ(s.delta, 0.0);
    EXPECT_TRUE(s.qdot.isZero(0.0));
  }
  {
    Problem pb = scene.problem(Formulation::Eq11);
    pb.J = nullptr;
    NativeSolver native;
    native.prepare(scene.robot, scene.capacity());
    Solution s;
    native.solve(pb, s);
    EXPECT_EQ(s.status, Status::Failed);
    EXPECT_EQ(s.qdot.size(), 6);
  }
}

// --- the one-variable formulations are lib's ------------------------------------------------

TEST(Native, Eq14Eq12AndExactEqualLibsSolvers) {
  const int count = test::test_count(60);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Native.Eq14Eq12AndExactEqualLibsSolvers", static_cast<std::uint64_t>(c));
    Scene scene(irb140(false), 6);
    randomize(scene, rnd, rnd.integer(0, 6), 0.0, 0.4, rnd.chance(0.5) ? 0.05 : 0.0);
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      scene.update(rule);
      const std::string where = rnd.context() + "\n" + scene.print();
      for (Formulation f : {Formulation::Eq14, Formulation::Eq12}) {
        const Solution a = solve_native(scene, f), b = closed_form(scene, f);
        EXPECT_EQ(a.status, b.status) << where;
        EXPECT_EQ(a.delta, b.delta) << where;  // the same code path: bit-identical
        EXPECT_EQ(a.binding_row, b.binding_row) << where;
        if (a.status == Status::Optimal) {
          EXPECT_LE((a.qdot - b.qdot).norm(), 1e-15 * (1 + b.qdot.norm())) << where;
        }
        expect_well_formed(a, scene, f, where);
      }
      const Solution e = solve_native(scene, Formulation::Exact);
      const ExactDelta ref = solve_exact(scene.kin, scene.v_nom, scene.tb, scene.obstacles.data(),
                                         static_cast<int>(scene.obstacles.size()));
      EXPECT_EQ(e.status, ref.status) << where;
      if (e.status == Status::Optimal) {
        // Certified: never above an attained N/D (solve_exact's minimum), within the gap of it.
        ASSERT_TRUE(e.certificate.present) << where;
        EXPECT_LE(e.delta, ref.delta + 1e-12) << where;
        if (!e.certificate.budget_spent) {
          EXPECT_GE(e.delta, (1.0 - 1e-3) * ref.delta - 1e-9) << where;
        }
      } else {
        EXPECT_EQ(e.delta, 0.0) << where;
      }
      if (e.status == Status::Optimal) {
        EXPECT_LE((e.qdot - e.delta * scene.qdot_nom).norm(), 1e-15 * (1 + scene.qdot_nom.norm())) << where;
        PointVelocities v{};
        point_velocities(scene.kin, e.qdot, v);
        const ExactMargin m = exact_criterion_margin(scene.kin, v, scene.tb, scene.obstacles.data(),
                                                     static_cast<int>(scene.obstacles.size()));
        EXPECT_GE(m.margin, -1e-7) << where;  // the cycle's check of an exact answer
      }
    }
  }
}

TEST(Native, Eq12SingularJIsSingular) {
  Scene scene(irb140(false), 2);
  scene.q = test::joints_deg({20, -20, 40, 30, 0, 10});  // q5 = 0: wrist singularity
  scene.qdot_nom = test::joints_deg({10, 10, 10, 10, 10, 10});
  scene.obstacles = {Obstacle::point(Vector3(0.3, 0.4, 0.2))};
  scene.update(CapsuleRule::Nearest);
  const Solution s = solve_native(scene, Formulation::Eq12);
  EXPECT_EQ(s.status, Status::Singular);
  expect_well_formed(s, scene, Formulation::Eq12, "singular eq12");
  scene.update(CapsuleRule::Nearest, true);  // position task: 3×6, not square
  EXPECT_EQ(solve_native(scene, Formulation::Eq12).status, Status::Singular);
}

// --- eq11 against independent checks ---------------------------------------------------------

struct RobotCase {
  const char* name;
  int kind;  // 0 IRB 140, 1 iiwa, 2 chain 12, 3 chain 24
  bool position;
  bool limits;
  int count;
  int obstacles;
};

Robot make_robot(const RobotCase& rc, test::Randomizer& rnd) {
  switch (rc.kind) {
    case 0: return irb140(rc.limits);
    case 1: return iiwa(rc.limits);
    case 2: return chain(rnd, 12, rc.limits);
    default: return chain(rnd, 24, rc.limits);
  }
}

const RobotCase kCases[] = {
    {"irb140 pose", 0, false, true, 40, 6},   {"irb140 pose, no limits", 0, false, false, 30, 6},
    {"irb140 position", 0, true, true, 40, 6}, {"irb140 position, no limits", 0, true, false, 30, 6},
    {"iiwa pose", 1, false, true, 40, 6},     {"iiwa pose, no limits", 1, false, false, 30, 6},
    {"iiwa position", 1, true, true, 40, 6},  {"chain 12 pose", 2, false, true, 20, 6},
    {"chain 12 position", 2, true, false, 20, 6}, {"chain 24 pose", 3, false, true, 8, 8},
    {"chain 24 position", 3, true, true, 8, 8},
};

TEST(Native, Eq11AnswersCarryAnOptimalityCertificate) {
  int optimal = 0, infeasible = 0, scaled = 0, certified = 0;
  int generated = 0, left_out = 0;  // LPs of d ≥ 2, and those that held fewer safety rows
#if PATHSAFE_HAS_GLPK
  GlpkComparison glpk;
#endif
  for (const RobotCase& rc : kCases) {
    const int count = test::test_count(rc.count);
    for (int c = 0; c < count; ++c) {
      test::Randomizer rnd(std::string("Native.Eq11Certificate.") + rc.name, static_cast<std::uint64_t>(c));
      Scene scene(make_robot(rc, rnd), rc.obstacles);
      randomize(scene, rnd, rnd.integer(1, rc.obstacles), 0.0, 0.4, rnd.chance(0.5) ? 0.03 : 0.0);
      for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
        scene.update(rule, rc.position);
        if (scene.sigma_min() < 1e-3) continue;  // well away from the singular convention
        const std::string where = std::string(rc.name) + ", rule " + (rule == CapsuleRule::Sound ? "sound" : "nearest") +
                                  "\n" + rnd.context() + "\n" + scene.print();
        NativeStats stats;
        const Solution s = solve_native(scene, Formulation::Eq11, false, &stats);
        expect_well_formed(s, scene, Formulation::Eq11, where);
        ASSERT_NE(s.status, Status::Failed) << s.reason << "\n" << where;
        if (stats.dimension >= 2 && s.status == Status::Optimal) {
          // Row generation: the certificate below is over every row, held by the LP or not.
          ++generated;
          const int bounds = 2 + 2 * scene.robot.dof() + 2 * (stats.dimension - 1);  // at most
          left_out += stats.lp_rows < scene.rows.size() + 2 ? 1 : 0;
          EXPECT_LE(stats.lp_rows, scene.rows.size() + bounds) << where;
        }
        if (s.status == Status::Infeasible) {
          ++infeasible;
        } else {
          ++optimal;
          scaled += s.delta > 0.0 && s.delta < 1.0;
          const Certificate cert = certify(scene, s);
          EXPECT_LE(cert.primal_violation, 1e-9) << where;
          EXPECT_LE(cert.kkt_residual, kKktResidual) << "delta " << s.delta << ", active rows " << cert.active << "\n"
                                                      << where;
          ++certified;
        }
#if PATHSAFE_HAS_GLPK
        if (rule == CapsuleRule::Nearest) compare_with_glpk(scene, s, where, glpk);
#endif
      }
    }
  }
  // The states exercised every outcome.
  EXPECT_GT(optimal, 100);
  EXPECT_GT(scaled, 30);
  EXPECT_GT(infeasible, 0);
  EXPECT_EQ(certified, optimal);
  EXPECT_GT(left_out, generated / 2) << "row generation leaves most rows out";
  std::printf("[ info ] eq11: %d optimal (%d with 0 < delta < 1), %d infeasible; %d of %d LPs (d >= 2) held fewer "
              "rows than there are safety rows\n",
              optimal, scaled, infeasible, left_out, generated);
#if PATHSAFE_HAS_GLPK
  std::printf("[ info ] glpk-simplex (nearest): %d compared, %d agree to 1e-8, %d GLPK misses\n", glpk.compared,
              glpk.agreed, glpk.glpk_missed);
  EXPECT_GT(glpk.compared, 100);
  EXPECT_LE(glpk.glpk_missed, glpk.compared / 50 + 1);  // rare: near-singular wrists
#endif
}

// Two LP variables (7-DOF pose task): the optimum over every vertex of the polygon in
// (δ, z), built here from lib's DenseProgram and an SVD of our own.
TEST(Native, TwoVariableEq11EqualsVertexEnumeration) {
  const int count = test::test_count(60);
  int checked = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Native.TwoVariableEq11EqualsVertexEnumeration", static_cast<std::uint64_t>(c));
    Scene scene(iiwa(rnd.chance(0.7)), 6);
    randomize(scene, rnd, rnd.integer(1, 6), 0.0, 0.4, rnd.chance(0.5) ? 0.03 : 0.0);
    scene.update(CapsuleRule::Nearest);
    if (scene.sigma_min() < 1e-3) continue;
    const std::string where = rnd.context() + "\n" + scene.print();
    const Solution s = solve_native(scene, Formulation::Eq11);

    // q̇ = m0 + δ m1 + z nvec, from a dynamic SVD.
    const Eigen::MatrixXd J = scene.J;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::VectorXd nvec = svd.matrixV().col(6);
    const Eigen::VectorXd m1 = svd.solve(Eigen::VectorXd(scene.xdot)), m0 = svd.solve(Eigen::VectorXd(scene.feedback));
    DenseProgram dp;
    dp.reserve(scene.capacity(), 7, scene.robot.point_count());
    ASSERT_EQ(dp.build(scene.problem(Formulation::Eq11)), Status::Optimal);
    // Rows a (δ, z) ≤ b in the plane; x = (δ, q̇).
    std::vector<Eigen::Vector2d> a;
    std::vector<double> b;
    const auto add = [&](const Eigen::VectorXd& row, double rhs) {  // row over x
      const double ad = row[0] + row.tail(7).dot(m1), az = row.tail(7).dot(nvec);
      a.emplace_back(ad, az);
      b.push_back(rhs - row.tail(7).dot(m0));
    };
    for (int k = 0; k < dp.rows(); ++k) add(dp.A().row(k).transpose(), dp.b()[k]);
    for (int j = 0; j < 8; ++j) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(8);
      e[j] = 1.0;
      if (std::isfinite(dp.upper()[j])) add(e, dp.upper()[j]);
      if (std::isfinite(dp.lower()[j])) add(-e, -dp.lower()[j]);
    }
    // A box far outside anything the rows allow, so that the polygon has vertices.
    a.emplace_back(0.0, 1.0), b.push_back(1e4);
    a.emplace_back(0.0, -1.0), b.push_back(1e4);
    double best = -std::numeric_limits<double>::infinity();
    const auto feasible = [&](const Eigen::Vector2d& p) {
      for (size_t i = 0; i < a.size(); ++i)
        if (a[i].dot(p) - b[i] > 1e-10 * (1.0 + std::abs(b[i]) + a[i].norm() * p.norm())) return false;
      return true;
    };
    for (size_t i = 0; i < a.size(); ++i)
      for (size_t j = i + 1; j < a.size(); ++j) {
        Eigen::Matrix2d M;
        M << a[i].transpose(), a[j].transpose();
        if (!(std::abs(M.determinant()) > 1e-12 * a[i].norm() * a[j].norm())) continue;  // parallel or a zero row
        const Eigen::Vector2d p = M.partialPivLu().solve(Eigen::Vector2d(b[i], b[j]));
        if (feasible(p)) best = std::max(best, p[0]);
      }
    if (best == -std::numeric_limits<double>::infinity()) {
      EXPECT_EQ(s.status, Status::Infeasible) << s.delta << "\n" << where;
    } else {
      ASSERT_EQ(s.status, Status::Optimal) << s.reason << "\n" << where;
      EXPECT_NEAR(s.delta, best, kSameDelta) << "rows " << a.size() << "\n" << where;
      ++checked;
    }
  }
  EXPECT_GT(checked, count / 2);
}

TEST(Native, Eq11EqualsEq12ForASquareJ) {
  const int count = test::test_count(80);
  int equal = 0, limited = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Native.Eq11EqualsEq12ForASquareJ", static_cast<std::uint64_t>(c));
    for (bool limits : {false, true}) {
      Scene scene(irb140(limits), 6);
      randomize(scene, rnd, rnd.integer(1, 6), 0.0, 0.4, rnd.chance(0.5) ? 0.05 : 0.0);
      // Sometimes faster than the limits allow, so that they bind.
      if (limits && rnd.chance(0.5)) scene.qdot_nom *= 1.8;
      for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
        scene.update(rule);
        if (scene.sigma_min() < 1e-4) continue;
        const std::string where = rnd.context() + (limits ? " (limits)" : "") + "\n" + scene.print();
        const Solution e11 = solve_native(scene, Formulation::Eq11);
        const Solution e12 = closed_form(scene, Formulation::Eq12);
        expect_well_formed(e11, scene, Formulation::Eq11, where);
        if (!limits && rule == CapsuleRule::Nearest) {
          // The same LP in one variable: the same rule, the same statuses.
          EXPECT_EQ(e11.status, e12.status) << where;
          EXPECT_NEAR(e11.delta, e12.delta, kSameDelta) << where;
          if (e11.status == Status::Optimal) {
            EXPECT_LE((e11.qdot - e12.qdot).norm(), 1e-9 * (1 + e12.qdot.norm())) << where;
          }
          ++equal;
        } else if (e11.status == Status::Optimal) {
          // More rows (speed limits; ℓ1 ≥ the true norm): never a larger δ.
          ASSERT_EQ(e12.status, Status::Optimal) << where;
          EXPECT_LE(e11.delta, e12.delta + kSameDelta) << where;
          if (limits && rule == CapsuleRule::Nearest && scene.speed_violation(e12.qdot) <= 0.0) {
            EXPECT_NEAR(e11.delta, e12.delta, kSameDelta) << where;
          }
          limited += limits;
        }
      }
    }
  }
  EXPECT_GT(equal, count / 2);
  EXPECT_GT(limited, count / 4);
}

// The rows given as pairs (Problem::paper_pairs, no stored rows) are the same LP as the stored
// rows: the same answer, with a null space (IRB 140 position, the iiwa) and without (IRB 140
// pose: the line of u and w, here without its rows given), speed limits or none.
TEST(Native, Eq11FromPairsEqualsEq11FromStoredRows) {
  const int count = test::test_count(60);
  int compared = 0, scaled = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Native.Eq11FromPairsEqualsEq11FromStoredRows", static_cast<std::uint64_t>(c));
    const int kind = c % 3;  // IRB 140 position, IRB 140 pose, iiwa pose
    const bool limits = rnd.chance(0.5);
    Scene scene(kind == 2 ? iiwa(limits) : irb140(limits), 6);
    randomize(scene, rnd, rnd.integer(0, 6), 0.0, 0.4, rnd.chance(0.5) ? 0.05 : 0.0);
    scene.update(CapsuleRule::Nearest, kind == 0);
    const int m = static_cast<int>(scene.obstacles.size());
    PairStorage storage(scene.kin.link_count() * m);
    const RowEvaluation e =
        assemble_pairs(scene.kin, scene.tb, ObstacleView(scene.obstacles.data(), m), CapsuleRule::Nearest, storage);
    ASSERT_FALSE(e.overflowed);
    const ConstraintSet none(scene.capacity());
    Problem from_pairs = scene.problem(Formulation::Eq11);
    from_pairs.rows = &none;
    from_pairs.paper_pairs = storage.view(e.count, m);
    NativeSolver a, b;
    a.prepare(scene.robot, scene.capacity());
    b.prepare(scene.robot, scene.capacity());
    Solution x, y;
    a.solve(from_pairs, x);
    b.solve(scene.problem(Formulation::Eq11), y);
    const std::string where = rnd.context() + (limits ? " (limits)" : "") + "\n" + scene.print();
    ASSERT_EQ(x.status, y.status) << where << x.reason << " / " << y.reason;
    EXPECT_EQ(a.last_stats().dimension, b.last_stats().dimension) << where;
    if (x.status != Status::Optimal) continue;
    EXPECT_NEAR(x.delta, y.delta, kSameDelta) << where;
    EXPECT_LE((x.qdot - y.qdot).norm(), 1e-9 * (1.0 + y.qdot.norm())) << where;
    EXPECT_EQ(x.binding_row, y.binding_row) << where;
    expect_well_formed(x, scene, Formulation::Eq11, where);
    ++compared;
    scaled += x.delta < 1.0;
  }
  EXPECT_GT(compared, count / 2);
  EXPECT_GT(scaled, count / 6) << "some answers are limited by a row";
}

// A redundant arm: q̇ = J⁺(δ x' + K ε) (z = 0) is one choice of eq11's, so eq11 is at least the
// one-variable LP along it (rows and speed limits).
TEST(Native, RedundantEq11IsAtLeastThePseudoInverseLine) {
  const int count = test::test_count(60);
  int strictly = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Native.RedundantEq11IsAtLeastThePseudoInverseLine", static_cast<std::uint64_t>(c));
    Scene scene(iiwa(true), 6);
    randomize(scene, rnd, rnd.integer(1, 6), 0.0, 0.4, rnd.chance(0.5) ? 0.03 : 0.0);
    scene.update(CapsuleRule::Nearest, rnd.chance(0.5));
    if (scene.sigma_min() < 1e-3) continue;
    const std::string where = rnd.context() + "\n" + scene.print();
    const Eigen::MatrixXd J = scene.J;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const JointVector u = svd.solve(Eigen::VectorXd(scene.xdot)), w = svd.solve(Eigen::VectorXd(scene.feedback));
    PointVelocities vu{}, vw{};
    point_velocities(scene.kin, u, vu);
    point_velocities(scene.kin, w, vw);
    OneVariableLp lp;
    for (const ConstraintRow& row : scene.rows)
      lp.add(row.linear(vu[row.link - 1], vu[row.link]), row.f - row.linear(vw[row.link - 1], vw[row.link]));
    for (int j = 0; j < 7; ++j) {
      const double limit = *scene.robot.joints[static_cast<size_t>(j)].qdot_max;
      lp.add(u[j], limit - w[j]);
      lp.add(-u[j], limit + w[j]);
    }
    const OneVariableLp::Result line = lp.solve();
    const Solution s = solve_native(scene, Formulation::Eq11);
    expect_well_formed(s, scene, Formulation::Eq11, where);
    if (line.status == Status::Optimal) {
      ASSERT_EQ(s.status, Status::Optimal) << where;
      EXPECT_GE(s.delta, line.delta - kSameDelta) << where;
      strictly += s.delta > line.delta + 1e-6;
    }
  }
  EXPECT_GT(strictly, 0);  // the null space does help somewhere
}

// --- hard cases ----------------------------------------------------------------------------

// Each robot at a random configuration with a capsule that the TCP touches, 5 mm deep, so that
// f = 0 and r_obst is the axis point (nearest rule at d ≤ 0): only motion away is allowed. (At
// a clearance of exactly 0 the nearest rule puts r_obst on the TCP itself, where eq. 9's rows
// have no coefficients.)
Scene contact_scene(int kind, bool position, test::Randomizer& rnd, Vector3& n_out) {
  Scene scene(kind == 0 ? irb140(true) : iiwa(true), 2);
  for (;;) {
    randomize(scene, rnd, 0, 0.0, 0.0, 0.0);
    scene.qdot_nom *= 0.3;
    scene.update(CapsuleRule::Nearest, position);
    if (scene.sigma_min() > 1e-2) break;
  }
  const Vector3 tcp = scene.kin.tcp();
  const Vector3 axis = scene.kin.point[static_cast<size_t>(scene.robot.dof())] - scene.kin.point[static_cast<size_t>(scene.robot.dof() - 1)];
  // n ⟂ the last link, so the TCP is the link point nearest the capsule.
  Vector3 n = rnd.orthogonal_unit(axis.norm() > 1e-9 ? axis : Vector3::UnitZ());
  const double rho = 0.05;
  const Vector3 c = tcp + (rho - 0.005) * n;
  const Vector3 t = rnd.orthogonal_unit(n);
  scene.obstacles = {Obstacle::capsule(c - 0.1 * t, c + 0.1 * t, rho)};
  n_out = n;
  return scene;
}

TEST(Native, HardCases) {
  const int count = test::test_count(20);
  int contact_stops = 0, infeasible = 0, away = 0;
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Native.HardCases", static_cast<std::uint64_t>(c));
    for (int kind : {0, 1}) {
      for (bool position : {false, true}) {
        Vector3 n;
        Scene scene = contact_scene(kind, position, rnd, n);
        // Contact, the TCP commanded straight into the capsule: δ = 0 (a stop that is solved).
        scene.xdot.setZero(scene.J.rows());
        scene.xdot.head<3>() = 0.1 * n;
        scene.update(CapsuleRule::Nearest, position, true);
        std::string where = rnd.context() + "\n" + scene.print();
        ASSERT_LE(scene.rows.clearance.min_clearance, 1e-9) << where;
        Solution s = solve_native(scene, Formulation::Eq11);
        expect_well_formed(s, scene, Formulation::Eq11, where);
        ASSERT_EQ(s.status, Status::Optimal) << s.reason << "\n" << where;
        EXPECT_LE(s.delta, 1e-9) << where;
        contact_stops += s.delta <= 1e-9;

        // … moving away: every row allows it (δ = 1 unless a speed limit binds).
        scene.xdot.head<3>() = -0.1 * n;
        scene.update(CapsuleRule::Nearest, position, true);
        where = rnd.context() + " (away)\n" + scene.print();
        // (Other links may touch the capsule too and move toward it: δ > 0 is not certain.)
        s = solve_native(scene, Formulation::Eq11);
        expect_well_formed(s, scene, Formulation::Eq11, where);
        ASSERT_EQ(s.status, Status::Optimal) << s.reason << "\n" << where;
        away += s.delta > 0.5;

        // K ε pulling the TCP into the capsule: infeasible even at δ = 0.
        scene.xdot.setZero(scene.J.rows());
        scene.feedback6.setZero();
        scene.feedback6.head<3>() = 0.05 * n;
        scene.update(CapsuleRule::Nearest, position, true);
        where = rnd.context() + " (K eps)\n" + scene.print();
        s = solve_native(scene, Formulation::Eq11);
        expect_well_formed(s, scene, Formulation::Eq11, where);
        EXPECT_EQ(s.status, Status::Infeasible) << where;
        infeasible += s.status == Status::Infeasible;
        scene.feedback6.setZero();
      }
    }
  }
  EXPECT_EQ(contact_stops, 4 * count);
  EXPECT_EQ(infeasible, 4 * count);
  EXPECT_GT(away, 2 * count);
}

TEST(Native, FarObstaclesAndNoObstaclesGiveOne) {
  const int count = test::test_count(30);
  for (int c = 0; c < count; ++c) {
    test::Randomizer rnd("Native.FarObstaclesAndNoObstaclesGiveOne", static_cast<std::uint64_t>(c));
    const int kind = c % 3;
    Scene scene(kind == 0 ? irb140(false) : kind == 1 ? iiwa(false) : chain(rnd, 12, false), 4);
    randomize(scene, rnd, 0, 0.0, 0.0, 0.0);
    for (int o = 0; o < 3; ++o) scene.obstacles.push_back(Obstacle::point(Vector3(100.0 + o, -50.0, 30.0)));
    scene.obstacles.push_back(Obstacle::capsule(Vector3(0, 80, 0), Vector3(0, 80, 5), 0.3));
    for (bool none : {false, true}) {
      if (none) scene.obstacles.clear();
      for (bool position : {false, true}) {
        scene.update(CapsuleRule::Sound, position);
        const std::string where = rnd.context() + "\n" + scene.print();
        const Solution s = solve_native(scene, Formulation::Eq11);
        expect_well_formed(s, scene, Formulation::Eq11, where);
        ASSERT_EQ(s.status, Status::Optimal) << s.reason << "\n" << where;
        EXPECT_EQ(s.delta, 1.0) << where;
        EXPECT_EQ(s.binding_row, -1) << where;
      }
    }
  }
}

// Wrist singularity of the IRB 140 (q5 → 0, σ_min ≈ 0.34 |q5|): exactly singular, just below
// and just above kSingularValueMin. Above it the LP is the regular one (GLPK's, if built);
// below it the singular direction has no task authority (native.hpp).
TEST(Native, SingularAndNearSingularJ) {
#if PATHSAFE_HAS_GLPK
  GlpkComparison glpk;
#endif
  for (bool limits : {true, false}) {
    for (double q5 : {0.0, 1e-7, 1.5e-6, 3e-6, 1e-5, 1e-3}) {
      for (int variant = 0; variant < 3; ++variant) {
        test::Randomizer rnd("Native.SingularAndNearSingularJ", static_cast<std::uint64_t>(variant));
        Scene scene(irb140(limits), 2);
        scene.q = test::joints_deg({20, -20, 40, 30, 0, 10});
        scene.q[4] = q5;
        scene.qdot_nom = rnd.joint_vector(6, -1.0, 1.0);
        scene.obstacles = {Obstacle::point(Vector3(0.3, 0.4, 0.2)),
                           Obstacle::capsule(Vector3(0.5, -0.2, 0.1), Vector3(0.5, 0.2, 0.1), 0.1)};
        scene.update(CapsuleRule::Nearest);
        if (variant == 1) scene.xdot = (TaskVector(6) << 0.1, -0.2, 0.05, 0.3, -0.1, 0.2).finished();  // generic x'
        if (variant == 2) scene.feedback = (TaskVector(6) << 0.02, -0.01, 0.01, 0.0, 0.0, 0.0).finished();
        const double sigma = scene.sigma_min();
        const std::string where = "q5 = " + std::to_string(q5) + ", sigma_min " + std::to_string(sigma) +
                                  ", variant " + std::to_string(variant) + (limits ? ", limits" : "") + "\n" +
                                  scene.print();
        const Solution s = solve_native(scene, Formulation::Eq11);
        expect_well_formed(s, scene, Formulation::Eq11, where);
        ASSERT_NE(s.status, Status::Failed) << s.reason << "\n" << where;
        if (variant == 0) {  // x' = J q̇_nom, K ε = 0: δ = 0 is feasible
          EXPECT_EQ(s.status, Status::Optimal) << where;
        }
        if (sigma < kSingularValueMin) {
          // The consistency condition of native.hpp, recomputed: δ ∈ [0, 1] with
          // ‖U_⊥ᵀ(δ x' + K ε)‖ ≤ kConsistencyTolerance, U_⊥ the singular values below 1e-6.
          const Eigen::MatrixXd J = scene.J;
          const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU);
          const Eigen::VectorXd e = svd.matrixU().rightCols(1).transpose() * Eigen::VectorXd(scene.xdot);
          const Eigen::VectorXd g = svd.matrixU().rightCols(1).transpose() * Eigen::VectorXd(scene.feedback);
          double lo = 2.0, hi = -1.0;
          for (int k = 0; k <= 100000; ++k) {
            const double delta = k / 100000.0;
            if ((delta * e + g).norm() <= NativeSolver::kConsistencyTolerance) lo = std::min(lo, delta), hi = std::max(hi, delta);
          }
          if (lo > hi) {
            EXPECT_EQ(s.status, Status::Infeasible) << where;
          } else if (s.status == Status::Optimal) {
            EXPECT_GE(s.delta, lo - 1e-5) << where;
            EXPECT_LE(s.delta, hi + 1e-5) << where;
          }
        }
        if (sigma >= kSingularValueMin && s.status == Status::Optimal) {
          const Certificate cert = certify(scene, s);
          EXPECT_LE(cert.kkt_residual, kKktResidual) << where;
        }
#if PATHSAFE_HAS_GLPK
        if (sigma >= kSingularValueMin) compare_with_glpk(scene, s, where, glpk);
#endif
      }
    }
  }
#if PATHSAFE_HAS_GLPK
  EXPECT_EQ(glpk.agreed, glpk.compared);  // σ_min ≥ 1e-6: the regular LP, GLPK's too
#endif
}

// --- warm start ----------------------------------------------------------------------------

TEST(Native, WarmStartEqualsColdStartOverASequence) {
  struct Seq {
    const char* name;
    int kind;
    bool position;
    CapsuleRule rule;  // `sound`: a corner row may sit in the basis with two sign patterns
  };
  for (const Seq& seq : {Seq{"irb140 position", 0, true, CapsuleRule::Nearest}, Seq{"iiwa pose", 1, false, CapsuleRule::Nearest},
                         Seq{"chain 12 pose", 2, false, CapsuleRule::Nearest},
                         Seq{"irb140 position sound", 0, true, CapsuleRule::Sound},
                         Seq{"iiwa pose sound", 1, false, CapsuleRule::Sound}}) {
    test::Randomizer rnd(std::string("Native.WarmStart.") + seq.name, 0);
    Scene scene(seq.kind == 0 ? irb140(true) : seq.kind == 1 ? iiwa(true) : chain(rnd, 12, true), 8);
    randomize(scene, rnd, 0, 0.0, 0.0, 0.0);
    const JointVector q0 = scene.q, qd0 = scene.qdot_nom;
    // Obstacles that sweep through the arm and back.
    std::vector<Obstacle> base;
    for (int o = 0; o < 6; ++o) base.push_back(rnd.obstacle_near(scene.kin, 0.7, 0.05, 0.3));
    std::vector<Vector3> drift;
    for (int o = 0; o < 6; ++o) drift.push_back(rnd.unit_vector());
    NativeSolver warm, cold;
    warm.prepare(scene.robot, scene.capacity());
    cold.prepare(scene.robot, scene.capacity());
    cold.set_warm_start(false);
    long warm_pivots = 0, cold_pivots = 0;
    int warm_used = 0, scaled = 0, stops = 0;
    for (int step = 0; step < 500; ++step) {
      for (int j = 0; j < scene.robot.dof(); ++j) {
        scene.q[j] = q0[j] + 0.2 * std::sin(0.004 * step + j);
        scene.qdot_nom[j] = qd0[j] * std::cos(0.003 * step * (j + 1));
      }
      scene.obstacles.clear();
      const double phase = 0.15 * std::sin(0.01 * step);
      for (size_t o = 0; o < base.size(); ++o) {
        Obstacle ob = base[o];
        ob.c0 += phase * drift[o];
        ob.c1 += phase * drift[o];
        scene.obstacles.push_back(ob);
      }
      scene.feedback6.setConstant(0.01 * std::sin(0.02 * step));
      scene.update(seq.rule, seq.position);
      const std::string where = std::string(seq.name) + ", step " + std::to_string(step) + "\n" + scene.print();
      const Solution a = solve_with(warm, scene, Formulation::Eq11);
      const int warm_iterations = warm.last_stats().iterations;
      warm_used += warm.last_stats().warm_started;
      const Solution b = solve_with(cold, scene, Formulation::Eq11);
      ASSERT_FALSE(cold.last_stats().warm_started);
      ASSERT_EQ(a.status, b.status) << where;
      ASSERT_NEAR(a.delta, b.delta, kWarmCold) << where;
      expect_well_formed(a, scene, Formulation::Eq11, where);
      warm_pivots += warm_iterations;
      cold_pivots += cold.last_stats().iterations;
      scaled += a.status == Status::Optimal && a.delta > 0.0 && a.delta < 1.0;
      stops += a.status != Status::Optimal || a.delta == 0.0;
    }
    std::printf("[ info ] %s: warm start used %d/500, pivots warm %ld vs cold %ld, %d scaled, %d stops\n", seq.name,
                warm_used, warm_pivots, cold_pivots, scaled, stops);
    EXPECT_GT(warm_used, 250) << seq.name;
    EXPECT_LT(warm_pivots, cold_pivots) << seq.name;
    EXPECT_GT(scaled, 50) << seq.name;
  }
}

// --- through the cycle, and the time per solve -----------------------------------------------

TEST(Native, CycleRunsEq11AndReportsTheTimePerSolve) {
  // IRB 140 pose task with 15 capsules (the case study's skeleton size), a slowly moving scene.
  test::Randomizer rnd("Native.CycleRunsEq11AndReportsTheTimePerSolve", 0);
  for (bool position : {false, true}) {
    NativeSolver native;
    CycleOptions options;
    options.formulation = Formulation::Eq11;
    options.t_comm = 0.1;
    options.max_obstacles = 16;
    SafetyCycle cycle(irb140(true), options, native);
    Kinematics kin;
    JointVector q = test::fig3_q();
    forward_kinematics(cycle.robot(), q, kin);
    std::vector<Obstacle> obstacles, base;
    for (int k = 0; k < 15; ++k) base.push_back(rnd.obstacle_near(kin, 1.0, 0.05, 0.5));
    obstacles = base;
    Task task;
    task.space = position ? TaskSpace::Position : TaskSpace::Pose;
    task.K = TaskVector::Constant(task.size(), 2.0);
    CycleInput in;
    in.obstacles = obstacles.data();
    in.obstacle_count = 15;
    in.task = &task;
    CycleOutput out;
    std::vector<double> us;
    int optimal = 0;
    for (int step = 0; step < 2000; ++step) {
      for (int j = 0; j < 6; ++j) q[j] = test::fig3_q()[j] + 0.2 * std::sin(0.002 * step + j);
      in.q = q;
      forward_kinematics(cycle.robot(), q, kin);
      TaskJacobian J;
      task_jacobian(kin, position, J);
      task.xdot = J * test::fig3_qdot();
      const double phase = 0.1 * std::sin(0.005 * step);
      for (size_t k = 0; k < base.size(); ++k) {
        obstacles[k].c0 = base[k].c0 + Vector3(phase, -phase, 0.0);
        obstacles[k].c1 = base[k].c1 + Vector3(phase, -phase, 0.0);
      }
      cycle.update(in, out);
      if (out.status == Status::Optimal) {
        ++optimal;
        EXPECT_LE(out.max_row_violation, native.tolerance());
      }
      if (step >= 100) us.push_back(out.cycle_time_us);
    }
    std::sort(us.begin(), us.end());
    std::printf("[ info ] IRB 140 %s eq11, 15 capsules (cycle incl. kinematics and rows): median %.1f us, p99 %.1f us, "
                "max %.1f us (Release timing is what counts; this build may be Debug)\n",
                position ? "position" : "pose", us[us.size() / 2], us[us.size() * 99 / 100], us.back());
    EXPECT_GT(optimal, 1000);
  }
}

}  // namespace
}  // namespace pathsafe
