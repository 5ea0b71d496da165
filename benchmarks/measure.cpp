#include "measure.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <stdexcept>

#include "allocation_counter.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/geometry.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/solvers/registry.hpp"
#include "problems.hpp"

namespace pathsafe::bench {

namespace {

using Clock = std::chrono::steady_clock;

double micros(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::micro>(b - a).count(); }

CycleInput input_of(const State& s, int capsules, TaskKind task) {
  CycleInput in;
  in.q = s.q;
  in.qdot_nom = s.qdot_nom;
  in.obstacles = s.obstacles.data();
  in.obstacle_count = std::min<int>(capsules, static_cast<int>(s.obstacles.size()));
  in.task = task == TaskKind::Position ? &s.position_task : &s.pose_task;
  return in;
}

// Runs `body(state_index)` over the warm-up states, then times it over the following ones, each
// after an untimed `setup(state_index)`. `timed(k, µs)` receives each timed cycle.
template <class Setup, class Body, class Timed>
int run(const StateSequence& seq, const Budget& budget, Setup&& setup, Body&& body, Timed&& timed) {
  const int n = static_cast<int>(seq.states.size());
  const auto warm_start = Clock::now();
  int k = 0;
  while (k < std::min(budget.warmup, n - 1)) {
    setup(k);
    body(k++);
    if (micros(warm_start, Clock::now()) > 0.25e6 * budget.time_cap_s) break;
  }
  const int first = k;
  const auto start = Clock::now();
  for (int taken = 0; k < n && taken < budget.max_samples; ++k, ++taken) {
    setup(k);
    const auto t0 = Clock::now();
    body(k);
    const auto t1 = Clock::now();
    timed(k, micros(t0, t1));
    if (taken + 1 >= kMinSamples && micros(start, t1) > 1e6 * budget.time_cap_s) break;
  }
  return first;
}

// The kernel floor of state k (measure.hpp): FK, J_P q̇_nom and every link–obstacle distance.
class FloorWork {
 public:
  FloorWork(const StateSequence& seq, int capsules) : seq_(seq), capsules_(capsules) {}
  void operator()(int k) noexcept {
    const State& s = seq_.states[static_cast<size_t>(k)];
    const int m = std::min<int>(capsules_, static_cast<int>(s.obstacles.size()));
    forward_kinematics(seq_.robot, s.q, kin_);
    point_velocities(kin_, s.qdot_nom, v_);
    double acc = 0.0;
    for (int i = 1; i <= kin_.link_count(); ++i) {
      for (int o = 0; o < m; ++o) {
        const LinkObstacleGeometry g =
            link_obstacle_geometry(kin_.point[i - 1], kin_.point[i], s.obstacles[static_cast<size_t>(o)]);
        acc += g.clearance + g.r_obst.dot(v_[i]);
      }
    }
    sink_ = acc;
  }

