// Cross-validation of every formulation on every backend, over seeded
// random instances: the ABB IRB 140 (Table I), the KUKA iiwa (7 DOF, redundant for a pose
// task) and random DH chains of 2–9 joints; pose and position tasks with K ε feedback; point
// and capsule obstacles; three regimes — feasible (clear of the arm, small K ε), pushed
// (obstacles within 2–50 mm and a large K ε: many instances are infeasible), and contact (one
// obstacle touching a link); joint speed limits on half of them.
//
//   - every backend agrees with glpk-simplex on status and δ, to the tolerance stated per
//     backend in solvers/registry/src/registry.cpp, on the same program: for `sound` eq11/eq12 a
//     backend that takes the true norm (cone / convex row) is compared with the exact 1-D
//     answer (closed-form, eq12) and must be at least glpk's ℓ1 answer; `exact` backends
//     equal lib's solve_exact; at contact, where a program can flip between infeasible and
//     optimal when its rows move by rounding, an answer is accepted (and counted apart) if
//     the reference gives it with every row shifted by ±1e-9 m² (kRowShift); a reference
//     answer that fails or fails its own check is not used (glpk-simplex's test reports it);
//   - eq11 = eq12 for a square J without speed limits; with limits eq11 ≤ eq12, equal when
//     eq12's q̇ respects them;
//   - exact ≥ eq14 for point obstacles and for capsules under `sound`, for lib's solve_exact
//     and every `exact` backend;
//   - every returned answer: a stop is δ = 0, q̇ = 0 with a reason; an optimum has δ ∈ [0, 1],
//     J q̇ = δ x' + K ε (eq11, eq12) or q̇ = δ q̇_nom (eq14, exact), |q̇| ≤ q̇_max (eq11), and
//     satisfies the rows of eqs. (8)–(9) recomputed here from the test's own kinematics and
//     geometry (reference.hpp), not lib's; an `exact` answer satisfies eq. (2) on 200
//     samples of s per link against the obstacle's whole solid;
//   - how often and by how much `nearest` capsules let eq14's δ exceed `exact` is measured
//     and recorded (RecordProperty and one printed line).
// Default: 1000 instances per test (ipopt: every 40th), PATHSAFE_TEST_COUNT=N for a long run,
// PATHSAFE_TEST_SEED to change the seed. A failure prints the seed, the case and the whole
// instance as a scenario file (`pathsafe eval` reads it).

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "allocation/counter.hpp"
#include "pathsafe/constraints.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/scenario.hpp"
#include "pathsafe/solver.hpp"
#include "pathsafe/task.hpp"
#include "pathsafe/tolerances.hpp"
#include "support/answers.hpp"
#include "support/backends.hpp"
#include "support/randomizer.hpp"
#include "support/reference.hpp"
#include "support/robots.hpp"
#include "support/scene.hpp"

namespace pathsafe {
namespace {

using test::Backend;
using test::deg;
using test::kPi;
using test::NormModel;
using test::solve_with;

constexpr int kDefaultInstances = 1000;
/// A slow backend (ipopt, ~15 ms per solve) runs every kSlowStride-th instance.
constexpr int kSlowStride = 40;
/// Failing cases printed in full per test (every failure is counted).
constexpr int kPrintedFailures = 5;

/// Slack of the independent row check beyond the backend's own tolerance [m²]: the test's
/// geometry (projection, ternary search) and lib's (Ericson's closed form) round differently.
constexpr double kGeometrySlack = 1e-10;
/// Clearance band [m] around contact in which the `nearest` rule's obstacle point may be
/// either the surface point or the axis point (the rule is discontinuous at d = 0).
constexpr double kContactBand = 1e-9;
/// Distance band [m] of the `nearest` rule's link point: where the link runs nearly parallel to a
/// capsule's axis the distance is flat in s and its minimiser is ill-conditioned (lib's closed
/// form and this test's search part by ~1e-8 of the link, the row by ~2e-9 m² — by 1e-6 m² at
/// a link speed of 10 m/s), so the row is accepted at its smallest over the link points within
/// this band of the smallest distance.
constexpr double kNearestBand = 1e-12;
/// Task equality J q̇ = δ x' + K ε, relative (the cycle's own check, cycle.cpp).
constexpr double kEqualityTolerance = 1e-7;
/// eq. (2) at an `exact` answer, sampled: value of ‖p − r_s‖² − t_b (p − r_s)ᵀ v_s [m²].
constexpr double kExactEq2Tolerance = 1e-8;
/// |δ − δ(solve_exact)| for `exact` backends: both minimise the same ratio N/D, lib on 64
/// samples + golden section, the backends from their own grids + a local solver; at contact
/// (N → 0) the minimiser is ill-conditioned and answers of ~1e-6 differ by that much.
constexpr double kExactDeltaTolerance = 1e-5;
/// Row perturbation [m²] under which a disagreement is "undecided" rather than wrong: the
/// reference tolerance. At contact (f = 0) a program can be infeasible, or its δ jump, when
/// every row moves by this much; any answer within the reference's δ over rows shifted by
/// ±kRowShift (and passing its own row check) is accepted, and counted apart.
constexpr double kRowShift = 1e-9;
/// eq11 vs eq12: the simplex basis carries J (cond(J) × rounding), a few 1e-9 in δ.
constexpr double kEq11Eq12Tolerance = 1e-8;
/// |q̇_i| ≤ q̇_max,i in eq11 [rad/s].
constexpr double kSpeedLimitTolerance = 1e-9;

// --- robots --------------------------------------------------------------------------------

// The IRB 140 of Table I with its data-sheet speed limits: test::irb140 (support/scene.hpp).
using test::irb140;

/// The KUKA LBR iiwa 14 of data/robots/kuka_iiwa14.json (standard DH, assumed braking times).
Robot iiwa(bool limits) {
  constexpr double kBrakingTimes[7] = {0.35, 0.33, 0.28, 0.26, 0.22, 0.20, 0.18};
  return test::iiwa_dh("KUKA LBR iiwa 14 R820 (tests)", kBrakingTimes, limits);
}

// --- instances -----------------------------------------------------------------------------

enum class RobotKind { Irb140, Iiwa, Chain };
enum class Regime { Feasible, Pushed, Contact };

const char* name_of(RobotKind k) { return k == RobotKind::Irb140 ? "irb140" : k == RobotKind::Iiwa ? "iiwa" : "chain"; }
const char* name_of(Regime r) { return r == Regime::Feasible ? "feasible" : r == Regime::Pushed ? "pushed" : "contact"; }
const char* name_of(CapsuleRule r) { return r == CapsuleRule::Nearest ? "nearest" : "sound"; }
std::string name_of(Formulation f) { return std::string(to_string(f)); }

struct InstanceOptions {
  bool square_only = false;  ///< only square task Jacobians (eq11 vs eq12)
};

/// One random instance. Everything a backend reads is built by lib (kinematics, rows, J,
/// K ε); `ref_*` are the test's own values for checking answers.
struct Instance {
  std::string context;
  RobotKind kind = RobotKind::Irb140;
  Regime regime = Regime::Feasible;
  Robot robot;
  JointVector q, qdot_nom;
  std::vector<Obstacle> obstacles;
  Task task;
  double min_clearance = 0.0;  ///< by the test's geometry [m]

  // lib's
  BrakingTimes tb;
  Kinematics kin;
  TaskJacobian J;
  TaskVector xdot, feedback;
  PointVelocities v_nom{};
  ConstraintSet rows;
  CapsuleRule rule = CapsuleRule::Nearest;

