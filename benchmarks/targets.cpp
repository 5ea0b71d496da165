#include "targets.hpp"

#include <algorithm>
#include <cstdio>

#include "statistics.hpp"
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

/// The speed-up of `fast` over `slow` on the solves alone (the same states; problems.hpp).
Target solve_speedup(const std::vector<SolveResult>& solves, const std::string& name, const std::string& robot,
                     TaskKind task, Formulation f, const std::string& fast, const std::string& slow, double required) {
  Target t;
  t.name = name;
  t.measured_as = "median(" + slow + " solve) / median(" + fast + " solve)";
  t.comparison = ">=";
  t.required = required;
  const SolveResult* a = find_solve(solves, robot, task, f, fast);
  const SolveResult* b = find_solve(solves, robot, task, f, slow);
  if (a == nullptr || b == nullptr || a->time.median <= 0.0) {
    t.detail = "not measured in this build";
    return t;
  }
  t.measured = b->time.median / a->time.median;
  t.pass = t.measured >= required;
  t.detail = format("solve %.2f us vs %.2f us", b->time.median, a->time.median);
  if (b->warm_share) t.detail += "; " + slow + format(" warm-started in %.0f%% of solves", 100.0 * *b->warm_share);
  return t;
}

/// A whole cycle against the kernel floor of the same robot and capsules.
Target floor_target(const std::vector<CaseResult>& results, const std::string& robot, TaskKind task, Formulation f,
                    const std::string& solver, double required) {
  Target t;
  t.name = solver + " " + std::string(to_string(f)) + " cycle vs kernel floor, " + robot + " " + to_string(task) + ", 15 capsules";
  t.measured_as = "median(" + solver + " " + std::string(to_string(f)) + " cycle) / median(kernel floor)";
  t.comparison = "<=";
  t.required = required;
  const CaseResult* c = find(results, robot, task, f, solver);
  if (c != nullptr && c->kernel_floor_us > 0.0) {
    t.measured = c->time.median / c->kernel_floor_us;
    t.pass = t.measured <= t.required;
    t.detail = format("%.2f us vs floor %.2f us", c->time.median, c->kernel_floor_us);
  } else {
    t.detail = "not measured in this build";
  }
  return t;
}

/// Cost linear in capsules: the power law fitted to the capsule sweep's medians from 16 up.
Target linearity_target(const std::vector<SweepSeries>& sweeps, const std::string& formulation,
                        const std::string& solver) {
  Target t;
  t.name = solver + " " + formulation + " cost against capsules (IRB 140), fitted exponent from 16 capsules up";
  t.measured_as = "b of median = c capsules^b over the capsule sweep's points >= 16";
  t.comparison = "<=";
  t.required = 1.1;
  for (const SweepSeries& s : sweeps) {
    if (s.kind != "capsules" || s.formulation != formulation || s.solver != solver) continue;
    std::vector<double> x, y;
    for (const SweepPoint& p : s.points) {
      if (p.size < 16) continue;
      x.push_back(p.size);
      y.push_back(p.time.median);
    }
    const std::optional<PowerLaw> fit = x.size() >= 2 ? fit_power_law(x, y) : std::nullopt;
    if (!fit) break;
    t.measured = fit->exponent;
    t.pass = t.measured <= t.required;
    t.detail = format("%d points, %.1f us at %.0f capsules", static_cast<int>(x.size()), y.back(), x.back());
    return t;
  }
  t.detail = "not measured in this run";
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

/// The real-time backends' p99 within 1% of the cycle budget (the rows' formulations; the exact
/// criterion's targets are its own).
Target budget_target(const std::vector<CaseResult>& results) {
  Target t;
  t.name = "closed-form and native p99 under 1% of the 4 ms budget (every eq14, eq12, eq11 case)";
  t.measured_as = "largest p99 / 4000 us, in %";
  t.comparison = "<";
  t.required = 1.0;
  std::string worst;
  for (const CaseResult& r : results) {
    if (r.spec.solver != "closed-form" && r.spec.solver != "native") continue;
    if (r.spec.formulation == Formulation::Exact || r.spec.criterion == Criterion::Exact) continue;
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

std::vector<Target> evaluate_targets(const std::vector<CaseResult>& results, const std::vector<SolveResult>& solves,
                                     const std::vector<SweepSeries>& sweeps) {
  std::vector<Target> out;
  out.push_back(floor_target(results, "irb140", TaskKind::Joint, Formulation::Eq14, "closed-form", 1.3));
  out.push_back(floor_target(results, "irb140", TaskKind::Pose, Formulation::Eq11, "native", 2.0));
  out.push_back(floor_target(results, "irb140", TaskKind::Position, Formulation::Eq11, "native", 2.0));
  out.push_back(floor_target(results, "iiwa14", TaskKind::Pose, Formulation::Eq11, "native", 2.0));
  out.push_back(floor_target(results, "irb140", TaskKind::Pose, Formulation::Eq12, "closed-form", 2.0));
  out.push_back(solve_speedup(solves, "native eq11 solve vs warm glpk-simplex solve, IRB 140 pose", "irb140",
                              TaskKind::Pose, Formulation::Eq11, "native", "glpk-simplex", 20.0));
  out.push_back(solve_speedup(solves, "native eq11 solve vs warm glpk-simplex solve, IRB 140 position", "irb140",
                              TaskKind::Position, Formulation::Eq11, "native", "glpk-simplex", 20.0));
  out.push_back(solve_speedup(solves, "native eq11 solve vs warm glpk-simplex solve, iiwa pose", "iiwa14",
                              TaskKind::Pose, Formulation::Eq11, "native", "glpk-simplex", 20.0));
  out.push_back(linearity_target(sweeps, "eq14", "closed-form"));
  out.push_back(linearity_target(sweeps, "eq11", "native"));
  out.push_back(allocation_target(results));
  out.push_back(budget_target(results));
  exact_targets(results, out);
  eq11_exact_targets(results, out);
  return out;
}

}  // namespace pathsafe::bench
