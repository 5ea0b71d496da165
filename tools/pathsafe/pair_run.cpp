#include "pair_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "pathsafe/io.hpp"
#include "registry.hpp"

namespace pathsafe::cli {

namespace {

const char* row_kind_name(RowKind kind) {
  switch (kind) {
    case RowKind::Start: return "start";
    case RowKind::End: return "end";
    case RowKind::Corner: return "corner";
  }
  return "start";
}

bool same_answer(const CycleOutput& a, const CycleOutput& b) { return a.status == b.status && a.delta == b.delta; }

}  // namespace

double PairRun::median_us() const {
  if (times_us.empty()) return 0.0;
  std::vector<double> t = times_us;
  const size_t mid = t.size() / 2;
  std::nth_element(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(mid), t.end());
  if (t.size() % 2 == 1) return t[mid];
  const double upper = t[mid];
  return 0.5 * (upper + *std::max_element(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(mid)));
}

PairRun run_pair(const std::string& scenario_file, const Scenario& sc, Formulation formulation,
                 CapsuleRule capsule_rule, Solver& solver, const RunPlan& plan) {
  CycleOptions options;
  options.formulation = formulation;
  options.capsule_rule = capsule_rule;
  options.t_react = sc.t_react;
  options.t_comm = sc.t_comm;
  options.max_obstacles = std::max<int>(1, static_cast<int>(sc.obstacles.size()));
  options.exact = plan.exact;
  options.criterion = plan.criterion;
  options.human_motion = plan.human_motion;

  std::unique_ptr<SafetyCycle> cycle;
  try {
    cycle = std::make_unique<SafetyCycle>(sc.robot, options, solver);
  } catch (const std::invalid_argument& e) {  // validate(): "field: what"
    const std::string msg = e.what();
    const size_t colon = msg.find(": ");
    throw InputError(scenario_file, colon == std::string::npos ? "scenario" : msg.substr(0, colon),
                     colon == std::string::npos ? msg : msg.substr(colon + 2));
  }

  CycleInput in;
  in.q = sc.q;
  in.qdot_nom = sc.qdot;
  in.obstacles = sc.obstacles.data();
  in.obstacle_count = static_cast<int>(sc.obstacles.size());
  in.task = sc.task ? &*sc.task : nullptr;

  PairRun run;
  run.formulation = formulation;
  run.capsule_rule = capsule_rule;
  run.criterion = plan.criterion;
  run.human_motion = plan.human_motion;
  run.solver = std::string(solver.name());
  run.has_obstacles = !sc.obstacles.empty();
  CycleOutput& out = run.out;
  for (int k = 0; k < plan.warmup; ++k) cycle->update(in, out);

  const int repeats = std::max(1, plan.repeats);
  const int min_repeats = std::clamp(plan.min_repeats, 1, repeats);
  run.times_us.reserve(static_cast<size_t>(repeats));
  std::vector<CycleOutput> answers;
  answers.reserve(static_cast<size_t>(repeats));
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < repeats; ++k) {
    if (k >= min_repeats && plan.budget_s > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= plan.budget_s) {
      break;
    }
    cycle->update(in, out);
    run.times_us.push_back(out.cycle_time_us);
    answers.push_back(out);
  }
  run.unstable_repeats = static_cast<int>(
      std::count_if(answers.begin(), answers.end(), [&](const CycleOutput& a) { return !same_answer(a, out); }));
  for (const CycleOutput& a : answers) run.delta_spread = std::max(run.delta_spread, std::abs(a.delta - out.delta));

  run.binding = binding_of(*cycle, out);
  return run;
}

std::optional<Binding> binding_of(const SafetyCycle& cycle, const CycleOutput& out) {
  if (out.binding_row < 0 || out.binding_row >= cycle.rows().size()) return std::nullopt;
  const ConstraintRow& row = cycle.rows()[out.binding_row];
  return Binding{row.link, row.obstacle, out.binding_row, row_kind_name(row.kind)};
}

nlohmann::ordered_json result_json(const PairRun& run) {
  nlohmann::ordered_json j;
  j["formulation"] = std::string(to_string(run.formulation));
  j["solver"] = run.solver;
  j["capsule_rule"] = std::string(to_string(run.capsule_rule));
  if (run.criterion == Criterion::Exact) j["criterion"] = "exact";
  if (run.human_motion.grows()) {
    const HumanMotionOptions& h = run.human_motion;
    j["human_motion"] = {{"model", std::string(to_string(h.model))}, {"human_speed", h.human_speed},
                         {"human_acceleration", h.human_acceleration}, {"intrusion", h.intrusion},
                         {"sensing_uncertainty", h.sensing_uncertainty}, {"robot_uncertainty", h.robot_uncertainty}};
  }
  j["status"] = std::string(to_string(run.out.status));
  j["delta"] = run.out.delta;
  nlohmann::ordered_json qdot = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < run.out.qdot.size(); ++i) qdot.push_back(run.out.qdot[i]);
  j["qdot"] = qdot;
  j["min_distance"] = run.has_obstacles ? nlohmann::ordered_json(run.out.min_clearance) : nlohmann::ordered_json(nullptr);
  if (run.binding) {
    j["binding"] = {{"link", run.binding->link},
                    {"obstacle", run.binding->obstacle},
                    {"row", run.binding->row},
                    {"kind", run.binding->kind}};
  } else {
    j["binding"] = nullptr;
  }
  const Certificate& c = run.out.certificate;
  if (c.present) {
    j["exact_upper"] = c.upper;
    j["gap"] = c.gap;
    j["bound_evaluations"] = c.evaluations;
    j["budget_spent"] = c.budget_spent;
  }
  return j;
}

std::string fixed(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

}  // namespace pathsafe::cli
