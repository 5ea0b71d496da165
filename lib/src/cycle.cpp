#include "pathsafe/cycle.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "pathsafe/eq12.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/link_obstacles.hpp"
#include "pathsafe/tolerances.hpp"

namespace pathsafe {

namespace {

bool finite(double x) noexcept { return std::isfinite(x); }

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument(field + ": " + what);
}

// Pieces the exact criterion in eq11 / eq12 may add to one per link–obstacle pair: within the
// native backend's link points (kMaxLinkPoints), since each split adds at most one.
constexpr int kRefinementPieces = 120;

// The fail-safe (docs/conventions.md) for values that bypassed validation: a NaN or Inf anywhere in the
// cycle's input is a stop, never a δ computed from it. O(n + obstacles), allocation-free.
bool input_is_finite(const CycleInput& in, bool task_based) noexcept {
  if (!in.q.allFinite()) return false;
  if (!task_based && !in.qdot_nom.allFinite()) return false;
  // x − x is 0 for a finite x and NaN otherwise: running sums over the obstacles, not a branch per
  // value, each obstacle one addition on them (not a chain of additions through every value).
  Vector3 zero = Vector3::Zero();
  double radius_zero = 0.0;
  bool negative = false;
  for (int o = 0; o < in.obstacle_count; ++o) {
    const Obstacle& ob = in.obstacles[o];
    zero += (ob.c0 - ob.c0) + (ob.c1 - ob.c1);
    radius_zero += ob.radius - ob.radius;
    negative |= ob.radius < 0.0;
    if (ob.has_velocity) zero += (ob.v0 - ob.v0) + (ob.v1 - ob.v1);
  }
  if (!(zero.sum() + radius_zero == 0.0) || negative) return false;
  if (!std::isfinite(in.obstacle_age) || in.obstacle_age < 0.0) return false;
  if (!std::isfinite(in.velocity_lag) || in.velocity_lag < 0.0) return false;
  if (task_based) {
    const Task& t = *in.task;
    if (!t.xdot.allFinite() || !t.K.allFinite() || t.xdot.size() != t.size() || t.K.size() != t.size()) return false;
    if (t.x_des && (!t.x_des->position.allFinite() || !t.x_des->orientation.coeffs().allFinite())) return false;
  }
  return true;
}

bool sizes_match(const CycleInput& in, int n, bool task_based, int max_obstacles) noexcept {
  return in.q.size() == n && (task_based || in.qdot_nom.size() == n) && in.obstacle_count >= 0 &&
         in.obstacle_count <= max_obstacles && (in.obstacle_count == 0 || in.obstacles != nullptr) &&
         (!task_based || in.task != nullptr);
}

/// The problem's model and obstacles; the formulation's own inputs are added by the caller.
Problem base_problem(const CycleOptions& options, const Robot& robot, const Kinematics& kin, const BrakingTimes& tb,
                     const ConstraintSet& rows, ObstacleView obstacles) noexcept {
  Problem problem;
  problem.obstacles = obstacles;
  problem.formulation = options.formulation;
  problem.capsule_rule = options.capsule_rule;
  problem.robot = &robot;
  problem.kin = &kin;
  problem.braking_times = &tb;
  problem.rows = &rows;
  problem.exact = options.exact;
  problem.rows_rechecked = true;  // accept() checks every answer
  return problem;
}

/// A stop until a backend says otherwise.
void reset(Solution& sol, int n) noexcept {
  sol.status = Status::Failed;
  sol.delta = 0.0;
  sol.binding_row = -1;
  sol.reason = "";
  sol.certificate = Certificate{};
  sol.qdot.setZero(n);
}

/// Finite, δ within kCycleDeltaSlack of [0, 1], q̇ of the robot's size.
bool well_formed(const Solution& sol, int n) noexcept {
  return std::isfinite(sol.delta) && !(sol.delta < -kCycleDeltaSlack) && !(sol.delta > 1.0 + kCycleDeltaSlack) &&
         sol.qdot.size() == n && sol.qdot.allFinite();
}

bool task_equality_holds(const TaskJacobian& J, const TaskVector& xdot, const TaskVector& feedback,
                         const Solution& sol) noexcept {
  const TaskVector target = sol.delta * xdot + feedback;
  return (J * sol.qdot - target).norm() <= kCycleEqualityTolerance * (1.0 + target.norm());
}

bool nominal_equality_holds(const JointVector& qdot_nom, const Solution& sol) noexcept {
  return (sol.qdot - sol.delta * qdot_nom).norm() <= kCycleEqualityTolerance * (1.0 + qdot_nom.norm());
}

// The URDF form: n + 1 finite rigid transforms (rotations orthonormal, det +1).
void validate_chain(const Robot& robot) {
  const std::vector<RigidTransform>& origin = robot.chain->origin;
  require(origin.size() == static_cast<size_t>(robot.dof()) + 1, "chain.origin",
          "must hold one transform per joint and one for the tip (" + std::to_string(robot.dof() + 1) + ")");
  for (size_t i = 0; i < origin.size(); ++i) {
    const std::string at = "chain.origin[" + std::to_string(i) + "]";
    require(origin[i].translation.allFinite(), at + ".translation", "must be finite");
    const Matrix3& R = origin[i].rotation;
    require(R.allFinite() && (R.transpose() * R - Matrix3::Identity()).norm() <= kRotationTolerance &&
                R.determinant() > 0.0,
            at + ".rotation", "must be a rotation matrix");
  }
}

// max(0, excess(0), …, excess(count − 1)), NaN if any excess is NaN (a violation). Four running
// maxima, so that the loop is not one chain of dependent compares.
template <class Excess>
double worst_excess(int count, const Excess& excess) noexcept {
  double worst[4] = {0.0, 0.0, 0.0, 0.0};
  bool nan = false;
  for (int k = 0; k < count; ++k) {
    const double e = excess(k);
    nan |= e != e;
    double& w = worst[k & 3];
    w = e > w ? e : w;
  }
  if (nan) return std::numeric_limits<double>::quiet_NaN();
  return std::max(std::max(worst[0], worst[1]), std::max(worst[2], worst[3]));
}

}  // namespace