  // the test's own (reference.hpp frames)
  std::vector<Vector3> ref_point;   ///< chain points P_0..P_L
  std::vector<Vector3> ref_origin;  ///< o_0..o_{n−1}
  std::vector<Vector3> ref_axis;    ///< z_0..z_{n−1}
  Eigen::MatrixXd ref_J;
  Eigen::VectorXd ref_feedback;

  int links() const { return robot.link_count(); }
  int capacity() const { return rows_needed(robot.link_count(), std::max<int>(1, static_cast<int>(obstacles.size())), CapsuleRule::Sound); }
  bool square() const { return J.rows() == J.cols(); }
  bool has_capsule() const {
    return std::any_of(obstacles.begin(), obstacles.end(), [](const Obstacle& o) { return !o.is_point(); });
  }
  bool has_limits() const { return robot.has_speed_limits(); }
  /// J's smallest singular value (of min(m, n)) below kSingularValueMin (pathsafe/tolerances.hpp),
  /// on the test's J.
  bool singular_J() const {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(ref_J);
    return !(svd.singularValues().minCoeff() >= kSingularValueMin);
  }

  void assemble(CapsuleRule r) {
    rule = r;
    assemble_rows(kin, tb, obstacles.data(), static_cast<int>(obstacles.size()), rule, rows);
  }

  Problem problem(Formulation f) const { return test::problem_of(*this, f); }