 private:
  const StateSequence& seq_;
  int capsules_;
  Kinematics kin_;
  PointVelocities v_{};
  volatile double sink_ = 0.0;  // keeps the work observable
};

}  // namespace

const char* to_string(TaskKind t) noexcept {
  switch (t) {
    case TaskKind::Joint: return "joint";
    case TaskKind::Pose: return "pose";
    case TaskKind::Position: return "position";
  }
  return "joint";
}

bool measure_cycle(const StateSequence& seq, int capsules, const CaseSpec& spec, const Budget& budget,
                   CaseResult& out) {
  const std::unique_ptr<Solver> solver = make_solver(spec.solver);
  if (!solver || !solver->supports(spec.formulation, spec.capsule_rule) || seq.states.empty()) return false;
  CycleOptions options;
  options.formulation = spec.formulation;
  options.capsule_rule = spec.capsule_rule;
  options.criterion = spec.criterion;
  options.max_obstacles = std::max(capsules, 1);
  SafetyCycle cycle(seq.robot, options, *solver);

  // Inputs are built before timing: copying q into CycleInput is the caller's work.
  std::vector<CycleInput> inputs;
  inputs.reserve(seq.states.size());
  for (const State& s : seq.states) inputs.push_back(input_of(s, capsules, spec.task));

  CaseResult r;
  r.robot = seq.robot_label;
  r.dof = seq.robot.dof();
  r.task = spec.task;
  r.capsules = capsules;
  r.spec = spec;
  std::vector<double> times, evaluations;
  times.reserve(static_cast<size_t>(budget.max_samples));
  evaluations.reserve(static_cast<size_t>(budget.max_samples));
  r.deltas.reserve(static_cast<size_t>(budget.max_samples));
  long allocations = 0;
  CycleOutput output;
  output.qdot = JointVector::Zero(seq.robot.dof());
  long last_allocations = 0;
  const auto body = [&](int k) {
    begin_counting();
    cycle.update(inputs[static_cast<size_t>(k)], output);
    last_allocations = end_counting();
  };

  const auto timed = [&](int, double us) {
    times.push_back(us);
    allocations += last_allocations;
    r.deltas.push_back(output.status == Status::Optimal ? output.delta : 0.0);
    if (output.certificate.present) {
      evaluations.push_back(output.certificate.evaluations);
      r.budget_spent += output.certificate.budget_spent ? 1 : 0;
    }
    if (output.status == Status::Optimal) {
      ++r.optimal;
    } else if (r.first_stop == Status::Optimal) {
      r.first_stop = output.status;
    }
  };
  // The kernel floor on the same states, timed just before the cycles (a millisecond apart), so
  // that floor and cycle share the machine's moment: on a shared host its speed drifts by more
  // than the targets' margins between cases seconds apart. Each in its own loop, as in the loop.
  r.kernel_floor_us = measure_kernel_floor(seq, capsules, budget).median;
  r.first_state = run(seq, budget, [](int) {}, body, timed);
  r.state_times.reserve(seq.states.size());
  for (const State& s : seq.states) r.state_times.push_back(s.t);
  r.allocations_per_cycle = times.empty() ? 0.0 : static_cast<double>(allocations) / static_cast<double>(times.size());
  r.time = summarize(times);
  r.bound_evaluations = summarize(evaluations);
  out = std::move(r);
  return true;
}

bool measure_solve(const StateSequence& seq, int capsules, const CaseSpec& spec, const Budget& budget,
                   SolveResult& out) {
  const std::unique_ptr<Solver> solver = make_solver(spec.solver);
  if (!solver || !solver->supports(spec.formulation, spec.capsule_rule) || seq.states.empty()) return false;
  const TaskSpace space = spec.task == TaskKind::Position ? TaskSpace::Position : TaskSpace::Pose;
  const std::unique_ptr<PreparedSet> set = prepare_problems(seq, capsules, spec.formulation, space);
  solver->prepare(set->robot, set->max_rows);
  SolveResult r;
  r.robot = seq.robot_label;
  r.task = spec.task;
  r.capsules = capsules;
  r.spec = spec;
  Solution sol;
  std::vector<double> times;
  times.reserve(static_cast<size_t>(budget.max_samples));
  long allocations = 0, last_allocations = 0;
  int warm = 0;
  bool reports_warm = false;
  const auto body = [&](int k) {
    sol.status = Status::Failed;  // as SafetyCycle::update resets it
    sol.delta = 0.0;
    sol.binding_row = -1;
    sol.reason = "";
    sol.qdot.setZero(set->robot.dof());
    begin_counting();
    solver->solve(set->items[static_cast<size_t>(k)]->problem, sol);
    last_allocations = end_counting();
  };
  const auto timed = [&](int, double us) {
    times.push_back(us);
    allocations += last_allocations;
    if (sol.status == Status::Optimal) ++r.optimal;
    if (const std::optional<bool> w = last_solve_warm_started(*solver)) {
      reports_warm = true;
      warm += *w ? 1 : 0;
    }
  };
  // Each problem's kinematics and rows are written again just before its solve, as the cycle's
  // assembly writes them: the solve finds them in cache, whatever the number of states.
  const auto setup = [&](int k) {
    refresh_problem(*set, seq.states[static_cast<size_t>(k)], capsules, space, *set->items[static_cast<size_t>(k)]);
  };
  run(seq, budget, setup, body, timed);
  r.allocations_per_cycle = times.empty() ? 0.0 : static_cast<double>(allocations) / static_cast<double>(times.size());
  if (reports_warm && !times.empty()) r.warm_share = static_cast<double>(warm) / static_cast<double>(times.size());
  r.time = summarize(times);
  out = std::move(r);
  return true;
}

Summary measure_kernel_floor(const StateSequence& seq, int capsules, const Budget& budget) {
  FloorWork floor(seq, capsules);
  std::vector<double> times;
  times.reserve(static_cast<size_t>(budget.max_samples));
  run(seq, budget, [](int) {}, [&](int k) { floor(k); }, [&](int, double us) { times.push_back(us); });
  return summarize(times);
}

}  // namespace pathsafe::bench