void validate(const Robot& robot) {
  require(robot.dof() >= 1, "joints", "at least one joint is required");
  require(robot.dof() <= kMaxJoints, "joints", "at most " + std::to_string(kMaxJoints) + " joints are supported");
  for (int i = 0; i < robot.dof(); ++i) {
    const DhJoint& j = robot.joints[static_cast<size_t>(i)];
    const std::string at = "joints[" + std::to_string(i) + "].";
    require(finite(j.a), at + "a", "must be finite");
    require(finite(j.d), at + "d", "must be finite");
    require(finite(j.alpha), at + "alpha_deg", "must be finite");
    require(finite(j.theta_offset), at + "theta_offset_deg", "must be finite");
    require(finite(j.braking_time) && j.braking_time >= 0.0, at + "braking_time", "must be finite and ≥ 0");
    if (j.qdot_max) require(finite(*j.qdot_max) && *j.qdot_max > 0.0, at + "qdot_max_deg_s", "must be finite and > 0");
    if (j.q_min) require(finite(*j.q_min), at + "q_min_deg", "must be finite");
    if (j.q_max) require(finite(*j.q_max), at + "q_max_deg", "must be finite");
    if (j.q_min && j.q_max) require(*j.q_min <= *j.q_max, at + "q_min_deg", "must not exceed q_max_deg");
  }
  if (robot.tool) require(robot.tool->allFinite(), "tool.translation", "must be finite");
  if (robot.chain) {
    validate_chain(robot);
  } else {
    for (int i = 0; i < robot.dof(); ++i) {
      require(!robot.joints[static_cast<size_t>(i)].prismatic, "joints[" + std::to_string(i) + "]",
              "a prismatic joint needs the URDF form");
    }
  }
  if (!robot.link_radius.empty()) {
    require(robot.link_radius.size() == static_cast<size_t>(robot.link_count()), "link_radius",
            "must have " + std::to_string(robot.link_count()) + " values, one per link (tool included), or none");
    for (size_t k = 0; k < robot.link_radius.size(); ++k) {
      const double r = robot.link_radius[k];
      require(finite(r) && r >= 0.0, "link_radius[" + std::to_string(k) + "]", "must be finite and ≥ 0 [m]");
    }
  }
}