  std::string describe() const {
    Scenario sc;
    sc.robot = robot;
    sc.q = q;
    sc.qdot = qdot_nom;
    sc.obstacles = obstacles;
    sc.task = task;
    std::ostringstream s;
    s << context << " [" << name_of(kind) << ", " << name_of(regime) << ", "
      << (task.position_only() ? "position" : "pose") << " task, rule " << name_of(rule) << "]\n"
      << scenario_to_json(sc);
    return s.str();
  }
};

/// The test's own point velocities: v_k = Σ_{j ≤ min(k, n)} q̇_j z_{j−1} × (P_k − o_{j−1}).
std::vector<Vector3> ref_point_velocities(const Instance& in, const JointVector& qdot) {
  const int n = in.robot.dof();
  std::vector<Vector3> v(in.ref_point.size(), Vector3::Zero());
  for (size_t k = 0; k < in.ref_point.size(); ++k)
    for (int j = 0; j < std::min<int>(static_cast<int>(k), n); ++j)
      v[k] += qdot[j] * in.ref_axis[static_cast<size_t>(j)].cross(in.ref_point[k] - in.ref_origin[static_cast<size_t>(j)]);
  return v;
}

Vector3 closest_on_segment(const Vector3& a, const Vector3& b, const Vector3& p) {
  const Vector3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

/// Braking time of link i (1-based): max_{j ≤ min(i, n)} t_b,j (no t_react, t_comm here).
double ref_braking_time(const Robot& robot, int link) {
  double t = 0.0;
  for (int j = 0; j < std::min(link, robot.dof()); ++j) t = std::max(t, robot.joints[static_cast<size_t>(j)].braking_time);
  return t;
}

/// Largest excess over every row of eqs. (8)–(9) under `rule` at q̇, each row rebuilt from
/// the test's geometry [m²]; `scale` receives the largest |term| seen (for relative slack).
double ref_row_excess(const Instance& in, CapsuleRule rule, const JointVector& qdot, double* scale) {
  const std::vector<Vector3> v = ref_point_velocities(in, qdot);
  double worst = -std::numeric_limits<double>::infinity();
  double big = 0.0;
  for (int i = 1; i <= in.links(); ++i) {
    const Vector3& r_a = in.ref_point[static_cast<size_t>(i - 1)];
    const Vector3& r_b = in.ref_point[static_cast<size_t>(i)];
    const Vector3& v_a = v[static_cast<size_t>(i - 1)];
    const Vector3& v_b = v[static_cast<size_t>(i)];
    const double t_b = ref_braking_time(in.robot, i);
    for (const Obstacle& o : in.obstacles) {
      // Link point nearest the obstacle's axis: the distance is convex in s (ternary search).
      auto axis_distance = [&](double s) { return test::reference_point_segment_distance(o.c0, o.c1, r_a + s * (r_b - r_a)); };
      double lo = 0.0, hi = 1.0;
      for (int it = 0; it < 200; ++it) {
        const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
        if (axis_distance(m1) < axis_distance(m2)) hi = m2; else lo = m1;
      }
      double s = 0.5 * (lo + hi);
      if (axis_distance(0.0) <= axis_distance(s)) s = 0.0;
      if (axis_distance(1.0) < axis_distance(s)) s = 1.0;
      // The band of near-minimisers [s_lo, s_hi] (distance convex in s: bisection on each side).
      const double d_band = axis_distance(s) + kNearestBand;
      const auto band_end = [&](double outside) {
        if (axis_distance(outside) <= d_band) return outside;
        double in_band = s, out = outside;
        for (int it = 0; it < 100; ++it) {
          const double mid = 0.5 * (in_band + out);
          (axis_distance(mid) <= d_band ? in_band : out) = mid;
        }
        return in_band;
      };
      const double s_lo = band_end(0.0), s_hi = band_end(1.0);
      const Vector3 r_s = r_a + s * (r_b - r_a);
      const Vector3 c = closest_on_segment(o.c0, o.c1, r_s);
      const double d = (r_s - c).norm() - o.radius;
      // d² for the paper's rows (docs/conventions.md); for `sound` corner rows the smallest ‖c(u) −
      // r_s‖² − ρ², (d + ρ)² − ρ² with d + ρ the link–axis distance.
      const bool corner_rows = rule == CapsuleRule::Sound && !o.is_point();
      const double f = d > 0.0 ? (corner_rows ? (d + o.radius) * (d + o.radius) - o.radius * o.radius : d * d) : 0.0;
      auto consider = [&](double lhs) {
        worst = std::max(worst, lhs - f);
        big = std::max({big, std::abs(lhs), f});
      };
      // The paper's two rows for obstacle point r_obst, their larger excess.
      auto paper_rows = [&](const Vector3& r_obst) {
        const double start = t_b * (r_obst - r_a).dot(v_a);
        const double end = t_b * ((r_obst - r_a).dot(v_b) - (r_b - r_a).dot(v_a));
        big = std::max({big, std::abs(start), std::abs(end), f});
        return std::max(start, end) - f;
      };
      if (corner_rows) {
        for (const Vector3* ck : {&o.c0, &o.c1}) {
          consider(t_b * ((*ck - r_a).dot(v_a) + o.radius * v_a.norm()));
          consider(t_b * ((*ck - r_b).dot(v_b) + o.radius * v_b.norm()));
        }
      } else if (o.is_point()) {
        worst = std::max(worst, paper_rows(c));
      } else {
        // `nearest`: the surface point (d > 0) or the axis point (d ≤ 0) of the link point
        // nearest the axis. Within kContactBand of contact rounding picks the branch, and along
        // the band of near-minimisers it picks the link point: any of them is accepted.
        const auto nearest_rows = [&](double t) {
          const Vector3 r_t = r_a + t * (r_b - r_a);
          const Vector3 c_t = closest_on_segment(o.c0, o.c1, r_t);
          const double axis = paper_rows(c_t);
          if (d <= -kContactBand) return axis;
          const double surface = paper_rows(Vector3(c_t + o.radius * (r_t - c_t) / (r_t - c_t).norm()));
          return d >= kContactBand ? surface : std::min(surface, axis);
        };
        // Over the band the rows are a maximum of two nearly affine functions of t (convex):
        // their smallest value by ternary search, the ends and s included.
        double lo_t = s_lo, hi_t = s_hi;
        for (int it = 0; it < 80 && hi_t > lo_t; ++it) {
          const double m1 = lo_t + (hi_t - lo_t) / 3.0, m2 = hi_t - (hi_t - lo_t) / 3.0;
          if (nearest_rows(m1) < nearest_rows(m2)) hi_t = m2; else lo_t = m1;
        }
        worst = std::max(worst, std::min({nearest_rows(s), nearest_rows(s_lo), nearest_rows(s_hi),
                                          nearest_rows(0.5 * (lo_t + hi_t))}));
      }
    }
  }
  if (scale) *scale = big;
  return in.obstacles.empty() ? 0.0 : worst;
}

/// min over 200 + 1 samples of s per link and every point of every obstacle's solid of
/// eq. (3), ‖p − r_s‖² − t_b (p − r_s)ᵀ v_s, at q̇ [m²] (≥ 0: eq. (2) holds).
double ref_exact_value(const Instance& in, const JointVector& qdot) {
  const std::vector<Vector3> v = ref_point_velocities(in, qdot);
  double worst = std::numeric_limits<double>::infinity();
  for (int i = 1; i <= in.links(); ++i) {
    const double t_b = ref_braking_time(in.robot, i);
    for (int k = 0; k <= 200; ++k) {
      const double s = k / 200.0;
      const Vector3 r_s = (1 - s) * in.ref_point[static_cast<size_t>(i - 1)] + s * in.ref_point[static_cast<size_t>(i)];
      const Vector3 v_s = (1 - s) * v[static_cast<size_t>(i - 1)] + s * v[static_cast<size_t>(i)];
      for (const Obstacle& o : in.obstacles) worst = std::min(worst, test::eq3_min_over_obstacle(o, r_s, v_s, t_b));
    }
  }
  return worst;
}

Eigen::Matrix3d small_rotation(test::Randomizer& rnd, double max_angle) {
  return Eigen::AngleAxisd(rnd.uniform(0.0, max_angle), rnd.unit_vector()).toRotationMatrix();
}

Instance make_instance(test::Randomizer& rnd, const InstanceOptions& opt = {}) {
  Instance in;
  in.context = rnd.context();
  const double kind_draw = rnd.uniform(0.0, 1.0);
  const double regime_draw = rnd.uniform(0.0, 1.0);
  in.regime = regime_draw < 0.6 ? Regime::Feasible : regime_draw < 0.8 ? Regime::Pushed : Regime::Contact;
  const bool limits = rnd.chance(0.5);
  bool position = rnd.chance(0.5);
  if (!opt.square_only) {
    in.kind = kind_draw < 0.4 ? RobotKind::Irb140 : kind_draw < 0.7 ? RobotKind::Iiwa : RobotKind::Chain;
    if (in.kind == RobotKind::Irb140) in.robot = irb140(limits);
    if (in.kind == RobotKind::Iiwa) in.robot = iiwa(limits);
    if (in.kind == RobotKind::Chain) in.robot = rnd.robot(2, 9, 0.3);
  } else {  // square J: the IRB 140 (pose), or a chain of 6 (pose) or 3 (position) joints
    in.kind = kind_draw < 0.5 ? RobotKind::Irb140 : RobotKind::Chain;
    if (in.kind == RobotKind::Irb140) {
      in.robot = irb140(limits);
      position = false;
    } else {
      in.robot = rnd.robot(position ? 3 : 6, position ? 3 : 6, 0.3);
    }
  }
  if (in.kind == RobotKind::Chain && limits)
    for (DhJoint& j : in.robot.joints) j.qdot_max = rnd.uniform(1.5, 3.0);
  const int n = in.robot.dof();
  in.q = rnd.joint_vector(n, -kPi, kPi);
  in.qdot_nom = JointVector(n);
  for (int i = 0; i < n; ++i) {
    const auto& lim = in.robot.joints[static_cast<size_t>(i)].qdot_max;
    in.qdot_nom[i] = rnd.uniform(-0.9, 0.9) * (lim ? *lim : 2.0);
  }
  in.tb = braking_times(in.robot, 0.0, 0.0);
  forward_kinematics(in.robot, in.q, in.kin);

  // Obstacles: all points, all capsules, or mixed.
  const double mix = rnd.uniform(0.0, 1.0);
  const double capsule_probability = mix < 0.4 ? 0.0 : mix < 0.8 ? 1.0 : 0.5;
  const int count = rnd.integer(1, 4);
  const double min_gap = in.regime == Regime::Pushed ? 0.002 : 0.02;
  const double max_gap = in.regime == Regime::Pushed ? 0.05 : 0.5;
  const double min_clearance = in.regime == Regime::Pushed ? 1e-4 : 1e-3;
  for (int attempts = 0; static_cast<int>(in.obstacles.size()) < count && attempts < 200; ++attempts) {
    const Obstacle o = rnd.obstacle_near(in.kin, capsule_probability, min_gap, max_gap);
    if (test::chain_clearance(in.kin, o) >= min_clearance) in.obstacles.push_back(o);
  }
  if (in.regime == Regime::Contact) {  // touching a link point (the rest of the chain may penetrate)
    in.obstacles.push_back(rnd.obstacle_near(in.kin, capsule_probability, 0.0, 0.0));
  }
  in.min_clearance = std::numeric_limits<double>::infinity();
  for (const Obstacle& o : in.obstacles) in.min_clearance = std::min(in.min_clearance, test::chain_clearance(in.kin, o));

  // Task: x' = J q̇_nom (the programmed motion), a desired pose near the current one.
  in.task.space = position ? TaskSpace::Position : TaskSpace::Pose;
  task_jacobian(in.kin, position, in.J);
  in.xdot = in.J * in.qdot_nom;
  in.task.xdot = in.xdot;
  const int m = in.task.size();
  in.task.K = TaskVector::Constant(m, 1.0);
  if (rnd.chance(in.regime == Regime::Pushed ? 1.0 : 0.7)) {
    const bool big = in.regime == Regime::Pushed;
    DesiredPose pose;
    pose.position = in.kin.tcp() + rnd.uniform(0.0, big ? 0.1 : 0.01) * rnd.unit_vector();
    pose.orientation = Eigen::Quaterniond(small_rotation(rnd, big ? 0.3 : 0.02) * in.kin.tcp_rotation);
    pose.orientation.normalize();
    in.task.x_des = pose;
    for (int r = 0; r < m; ++r) in.task.K[r] = rnd.uniform(big ? 5.0 : 1.0, big ? 20.0 : 5.0);
  }
  in.feedback = in.task.K.cwiseProduct(task_error(in.task, in.kin));
  point_velocities(in.kin, in.qdot_nom, in.v_nom);
  in.rows.reserve(in.capacity());

  // The test's own kinematics, task Jacobian and K ε.
  const std::vector<Eigen::Isometry3d> frames = test::reference_frames(in.robot, in.q);
  for (const Eigen::Isometry3d& T : frames) in.ref_point.push_back(T.translation());
  for (int j = 0; j < n; ++j) {
    in.ref_origin.push_back(frames[static_cast<size_t>(j)].translation());
    in.ref_axis.push_back(frames[static_cast<size_t>(j)].rotation().col(2));
  }
  const Vector3 tcp = in.ref_point.back();
  in.ref_J.setZero(m, n);
  for (int j = 0; j < n; ++j) {
    in.ref_J.block(0, j, 3, 1) = in.ref_axis[static_cast<size_t>(j)].cross(tcp - in.ref_origin[static_cast<size_t>(j)]);
    if (!position) in.ref_J.block(3, j, 3, 1) = in.ref_axis[static_cast<size_t>(j)];
  }
  Eigen::VectorXd eps = Eigen::VectorXd::Zero(m);
  if (in.task.x_des) {
    eps.head<3>() = in.task.x_des->position - tcp;
    if (!position) {
      const Eigen::AngleAxisd e(in.task.x_des->orientation.toRotationMatrix() *
                                frames[static_cast<size_t>(n)].rotation().transpose());
      eps.tail<3>() = e.angle() * e.axis();
    }
  }
  in.ref_feedback = Eigen::VectorXd(in.task.K).cwiseProduct(eps);
  return in;
}

// --- answers -------------------------------------------------------------------------------

/// Why the answer is malformed, or "" when it is well formed (see the header comment).
std::string answer_defect(const Instance& in, Formulation f, const Solution& s, double row_tolerance) {
  std::ostringstream why;
  const int n = in.robot.dof();
  if (s.qdot.size() != n) return "q̇ has " + std::to_string(s.qdot.size()) + " entries";
  if (s.status != Status::Optimal) {
    if (s.delta != 0.0) why << "stop with δ = " << s.delta << "; ";
    if (!s.qdot.isZero(0.0)) why << "stop with q̇ ≠ 0; ";
    if (std::string(s.reason).empty()) why << "stop without a reason; ";
    return why.str();
  }
  if (!(s.delta >= 0.0 && s.delta <= 1.0)) why << "δ = " << s.delta << " outside [0, 1]; ";
  if (!s.qdot.allFinite()) return why.str() + "q̇ not finite";
  if (f == Formulation::Eq14 || f == Formulation::Exact) {
    const double e = (s.qdot - s.delta * in.qdot_nom).norm();
    if (!(e <= 1e-9 * (1.0 + in.qdot_nom.norm()))) why << "‖q̇ − δ q̇_nom‖ = " << e << "; ";
  } else {
    const Eigen::VectorXd target = s.delta * Eigen::VectorXd(in.xdot) + in.ref_feedback;
    const double e = (in.ref_J * Eigen::VectorXd(s.qdot) - target).norm();
    if (!(e <= kEqualityTolerance * (1.0 + target.norm()))) why << "‖J q̇ − (δ x' + K ε)‖ = " << e << "; ";
  }
  if (f == Formulation::Eq11)
    for (int j = 0; j < n; ++j) {
      const auto& lim = in.robot.joints[static_cast<size_t>(j)].qdot_max;
      if (lim && !(std::abs(s.qdot[j]) <= *lim + kSpeedLimitTolerance)) why << "|q̇_" << j << "| over its limit; ";
    }
  if (f == Formulation::Exact) {
    const double v = ref_exact_value(in, s.qdot);
    if (!(v >= -kExactEq2Tolerance)) why << "eq. (2) violated by " << -v << " m²; ";
  } else {
    double scale = 0.0;
    const double excess = ref_row_excess(in, in.rule, s.qdot, &scale);
    if (!(excess <= row_tolerance + kGeometrySlack * (1.0 + scale)))
      why << "rows (recomputed) violated by " << excess << " m² (tolerance " << row_tolerance << "); ";
  }
  if (!why.str().empty()) why << "(‖q̇‖ = " << s.qdot.norm() << " rad/s)";
  return why.str();
}

/// Why the reference cannot referee ("" when it can): its stop's reason, or the check it fails.
std::string referee_defect(const Instance& in, Formulation f, const Solution& g, const Solver& reference) {
  if (g.status == Status::Failed) return std::string("failed: ") + g.reason;
  return answer_defect(in, f, g, reference.tolerance()).empty() ? std::string() : "its answer fails the check";
}

/// Open backend defects this suite found, as counted at the default seed and count (the
/// cross-validation section of docs/formulations.md describes each class). At the default run a
/// test may show at most this many failing cases (plus a fifth, for run-to-run variation of the
/// iterative solvers), printed as [ KNOWN ]; more fails. Any other seed or count (the long
/// mode) allows none: there the suite shows every defect as a failure.
struct KnownDefects {
  const char* test;     ///< the test's name without the backend parameter
  const char* backend;
  int count;
  const char* what;
};
// None open at the default seed: the classes found when the suite landed (GLPK
// vertices at |q̇| ~ 1e17, glpk-interior's singular normal matrices, Ipopt's missing degrees of
// freedom, NLopt's phase 1, `exact` at contact) are fixed, each with a regression test.
constexpr std::array<KnownDefects, 0> kKnownDefects{};

/// Counts failures, keeps the first few in full, and summarises agreement per program.
class Ledger {
 public:
  void fail(const Instance& in, const std::string& what) {
    ++failures_;
    if (failures_ <= kPrintedFailures) printed_.push_back(what + "\n" + in.describe());
  }
  /// The verdict at the end of a test: every kept case as a failure, or as [ KNOWN ] when
  /// the default run stays within the known count of `test` × `backend`.
  void verdict(const char* test, std::string_view backend, int count) const {
    int allowed = 0;
    const char* what = "";
    const bool default_run = test::test_seed() == test::kDefaultSeed && count == kDefaultInstances;
    for (const KnownDefects& k : kKnownDefects)
      if (default_run && std::string_view(k.test) == test && k.backend == backend) {
        allowed = k.count + std::max(2, k.count / 5);
        what = k.what;
      }
    if (failures_ <= allowed) {
      for (const std::string& p : printed_) std::printf("[ KNOWN    ] %s\n", p.c_str());
      if (failures_ > 0)
        std::printf("[ KNOWN    ] %s/%s: %d failing cases, known up to %d: %s\n", test, std::string(backend).c_str(),
                    failures_, allowed, what);
      return;
    }
    for (const std::string& p : printed_) ADD_FAILURE() << p;
    ADD_FAILURE() << failures_ << " failing cases (the first " << kPrintedFailures << " printed above); known "
                  << allowed << (default_run ? "" : " (not the default seed and count: none allowed)");
  }
  void agree(const std::string& program, double gap) {
    Entry& e = entries_[program];
    ++e.count;
    e.worst = std::max(e.worst, gap);
  }
  void status(const std::string& program, Status s) { ++entries_[program].statuses[std::string(to_string(s))]; }
  void within_shift(const std::string& program) { ++entries_[program].within_shift; }
  /// A program the reference cannot referee, and why (its stop's reason, or the check it fails).
  void reference_defect(const std::string& program, const std::string& why) {
    Entry& e = entries_[program];
    ++e.reference_defect;
    ++e.reference_reasons[why];
  }
  void singular_policy(const std::string& program) { ++entries_[program].singular_policy; }
  int failures() const { return failures_; }
  std::string summary() const {
    std::ostringstream out;
    for (const auto& [program, e] : entries_) {
      out << "  " << program << ": " << e.count << " agree, worst |Δδ| " << e.worst << "; " << e.within_shift
          << " agree only within ±1e-9 m² of the rows;";
      if (e.reference_defect) {
        out << " " << e.reference_defect << " not compared (the reference failed or its answer fails its check:";
        for (const auto& [why, c] : e.reference_reasons) out << " " << c << " × " << why << ";";
        out << ")";
      }
      if (e.singular_policy)
        out << " " << e.singular_policy << " differ at a singular J by design (no task authority for σ < 1e-6; answer checked);";
      for (const auto& [s, c] : e.statuses) out << " " << s << " " << c;
      out << "\n";
    }
    return out.str();
  }

 private:
  std::vector<std::string> printed_;
  struct Entry {
    int count = 0;
    int within_shift = 0;
    int reference_defect = 0;
    std::map<std::string, int> reference_reasons;
    int singular_policy = 0;
    double worst = 0.0;
    std::map<std::string, int> statuses;
  };
  std::map<std::string, Entry> entries_;
  int failures_ = 0;
};

std::string program_name(Formulation f, CapsuleRule r) { return name_of(f) + "/" + name_of(r); }

std::unique_ptr<Solver> prepared(const Backend& b, const Instance& in) {
  std::unique_ptr<Solver> s = b.make();
  s->prepare(in.robot, in.capacity());
  return s;
}

/// The reference's answer with every row's right-hand side f moved by `shift` [m²].
Solution solve_shifted(Solver& reference, Instance in, Formulation f, double shift) {
  const ConstraintSet rows = in.rows;
  in.rows.clear();
  for (const ConstraintRow& row : rows) {
    ConstraintRow moved = row;
    moved.f += shift;
    in.rows.push(moved);
  }
  return solve_with(reference, in, f);
}

enum class Verdict { Agree, WithinShift, Disagree };

/// Whether answer `s` agrees with the reference answer `r` (same status; δ within `tol`), or
/// only with the reference on rows shifted by ±kRowShift (see kRowShift), or not at all.
Verdict compare(const Solution& s, const Solution& r, Solver& reference, const Instance& in, Formulation f, double tol) {
  if (s.status == r.status && (s.status != Status::Optimal || std::abs(s.delta - r.delta) <= tol)) return Verdict::Agree;
  if (s.status != Status::Optimal && s.status != Status::Infeasible) return Verdict::Disagree;
  if (r.status != Status::Optimal && r.status != Status::Infeasible) return Verdict::Disagree;
  const Solution relaxed = solve_shifted(reference, in, f, kRowShift);
  const Solution tight = solve_shifted(reference, in, f, -kRowShift);
  if (s.status == Status::Infeasible) return tight.status == Status::Infeasible ? Verdict::WithinShift : Verdict::Disagree;
  if (relaxed.status != Status::Optimal || s.delta > relaxed.delta + tol) return Verdict::Disagree;
  if (tight.status == Status::Optimal && s.delta < tight.delta - tol) return Verdict::Disagree;
  return Verdict::WithinShift;
}

// --- every backend against glpk-simplex ------------------------------------------------------

class CrossValBackend : public ::testing::TestWithParam<std::string> {
 protected:
  const Backend& backend() const { return *test::find_backend(GetParam()); }
  int stride() const { return backend().slow ? kSlowStride : 1; }
};

TEST_P(CrossValBackend, AgreesWithGlpkSimplexOnStatusAndDelta) {
  const Backend& b = backend();
  const Backend* glpk = test::find_backend("glpk-simplex");
  const Backend* closed_form = test::find_backend("closed-form");
  if (glpk == nullptr) GTEST_SKIP() << "glpk-simplex (the reference) is not in this build";
  const int count = test::test_count(kDefaultInstances);
  Ledger ledger;
  for (int k = 0; k < count; k += stride()) {
    test::Randomizer rnd("CrossVal.instances", static_cast<std::uint64_t>(k));
    Instance in = make_instance(rnd);
    std::unique_ptr<Solver> solver = prepared(b, in), reference = prepared(*glpk, in), exact_1d = prepared(*closed_form, in);
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      in.assemble(rule);
      for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11}) {
        if (!solver->supports(f, rule) || !reference->supports(f, rule)) continue;
        const std::string program = program_name(f, rule);
        const Solution s = solve_with(*solver, in, f);
        const Solution g = solve_with(*reference, in, f);
        ledger.status(program, s.status);
        const std::string defect = answer_defect(in, f, s, solver->tolerance());
        if (!defect.empty()) ledger.fail(in, std::string(b.name) + " " + program + ": " + defect);
        // A reference that failed, or whose answer fails its check, cannot referee: counted
        // here, reported as a failure by glpk-simplex's own instance of this test — except an
        // answer too large to check (DenseProgram::verifiable), the expected stop where the LP
        // is feasible only with |q̇| ~ 1/rounding (seen on redundant arms whose rows no
        // reasonable (δ, q̇) meets; GLPK's exact rational simplex agrees it is feasible).
        if (b.name == glpk->name && s.status == Status::Failed &&
            std::string_view(s.reason).find("too large to check") == std::string_view::npos)
          ledger.fail(in, std::string(b.name) + " " + program + ": failed (" + s.reason + ")");
        if (const std::string why = referee_defect(in, f, g, *reference); !why.empty()) {
          ledger.reference_defect(program, why);
          continue;
        }
        std::ostringstream got;
        got << b.name << " " << program << ": " << to_string(s.status) << " δ = " << s.delta << " (" << s.reason
            << "), glpk-simplex " << to_string(g.status) << " δ = " << g.delta << " (" << g.reason << ")";
        // A backend taking the true norm where glpk takes its ℓ1 bound solves a larger program.
        const bool true_norm_vs_l1 = rule == CapsuleRule::Sound && in.has_capsule() && f != Formulation::Eq14 &&
                                     b.sound_model(f) == NormModel::Exact;
        if (!true_norm_vs_l1) {
          const Verdict v = compare(s, g, *reference, in, f, b.delta_tolerance);
          if (v == Verdict::Agree && s.status == Status::Optimal) ledger.agree(program, std::abs(s.delta - g.delta));
          if (v == Verdict::WithinShift) ledger.within_shift(program);
          // A backend that drops J's singular directions solves another LP than GLPK's at a
          // singular J: its answer is checked above (answer_defect), its δ is not compared.
          const bool policy = f == Formulation::Eq11 && b.eq11_drops_singular_directions && in.singular_J();
          if (v == Verdict::Disagree && policy) ledger.singular_policy(program);
          if (v == Verdict::Disagree && !policy)
            ledger.fail(in, got.str() + (s.status != g.status ? ": status differs" : ": δ differs"));
          continue;
        }
        if (g.status == Status::Optimal && !(s.status == Status::Optimal && s.delta >= g.delta - b.delta_tolerance))
          ledger.fail(in, got.str() + ": below glpk's sufficient ℓ1 program");
        if (f == Formulation::Eq12 && b.name != closed_form->name) {  // the exact 1-D answer
          const Solution c = solve_with(*exact_1d, in, f);
          const Verdict v = compare(s, c, *exact_1d, in, f, b.delta_tolerance + 1e-9);
          if (v == Verdict::Agree && s.status == Status::Optimal) ledger.agree(program + " vs closed-form", std::abs(s.delta - c.delta));
          if (v == Verdict::WithinShift) ledger.within_shift(program + " vs closed-form");
          if (v == Verdict::Disagree)
            ledger.fail(in, got.str() + ", closed-form " + std::string(to_string(c.status)) + " δ = " + std::to_string(c.delta) +
                                ": differs");
        }
      }
      // `exact` (the rule does not enter it): lib's solve_exact is its reference.
      if (rule == CapsuleRule::Nearest && solver->supports(Formulation::Exact, rule)) {
        const Solution s = solve_with(*solver, in, Formulation::Exact);
        const ExactDelta e = solve_exact(in.kin, in.v_nom, in.tb, in.obstacles.data(), static_cast<int>(in.obstacles.size()));
        ledger.status("exact", s.status);
        const std::string defect = answer_defect(in, Formulation::Exact, s, solver->tolerance());
        if (!defect.empty()) ledger.fail(in, std::string(b.name) + " exact: " + defect);
        std::ostringstream got;
        got << b.name << " exact: " << to_string(s.status) << " δ = " << s.delta << ", solve_exact "
            << to_string(e.status) << " δ = " << e.delta;
        if (s.status != e.status) {
          ledger.fail(in, got.str() + ": status differs");
        } else if (s.status == Status::Optimal) {
          ledger.agree("exact vs solve_exact", std::abs(s.delta - e.delta));
          if (s.certificate.present) {
            // A certified δ is never above an attained N/D, and within its gap of δ* unless the
            // budget ended the search.
            const double floor = s.certificate.budget_spent ? 0.0 : (1.0 - 1e-3) * e.delta - kExactDeltaTolerance;
            if (!(s.delta <= e.delta + kExactDeltaTolerance && s.delta >= floor))
              ledger.fail(in, got.str() + ": outside the certified interval");
          } else if (!(std::abs(s.delta - e.delta) <= kExactDeltaTolerance)) {
            ledger.fail(in, got.str() + ": δ differs");
          }
        }
      }
    }
  }
  const std::string summary = ledger.summary();
  std::printf("[ crossval ] %s vs glpk-simplex, %d instances (stride %d):\n%s", std::string(b.name).c_str(),
              (count + stride() - 1) / stride(), stride(), summary.c_str());
  RecordProperty("summary", summary);
  ledger.verdict("AgreesWithGlpkSimplexOnStatusAndDelta", b.name, count);
}

