#include "pathsafe/cycle.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "pathsafe/exact_criterion.hpp"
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
  for (int o = 0; o < in.obstacle_count; ++o) {
    const Obstacle& ob = in.obstacles[o];
    if (!ob.c0.allFinite() || !ob.c1.allFinite() || !std::isfinite(ob.radius) || ob.radius < 0.0) return false;
  }
  if (task_based) {
    const Task& t = *in.task;
    if (!t.xdot.allFinite() || !t.K.allFinite() || t.xdot.size() != t.size() || t.K.size() != t.size()) return false;
    if (t.x_des && (!t.x_des->position.allFinite() || !t.x_des->orientation.coeffs().allFinite())) return false;
  }
  return true;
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
}

void validate(const CycleOptions& options) {
  require(finite(options.t_react) && options.t_react >= 0.0, "t_react", "must be finite and ≥ 0");
  require(finite(options.t_comm) && options.t_comm >= 0.0, "t_comm", "must be finite and ≥ 0");
  require(options.max_obstacles >= 0, "max_obstacles", "must be ≥ 0");
  require(finite(options.exact.tolerance) && options.exact.tolerance > 0.0 && options.exact.tolerance < 1.0,
          "exact_tolerance", "must be in (0, 1)");
  require(options.criterion == Criterion::Rows || needs_task(options.formulation), "criterion",
          "exact applies to eq11 and eq12 (for eq14 use the formulation exact)");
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

double SafetyCycle::check_answer(const Problem& problem, const Solution& sol) noexcept {
  // Rows at the answer's own q̇ (for every formulation but `exact`, whose constraint is eq. 2).
  point_velocities(kin_, sol.qdot, v_check_);
  if (problem.formulation == Formulation::Exact) {
    const ExactMargin m = exact_criterion_check(kin_, v_check_, braking_times_, problem.obstacles,
                                                problem.obstacle_count, kCycleExactSamples);
    return m.margin < -kCycleExactMargin ? -m.margin : 0.0;
  }
  double worst = 0.0;
  for (const ConstraintRow& row : rows_) {
    const double excess = row.lhs(v_check_) - row.f;
    if (!(excess <= worst)) worst = excess;  // NaN propagates as a violation
  }
  return worst;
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
  if (in.q.size() != n || (!task_based && in.qdot_nom.size() != n) || in.obstacle_count < 0 ||
      in.obstacle_count > options_.max_obstacles || (in.obstacle_count > 0 && in.obstacles == nullptr) ||
      (task_based && in.task == nullptr)) {
    stop(out, Status::InvalidInput, "input sizes do not match the model");
    out.min_clearance = std::numeric_limits<double>::infinity();
    finish();
    return;
  }

  if (!input_is_finite(in, task_based)) {
    stop(out, Status::InvalidInput, "non-finite joint state, obstacle or task value");
    out.min_clearance = std::numeric_limits<double>::infinity();
    finish();
    return;
  }

  forward_kinematics(robot_, in.q, kin_);
  assemble_rows(kin_, braking_times_, in.obstacles, in.obstacle_count, options_.capsule_rule, rows_);
  out.min_clearance = rows_.clearance.min_clearance;
  if (rows_.overflowed()) {  // cannot happen within max_obstacles; a stop if it ever does
    stop(out, Status::Failed, "constraint workspace overflowed");
    finish();
    return;
  }

  Problem problem;
  problem.formulation = options_.formulation;
  problem.capsule_rule = options_.capsule_rule;
  problem.robot = &robot_;
  problem.kin = &kin_;
  problem.braking_times = &braking_times_;
  problem.rows = &rows_;
  problem.obstacles = in.obstacles;
  problem.obstacle_count = in.obstacle_count;
  problem.exact = options_.exact;
  if (task_based) {
    const Task& task = *in.task;
    task_jacobian(kin_, task.position_only(), J_);
    xdot_ = task.xdot;
    feedback_ = task.K.cwiseProduct(task_error(task, kin_));
    problem.J = &J_;
    problem.xdot = &xdot_;
    problem.feedback = &feedback_;
  } else {
    point_velocities(kin_, in.qdot_nom, v_nom_);
    problem.qdot_nom = &in.qdot_nom;
    problem.v_nom = &v_nom_;
  }

  solution_.status = Status::Failed;
  solution_.delta = 0.0;
  solution_.binding_row = -1;
  solution_.reason = "";
  solution_.certificate = Certificate{};
  solution_.qdot.setZero(n);
  if (refinement_) {
    refinement_->solve(problem, *solver_, options_.exact, rows_, solution_);  // rows_: the pieces' rows
  } else {
    solver_->solve(problem, solution_);
  }
  out.certificate = solution_.certificate;

  if (solution_.status != Status::Optimal) {
    stop(out, solution_.status, *solution_.reason ? solution_.reason : "solver returned no solution");
    out.binding_row = solution_.binding_row;
  } else if (!std::isfinite(solution_.delta) || solution_.delta < -kCycleDeltaSlack ||
             solution_.delta > 1.0 + kCycleDeltaSlack || solution_.qdot.size() != n || !solution_.qdot.allFinite()) {
    stop(out, Status::Failed, "solver answer is not finite or δ is outside [0, 1]");
  } else {
    const double violation = check_answer(problem, solution_);
    out.max_row_violation = violation;
    bool equality_ok = true;
    if (task_based) {
      const TaskVector target = solution_.delta * xdot_ + feedback_;
      equality_ok = (J_ * solution_.qdot - target).norm() <= kCycleEqualityTolerance * (1.0 + target.norm());
    } else {
      equality_ok = (solution_.qdot - solution_.delta * in.qdot_nom).norm() <=
                    kCycleEqualityTolerance * (1.0 + in.qdot_nom.norm());
    }
    if (!(violation <= solver_->tolerance())) {
      stop(out, Status::Failed, "solver answer violates the safety rows beyond its tolerance");
    } else if (!equality_ok) {
      stop(out, Status::Failed, "solver answer violates the task equality");
    } else {
      out.status = Status::Optimal;
      out.delta = std::min(1.0, std::max(0.0, solution_.delta));
      out.qdot = solution_.qdot;
      out.binding_row = solution_.binding_row;
    }
  }
  if (out.binding_row >= 0 && out.binding_row < rows_.size()) {
    out.binding_link = rows_[out.binding_row].link;
    out.binding_obstacle = rows_[out.binding_row].obstacle;
  }
  finish();
}

}  // namespace pathsafe