void validate(const CycleOptions& options) {
  require(finite(options.t_react) && options.t_react >= 0.0, "t_react", "must be finite and ≥ 0");
  require(finite(options.t_comm) && options.t_comm >= 0.0, "t_comm", "must be finite and ≥ 0");
  require(options.max_obstacles >= 0, "max_obstacles", "must be ≥ 0");
  require(finite(options.exact.tolerance) && options.exact.tolerance > 0.0 && options.exact.tolerance < 1.0,
          "exact_tolerance", "must be in (0, 1)");
  require(options.criterion == Criterion::Rows || needs_task(options.formulation), "criterion",
          "exact applies to eq11 and eq12 (for eq14 use the formulation exact)");
  validate(options.human_motion);
  require(options.exact.max_evaluations >= 1 && options.exact.max_evaluations <= kMaxExactEvaluations,
          "exact_budget", "must be in [1, " + std::to_string(kMaxExactEvaluations) + "]");
}

SafetyCycle::SafetyCycle(Robot robot, CycleOptions options, Solver& solver)
    : robot_(std::move(robot)), options_(options), solver_(&solver) {
  validate(robot_);
  validate(options_);
  if (!solver_->supports(options_.formulation, options_.capsule_rule)) {
    throw std::invalid_argument("solver: '" + std::string(solver_->name()) + "' does not support formulation '" +
                                std::string(to_string(options_.formulation)) + "'");
  }
  braking_times_ = pathsafe::braking_times(robot_, options_.t_react, options_.t_comm);
  int capacity = rows_needed(robot_.link_count(), options_.max_obstacles, options_.capsule_rule);
  if (options_.criterion == Criterion::Exact) {
    const int pairs = robot_.link_count() * options_.max_obstacles;
    refinement_ = std::make_unique<ExactRefinement>(pairs, pairs + kRefinementPieces);
    capacity = std::max(capacity, refinement_->max_rows());
  }
  rows_.reserve(capacity);
  stores_rows_ = !rows_on_a_line(options_.formulation, options_.capsule_rule) || refinement_ != nullptr ||
                 solver_->reads_rows(options_.formulation, options_.capsule_rule);
  if (options_.formulation == Formulation::Eq14) {
    line_rows_.resize(static_cast<size_t>(robot_.link_count() * options_.max_obstacles));  // one per pair
  }
  if (needs_task(options_.formulation) && !stores_rows_) line_rows_.resize(static_cast<size_t>(capacity));
  if (options_.formulation == Formulation::Eq11 && !stores_rows_) {
    pairs_ = PairStorage(robot_.link_count() * options_.max_obstacles);
  }
  if (options_.formulation == Formulation::Exact) {
    geometry_.resize(static_cast<size_t>(robot_.link_count() * options_.max_obstacles));
  }
  if (options_.human_motion.grows() || !robot_.link_radius.empty()) {
    seen_.resize(static_cast<size_t>(robot_.link_count() * options_.max_obstacles));
  } else if (!stores_rows_) {
    obstacles_.resize(static_cast<size_t>(options_.max_obstacles));
  }
  solver_->prepare(robot_, capacity);
  solution_.qdot = JointVector::Zero(robot_.dof());
}

SafetyCycle::SafetyCycle(SafetyCycle&&) noexcept = default;
SafetyCycle& SafetyCycle::operator=(SafetyCycle&&) noexcept = default;
SafetyCycle::~SafetyCycle() = default;

