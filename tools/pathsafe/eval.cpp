// `pathsafe eval`: one cycle of one formulation × solver at a scenario's state (conventions.md, Files and results).

#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "human_motion_options.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/io.hpp"
#include "pair_run.hpp"
#include "registry.hpp"

namespace pathsafe::cli {

namespace {

// Cycles run before the reported one, so that `solve_time_us` is a warm cycle (caches,
// branch predictors, the backend's own warm start), not the first call.
constexpr int kWarmupCycles = 10;

}  // namespace

CLI::App* add_eval_command(CLI::App& app, EvalOptions& o) {
  CLI::App* cmd = app.add_subcommand("eval", "Evaluate one formulation × solver at a scenario's state (one cycle).");
  cmd->add_option("SCENARIO", o.scenario, "scenario file (JSON)")->required();
  cmd->add_option("--formulation", o.cycle.formulation, "eq11 | eq12 | eq14 | exact")->required();
  cmd->add_option("--solver", o.cycle.solver, "closed-form | glpk-simplex | glpk-interior | ipopt | nlopt | native")
      ->required();
  cmd->add_option("--capsule-rule", o.cycle.capsule_rule, "nearest | sound")->capture_default_str();
  cmd->add_option("--exact-tol", o.cycle.exact_tolerance,
                  "certified exact (native): relative gap (upper - delta) / upper at which it stops, in (0, 1)")
      ->capture_default_str();
  cmd->add_option("--criterion", o.cycle.criterion,
                  "eq11, eq12: rows (eqs. 8-9 under the capsule rule) | exact (eq. 2 itself, refined pieces, within --exact-tol)")
      ->capture_default_str();
  add_human_motion_options(cmd, o.cycle.human_motion);
  cmd->add_flag("--json", o.json, "print one JSON object instead of a summary");
  cmd->footer(
      "JSON output (one line): scenario, robot, formulation, solver, capsule_rule,\n"
      "  status         optimal | infeasible | singular | failed | ... (a stop prints delta 0, qdot 0)\n"
      "  delta          the speed scaling in [0, 1]\n"
      "  qdot           commanded joint velocity [rad/s]\n"
      "  min_distance   smallest link-obstacle clearance [m], negative when penetrating; null without obstacles\n"
      "  binding        {link, obstacle, row, kind} of the row that set delta, or null\n"
      "  exact_upper, gap, bound_evaluations, budget_spent\n"
      "                 certified exact (native): delta <= exact delta <= exact_upper, gap = relative gap;\n"
      "                 with --criterion exact (and criterion: exact): the same bound, bound_evaluations = solves\n"
      "  solve_time_us  one warm cycle: kinematics, rows, solve, check [us]\n"
      "  reason         only when status is not optimal\n"
      "Exit: 0 a result was printed (a stop included); 2 bad input or options (one line on stderr).\n");
  return cmd;
}

int run_eval(const EvalOptions& o) {
  CycleChoice choice = choose_cycle(o.cycle);
  const Selection& sel = choice.selection;
  const Scenario sc = load_scenario(o.scenario);
  if (needs_task(sel.formulation) && !sc.task) {
    throw InputError(o.scenario, "task", "missing (required by formulation '" + o.cycle.formulation + "')");
  }

  RunPlan plan;
  plan.warmup = kWarmupCycles;
  plan.exact = choice.options.exact;
  plan.criterion = choice.options.criterion;
  plan.human_motion = choice.options.human_motion;
  const PairRun run = run_pair(o.scenario, sc, sel.formulation, sel.capsule_rule, *sel.solver, plan);
  const CycleOutput& out = run.out;
  const bool solved = out.status == Status::Optimal;

  if (o.json) {
    nlohmann::ordered_json j;
    j["scenario"] = o.scenario;
    j["robot"] = sc.robot.name;
    j.update(result_json(run));
    j["solve_time_us"] = out.cycle_time_us;
    if (!solved) j["reason"] = out.reason;
    std::cout << j.dump() << '\n';
    return kExitOk;
  }

  std::string qdot;
  for (Eigen::Index i = 0; i < out.qdot.size(); ++i) qdot += (i ? " " : "") + fixed(out.qdot[i]);
  std::cout << "scenario       " << o.scenario << '\n'
            << "robot          " << sc.robot.name << '\n'
            << "formulation    " << to_string(sel.formulation) << " (solver " << sel.solver->name()
            << ", capsule rule " << to_string(sel.capsule_rule) << ")\n"
            << "status         " << to_string(out.status) << (solved ? "" : std::string(": ") + out.reason) << '\n'
            << "delta          " << fixed(out.delta) << '\n'
            << "qdot [rad/s]   " << qdot << '\n'
            << "min distance   " << (sc.obstacles.empty() ? std::string("none (no obstacles)") : fixed(out.min_clearance) + " m")
            << '\n';
  if (run.binding) {
    std::cout << "binding        link " << run.binding->link << ", obstacle " << run.binding->obstacle << ", row "
              << run.binding->row << " (" << run.binding->kind << ")\n";
  } else {
    std::cout << "binding        none\n";
  }
  if (out.certificate.present) {
    std::cout << "certified      delta <= exact optimum <= " << fixed(out.certificate.upper) << " (gap "
              << fixed(out.certificate.gap, 6) << ", " << out.certificate.evaluations << " bound evaluations"
              << (out.certificate.budget_spent ? ", budget spent" : "") << ")\n";
  }
  std::cout << "solve time     " << fixed(out.cycle_time_us, 2) << " us\n";
  return kExitOk;
}

}  // namespace pathsafe::cli
