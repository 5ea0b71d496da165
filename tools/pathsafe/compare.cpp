// `pathsafe compare`: every formulation × solver pair of this build at one scenario's state
// status, δ, the median cycle time, and agreement with the reference.
//
// Reference: GLPK simplex for the LP formulations (eqs. 11, 12, 14), under the same
// capsule rule; for `exact`, which GLPK cannot solve, native: the library's dense sampling of
// eq. (2) with golden-section refinement (the cross-check; deterministic, no iteration
// limit, where Ipopt's local solves can stop at theirs). Agreement is the status match and
// δ − δ_ref. Under `sound`, GLPK takes a capsule's cone row through its ℓ1 bound
// (‖v‖₂ ≤ ‖v‖₁, sufficient but conservative), while Ipopt and NLopt (eq11, eq12) and the
// closed form and native (eq12's exact convex row) solve the cone row itself: for those
// pairs δ ≥ δ_ref is the agreement to expect, not equality.
//
// Time: the cycle's own cycle_time_us (kinematics, rows, solve, check), median over the
// timed cycles after kWarmupCycles warm-up cycles. Default: up to kDefaultRepeats timed
// cycles per pair, stopping after kDefaultBudget seconds (at least kMinRepeats); with
// --repeat N exactly N.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "human_motion_options.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "pair_run.hpp"
#include "pathsafe/io.hpp"
#include "registry.hpp"

namespace pathsafe::cli {

namespace {

constexpr int kWarmupCycles = 3;
constexpr int kDefaultRepeats = 100;
constexpr int kMinRepeats = 5;
constexpr double kDefaultBudget = 0.5;  // [s] of timed cycles per pair (Ipopt: ~0.1 s a cycle)

/// The solver each formulation is compared with.
std::string_view reference_solver(Formulation f) { return f == Formulation::Exact ? "native" : "glpk-simplex"; }

/// Whether this pair solves a capsule's `sound` cone row exactly where the reference takes
/// its ℓ1 bound: then δ ≥ δ_ref is expected (see the header comment).
bool cone_against_l1(Formulation f, CapsuleRule rule, std::string_view solver) {
  if (rule != CapsuleRule::Sound || (f != Formulation::Eq11 && f != Formulation::Eq12)) return false;
  const bool l1 = solver == "glpk-simplex" || solver == "glpk-interior" || (solver == "native" && f == Formulation::Eq11);
  return !l1;
}

struct Row {
  PairRun run;
  const PairRun* reference = nullptr;  ///< nullptr: no reference in this build (or this is it)
  bool is_reference = false;
  bool at_least = false;               ///< δ ≥ δ_ref expected (cone vs ℓ1)
};

struct Skipped {
  std::string pair;
  std::string reason;
};

std::string describe_agreement(const Row& r) {
  if (r.is_reference) return "reference";
  const std::string ref(reference_solver(r.run.formulation));
  if (r.reference == nullptr) return "no " + ref + " in this build";
  const bool match = r.run.out.status == r.reference->out.status;
  const double diff = r.run.out.delta - r.reference->out.delta;
  char buf[64];
  std::snprintf(buf, sizeof buf, r.at_least ? "%+.1e" : "%.1e", r.at_least ? diff : std::abs(diff));
  std::string s = ref + ": status " + (match ? "same" : "DIFFERS (" + std::string(to_string(r.reference->out.status)) + ")") +
                  (r.at_least ? ", Δδ " : ", |Δδ| ") + buf;
  if (r.at_least) s += " (cone row vs GLPK's ℓ1 bound: ≥ 0 expected)";
  return s;
}

std::string pad(std::string s, size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}

}  // namespace

CLI::App* add_compare_command(CLI::App& app, CompareOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "compare", "Run every formulation x solver pair of this build at a scenario's state and compare with GLPK.");
  cmd->add_option("SCENARIO", o.scenario, "scenario file (JSON)")->required();
  cmd->add_option("--capsule-rule", o.capsule_rule, "nearest | sound | both")->capture_default_str();
  cmd->add_flag("--json", o.json, "print one JSON object instead of a table");
  cmd->add_option("--repeat", o.repeat,
                  "timed cycles per pair (default: up to 100, stopping after 0.5 s of cycles, at least 5)");
  add_human_motion_options(cmd, o.human_motion);
  cmd->callback([&o, cmd] { o.repeat_given = cmd->count("--repeat") > 0; });
  cmd->footer(
      "Columns: formulation, solver, capsule rule, status, delta, n (timed cycles), median cycle time [us]\n"
      "  (kinematics, rows, solve, check; after 3 warm-up cycles), and agreement with the reference:\n"
      "  glpk-simplex for eq11, eq12, eq14 under the same rule; native (dense sampling) for exact, which\n"
      "  GLPK cannot solve:\n"
      "  status match and |delta - delta_ref|; under `sound`, pairs that solve the cone row exactly\n"
      "  (ipopt, nlopt; closed-form and native for eq12) show delta - delta_ref, expected >= 0 against\n"
      "  GLPK's l1 bound. Formulations that need a task are skipped when the scenario has none.\n"
      "JSON: {scenario, robot, timing, results: [{formulation, solver, capsule_rule, status, delta, qdot,\n"
      "  min_distance, binding, solve_time_us (median), repeats, unstable_repeats, delta_spread, reason?,\n"
      "  reference: {solver, status, delta} | null, status_match, delta_difference, expect: equal | at_least}], skipped}\n"
      "Exit: 0 a table was printed (stops included); 2 bad input or options (one line on stderr).\n");
  return cmd;
}