void SafetyCycle::stop(CycleOutput& out, Status status, const char* reason) const noexcept {
  out.status = status;
  out.delta = 0.0;
  out.qdot.setZero(robot_.dof());
  out.reason = reason;
}

double SafetyCycle::check_answer(const Problem& problem, const Solution& sol, double delta) noexcept {
  if (problem.line_rows.data != nullptr) {
    // eq14, eq12: the answer is q̇ = δ u + w (accept() commands exactly that), and every row on
    // that line is a δ ≤ b, evaluated once this cycle.
    const EvaluatedRow* rows = problem.line_rows.data;
    return worst_excess(problem.line_rows.count, [&](int k) noexcept { return delta * rows[k].a - rows[k].b; });
  }
  // Rows at the answer's own q̇ (for every formulation but `exact`, whose constraint is eq. 2):
  // from the pairs when the rows were kept as pairs (eq11 without its line), else stored.
  point_velocities(kin_, sol.qdot, v_check_);
  if (problem.paper_pairs.given()) return paper_excess(kin_, braking_times_, problem.paper_pairs, v_check_);
  if (problem.formulation == Formulation::Exact) {
    const ExactMargin m = exact_criterion_check(kin_, v_check_, braking_times_, problem.obstacles, kCycleExactSamples,
                                                problem.pair_geometry);
    return m.margin < -kCycleExactMargin ? -m.margin : 0.0;
  }
  // rows(): assembled now if they were only evaluated, so that an answer is never checked
  // against none.
  const ConstraintSet& rows = this->rows();
  return worst_excess(rows.size(), [&](int k) noexcept { return rows[k].lhs(v_check_) - rows[k].f; });
}

ObstacleView SafetyCycle::obstacles_seen(const CycleInput& in) noexcept {
  if (!options_.human_motion.grows()) return link_obstacles(robot_, in.obstacles, in.obstacle_count, seen_.data());
  for (int i = 1; i <= robot_.link_count(); ++i) {
    // Link i's capsule (link_obstacles.hpp) against the person, who moves while the data ages
    // and while link i stops (human_motion.hpp).
    const double time = braking_times_.link[i] + in.obstacle_age;
    Obstacle* seen = seen_.data() + static_cast<long>(i - 1) * in.obstacle_count;
    for (int o = 0; o < in.obstacle_count; ++o)
      seen[o] =
          grown(inflated(in.obstacles[o], robot_.radius_of_link(i)), time, options_.human_motion, in.velocity_lag);
  }
  return ObstacleView(seen_.data(), in.obstacle_count, in.obstacle_count);
}

// The re-check (tolerances.hpp, kCycle*) of solution_: anything outside it is a stop, never a δ.
void SafetyCycle::accept(const Problem& problem, const CycleInput& in, CycleOutput& out) noexcept {
  const int n = robot_.dof();
  if (solution_.status != Status::Optimal) {
    stop(out, solution_.status, *solution_.reason ? solution_.reason : "solver returned no solution");
    out.binding_row = solution_.binding_row;
    return;
  }
  if (!well_formed(solution_, n)) {
    stop(out, Status::Failed, "solver answer is not finite or δ is outside [0, 1]");
    return;
  }
  const double delta = std::min(1.0, std::max(0.0, solution_.delta));
  out.max_row_violation = check_answer(problem, solution_, delta);
  const bool equality_ok = needs_task(options_.formulation) ? task_equality_holds(J_, xdot_, feedback_, solution_)
                                                            : nominal_equality_holds(in.qdot_nom, solution_);
  if (!(out.max_row_violation <= solver_->tolerance())) {
    stop(out, Status::Failed, "solver answer violates the safety rows beyond its tolerance");
  } else if (!equality_ok) {
    stop(out, Status::Failed, "solver answer violates the task equality");
  } else {
    out.status = Status::Optimal;
    out.delta = delta;
    if (problem.line_rows.data == nullptr) {
      out.qdot = solution_.qdot;
    } else if (problem.line_w != nullptr) {  // what check_answer checked: δ u + w, or δ q̇_nom
      out.qdot = delta * *problem.line_u + *problem.line_w;
    } else {
      out.qdot = delta * in.qdot_nom;
    }
    out.binding_row = solution_.binding_row;
  }
}

