// pathsafe-bench: µs per cycle for every formulation × solver on the case study's states,
// the capsule and degree-of-freedom sweeps, and the targets of docs/benchmarks.md.
//
//   pathsafe-bench [--quick] [--json FILE] [--data DIR] [--solvers a,b,…] [--no-sweeps] [--progress]
//   pathsafe-bench [--quick] --scenario ROBOT:TASK:INDEX     (one state as a scenario file)
//
// --quick: a few seconds (CI): 200 timed cycles per case, a reduced sweep (capsules 1, 4, 16,
// 64; dof 6, 7, 12; eq14 and eq11). Full: 2000 timed cycles per case, capsules 1 … 256,
// dof 6, 7, 12, 24, 48, every formulation. Timing never fails: the exit code is 0 whenever
// the benchmark ran, 2 for a bad command line or unreadable data (one line on stderr), 1 for
// an internal error.

#include <algorithm>
#include <chrono>
#include <exception>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "machine.hpp"
#include "measure.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/solvers/registry.hpp"
#include "report.hpp"
#include "states.hpp"
#include "sweeps.hpp"
#include "targets.hpp"

#ifndef PATHSAFE_BENCH_DATA_DIR
#define PATHSAFE_BENCH_DATA_DIR "data"
#endif

namespace pathsafe::bench {
namespace {

constexpr int kExitBadInput = 2;

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Options {
  bool quick = false;
  std::string json_file;
  std::string data_dir = PATHSAFE_BENCH_DATA_DIR;
  std::string solvers;  // comma-separated; empty: every built backend
  bool sweeps = true;
  bool progress = false;
  std::string scenario;  // ROBOT:TASK:INDEX — print that state as a scenario file and stop
};

// --scenario irb140:pose:885 → the state as a scenario file (pathsafe eval reads it), so that a
// disagreement the table shows becomes a regression input.
int print_scenario(const std::string& spec, const StateSequence& irb140, const StateSequence& iiwa) {
  std::stringstream in(spec);
  std::string robot, task, index;
  std::getline(in, robot, ':');
  std::getline(in, task, ':');
  std::getline(in, index);
  const StateSequence* seq = robot == "irb140" ? &irb140 : robot == "iiwa14" ? &iiwa : nullptr;
  if (seq == nullptr) throw UsageError("--scenario: robot '" + robot + "' is not irb140 or iiwa14");
  if (task != "pose" && task != "position" && task != "joint")
    throw UsageError("--scenario: task '" + task + "' is not joint, pose or position");
  size_t used = 0;
  long k = -1;
  try {
    k = std::stol(index, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != index.size() || index.empty() || k < 0 || k >= static_cast<long>(seq->states.size()))
    throw UsageError("--scenario: index '" + index + "' is not in 0.." + std::to_string(seq->states.size() - 1));
  const State& st = seq->states[static_cast<size_t>(k)];
  Scenario sc;
  sc.robot = seq->robot;
  sc.q = st.q;
  sc.qdot = st.qdot_nom;
  sc.obstacles = st.obstacles;
  if (task != "joint") sc.task = task == "pose" ? st.pose_task : st.position_task;
  std::cout << scenario_to_json(sc) << "\n";
  return 0;
}

std::vector<std::string> selected_solvers(const std::string& list) {
  std::vector<std::string> out;
  if (list.empty()) {
    for (const Backend& b : backends()) out.emplace_back(b.name);
    return out;
  }
  std::stringstream in(list);
  for (std::string name; std::getline(in, name, ',');) {
    const bool known = find_backend(name) != nullptr;
    if (!known) {
      std::string valid;
      for (const Backend& b : backends()) valid += (valid.empty() ? "" : ", ") + std::string(b.name);
      throw UsageError("--solvers: '" + name + "' is not a backend of this build; valid: " + valid);
    }
    out.push_back(name);
  }
  return out;
}


// Every formulation × solver the main table measures, on one sequence and task.
void measure_all(const StateSequence& seq, const std::vector<Formulation>& formulations, TaskKind task,
                 const std::vector<std::string>& solvers, const Budget& budget, std::vector<CaseResult>& out) {
  for (Formulation f : formulations) {
    const TaskKind t = needs_task(f) ? task : TaskKind::Joint;
    for (const std::string& s : solvers) {
      CaseResult r;
      if (measure_cycle(seq, kOperatorCapsules, CaseSpec{f, CapsuleRule::Nearest, s, t}, budget, r))
        out.push_back(std::move(r));
    }
  }
}

std::vector<Formulation> all_formulations() {
  return {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact};
}

// The main table: every formulation on both robots, eq. 11 under the exact criterion, and the
// kernel floor of each robot on its own (each case also times it beside its cycles: the targets').
void measure_main_table(const StateSequence& irb140, const StateSequence& iiwa, const std::vector<std::string>& solvers,
                        Run& run) {
  const std::vector<Formulation> all = all_formulations();
  measure_all(irb140, all, TaskKind::Pose, solvers, run.main_budget, run.results);
  measure_all(irb140, {Formulation::Eq11}, TaskKind::Position, solvers, run.main_budget, run.results);
  // eq12 needs a square J: the 7-DOF arm gives `singular` by design (conventions.md, Singular J), not timed.
  measure_all(iiwa, {Formulation::Eq14, Formulation::Eq11, Formulation::Exact}, TaskKind::Pose, solvers,
              run.main_budget, run.results);
  // eq. 11 under the exact criterion (exact_rows.hpp), native: the redundant tasks.
  for (const auto& [seq, task] : {std::pair{&irb140, TaskKind::Position}, std::pair{&iiwa, TaskKind::Pose}}) {
    CaseResult r;
    const CaseSpec spec{Formulation::Eq11, CapsuleRule::Sound, "native", task, Criterion::Exact};
    if (std::find(solvers.begin(), solvers.end(), "native") != solvers.end() &&
        measure_cycle(*seq, kOperatorCapsules, spec, run.main_budget, r))
      run.results.push_back(std::move(r));
  }
  for (const StateSequence* seq : {&irb140, &iiwa}) {
    run.kernel_floors.push_back(
        KernelFloor{seq->robot_label, seq->robot.dof(), kOperatorCapsules, measure_kernel_floor(*seq, kOperatorCapsules, run.main_budget)});
  }
}

// The solves alone for the speed-up targets.
void measure_solves(const StateSequence& irb140, const StateSequence& iiwa, const std::vector<std::string>& solvers,
                    Run& run) {
  struct Solo {
    const StateSequence* seq;
    Formulation f;
    TaskKind task;
    std::vector<std::string> solvers;
  };
  for (const Solo& s : {Solo{&irb140, Formulation::Eq11, TaskKind::Pose, {"native", "glpk-simplex"}},
                        Solo{&iiwa, Formulation::Eq11, TaskKind::Pose, {"native", "glpk-simplex"}},
                        Solo{&irb140, Formulation::Eq11, TaskKind::Position, {"native", "glpk-simplex"}}}) {
    for (const std::string& name : s.solvers) {
      if (std::find(solvers.begin(), solvers.end(), name) == solvers.end()) continue;
      SolveResult r;
      if (measure_solve(*s.seq, kOperatorCapsules, CaseSpec{s.f, CapsuleRule::Nearest, name, s.task}, run.main_budget, r))
        run.solves.push_back(std::move(r));
    }
  }
}

// The capsule and degree-of-freedom sweeps.
template <class Progress>
void measure_sweeps(const Options& opt, const StateSequence& irb140, const StateSequence& iiwa,
                    const std::vector<std::string>& solvers, const Progress& progress, Run& run) {
  SweepPlan plan;
  plan.solvers = solvers;
  plan.budget = run.sweep_budget;
  if (opt.quick) {
    plan.capsules = {1, 4, 16, 64};
    plan.formulations = {Formulation::Eq14, Formulation::Eq11};
  } else {
    plan.capsules = {1, 2, 4, 8, 16, 32, 64, 128, 256};
    plan.formulations = all_formulations();
  }
  progress("capsule sweep");
  run.sweeps = capsule_sweep(irb140, plan);
  progress("degree-of-freedom sweep");
  std::vector<StateSequence> chains;
  for (int n : opt.quick ? std::vector<int>{12} : std::vector<int>{12, 24, 48})
    chains.push_back(moving_robot_sequence(irb140, synthetic_chain(n), "chain" + std::to_string(n)));
  std::vector<const StateSequence*> by_dof = {&irb140, &iiwa};
  for (const StateSequence& c : chains) by_dof.push_back(&c);
  std::vector<SweepSeries> dof = dof_sweep(by_dof, plan);
  run.sweeps.insert(run.sweeps.end(), dof.begin(), dof.end());
}

int run_benchmark(const Options& opt) {
  const auto wall = std::chrono::steady_clock::now();
  const auto progress = [&](const std::string& what) {
    if (opt.progress) std::cerr << "pathsafe-bench: " << what << "\n";
  };
  const std::vector<std::string> solvers = selected_solvers(opt.solvers);
  std::ofstream json_out;
  if (!opt.json_file.empty()) {
    json_out.open(opt.json_file);
    if (!json_out) throw UsageError("--json: cannot write '" + opt.json_file + "'");
  }

  Run run;
  run.mode = opt.quick ? "quick" : "full";
  run.machine = describe_machine();
  run.main_budget = opt.quick ? Budget{20, 200, 0.2} : Budget{100, 2000, 3.0};
  run.sweep_budget = opt.quick ? Budget{5, 40, 0.05} : Budget{30, 300, 1.0};

  progress("generating the case-study states (inverse kinematics of the path)");
  SequenceOptions so;
  so.data_dir = opt.data_dir;
  so.count = run.main_budget.warmup + run.main_budget.max_samples;
  const StateSequence irb140 = case_study_sequence(so);
  const StateSequence iiwa =
      moving_robot_sequence(irb140, load_robot(opt.data_dir + "/robots/kuka_iiwa14.json"), "iiwa14");
  if (!opt.scenario.empty()) return print_scenario(opt.scenario, irb140, iiwa);

  progress("main table");
  measure_main_table(irb140, iiwa, solvers, run);
  progress("solve-only timings");
  measure_solves(irb140, iiwa, solvers, run);

  if (opt.sweeps) measure_sweeps(opt, irb140, iiwa, solvers, progress, run);

  run.targets = evaluate_targets(run.results, run.solves, run.sweeps);
  run.load_average_end = load_average();
  run.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count();

  print_machine(std::cout, run);
  print_results(std::cout, run.results);
  print_solves(std::cout, run.solves);
  print_sweeps(std::cout, run.sweeps);
  print_targets(std::cout, run.targets);
  std::cout << "\nload average at the end: " << run.load_average_end << "; elapsed " << run.elapsed_s << " s\n";
  if (json_out.is_open()) {
    json_out << to_json(run).dump(2) << "\n";
    if (!json_out) throw UsageError("--json: cannot write '" + opt.json_file + "'");
  }
  return 0;
}

}  // namespace
}  // namespace pathsafe::bench

int main(int argc, char** argv) {
  using namespace pathsafe::bench;
  CLI::App app{"pathsafe-bench: microseconds per safety cycle, sweeps and targets"};
  Options opt;
  app.add_flag("--quick", opt.quick, "a few seconds (CI): fewer cycles, a reduced sweep");
  app.add_option("--json", opt.json_file, "also write the results as JSON to FILE");
  app.add_option("--data", opt.data_dir, "the repository's data/ folder")->capture_default_str();
  app.add_option("--solvers", opt.solvers, "comma-separated backends to time (default: every one built)");
  app.add_flag("!--no-sweeps", opt.sweeps, "skip the capsule and degree-of-freedom sweeps");
  app.add_flag("--progress", opt.progress, "say on stderr what is being measured");
  app.add_option("--scenario", opt.scenario,
                 "ROBOT:TASK:INDEX (irb140|iiwa14 : joint|pose|position : state index, as in the JSON's "
                 "worst_delta_diff; with --quick for a quick run's states): print that state as a scenario file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::cerr << "pathsafe-bench: " << e.what() << "\n";
    return kExitBadInput;
  }
  try {
    return run_benchmark(opt);
  } catch (const pathsafe::InputError& e) {
    std::cerr << "pathsafe-bench: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const UsageError& e) {
    std::cerr << "pathsafe-bench: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "pathsafe-bench: internal error: " << e.what() << "\n";
    return 1;
  }
}