namespace {

// The capsule rules of --capsule-rule (nearest, sound or both).
std::vector<CapsuleRule> selected_rules(const std::string& name) {
  if (name == "both") return {CapsuleRule::Nearest, CapsuleRule::Sound};
  if (const std::optional<CapsuleRule> rule = parse_capsule_rule(name)) return {*rule};
  throw UsageError("--capsule-rule: unknown capsule rule '" + name + "'; valid: " + join({"nearest", "sound", "both"}));
}

// Warm-up and repeats: --repeat, or the defaults with a time budget.
RunPlan timing_plan(const CompareOptions& o) {
  RunPlan plan;
  plan.warmup = kWarmupCycles;
  if (o.repeat_given) {
    plan.repeats = plan.min_repeats = o.repeat;
  } else {
    plan.repeats = kDefaultRepeats;
    plan.min_repeats = kMinRepeats;
    plan.budget_s = kDefaultBudget;
  }
  plan.human_motion = human_motion_options(o.human_motion);
  return plan;
}

// Every pair of this build under every rule, each row linked to its reference row.
void run_pairs(const CompareOptions& o, const Scenario& sc, const std::vector<CapsuleRule>& rules, const RunPlan& plan,
               std::vector<Row>& rows, std::vector<Skipped>& skipped) {
  const std::vector<Pair> pairs = available_pairs();
  for (CapsuleRule rule : rules) {
    for (const Pair& p : pairs) {
      const std::string name = std::string(to_string(p.formulation)) + "/" + std::string(p.solver) + " (" +
                               std::string(to_string(rule)) + ")";
      if (needs_task(p.formulation) && !sc.task) {
        skipped.push_back({name, "the scenario has no task"});
        continue;
      }
      std::unique_ptr<Solver> solver = make_solver(p.solver);
      if (!solver->supports(p.formulation, rule)) {
        skipped.push_back({name, "unsupported capsule rule"});
        continue;
      }
      Row row;
      row.run = run_pair(o.scenario, sc, p.formulation, rule, *solver, plan);
      row.is_reference = p.solver == reference_solver(p.formulation);
      row.at_least = cone_against_l1(p.formulation, rule, p.solver);
      rows.push_back(std::move(row));
    }
  }
  for (Row& r : rows) {
    if (r.is_reference) continue;
    for (const Row& ref : rows) {
      if (ref.is_reference && ref.run.formulation == r.run.formulation && ref.run.capsule_rule == r.run.capsule_rule)
        r.reference = &ref.run;
    }
  }
}

void print_json(const CompareOptions& o, const Scenario& sc, const RunPlan& plan, const std::vector<Row>& rows,
                const std::vector<Skipped>& skipped) {
  nlohmann::ordered_json j;
  j["scenario"] = o.scenario;
  j["robot"] = sc.robot.name;
  j["timing"] = {{"warmup_cycles", plan.warmup},
                 {"max_repeats", plan.repeats},
                 {"min_repeats", plan.min_repeats},
                 {"budget_s", plan.budget_s},
                 {"hardware_threads", std::thread::hardware_concurrency()}};
  nlohmann::ordered_json results = nlohmann::ordered_json::array();
  for (const Row& r : rows) {
    nlohmann::ordered_json e = result_json(r.run);
    e["solve_time_us"] = r.run.median_us();
    e["repeats"] = r.run.times_us.size();
    e["unstable_repeats"] = r.run.unstable_repeats;
    e["delta_spread"] = r.run.delta_spread;
    if (r.run.out.status != Status::Optimal) e["reason"] = r.run.out.reason;
    const PairRun* ref = r.is_reference ? &r.run : r.reference;
    if (ref != nullptr) {
      e["reference"] = {{"solver", std::string(reference_solver(r.run.formulation))},
                        {"status", std::string(to_string(ref->out.status))},
                        {"delta", ref->out.delta}};
      e["status_match"] = ref->out.status == r.run.out.status;
      e["delta_difference"] = r.run.out.delta - ref->out.delta;
    } else {
      e["reference"] = nullptr;
      e["status_match"] = nullptr;
      e["delta_difference"] = nullptr;
    }
    e["expect"] = r.at_least ? "at_least" : "equal";
    results.push_back(e);
  }
  j["results"] = results;
  nlohmann::ordered_json skip = nlohmann::ordered_json::array();
  for (const Skipped& s : skipped) skip.push_back({{"pair", s.pair}, {"reason", s.reason}});
  j["skipped"] = skip;
  std::cout << j.dump() << '\n';
}

void print_table(const CompareOptions& o, const Scenario& sc, const RunPlan& plan, const std::vector<Row>& rows,
                 const std::vector<Skipped>& skipped) {
  std::cout << "scenario   " << o.scenario << '\n'
            << "robot      " << sc.robot.name << '\n'
            << "time       median cycle_time_us over n timed cycles after " << plan.warmup << " warm-up cycles ("
            << (o.repeat_given ? "--repeat " + std::to_string(o.repeat)
                         : "default: up to " + std::to_string(kDefaultRepeats) + ", stopping after " +
                               fixed(kDefaultBudget, 1) + " s, at least " + std::to_string(kMinRepeats))
            << "); " << std::thread::hardware_concurrency() << " hardware threads\n\n";
  std::cout << pad("formulation", 12) << pad("solver", 14) << pad("rule", 9) << pad("status", 12) << pad("delta", 12)
            << pad("n", 5) << pad("median_us", 12) << "agreement\n";
  for (const Row& r : rows) {
    std::string status(to_string(r.run.out.status));
    if (r.run.unstable_repeats > 0) status += "*";
    std::cout << pad(std::string(to_string(r.run.formulation)), 12) << pad(r.run.solver, 14)
              << pad(std::string(to_string(r.run.capsule_rule)), 9) << pad(status, 12) << pad(fixed(r.run.out.delta, 9), 12)
              << pad(std::to_string(r.run.times_us.size()), 5) << pad(fixed(r.run.median_us(), 1), 12)
              << describe_agreement(r) << '\n';
  }
  if (std::any_of(rows.begin(), rows.end(), [](const Row& r) { return r.run.unstable_repeats > 0; })) {
    std::cout << "* status or delta changed between repeated cycles at the same state (the backend's warm start;\n"
                 "  last one shown, largest change in --json delta_spread)\n";
  }
  for (const Skipped& s : skipped) std::cout << "skipped    " << s.pair << ": " << s.reason << '\n';
}

}  // namespace

int run_compare(const CompareOptions& o) {
  const std::vector<CapsuleRule> rules = selected_rules(o.capsule_rule);
  if (o.repeat_given && o.repeat < 1) {
    throw UsageError("--repeat: must be at least 1 (got " + std::to_string(o.repeat) + ")");
  }
  const Scenario sc = load_scenario(o.scenario);
  const RunPlan plan = timing_plan(o);
  std::vector<Row> rows;
  std::vector<Skipped> skipped;
  run_pairs(o, sc, rules, plan, rows, skipped);
  if (o.json) {
    print_json(o, sc, plan, rows, skipped);
  } else {
    print_table(o, sc, plan, rows, skipped);
  }
  return kExitOk;
}

}  // namespace pathsafe::cli