// eq12's line q̇(δ) = δ u + w and its point velocities, when J is square and regular (eq11's
// line too: there the task equality leaves no other q̇).
void SafetyCycle::set_task_line() noexcept {
  line_regular_ = eq12_line(J_, xdot_, feedback_, u_, w_) == Status::Optimal;
  if (!line_regular_) return;
  point_velocities(kin_, u_, v_u_);
  point_velocities(kin_, w_, v_w_);
}

// This cycle's rows against `seen`: stored (rows_) when the backend reads them or eq12 has no
// line this cycle (J singular or not square), eq14's also evaluated at q̇_nom (line_rows_) for
// the solve and the re-check; else only evaluated on the formulation's line (eq14: δ q̇_nom;
// eq12, eq11: δ u + w from set_task_line), or, eq11 without its line, kept as pairs (pairs_);
// rows() then assembling them on request. Returns whether the workspace overflowed.
bool SafetyCycle::build_rows(const CycleInput& in, ObstacleView seen) noexcept {
  rows_pending_ = false;
  line_count_ = 0;
  pair_count_ = -1;
  const int capacity = static_cast<int>(line_rows_.size());
  if (options_.formulation == Formulation::Exact) {  // eq. (2) itself: no rows to assemble
    rows_.clear();
    rows_.clearance = min_clearance(kin_, seen, geometry_.data());
    return false;
  }
  const bool eq14 = options_.formulation == Formulation::Eq14;
  const bool as_pairs = !stores_rows_ && !eq14 && !line_regular_ && pairs_.capacity() > 0;
  if (stores_rows_ || !(eq14 || line_regular_ || as_pairs)) {
    const RowEvaluation e = assemble_rows(kin_, braking_times_, seen, options_.capsule_rule, rows_,
                                          eq14 ? RowValues{&v_nom_, line_rows_.data(), capacity} : RowValues{});
    line_count_ = e.count;
    return e.overflowed;
  }
  RowEvaluation e;
  if (as_pairs) {
    e = assemble_pairs(kin_, braking_times_, seen, options_.capsule_rule, pairs_);
    pair_count_ = e.count;
  } else {
    e = eq14 ? evaluate_rows(kin_, braking_times_, seen, options_.capsule_rule, v_nom_, line_rows_.data(), capacity)
             : evaluate_rows_on_line(kin_, braking_times_, seen, options_.capsule_rule, v_u_, v_w_,
                                     line_rows_.data(), capacity);
    line_count_ = e.count;
  }
  rows_.clear();
  rows_.clearance = e.clearance;
  if (seen.per_link()) {
    rows_obstacles_ = seen;  // seen_, kept until the next update
  } else {
    std::copy_n(in.obstacles, in.obstacle_count, obstacles_.begin());
    rows_obstacles_ = ObstacleView(obstacles_.data(), in.obstacle_count);
  }
  rows_pending_ = true;
  return e.overflowed;
}

const ConstraintSet& SafetyCycle::rows() const noexcept {
  if (rows_pending_) {
    assemble_rows(kin_, braking_times_, rows_obstacles_, options_.capsule_rule, rows_);
    rows_pending_ = false;
  }
  return rows_;
}