// --- eq11 against eq12 for a square J ----------------------------------------------------------

// Square J: q̇ = J⁻¹(δ x' + K ε) is the only joint velocity eq11 can take, so without speed
// limits eq11 is eq12; limits only remove δ, so eq11 ≤ eq12, and eq11 = eq12 whenever eq12's
// q̇ respects them. Compared on the same norm model: a backend's eq11 against the exact 1-D
// eq12 (closed-form), or, where it takes the ℓ1 bound under `sound`, against glpk's ℓ1 eq12.
TEST_P(CrossValBackend, Eq11EqualsEq12ForSquareJ) {
  const Backend& b = backend();
  const Backend* closed_form = test::find_backend("closed-form");
  const Backend* glpk = test::find_backend("glpk-simplex");
  if (!b.make()->supports(Formulation::Eq11, CapsuleRule::Nearest)) GTEST_SKIP() << b.name << " has no eq11";
  const int count = test::test_count(kDefaultInstances);
  Ledger ledger;
  int equal_cases = 0, bounded_cases = 0, singular = 0;
  for (int k = 0; k < count; k += stride()) {
    test::Randomizer rnd("CrossVal.square", static_cast<std::uint64_t>(k));
    Instance in = make_instance(rnd, {true});
    std::unique_ptr<Solver> solver = prepared(b, in);
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      const bool l1 = rule == CapsuleRule::Sound && b.sound_model(Formulation::Eq11) == NormModel::L1;
      const Backend* ref = l1 ? glpk : closed_form;
      if (ref == nullptr || !solver->supports(Formulation::Eq11, rule)) continue;
      std::unique_ptr<Solver> reference = prepared(*ref, in);
      in.assemble(rule);
      const Solution s11 = solve_with(*solver, in, Formulation::Eq11);
      const Solution s12 = solve_with(*reference, in, Formulation::Eq12);
      const std::string program = std::string("eq11/") + name_of(rule) + (in.has_limits() ? " (limits)" : "");
      ledger.status(program, s11.status);
      const std::string defect = answer_defect(in, Formulation::Eq11, s11, solver->tolerance());
      if (!defect.empty()) ledger.fail(in, std::string(b.name) + " " + program + ": " + defect);
      std::ostringstream got;
      got << b.name << " " << program << ": " << to_string(s11.status) << " δ = " << s11.delta << " (" << s11.reason
          << "), " << ref->name << " eq12 " << to_string(s12.status) << " δ = " << s12.delta;
      const double tol = b.delta_tolerance + ref->delta_tolerance + kEq11Eq12Tolerance;
      if (s12.status == Status::Singular) {  // eq12 is undefined there; eq11 still is
        ++singular;
        continue;
      }
      if (s12.status == Status::Failed && ref->name != b.name) {  // the reference's own failure
        ledger.reference_defect(program, std::string("failed: ") + s12.reason);
        continue;
      }
      bool within_limits = true;
      for (int j = 0; j < in.robot.dof(); ++j) {
        const auto& lim = in.robot.joints[static_cast<size_t>(j)].qdot_max;
        if (lim && std::abs(s12.qdot[j]) > *lim) within_limits = false;
      }
      if (!in.has_limits() || (s12.status == Status::Optimal && within_limits)) {
        ++equal_cases;
        const Verdict v = compare(s11, s12, *reference, in, Formulation::Eq12, tol);
        if (v == Verdict::Agree && s11.status == Status::Optimal) ledger.agree(program, std::abs(s11.delta - s12.delta));
        if (v == Verdict::WithinShift) ledger.within_shift(program);
        if (v == Verdict::Disagree) ledger.fail(in, got.str() + (s11.status != s12.status ? ": status differs" : ": eq11 ≠ eq12"));
      } else {
        ++bounded_cases;
        // eq11 ≤ eq12 (an infeasible eq12 makes eq11 infeasible), up to rows shifted by kRowShift.
        const bool above = s11.status == Status::Optimal &&
                           (s12.status != Status::Optimal || !(s11.delta <= s12.delta + tol));
        if (above) {
          const Solution relaxed = solve_shifted(*reference, in, Formulation::Eq12, kRowShift);
          if (relaxed.status == Status::Optimal && s11.delta <= relaxed.delta + tol) {
            ledger.within_shift(program);
          } else {
            ledger.fail(in, got.str() + ": eq11 above eq12 with speed limits");
          }
        }
      }
    }
  }
  const std::string summary = ledger.summary();
  std::printf("[ crossval ] %s eq11 vs eq12 (square J): %d equal-case, %d limited-case comparisons, %d singular J\n%s",
              std::string(b.name).c_str(), equal_cases, bounded_cases, singular, summary.c_str());
  RecordProperty("summary", summary);
  EXPECT_GT(equal_cases, 0);
  // A slow backend sees every kSlowStride-th instance only (25 at the default count): a seed can
  // give it none whose speed limits bind.
  if (!b.slow) {
    EXPECT_GT(bounded_cases, 0);
  }
  ledger.verdict("Eq11EqualsEq12ForSquareJ", b.name, count);
}

