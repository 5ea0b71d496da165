#pragma once
// The subcommands of `pathsafe`, one file each. `add_*` registers the subcommand and its
// options on the app; `run_*` executes it after parsing and returns the exit code (see
// common.hpp). Errors are thrown (InputError, UsageError) and reported by main.

#include <cstdint>
#include <string>
#include <vector>

#include "cycle_args.hpp"
#include "human_motion_options.hpp"
#include "pathsafe/certified_exact.hpp"

namespace CLI {
class App;
}

namespace pathsafe::cli {

struct EvalOptions {
  std::string scenario;
  CycleArgs cycle;  ///< --formulation, --solver, --capsule-rule, --criterion, --exact-tol, --human-*
  bool json = false;
};
CLI::App* add_eval_command(CLI::App& app, EvalOptions& options);
int run_eval(const EvalOptions& options);

struct RegionOptions {
  std::string scenario;
  std::string out;    ///< grid CSV; empty: stdout
  std::string links;  ///< chain-point CSV; empty: beside `out` as FILE.links.csv
  double step = 0.05;
  bool step_given = false;
  std::string extent = "auto";
  double padding = 0.6;
  std::vector<double> scales{1.0, 0.5};
};
CLI::App* add_region_command(CLI::App& app, RegionOptions& options);
int run_region(const RegionOptions& options);

/// `pathsafe case-study` (case_study.cpp; needs pathsafe::sim, else it says so and exits 2).
struct CaseStudyOptions {
  std::string out;                                   ///< output folder
  std::string path_file = "data/case_study/path.json";
  std::string robot;  ///< --robot: replaces the path file's robot when non-empty
  std::vector<std::string> laws;                     ///< empty: all standard laws
  std::string formulation, solver;                   ///< optional custom paper law
  std::string capsule_rule = "nearest";
  std::string operator_file;                         ///< skeleton CSV; empty: the scripted operator
  int monte_carlo = 0;
  unsigned long long seed = 1;
  double t_comm = 0.1;                               ///< [s]
  double t_react = 0.1;                              ///< [s]
  double resume_distance = 0.25;                     ///< [m]
  double lookahead = -1.0;                           ///< [s]; negative: automatic
  HumanMotionArgs human_motion;                      ///< the -iso laws' terms; the model: the custom law's
  bool quiet = false;
};
CLI::App* add_case_study_command(CLI::App& app, CaseStudyOptions& options);
int run_case_study(const CaseStudyOptions& options);

struct StudyOptions {
  int count = 1000;                 ///< random states per measurement
  std::uint64_t seed = 20130903;    ///< seed of the random states
  bool json = false;
  std::string states_csv;           ///< per-state deltas; empty: none
};
CLI::App* add_study_command(CLI::App& app, StudyOptions& options);
int run_study(const StudyOptions& options);

struct CompareOptions {
  std::string scenario;
  std::string capsule_rule = "both";  ///< nearest | sound | both
  bool json = false;
  int repeat = 0;                     ///< timed cycles per pair, when repeat_given
  bool repeat_given = false;          ///< else up to 100 within a time budget (compare.cpp)
  HumanMotionArgs human_motion;
};
CLI::App* add_compare_command(CLI::App& app, CompareOptions& options);
int run_compare(const CompareOptions& options);

/// `pathsafe serve` (serve.cpp; needs pathsafe::bridge, else it says so and exits 2).
struct ServeOptions {
  std::string robot = "data/robots/abb_irb140.json";
  std::string formulation = "eq14", solver = "closed-form", capsule_rule = "nearest";
  std::string address = "127.0.0.1";
  int port = 5515, joint_port = 5516, skeleton_port = 5517;
  std::string replay;                 ///< skeleton CSV replacing the skeleton feed
  std::string path;                   ///< case-study path JSON for the look-ahead; empty: none
  double lookahead = -1.0;            ///< H [s]; negative: t_comm + 2/rate; 0: none
  std::string log;                    ///< log file; empty: stdout
  double rate = 10.0;                 ///< [Hz]
  double cycle = 0.004;               ///< [s]
  double max_joint_age = 0.1, max_skeleton_age = 0.2;  ///< [s]
  double t_react = 0.1, t_comm = 0.1;                  ///< [s]
  double resume_distance = 0.25;      ///< [m]
  double workspace_radius = 10.0;     ///< [m]
  double duration = 0.0;              ///< [s]; 0: until SIGINT / SIGTERM
  HumanMotionArgs human_motion;       ///< the person's motion while the robot stops
};
CLI::App* add_serve_command(CLI::App& app, ServeOptions& options);
int run_serve(const ServeOptions& options);

}  // namespace pathsafe::cli