void SafetyCycle::update(const CycleInput& in, CycleOutput& out) noexcept {
  const auto start = std::chrono::steady_clock::now();
  out.binding_row = -1;
  out.binding_link = 0;
  out.binding_obstacle = -1;
  out.max_row_violation = 0.0;
  out.reason = "";
  out.certificate = Certificate{};
  const auto finish = [&] {
    out.cycle_time_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  };
  const int n = robot_.dof();
  const bool task_based = needs_task(options_.formulation);
  const char* invalid = !sizes_match(in, n, task_based, options_.max_obstacles) ? "input sizes do not match the model"
                        : !input_is_finite(in, task_based) ? "non-finite joint state, obstacle or task value"
                                                           : nullptr;
  if (invalid != nullptr) {
    stop(out, Status::InvalidInput, invalid);
    out.min_clearance = out.row_clearance = std::numeric_limits<double>::infinity();
    finish();
    return;
  }

  forward_kinematics(robot_, in.q, kin_);
  const ObstacleView seen = obstacles_seen(in);
  if (task_based) {
    const Task& task = *in.task;
    task_jacobian(kin_, task.position_only(), J_);
    xdot_ = task.xdot;
    feedback_ = task.K.cwiseProduct(task_error(task, kin_));
    if (!stores_rows_) set_task_line();
  } else {
    point_velocities(kin_, in.qdot_nom, v_nom_);
  }
  const bool overflowed = build_rows(in, seen);
  // The clearance to the person as sensed; the rows' own is to the grown obstacles.
  out.row_clearance = rows_.clearance.min_clearance;
  out.min_clearance = options_.human_motion.grows()
                          ? min_clearance(robot_, kin_, in.obstacles, in.obstacle_count).min_clearance
                          : out.row_clearance;
  if (overflowed) {  // cannot happen within max_obstacles; a stop if it ever does
    stop(out, Status::Failed, "constraint workspace overflowed");
    finish();
    return;
  }

  Problem problem = base_problem(options_, robot_, kin_, braking_times_, rows_, seen);
  if (task_based) {
    problem.J = &J_;
    problem.xdot = &xdot_;
    problem.feedback = &feedback_;
    if (!stores_rows_ && line_regular_) {
      problem.line_rows = EvaluatedRows{line_rows_.data(), line_count_};
      problem.line_u = &u_;
      problem.line_w = &w_;
    }
    if (pair_count_ >= 0) problem.paper_pairs = pairs_.view(pair_count_, seen.count());
  } else {
    problem.qdot_nom = &in.qdot_nom;
    problem.v_nom = &v_nom_;
    if (options_.formulation == Formulation::Exact) problem.pair_geometry = geometry_.data();
    if (options_.formulation == Formulation::Eq14) problem.line_rows = EvaluatedRows{line_rows_.data(), line_count_};
  }

  reset(solution_, n);
  if (refinement_) {
    refinement_->solve(problem, *solver_, options_.exact, rows_, solution_);  // rows_: the pieces' rows
  } else {
    solver_->solve(problem, solution_);
  }
  out.certificate = solution_.certificate;

  accept(problem, in, out);
  if (problem.line_rows.data != nullptr) {
    // The entries' rows increase with the entry (assembly order).
    const EvaluatedRow *first = problem.line_rows.data, *last = first + problem.line_rows.count;
    const EvaluatedRow* entry = std::lower_bound(
        first, last, out.binding_row, [](const EvaluatedRow& e, int row) noexcept { return e.row < row; });
    if (out.binding_row >= 0 && entry != last && entry->row == out.binding_row) {
      out.binding_link = entry->link;
      out.binding_obstacle = entry->obstacle;
    }
  } else if (problem.paper_pairs.given()) {
    if (out.binding_row >= 0 && out.binding_row < problem.paper_pairs.rows()) {
      out.binding_link = problem.paper_pairs.link(out.binding_row / 2);
      out.binding_obstacle = problem.paper_pairs.obstacle(out.binding_row / 2);
    }
  } else if (out.binding_row >= 0 && out.binding_row < rows().size()) {
    out.binding_link = rows_[out.binding_row].link;
    out.binding_obstacle = rows_[out.binding_row].obstacle;
  }
  finish();
}

}  // namespace pathsafe
