#include "report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "allocation_counter.hpp"
#include "pathsafe/config.hpp"

namespace pathsafe::bench {

namespace {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// Times: three significant figures or so, whatever the magnitude.
std::string micros(double us) { return us >= 1000.0 ? fixed(us, 0) : us >= 10.0 ? fixed(us, 1) : fixed(us, 2); }

std::string pad(std::string s, size_t width, bool right = false) {
  if (s.size() >= width) return s + " ";
  const std::string fill(width - s.size(), ' ');
  return (right ? fill + s : s + fill) + " ";
}

std::string rule_name(CapsuleRule r) { return r == CapsuleRule::Sound ? "sound" : "nearest"; }

template <class T>
nlohmann::json optional_json(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

const CaseResult* reference_case(const std::vector<CaseResult>& results, const CaseResult& r) {
  for (const CaseResult& c : results)
    if (c.spec.solver == "glpk-simplex" && c.robot == r.robot && c.task == r.task && c.capsules == r.capsules &&
        c.spec.formulation == r.spec.formulation && c.spec.capsule_rule == r.spec.capsule_rule &&
        c.spec.criterion == r.spec.criterion)
      return &c;
  return nullptr;
}

std::optional<DeltaDifference> max_delta_difference(const CaseResult& a, const CaseResult& ref) {
  const int lo = std::max(a.first_state, ref.first_state);
  const int hi = std::min(a.first_state + static_cast<int>(a.deltas.size()), ref.first_state + static_cast<int>(ref.deltas.size()));
  if (hi <= lo) return std::nullopt;
  DeltaDifference worst;
  worst.state = lo;
  for (int k = lo; k < hi; ++k) {
    const double da = a.deltas[static_cast<size_t>(k - a.first_state)];
    const double dr = ref.deltas[static_cast<size_t>(k - ref.first_state)];
    if (k == lo || std::abs(da - dr) > worst.max_abs) worst = DeltaDifference{std::abs(da - dr), k, da, dr};
  }
  return worst;
}

void print_machine(std::ostream& out, const Run& run) {
  out << "pathsafe-bench " << PATHSAFE_VERSION_STRING << " (" << run.mode << ")\n"
      << "machine: " << run.machine.cpu_model << ", " << run.machine.logical_cpus << " logical CPUs, load average "
      << run.machine.load_average << " at start\n"
      << "build: " << run.machine.compiler << ", " << run.machine.build_type
      << (counts_malloc() ? ", allocations counted at operator new and malloc" : ", allocations counted at operator new only")
      << "\n"
      << "per case: " << run.main_budget.warmup << " warm-up cycles, then up to " << run.main_budget.max_samples
      << " timed cycles or " << run.main_budget.time_cap_s << " s; times in us per whole cycle; budget 4000 us\n\n";
}

void print_results(std::ostream& out, const std::vector<CaseResult>& results) {
  out << pad("robot", 8) << pad("task", 9) << pad("caps", 4, true) << pad("form", 11) << pad("solver", 13)
      << pad("median", 8, true) << pad("p99", 8, true) << pad("max", 8, true) << pad("p99/4ms", 8, true)
      << pad("allocs", 7, true) << pad("optimal", 8, true) << pad("n", 5, true) << pad("vs glpk", 8, true)
      << "\n";
  for (const CaseResult& r : results) {
    std::string diff = "-";
    if (const CaseResult* ref = reference_case(results, r); ref != nullptr && ref != &r) {
      if (const auto d = max_delta_difference(r, *ref)) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.1e", d->max_abs);
        diff = buf;
      }
    }
    const double optimal = r.time.samples > 0 ? 100.0 * r.optimal / r.time.samples : 0.0;
    out << pad(r.robot, 8) << pad(to_string(r.task), 9) << pad(std::to_string(r.capsules), 4, true)
        << pad(r.spec.label(), 11) << pad(r.spec.solver, 13)
        << pad(micros(r.time.median), 8, true) << pad(micros(r.time.p99), 8, true) << pad(micros(r.time.max), 8, true)
        << pad(fixed(100.0 * r.time.p99 / kBudgetUs, 2) + "%", 8, true) << pad(fixed(r.allocations_per_cycle, 1), 7, true)
        << pad(fixed(optimal, 0) + "%", 8, true) << pad(std::to_string(r.time.samples), 5, true) << pad(diff, 8, true)
        << "\n";
  }
  for (const CaseResult& r : results) {
    if (r.bound_evaluations.samples == 0) continue;
    out << "  certified " << r.spec.label() << " " << r.spec.solver << " " << r.robot << ", "
        << r.capsules << " capsules: bound evaluations per cycle median " << fixed(r.bound_evaluations.median, 0)
        << ", p99 " << fixed(r.bound_evaluations.p99, 0) << ", max " << fixed(r.bound_evaluations.max, 0) << "; "
        << r.budget_spent << " of " << r.bound_evaluations.samples << " cycles ended by the budget\n";
  }
}

void print_solves(std::ostream& out, const std::vector<SolveResult>& solves) {
  if (solves.empty()) return;
  out << "\nsolve only (the backend's solve() on the cycle's prepared problems; same states)\n";
  out << pad("robot", 8) << pad("task", 9) << pad("caps", 4, true) << pad("form", 5) << pad("solver", 13)
      << pad("median", 8, true) << pad("p99", 8, true) << pad("max", 8, true) << pad("allocs", 7, true)
      << pad("optimal", 8, true) << pad("warm", 6, true) << "\n";
  for (const SolveResult& r : solves) {
    const double optimal = r.time.samples > 0 ? 100.0 * r.optimal / r.time.samples : 0.0;
    out << pad(r.robot, 8) << pad(to_string(r.task), 9) << pad(std::to_string(r.capsules), 4, true)
        << pad(std::string(to_string(r.spec.formulation)), 5) << pad(r.spec.solver, 13)
        << pad(micros(r.time.median), 8, true) << pad(micros(r.time.p99), 8, true) << pad(micros(r.time.max), 8, true)
        << pad(fixed(r.allocations_per_cycle, 1), 7, true) << pad(fixed(optimal, 0) + "%", 8, true)
        << pad(r.warm_share ? fixed(100.0 * *r.warm_share, 0) + "%" : std::string("-"), 6, true) << "\n";
  }
}

void print_sweeps(std::ostream& out, const std::vector<SweepSeries>& sweeps) {
  std::string kind;
  for (const SweepSeries& s : sweeps) {
    if (s.kind != kind) {
      kind = s.kind;
      out << "\nsweep over " << kind << " (median us per cycle; 4 ms budget)\n";
    }
    out << "  " << pad(s.formulation, 5) << pad(s.solver, 13);
    for (const SweepPoint& p : s.points) out << s.kind.substr(0, 1) << p.size << "=" << micros(p.time.median) << " ";
    out << "\n      exponent ";
    out << (s.fit ? fixed(s.fit->exponent, 2) : std::string("-"));
    const auto size = [](const std::optional<int>& v) { return v ? std::to_string(*v) : std::string("none measured"); };
    out << "; over 4 ms from: median " << size(s.first_over_budget_median) << ", p99 " << size(s.first_over_budget);
    if (s.fitted_size_at_budget && !s.points.empty()) {
      const double largest = s.points.back().size, at = *s.fitted_size_at_budget;
      if (at < s.points.front().size && s.first_over_budget_median) {
        out << "; fit: over 4 ms throughout";
      } else if (at <= 100.0 * largest) {
        out << "; fit reaches 4 ms at " << fixed(at, 0);
      } else {
        out << "; fit reaches 4 ms beyond 100x the largest size";
      }
    }
    if (s.stopped_after) out << ", stopped after " << *s.stopped_after << " (median > 40 ms)";
    out << "\n";
  }
}

void print_targets(std::ostream& out, const std::vector<Target>& targets) {
  out << "\ntargets (docs/benchmarks.md; ratios of medians measured in this run)\n";
  for (const Target& t : targets) {
    const char* verdict = !t.pass ? "n/a " : *t.pass ? "PASS" : "MISS";
    out << "  " << verdict << "  " << t.name << ": " << fixed(t.measured, t.measured < 10 ? 2 : 1) << " "
        << t.comparison << " " << fixed(t.required, t.required < 10 ? 2 : 0);
    if (t.aim) out << " (aim " << fixed(*t.aim, 2) << ")";
    out << "  [" << t.measured_as << "; " << t.detail << "]\n";
  }
}

namespace {

using nlohmann::json;

/// One whole-cycle case, with its largest δ difference against glpk-simplex on the same case.
json case_json(const Run& run, const CaseResult& r) {
  std::optional<DeltaDifference> diff;
  if (const CaseResult* ref = reference_case(run.results, r); ref != nullptr && ref != &r)
    diff = max_delta_difference(r, *ref);
  json worst = nullptr;
  if (diff)
    worst = {{"state", diff->state},
             {"t_s", r.state_times.empty() ? json(nullptr) : json(r.state_times[static_cast<size_t>(diff->state)])},
             {"delta", diff->delta},
             {"delta_glpk_simplex", diff->delta_reference}};
  return json{{"formulation", to_string(r.spec.formulation)},
              {"criterion", to_string(r.spec.criterion)},
              {"solver", r.spec.solver},
              {"robot", r.robot},
              {"dof", r.dof},
              {"task", to_string(r.task)},
              {"capsules", r.capsules},
              {"capsule_rule", rule_name(r.spec.capsule_rule)},
              {"median_us", r.time.median},
              {"p99_us", r.time.p99},
              {"max_us", r.time.max},
              {"mean_us", r.time.mean},
              {"samples", r.time.samples},
              {"budget_share_median", r.time.median / kBudgetUs},
              {"budget_share_p99", r.time.p99 / kBudgetUs},
              {"allocations_per_cycle", r.allocations_per_cycle},
              {"optimal_share", r.time.samples > 0 ? static_cast<double>(r.optimal) / r.time.samples : 0.0},
              {"first_stop_status", r.optimal == r.time.samples ? json(nullptr) : json(to_string(r.first_stop))},
              {"kernel_floor_us", r.kernel_floor_us},
              {"bound_evaluations", r.bound_evaluations.samples == 0
                                        ? json(nullptr)
                                        : json{{"median", r.bound_evaluations.median},
                                               {"p99", r.bound_evaluations.p99},
                                               {"max", r.bound_evaluations.max},
                                               {"budget_spent", r.budget_spent}}},
              {"max_abs_delta_diff_vs_glpk_simplex", diff ? json(diff->max_abs) : json(nullptr)},
              {"worst_delta_diff", worst}};
}

json floor_json(const KernelFloor& f) {
  return json{{"robot", f.robot},
              {"dof", f.dof},
              {"capsules", f.capsules},
              {"median_us", f.time.median},
              {"p99_us", f.time.p99},
              {"max_us", f.time.max},
              {"samples", f.time.samples}};
}

json solve_json(const SolveResult& r) {
  return json{{"formulation", to_string(r.spec.formulation)},
              {"solver", r.spec.solver},
              {"robot", r.robot},
              {"task", to_string(r.task)},
              {"capsules", r.capsules},
              {"median_us", r.time.median},
              {"p99_us", r.time.p99},
              {"max_us", r.time.max},
              {"samples", r.time.samples},
              {"allocations_per_cycle", r.allocations_per_cycle},
              {"optimal_share", r.time.samples > 0 ? static_cast<double>(r.optimal) / r.time.samples : 0.0},
              {"warm_start_share", optional_json(r.warm_share)}};
}

json sweep_json(const SweepSeries& s) {
  json points = json::array();
  for (const SweepPoint& p : s.points)
    points.push_back({{"size", p.size},
                      {"median_us", p.time.median},
                      {"p99_us", p.time.p99},
                      {"max_us", p.time.max},
                      {"samples", p.time.samples},
                      {"allocations_per_cycle", p.allocations_per_cycle},
                      {"optimal_share", p.time.samples > 0 ? static_cast<double>(p.optimal) / p.time.samples : 0.0}});
  return json{{"kind", s.kind},
              {"formulation", s.formulation},
              {"solver", s.solver},
              {"task", s.task},
              {"points", points},
              {"fitted_exponent", s.fit ? json(s.fit->exponent) : json(nullptr)},
              {"fitted_coefficient_us", s.fit ? json(s.fit->coefficient) : json(nullptr)},
              {"first_size_over_budget_median", optional_json(s.first_over_budget_median)},
              {"first_size_over_budget_p99", optional_json(s.first_over_budget)},
              {"fitted_size_at_budget", optional_json(s.fitted_size_at_budget)},
              {"stopped_after", optional_json(s.stopped_after)}};
}

json target_json(const Target& t) {
  return json{{"name", t.name},
              {"measured_as", t.measured_as},
              {"measured", t.measured},
              {"comparison", t.comparison},
              {"required", t.required},
              {"aim", optional_json(t.aim)},
              {"pass", optional_json(t.pass)},
              {"detail", t.detail}};
}

}  // namespace

nlohmann::json to_json(const Run& run) {
  json j;
  j["tool"] = "pathsafe-bench";
  j["version"] = PATHSAFE_VERSION_STRING;
  j["mode"] = run.mode;
  j["machine"] = {{"cpu_model", run.machine.cpu_model},
                  {"logical_cpus", run.machine.logical_cpus},
                  {"load_average_start", run.machine.load_average},
                  {"load_average_end", run.load_average_end},
                  {"compiler", run.machine.compiler},
                  {"build_type", run.machine.build_type},
                  {"malloc_counted", counts_malloc()}};
  j["budget_us"] = kBudgetUs;
  const auto budget = [](const Budget& b) {
    return json{{"warmup_cycles", b.warmup}, {"max_timed_cycles", b.max_samples}, {"time_cap_s", b.time_cap_s}};
  };
  j["settings"] = {{"main", budget(run.main_budget)},
                   {"sweeps", budget(run.sweep_budget)},
                   {"cycle_s", kCycle},
                   {"statistic_of_ratios", "median"},
                   {"percentiles", "nearest rank"}};
  json results = json::array();
  for (const CaseResult& r : run.results) results.push_back(case_json(run, r));
  j["results"] = results;
  json floors = json::array();
  for (const KernelFloor& f : run.kernel_floors) floors.push_back(floor_json(f));
  j["kernel_floors"] = floors;
  json solves = json::array();
  for (const SolveResult& r : run.solves) solves.push_back(solve_json(r));
  j["solve_only"] = solves;
  json sweeps = json::array();
  for (const SweepSeries& s : run.sweeps) sweeps.push_back(sweep_json(s));
  j["sweeps"] = sweeps;
  json targets = json::array();
  for (const Target& t : run.targets) targets.push_back(target_json(t));
  j["targets"] = targets;
  j["elapsed_s"] = run.elapsed_s;
  return j;
}

}  // namespace pathsafe::bench