INSTANTIATE_TEST_SUITE_P(CrossVal, CrossValBackend, ::testing::ValuesIn(test::backend_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return test::backend_test_name(info.param); });

// --- exact against eq14, and how optimistic `nearest` capsules are -----------------------------

/// Running mean and worst of a difference.
struct Spread {
  int count = 0;
  double sum = 0.0, worst = 0.0;
  void add(double x) {
    ++count;
    sum += x;
    worst = std::max(worst, x);
  }
  double mean() const { return count ? sum / count : 0.0; }
};

// Eq. (7) is sufficient for eq. (2) for point obstacles and, under `sound`, for capsules:
// the exact δ is never below eq14's. Under `nearest` a capsule can let eq14 exceed `exact`
// (docs/conventions.md): counted and recorded, not asserted.
TEST(CrossVal, ExactIsAtLeastEq14AndNearestCapsulesAreMeasured) {
  const int count = test::test_count(kDefaultInstances);
  std::vector<std::pair<const Backend*, std::unique_ptr<Solver>>> exact_backends;
  const Backend* closed_form = test::find_backend("closed-form");
  Ledger ledger;
  Spread point_gap, capsule_gap, nearest_excess;
  int capsule_instances = 0, nearest_exceeds = 0, skipped_penetrating = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer rnd("CrossVal.instances", static_cast<std::uint64_t>(k));
    Instance in = make_instance(rnd);
    if (!(in.min_clearance > 1e-9)) {  // penetration: exact is Infeasible by definition
      ++skipped_penetrating;
      continue;
    }
    std::unique_ptr<Solver> eq14 = prepared(*closed_form, in);
    in.assemble(CapsuleRule::Sound);
    const Solution sound = solve_with(*eq14, in, Formulation::Eq14);
    in.assemble(CapsuleRule::Nearest);
    const Solution nearest = solve_with(*eq14, in, Formulation::Eq14);
    const ExactDelta lib = solve_exact(in.kin, in.v_nom, in.tb, in.obstacles.data(), static_cast<int>(in.obstacles.size()));
    if (sound.status != Status::Optimal || lib.status != Status::Optimal) {
      ledger.fail(in, "eq14/sound " + std::string(to_string(sound.status)) + ", solve_exact " +
                          std::string(to_string(lib.status)) + " on a state with positive clearance");
      continue;
    }
    std::vector<std::pair<std::string, double>> exact = {{"solve_exact", lib.delta}};
    for (const Backend& b : test::backends()) {
      if (b.slow && k % kSlowStride != 0) continue;
      std::unique_ptr<Solver> s = prepared(b, in);
      if (!s->supports(Formulation::Exact, CapsuleRule::Sound)) continue;
      const Solution e = solve_with(*s, in, Formulation::Exact);
      if (e.status != Status::Optimal) {
        ledger.fail(in, std::string(b.name) + " exact: " + std::string(to_string(e.status)) + " (" + e.reason + ")");
        continue;
      }
      exact.emplace_back(std::string(b.name), e.delta);
    }
    for (const auto& [who, delta] : exact)
      if (!(delta >= sound.delta - 1e-9)) {
        std::ostringstream why;
        why << who << " exact δ = " << delta << " < eq14/sound δ = " << sound.delta;
        ledger.fail(in, why.str());
      }
    (in.has_capsule() ? capsule_gap : point_gap).add(lib.delta - sound.delta);
    if (in.has_capsule()) {
      ++capsule_instances;
      if (nearest.status == Status::Optimal && nearest.delta > lib.delta + 1e-9) {
        ++nearest_exceeds;
        nearest_excess.add(nearest.delta - lib.delta);
      }
    }
  }
  char line[512];
  std::snprintf(line, sizeof line,
                "exact - eq14: point obstacles %d instances, mean %.4f, worst %.4f; capsules (sound) %d instances, "
                "mean %.4f, worst %.4f; nearest capsules exceed exact in %d of %d instances (%.1f%%), by mean %.4f, "
                "worst %.4f; %d penetrating instances skipped",
                point_gap.count, point_gap.mean(), point_gap.worst, capsule_gap.count, capsule_gap.mean(),
                capsule_gap.worst, nearest_exceeds, capsule_instances,
                capsule_instances ? 100.0 * nearest_exceeds / capsule_instances : 0.0, nearest_excess.mean(),
                nearest_excess.worst, skipped_penetrating);
  std::printf("[ crossval ] %s\n", line);
  RecordProperty("nearest_exceeds_exact_count", nearest_exceeds);
  RecordProperty("nearest_capsule_instances", capsule_instances);
  RecordProperty("nearest_excess_mean", std::to_string(nearest_excess.mean()));
  RecordProperty("nearest_excess_worst", std::to_string(nearest_excess.worst));
  RecordProperty("summary", line);
  EXPECT_GT(point_gap.count, 0);
  EXPECT_GT(capsule_gap.count, 0);
  ledger.verdict("ExactIsAtLeastEq14AndNearestCapsulesAreMeasured", "lib", count);
}

