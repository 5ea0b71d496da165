#include "targets.hpp"

#include <algorithm>
#include <cstdio>

#include "sweeps.hpp"

namespace pathsafe::bench {

namespace {

const CaseResult* find(const std::vector<CaseResult>& results, const std::string& robot, TaskKind task, Formulation f,
                       const std::string& solver) {
  for (const CaseResult& r : results)
    if (r.robot == robot && r.task == task && r.spec.formulation == f && r.spec.solver == solver &&
        r.spec.capsule_rule == CapsuleRule::Nearest && r.spec.criterion == Criterion::Rows &&
        r.capsules == kOperatorCapsules)
      return &r;
  return nullptr;
}

template <class... Args>
std::string format(const char* fmt, Args... args) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

std::string label(const CaseResult& r) {
  return r.spec.solver + " " + std::string(to_string(r.spec.formulation)) + " " + r.robot + " " + to_string(r.task);
}

const SolveResult* find_solve(const std::vector<SolveResult>& solves, const std::string& robot, TaskKind task,
                              Formulation f, const std::string& solver) {
  for (const SolveResult& r : solves)
    if (r.robot == robot && r.task == task && r.spec.formulation == f && r.spec.solver == solver) return &r;
  return nullptr;
}

Target speedup(const std::vector<CaseResult>& results, const std::vector<SolveResult>& solves, const std::string& name, const std::string& robot, TaskKind task,
               Formulation f, const std::string& fast, const std::string& slow, double required) {
  Target t;
  t.name = name;
  t.measured_as = "median(" + slow + ") / median(" + fast + ")";
  t.comparison = ">=";
  t.required = required;
  const CaseResult* a = find(results, robot, task, f, fast);
  const CaseResult* b = find(results, robot, task, f, slow);
  if (a == nullptr || b == nullptr || a->time.median <= 0.0) {
    t.detail = "not measured in this build";
    return t;
  }
  t.measured = b->time.median / a->time.median;
  t.pass = t.measured >= required;
  t.detail = format("cycle %.2f us vs %.2f us", b->time.median, a->time.median);
  const SolveResult* sa = find_solve(solves, robot, task, f, fast);
  const SolveResult* sb = find_solve(solves, robot, task, f, slow);
  if (sa != nullptr && sb != nullptr && sa->time.median > 0.0) {
    t.solve_only_ratio = sb->time.median / sa->time.median;
    t.detail += format("; solve only %.2f us vs %.2f us", sb->time.median, sa->time.median);
    if (sb->warm_share) t.detail += "; " + slow + format(" warm-started in %.0f%% of solves", 100.0 * *sb->warm_share);
  }
  return t;
}

/// The closed-form eq14 cycle against the kernel floor.
Target floor_target(const std::vector<CaseResult>& results) {
  Target t;
  t.name = "closed-form eq14 cycle vs kernel floor, IRB 140, 15 capsules";
  t.measured_as = "median(closed-form eq14 cycle) / median(kernel floor)";
  t.comparison = "<=";
  t.required = 3.0;
  t.aim = 1.5;
  const CaseResult* c = find(results, "irb140", TaskKind::Joint, Formulation::Eq14, "closed-form");
  if (c != nullptr && c->kernel_floor_us > 0.0) {
    t.measured = c->time.median / c->kernel_floor_us;
    t.pass = t.measured <= t.required;
    t.detail = format("%.2f us vs floor %.2f us", c->time.median, c->kernel_floor_us);
  } else {
    t.detail = "not measured";
  }
  return t;
}

/// The certified exact law (native): median and p99 against the kernel floor.
void exact_targets(const std::vector<CaseResult>& results, std::vector<Target>& out) {
  for (const char* robot : {"irb140", "iiwa14"}) {
    const CaseResult* c = find(results, robot, TaskKind::Joint, Formulation::Exact, "native");
    for (bool p99 : {false, true}) {
      Target t;
      t.name = std::string("certified exact cycle ") + (p99 ? "p99" : "median") + " vs kernel floor, " + robot +
               ", 15 capsules";
      t.measured_as = std::string(p99 ? "p99" : "median") + "(native exact cycle) / median(kernel floor)";
      t.comparison = "<=";
      t.required = p99 ? 20.0 : 3.0;
      if (c != nullptr && c->kernel_floor_us > 0.0) {
        t.measured = (p99 ? c->time.p99 : c->time.median) / c->kernel_floor_us;
        t.pass = t.measured <= t.required;
        t.detail = format("%.2f us vs floor %.2f us; bound evaluations median %.0f, p99 %.0f, max %.0f",
                          p99 ? c->time.p99 : c->time.median, c->kernel_floor_us, c->bound_evaluations.median,
                          c->bound_evaluations.p99, c->bound_evaluations.max);
      } else {
        t.detail = "not measured in this build";
      }
      out.push_back(t);
    }
  }
}

/// eq11 under the exact criterion (native) against the kernel floor.
void eq11_exact_targets(const std::vector<CaseResult>& results, std::vector<Target>& out) {
  for (const auto& [robot, task] : {std::pair{"irb140", TaskKind::Position}, std::pair{"iiwa14", TaskKind::Pose}}) {
    Target t;
    t.name = std::string("eq11 under the exact criterion (native) vs kernel floor, ") + robot + " " + to_string(task);
    t.measured_as = "median(native eq11-exact cycle) / median(kernel floor)";
    t.comparison = "<=";
    t.required = 5.0;
    const CaseResult* c = nullptr;
    for (const CaseResult& r : results)
      if (r.robot == robot && r.task == task && r.spec.formulation == Formulation::Eq11 &&
          r.spec.criterion == Criterion::Exact && r.spec.solver == "native")
        c = &r;
    if (c != nullptr && c->kernel_floor_us > 0.0) {
      t.measured = c->time.median / c->kernel_floor_us;
      t.pass = t.measured <= t.required;
      t.detail = format("%.2f us vs floor %.2f us; solves per cycle median %.0f, p99 %.0f", c->time.median,
                        c->kernel_floor_us, c->bound_evaluations.median, c->bound_evaluations.p99);
    } else {
      t.detail = "not measured in this build";
    }
    out.push_back(t);
  }
}

/// No heap allocation per cycle in closed-form and native.
Target allocation_target(const std::vector<CaseResult>& results) {
  Target t;
  t.name = "heap allocations per cycle, closed-form and native (every case)";
  t.measured_as = "largest allocations_per_cycle over those cases";
  t.comparison = "==";
  t.required = 0.0;
  int cases = 0;
  std::string worst;
  for (const CaseResult& r : results) {
    if (r.spec.solver != "closed-form" && r.spec.solver != "native") continue;
    if (cases++ == 0 || r.allocations_per_cycle > t.measured) {
      t.measured = r.allocations_per_cycle;
      worst = label(r);
    }
  }
  if (cases > 0) {
    t.pass = t.measured == 0.0;
    t.detail = std::to_string(cases) + " cases" + (t.measured > 0.0 ? "; worst: " + worst : "");
  }
  return t;
}

/// closed-form's p99 within 1% of the cycle budget.
Target closed_form_budget_target(const std::vector<CaseResult>& results) {
  Target t;
  t.name = "closed-form p99 under 1% of the 4 ms budget (every closed-form case)";
  t.measured_as = "largest closed-form p99 / 4000 us, in %";
  t.comparison = "<";
  t.required = 1.0;
  std::string worst;
  for (const CaseResult& r : results) {
    if (r.spec.solver != "closed-form") continue;
    const double share = 100.0 * r.time.p99 / kBudgetUs;
    if (worst.empty() || share > t.measured) {
      t.measured = share;
      worst = label(r) + format(": p99 %.2f us (%d samples)", r.time.p99, r.time.samples);
    }
  }
  if (!worst.empty()) {
    t.pass = t.measured < t.required;
    t.detail = "worst " + worst;
  }
  return t;
}

}  // namespace

std::vector<Target> evaluate_targets(const std::vector<CaseResult>& results, const std::vector<SolveResult>& solves) {
  std::vector<Target> out;
  out.push_back(speedup(results, solves, "native eq11 vs glpk-simplex, IRB 140 pose task", "irb140", TaskKind::Pose,
                        Formulation::Eq11, "native", "glpk-simplex", 20.0));
  out.push_back(speedup(results, solves, "native eq11 vs glpk-simplex, iiwa 7-DOF pose task", "iiwa14", TaskKind::Pose,
                        Formulation::Eq11, "native", "glpk-simplex", 20.0));
  out.push_back(speedup(results, solves, "native eq11 vs glpk-simplex, IRB 140 position task", "irb140", TaskKind::Position,
                        Formulation::Eq11, "native", "glpk-simplex", 20.0));
  out.push_back(speedup(results, solves, "closed-form eq14 vs glpk-simplex eq14, IRB 140", "irb140", TaskKind::Joint,
                        Formulation::Eq14, "closed-form", "glpk-simplex", 100.0));

  out.push_back(floor_target(results));
  exact_targets(results, out);
  eq11_exact_targets(results, out);
  out.push_back(allocation_target(results));
  out.push_back(closed_form_budget_target(results));
  return out;
}

}  // namespace pathsafe::bench
