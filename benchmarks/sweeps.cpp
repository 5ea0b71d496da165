#include "sweeps.hpp"

namespace pathsafe::bench {

namespace {

TaskKind task_for(Formulation f) { return needs_task(f) ? TaskKind::Pose : TaskKind::Joint; }

void finish(SweepSeries& s) {
  std::vector<double> x, y;
  for (const SweepPoint& p : s.points) {
    x.push_back(p.size);
    y.push_back(p.time.median);
    if (!s.first_over_budget && p.time.p99 > kBudgetUs) s.first_over_budget = p.size;
    if (!s.first_over_budget_median && p.time.median > kBudgetUs) s.first_over_budget_median = p.size;
  }
  s.fit = fit_power_law(x, y);
  if (s.fit) s.fitted_size_at_budget = s.fit->size_at(kBudgetUs);
}

// One point per size: `sequence_at(i)` gives the states and `capsules_at(i)` the obstacle count.
template <class SequenceAt>
std::vector<SweepSeries> sweep(const std::string& kind, const std::vector<int>& sizes, SequenceAt&& sequence_at,
                               const SweepPlan& plan) {
  std::vector<SweepSeries> out;
  SweepSeries floor;
  floor.kind = kind;
  floor.formulation = "-";
  floor.solver = "kernel-floor";
  floor.task = "joint";
  for (size_t i = 0; i < sizes.size(); ++i) {
    const StateSequence& seq = sequence_at(i);
    SweepPoint p;
    p.size = sizes[i];
    p.time = measure_kernel_floor(seq, seq.capsules(), plan.budget);
    floor.points.push_back(p);
  }
  finish(floor);
  out.push_back(std::move(floor));

  for (Formulation f : plan.formulations) {
    for (const std::string& solver : plan.solvers) {
      SweepSeries s;
      s.kind = kind;
      s.formulation = std::string(to_string(f));
      s.solver = solver;
      s.task = to_string(task_for(f));
      for (size_t i = 0; i < sizes.size(); ++i) {
        const StateSequence& seq = sequence_at(i);
        if (f == Formulation::Eq12 && seq.robot.dof() != 6) continue;  // J must be square
        CaseResult r;
        if (!measure_cycle(seq, seq.capsules(), CaseSpec{f, CapsuleRule::Nearest, solver, task_for(f)}, plan.budget, r))
          break;
        s.points.push_back(SweepPoint{sizes[i], r.time, r.allocations_per_cycle, r.optimal});
        if (r.time.median > kAbandonFactor * kBudgetUs) {
          if (i + 1 < sizes.size()) s.stopped_after = sizes[i];
          break;
        }
      }
      if (s.points.empty()) continue;
      finish(s);
      out.push_back(std::move(s));
    }
  }
  return out;
}

}  // namespace

std::vector<SweepSeries> capsule_sweep(const StateSequence& base, const SweepPlan& plan) {
  const int states = plan.budget.warmup + plan.budget.max_samples;
  std::vector<StateSequence> crowds;
  crowds.reserve(plan.capsules.size());
  for (int c : plan.capsules) crowds.push_back(crowd_sequence(base, c, states));
  return sweep("capsules", plan.capsules, [&](size_t i) -> const StateSequence& { return crowds[i]; }, plan);
}

std::vector<SweepSeries> dof_sweep(const std::vector<const StateSequence*>& sequences, const SweepPlan& plan) {
  std::vector<int> sizes;
  for (const StateSequence* s : sequences) sizes.push_back(s->robot.dof());
  return sweep("dof", sizes, [&](size_t i) -> const StateSequence& { return *sequences[i]; }, plan);
}

}  // namespace pathsafe::bench