// --- the instance mix ----------------------------------------------------------------------

// The suite is only as good as its instances: every robot, task space, obstacle kind and
// regime occurs, and the reference meets every outcome (δ = 1, 0 < δ < 1, δ = 0 at contact,
// infeasible, singular).
TEST(CrossVal, InstanceMixCoversEveryCase) {
  const int count = test::test_count(kDefaultInstances);
  std::map<std::string, int> seen;
  const Backend* closed_form = test::find_backend("closed-form");
  const Backend* ref = test::find_backend("glpk-simplex");
  if (ref == nullptr) ref = test::find_backend("native");
  for (int k = 0; k < count; ++k) {
    test::Randomizer rnd("CrossVal.instances", static_cast<std::uint64_t>(k));
    Instance in = make_instance(rnd);
    ++seen[name_of(in.kind)];
    ++seen[name_of(in.regime)];
    ++seen[in.task.position_only() ? "position" : "pose"];
    ++seen[in.has_capsule() ? "with capsules" : "points only"];
    ++seen[in.has_limits() ? "speed limits" : "no limits"];
    in.assemble(CapsuleRule::Nearest);
    std::unique_ptr<Solver> lp = prepared(*ref, in), one = prepared(*closed_form, in);
    const Solution s11 = solve_with(*lp, in, Formulation::Eq11);
    const Solution s12 = solve_with(*one, in, Formulation::Eq12);
    ++seen["eq11 " + std::string(to_string(s11.status))];
    ++seen["eq12 " + std::string(to_string(s12.status))];
    const Solution s14 = solve_with(*one, in, Formulation::Eq14);
    for (const auto& [f, s] : {std::pair<const char*, const Solution*>{"eq11", &s11}, {"eq14", &s14}})
      if (s->status == Status::Optimal)
        ++seen[std::string(f) + (s->delta == 1.0 ? " delta = 1" : s->delta > 0.0 ? " 0 < delta < 1" : " delta = 0")];
  }
  std::string summary;
  for (const auto& [what, n] : seen) summary += "  " + what + ": " + std::to_string(n) + "\n";
  std::printf("[ crossval ] instance mix over %d instances:\n%s", count, summary.c_str());
  RecordProperty("summary", summary);
  for (const char* what : {"irb140", "iiwa", "chain", "feasible", "pushed", "contact", "position", "pose",
                           "with capsules", "points only", "speed limits", "no limits", "eq11 optimal",
                           "eq11 infeasible", "eq12 optimal", "eq12 infeasible", "eq12 singular", "eq11 delta = 1",
                           "eq11 0 < delta < 1", "eq14 delta = 1", "eq14 0 < delta < 1", "eq14 delta = 0"})
    EXPECT_GT(seen[what], count / 100) << what;
}

// --- the soak: one pair at a time, 10⁶ states (long mode, not in CI) --------------------------

struct SoakCounts {
  long programs = 0, disagreements = 0, unsafe = 0, not_compared = 0;
};

// One state of the soak: `b` against glpk-simplex on f, both capsule rules. Counts the
// disagreements and the unsafe answers — any answer the independent check rejects
// (answer_defect: rows recomputed here violated, i.e. δ above the safe value, or a stop with
// δ ≠ 0) — and keeps each in the ledger.
// eq11 of the instance's `nearest` rows given as pairs, without stored rows.
Solution solve_from_pairs(Solver& solver, const Instance& in) {
  const int m = static_cast<int>(in.obstacles.size());
  PairStorage pairs(in.links() * m);
  const RowEvaluation e =
      assemble_pairs(in.kin, in.tb, ObstacleView(in.obstacles.data(), m), CapsuleRule::Nearest, pairs);
  EXPECT_FALSE(e.overflowed) << in.context;
  const ConstraintSet none;
  Problem pb = in.problem(Formulation::Eq11);
  pb.rows = &none;
  pb.paper_pairs = pairs.view(e.count, m);
  Solution out;
  out.qdot.setZero(in.robot.dof());
  solver.solve(pb, out);
  return out;
}

void soak_state(Instance& in, const Backend& b, const Backend& glpk, Formulation f, Ledger& ledger, SoakCounts& n) {
  std::unique_ptr<Solver> solver = prepared(b, in), reference = prepared(glpk, in);
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
    if (!solver->supports(f, rule) || !reference->supports(f, rule)) continue;
    in.assemble(rule);
    const std::string program = program_name(f, rule);
    const Solution s = solve_with(*solver, in, f);
    const Solution g = solve_with(*reference, in, f);
    ++n.programs;
    if (f == Formulation::Eq11 && rule == CapsuleRule::Nearest && b.name == "native") {
      // The cycle gives native these rows as pairs (Problem::paper_pairs): the same answer.
      const Solution p = solve_from_pairs(*solver, in);
      if (p.status != s.status || !(std::abs(p.delta - s.delta) <= 1e-12)) {
        ++n.disagreements;
        ledger.fail(in, "native eq11 from pairs: " + std::string(to_string(p.status)) + " δ = " +
                            std::to_string(p.delta) + ", from stored rows " + std::string(to_string(s.status)) +
                            " δ = " + std::to_string(s.delta));
      }
    }
    ledger.status(program, s.status);
    const std::string defect = answer_defect(in, f, s, solver->tolerance());
    if (!defect.empty()) {
      ++n.unsafe;
      ledger.fail(in, std::string(b.name) + " " + program + ": unsafe: " + defect);
    }
    const bool true_norm_vs_l1 = rule == CapsuleRule::Sound && in.has_capsule() && f != Formulation::Eq14 &&
                                 b.sound_model(f) != glpk.sound_model(f);
    const std::string why = true_norm_vs_l1 ? std::string("another norm model") : referee_defect(in, f, g, *reference);
    if (!why.empty()) {
      ++n.not_compared;
      ledger.reference_defect(program, why);
      continue;
    }
    const Verdict v = compare(s, g, *reference, in, f, b.delta_tolerance);
    const bool policy = f == Formulation::Eq11 && b.eq11_drops_singular_directions && in.singular_J();
    if (v == Verdict::Agree && s.status == Status::Optimal) ledger.agree(program, std::abs(s.delta - g.delta));
    if (v == Verdict::WithinShift) ledger.within_shift(program);
    if (v == Verdict::Disagree && policy) ledger.singular_policy(program);
    if (v == Verdict::Disagree && !policy) {
      ++n.disagreements;
      std::ostringstream got;
      got << b.name << " " << program << ": " << to_string(s.status) << " δ = " << s.delta << " (" << s.reason
          << "), glpk-simplex " << to_string(g.status) << " δ = " << g.delta << " at ‖q̇‖ = " << g.qdot.norm()
          << " rad/s";
      ledger.fail(in, got.str());
    }
  }
}

// One backend against glpk-simplex over the instances of AgreesWithGlpkSimplexOnStatusAndDelta
// (same stream: state k is that test's instance k), from PATHSAFE_TEST_FIRST. Disabled, so CI
// only lists it: scripts/soak.sh runs it with PATHSAFE_TEST_COUNT=1000000 and
// --gtest_also_run_disabled_tests, split into ranges.
void soak_against_glpk(const char* test_name, std::string_view backend, Formulation f) {
  const Backend* b = test::find_backend(backend);
  const Backend* glpk = test::find_backend("glpk-simplex");
  if (b == nullptr || glpk == nullptr) GTEST_SKIP() << backend << " or glpk-simplex is not in this build";
  const int count = test::test_count(kDefaultInstances), first = test::test_first();
  const auto start = std::chrono::steady_clock::now();
  Ledger ledger;
  SoakCounts n;
  for (int k = first; k < first + count; ++k) {
    test::Randomizer rnd("CrossVal.instances", static_cast<std::uint64_t>(k));
    Instance in = make_instance(rnd);
    soak_state(in, *b, *glpk, f, ledger, n);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  char line[320];
  std::snprintf(line, sizeof line,
                "%s %s vs glpk-simplex: %d states from %d, %ld programs, %ld disagreements, %ld unsafe answers, %ld not "
                "compared (reference failed or another norm model), %.1f s",
                std::string(to_string(f)).c_str(), std::string(backend).c_str(), count, first, n.programs,
                n.disagreements, n.unsafe, n.not_compared, seconds);
  std::printf("[ soak     ] %s\n%s", line, ledger.summary().c_str());
  ::testing::Test::RecordProperty("summary", line);
  ledger.verdict(test_name, backend, count);
}

// What the 10⁶-state soak found, pinned at its (seed, case) of the instance stream (the printed
// states do not reproduce them: their rounding moves the LP off the failing vertex). Native's
// primal phase met a direction along which δ rises by rounding only ("LP unbounded") at
// null-space motions of 10⁴ rad/s; stopped at a vertex of 10⁷ rad/s that no row check resolves
// where GLPK's has the same δ at 52 rad/s (2013/41145); and this test's own check judged a
// `nearest` row at three link points of its band, not its smallest (20130903/132944). The
// second run found native above all four other backends by 4e-5 in δ at a wrist near its
// singularity, bought with 5·10⁵ rad/s on joint 4 (20130903/360166): a rate of 10⁻¹⁰ per
// rad/s, below what its pivot test resolves, now settled as GLPK's tolerances settle it.
TEST(CrossVal, SoakFindingsAgreeWithGlpkSimplex) {
  const Backend* native = test::find_backend("native");
  const Backend* glpk = test::find_backend("glpk-simplex");
  if (native == nullptr || glpk == nullptr) GTEST_SKIP() << "native or glpk-simplex is not in this build";
  const std::pair<std::uint64_t, int> findings[] = {{20130903, 132944}, {20130903, 171426}, {20130903, 171876},
                                                    {20130903, 86411},  {2013, 41145},      {2013, 6731},
                                                    {2013, 68228},      {20130903, 360166}};
  Ledger ledger;
  SoakCounts n;
  for (const auto& [seed, k] : findings) {
    test::Randomizer rnd("CrossVal.instances", static_cast<std::uint64_t>(k), seed);
    Instance in = make_instance(rnd);
    soak_state(in, *native, *glpk, Formulation::Eq11, ledger, n);
    // Inside the cycle (which re-checks the rows itself), native finds the same answer.
    std::unique_ptr<Solver> solver = prepared(*native, in);
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      in.assemble(rule);
      const Solution alone = solve_with(*solver, in, Formulation::Eq11);
      Problem in_cycle = in.problem(Formulation::Eq11);
      in_cycle.rows_rechecked = true;
      Solution s;
      s.qdot.setZero(in.robot.dof());
      const allocation::Counts heap = allocation::count([&] { solver->solve(in_cycle, s); });  // a re-solve too
      EXPECT_EQ(heap.allocations(), 0) << in.context << " " << name_of(rule);
      EXPECT_EQ(s.status, alone.status) << in.context << " " << name_of(rule);
      EXPECT_EQ(s.delta, alone.delta) << in.context << " " << name_of(rule);
      EXPECT_EQ(answer_defect(in, Formulation::Eq11, s, solver->tolerance()), "") << in.context << " " << name_of(rule);
    }
  }
  EXPECT_EQ(n.programs, 16);
  ledger.verdict("SoakFindingsAgreeWithGlpkSimplex", "native", 8);
}

TEST(CrossValSoak, DISABLED_Eq14ClosedFormAgreesWithGlpkSimplex) {
  soak_against_glpk("Eq14ClosedFormAgreesWithGlpkSimplex", "closed-form", Formulation::Eq14);
}

TEST(CrossValSoak, DISABLED_Eq11NativeAgreesWithGlpkSimplex) {
  soak_against_glpk("Eq11NativeAgreesWithGlpkSimplex", "native", Formulation::Eq11);
}

}  // namespace
}  // namespace pathsafe
