// `pathsafe case-study --out DIR`: the case study of section IV (docs/case-study.md) run for every
// scaling law in the same loop — the RAPID path of data/case_study/path.json, the scripted
// operator (or a skeleton CSV), the 4 ms PC, SpeedRefresh at 10 Hz with t_comm — and the
// comparison table. Writes DIR/summary.json, DIR/<law>.csv, DIR/operator.csv and, with
// --monte-carlo N, DIR/monte_carlo.json. The loop itself is pathsafe::sim::simulate().

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "pathsafe/config.hpp"

#if PATHSAFE_HAS_CERES

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pathsafe/io.hpp"
#include "pathsafe/sim/case_study.hpp"
#include "pathsafe/sim/case_study_path.hpp"
#include "pathsafe/sim/operator.hpp"
#include "pathsafe/pc/scaling_law.hpp"
#include "pathsafe/pc/skeleton.hpp"
#include "case_study_laws.hpp"
#include "registry.hpp"

namespace pathsafe::cli {

namespace {

using json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

// --law a,b --law c → {a, b, c}; "all" → the standard list.
std::vector<std::string> split_laws(const std::vector<std::string>& given) {
  std::vector<std::string> out;
  for (const std::string& item : given) {
    size_t start = 0;
    while (start <= item.size()) {
      const size_t comma = item.find(',', start);
      std::string name = item.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (name == "all") {
        out.insert(out.end(), standard_law_names().begin(), standard_law_names().end());
      } else if (!name.empty()) {
        out.push_back(name);
      }
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  std::vector<std::string> unique;
  for (const std::string& n : out)
    if (std::find(unique.begin(), unique.end(), n) == unique.end()) unique.push_back(n);
  return unique;
}

void write_history(const std::string& file, const std::vector<sim::CaseStudySample>& history, int dof) {
  std::ofstream out(file);
  if (!out) throw InputError(file, "--out", "cannot write");
  out << "t,tau,delta_computed,delta_applied,min_clearance,tcp_x,tcp_y,tcp_z";
  for (int i = 1; i <= dof; ++i) out << ",q" << i;
  out << '\n';
  char buf[64];
  const auto put = [&](double x, const char* fmt) {
    if (std::isfinite(x)) {
      std::snprintf(buf, sizeof buf, fmt, x);
      out << buf;
    } else {
      out << (x > 0 ? "inf" : x < 0 ? "-inf" : "nan");
    }
  };
  for (const sim::CaseStudySample& s : history) {
    put(s.t, "%.3f");
    for (double x : {s.tau, s.delta_computed, s.delta_applied, s.min_clearance, s.tcp.x(), s.tcp.y(), s.tcp.z()}) {
      out << ',';
      put(x, "%.6g");
    }
    for (int i = 0; i < dof; ++i) {
      out << ',';
      put(s.q[i], "%.6g");
    }
    out << '\n';
  }
}

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

std::string clearance_cell(double m) { return std::isfinite(m) ? fmt("%.3f", m) : std::string("-"); }

void print_table(const std::vector<sim::CaseStudySummary>& rows) {
  int w = 13;  // the law column fits the longest name (a custom law's label is long)
  for (const sim::CaseStudySummary& s : rows) w = std::max(w, static_cast<int>(s.law.size()));
  std::printf("%-*s %9s %6s %5s %8s %9s %16s %16s %11s\n", w, "law", "time [s]", "prod.", "stops", "stop [s]",
              "min d [m]", "eq.2 viol (worst)", "ISO viol (worst)", "us med/p99");
  for (const sim::CaseStudySummary& s : rows) {
    const std::string crit = std::to_string(s.criterion_violations) + " (" + fmt("%.3f", s.criterion_worst_margin_m) + ")";
    const std::string iso = std::to_string(s.iso_violations) + " (" + fmt("%.3f", s.iso_worst_margin_m) + ")";
    const std::string us = fmt("%.1f", s.compute_us_median) + "/" + fmt("%.1f", s.compute_us_p99);
    std::printf("%-*s %8.2f%s %6.3f %5d %8.2f %9s %16s %16s %11s\n", w, s.law.c_str(), s.completion_time_s,
                s.finished ? " " : "*", s.productivity, s.stops, s.time_stopped_s, clearance_cell(s.min_clearance_m).c_str(),
                crit.c_str(), iso.c_str(), us.c_str());
  }
}

// Mean and spread of one quantity over the Monte Carlo runs.
struct Spread {
  double mean = 0.0, stddev = 0.0, min = 0.0, max = 0.0;
};
Spread spread(const std::vector<double>& x) {
  Spread s;
  if (x.empty()) return s;
  double sum = 0.0;
  for (double v : x) sum += v;
  s.mean = sum / static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - s.mean) * (v - s.mean);
  s.stddev = x.size() > 1 ? std::sqrt(ss / static_cast<double>(x.size() - 1)) : 0.0;
  s.min = *std::min_element(x.begin(), x.end());
  s.max = *std::max_element(x.begin(), x.end());
  return s;
}
json spread_json(const Spread& s) { return json{{"mean", s.mean}, {"stddev", s.stddev}, {"min", s.min}, {"max", s.max}}; }

void check_option(bool ok, const std::string& option, const std::string& what) {
  if (!ok) throw UsageError(option + ": " + what);
}

}  // namespace

CLI::App* add_case_study_command(CLI::App& app, CaseStudyOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "case-study", "Run the case study of section IV for every scaling law and compare them (docs/case-study.md).");
  cmd->add_option("--out", o.out, "output folder (created): summary.json, <law>.csv, operator.csv")->required();
  cmd->add_option("--path", o.path_file, "case-study path file")->capture_default_str();
  cmd->add_option("--robot", o.robot,
                  "robot file (DH or URDF form) instead of the path file's; the path's targets are solved for it");
  cmd->add_option("--law", o.laws,
                  "law(s), repeatable or comma-separated: nominal, zone, iso-ssm, eq14-nearest, eq14-sound, exact, eq12, "
                  "eq12-exact, eq11, eq11-exact, all (default: all)");
  cmd->add_option("--formulation", o.formulation, "add a custom paper law: eq11 | eq12 | eq14 (with --solver)");
  cmd->add_option("--solver", o.solver, "solver of the custom law (default closed-form)");
  add_human_motion_options(cmd, o.human_motion);
  cmd->add_option("--capsule-rule", o.capsule_rule, "capsule rule of the custom law: nearest | sound")
      ->capture_default_str();
  cmd->add_option("--operator", o.operator_file, "skeleton CSV (data/case_study/README.md); default: the scripted operator");
  cmd->add_option("--monte-carlo", o.monte_carlo, "also run N seeded random operators per law")->capture_default_str();
  cmd->add_option("--seed", o.seed, "seed of the random operators")->capture_default_str();
  cmd->add_option("--t-comm", o.t_comm, "PC → controller delay [s]")->capture_default_str();
  cmd->add_option("--t-react", o.t_react, "reaction allowance in the braking time [s]")->capture_default_str();
  cmd->add_option("--resume-distance", o.resume_distance, "hysteresis resume distance [m]")->capture_default_str();
  cmd->add_option("--lookahead", o.lookahead,
                  "look-ahead of the Fig. 5 laws [s]; negative: t_comm + 2/rate (0.3 s); 0: the paper's loop as printed")
      ->capture_default_str();
  cmd->add_flag("--quiet", o.quiet, "no progress on stderr");
  cmd->footer(
      "Prints the comparison table on stdout (a '*' after the time: not finished within the horizon).\n"
      "summary.json: one object per law with law, completion_time_s, productivity, stops, time_stopped_s,\n"
      "  min_clearance_m, criterion_violations (+ worst margin), iso_violations (+ worst margin), compute_us_*.\n"
      "Exit: 0 done; 2 bad input or options (one line on stderr).\n");
  return cmd;
}

namespace {

using Log = std::function<void(const std::string&)>;

void check_case_study_options(const CaseStudyOptions& o) {
  check_option(std::isfinite(o.t_comm) && o.t_comm >= 0.0 && o.t_comm <= 5.0, "--t-comm", "must be in [0, 5] s");
  check_option(std::isfinite(o.t_react) && o.t_react >= 0.0 && o.t_react <= 5.0, "--t-react", "must be in [0, 5] s");
  check_option(std::isfinite(o.resume_distance) && o.resume_distance >= 0.0 && o.resume_distance <= 10.0,
               "--resume-distance", "must be in [0, 10] m");
  check_option(std::isfinite(o.lookahead) && o.lookahead <= 5.0, "--lookahead", "must be at most 5 s (negative: automatic)");
  check_option(o.monte_carlo >= 0 && o.monte_carlo <= 10000, "--monte-carlo", "must be in [0, 10000]");
}

// The laws asked for, each checked (UsageError for a bad name or pair) before anything runs.
std::vector<LawSpec> law_specs(const CaseStudyOptions& o) {
  std::vector<std::string> names = split_laws(o.laws);
  if (o.laws.empty() && o.formulation.empty()) names = standard_law_names();
  std::vector<LawSpec> specs;
  for (const std::string& n : names) specs.push_back(standard_spec(n));
  if (!o.formulation.empty()) {
    const std::string solver = o.solver.empty() ? "closed-form" : o.solver;
    specs.push_back(paper_spec(o.formulation + "-" + solver + "-" + o.capsule_rule, o.formulation, solver, o.capsule_rule));
    specs.back().motion = human_motion_options(o.human_motion).model;
    if (specs.back().motion != HumanMotion::None) specs.back().name += "-" + o.human_motion.model;
  } else if (!o.solver.empty()) {
    throw UsageError("--solver: needs --formulation (the custom paper law)");
  }
  for (const LawSpec& s : specs) {
    if (s.formulation.empty()) continue;
    const std::optional<Formulation> f = parse_formulation(s.formulation);
    if (f && *f == Formulation::Exact && s.solver != "native")
      throw UsageError("--formulation: exact is a scaling law only as native's certified answer; use --solver native");
    (void)select(s.formulation, s.solver, s.capsule_rule);
  }
  return specs;
}

pc::SkeletonTrajectory load_operator(const CaseStudyOptions& o, const sim::CellLayout& cell, const Log& log) {
  if (!o.operator_file.empty()) {
    pc::SkeletonTrajectory person = pc::load_skeleton_csv(o.operator_file);
    log("operator " + o.operator_file + ": " + std::to_string(person.size()) + " frames");
    return person;
  }
  pc::SkeletonTrajectory person = sim::animate(sim::OperatorParameters{}, cell, sim::scripted_operator_keys(cell));
  log("operator: scripted (" + std::to_string(person.size()) + " frames, " + fmt("%.1f", person.end_time()) + " s)");
  return person;
}

double seconds_since(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// What every run shares: the path, the body model, the loop's options and the laws.
struct Bench {
  const sim::JointPath& path;
  const pc::BodyModel& body;
  const sim::CaseStudyOptions& options;
  std::vector<LawInstance>& laws;
  double nominal_time;
  const Log& log;
};

// The scripted (or given) operator through every law: the table, summary.json, one CSV per law.
void run_operator(const CaseStudyOptions& o, const Bench& b, const pc::SkeletonTrajectory& person) {
  std::vector<sim::CaseStudySummary> rows;
  json summary = json::array();
  std::vector<sim::CaseStudySample> history;
  for (LawInstance& li : b.laws) {
    const auto t_law = Clock::now();
    sim::CaseStudySummary s = sim::simulate(b.path, &person, b.body, *li.law, b.options, &history);
    s.productivity = b.nominal_time / s.completion_time_s;
    write_history(o.out + "/" + s.law + ".csv", history, b.path.robot().dof());
    b.log(s.law + ": " + (s.finished ? "finished" : "NOT finished") + " at " + fmt("%.2f", s.completion_time_s) + " s, " +
          std::to_string(s.criterion_violations) + " eq.2 violations (" + fmt("%.1f", seconds_since(t_law)) + " s)");
    summary.push_back(summary_json(li.spec, s));
    rows.push_back(s);
  }
  std::ofstream out(o.out + "/summary.json");
  if (!out) throw InputError(o.out + "/summary.json", "--out", "cannot write");
  out << summary.dump(2) << '\n';
  std::printf("case study: %s, %s operator, t_comm %.3f s, t_react %.3f s, resume %.2f m, look-ahead %s; nominal %.2f s\n",
              o.path_file.c_str(), o.operator_file.empty() ? "scripted" : o.operator_file.c_str(), o.t_comm, o.t_react,
              o.resume_distance, o.lookahead < 0 ? "auto" : (fmt("%.3f", o.lookahead) + " s").c_str(), b.nominal_time);
  print_table(rows);
}

struct Samples {
  std::vector<double> time, productivity, stops, stopped, clearance, crit, crit_worst, iso, iso_worst;
  int unfinished = 0;
  void add(const sim::CaseStudySummary& s, double nominal_time) {
    time.push_back(s.completion_time_s);
    productivity.push_back(nominal_time / s.completion_time_s);
    stops.push_back(s.stops);
    stopped.push_back(s.time_stopped_s);
    if (std::isfinite(s.min_clearance_m)) clearance.push_back(s.min_clearance_m);
    crit.push_back(s.criterion_violations);
    crit_worst.push_back(s.criterion_worst_margin_m);
    iso.push_back(s.iso_violations);
    iso_worst.push_back(s.iso_worst_margin_m);
    if (!s.finished) ++unfinished;
  }
  json to_json(const std::string& law) const {
    json j;
    j["law"] = law;
    j["unfinished"] = unfinished;
    j["completion_time_s"] = spread_json(spread(time));
    j["productivity"] = spread_json(spread(productivity));
    j["stops"] = spread_json(spread(stops));
    j["time_stopped_s"] = spread_json(spread(stopped));
    j["min_clearance_m"] = clearance.empty() ? json(nullptr) : spread_json(spread(clearance));
    j["criterion_violations"] = spread_json(spread(crit));
    j["criterion_worst_margin_m"] = spread_json(spread(crit_worst));
    j["iso_violations"] = spread_json(spread(iso));
    j["iso_worst_margin_m"] = spread_json(spread(iso_worst));
    return j;
  }
  void print(const std::string& law) const {
    const auto cell_of = [](const std::vector<double>& v, const char* f) {
      if (v.empty()) return std::string("-");
      const Spread s = spread(v);
      return fmt(f, s.mean) + "±" + fmt(f, s.stddev) + " [" + fmt(f, s.min) + "," + fmt(f, s.max) + "]";
    };
    std::printf("%-13s %20s %18s %18s %20s %22s %20s\n", law.c_str(), cell_of(productivity, "%.2f").c_str(),
                cell_of(stops, "%.0f").c_str(), cell_of(stopped, "%.1f").c_str(), cell_of(clearance, "%.2f").c_str(),
                cell_of(crit, "%.0f").c_str(), cell_of(iso, "%.0f").c_str());
  }
};

// N seeded random operators through every law: the spread table and monte_carlo.json.
void run_monte_carlo(const CaseStudyOptions& o, const Bench& b, const sim::CellLayout& cell) {
  std::vector<Samples> per_law(b.laws.size());
  sim::CaseStudyOptions mc_options = b.options;
  mc_options.record_history = false;
  for (int r = 0; r < o.monte_carlo; ++r) {
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(r);
    const sim::RandomOperator op = sim::random_operator(cell, seed, b.path.duration());
    const pc::SkeletonTrajectory person = sim::animate(op.person, cell, op.keys);
    for (size_t l = 0; l < b.laws.size(); ++l)
      per_law[l].add(sim::simulate(b.path, &person, b.body, *b.laws[l].law, mc_options), b.nominal_time);
    b.log("monte carlo " + std::to_string(r + 1) + "/" + std::to_string(o.monte_carlo) + " (seed " + std::to_string(seed) + ")");
  }
  json mc;
  mc["runs"] = o.monte_carlo;
  mc["seed"] = o.seed;
  mc["seeds"] = "seed + 0 ... seed + runs - 1, one random operator each (sim::random_operator)";
  json list = json::array();
  std::printf("\nmonte carlo: %d random operators (seeds %llu..%llu), mean ± stddev [min, max]\n", o.monte_carlo,
              static_cast<unsigned long long>(o.seed), static_cast<unsigned long long>(o.seed + o.monte_carlo - 1));
  std::printf("%-13s %20s %18s %18s %20s %22s %20s\n", "law", "productivity", "stops", "stopped [s]", "min d [m]",
              "eq.2 violations", "ISO violations");
  for (size_t l = 0; l < b.laws.size(); ++l) {
    list.push_back(per_law[l].to_json(b.laws[l].spec.name));
    per_law[l].print(b.laws[l].spec.name);
  }
  mc["laws"] = list;
  std::ofstream out(o.out + "/monte_carlo.json");
  if (!out) throw InputError(o.out + "/monte_carlo.json", "--out", "cannot write");
  out << mc.dump(2) << '\n';
}

}  // namespace

int run_case_study(const CaseStudyOptions& o) {
  check_case_study_options(o);  // nothing runs on a bad command line
  const std::vector<LawSpec> specs = law_specs(o);
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec || !std::filesystem::is_directory(o.out)) throw InputError(o.out, "--out", "cannot create the folder");
  const Log log = [&](const std::string& line) {
    if (!o.quiet) std::cerr << "case-study: " << line << '\n';
  };
  const auto t_start = Clock::now();

  // The files, read and checked before the IK runs.
  const sim::CaseStudyPath cs = sim::load_case_study_path(o.path_file, o.robot);
  const sim::CellLayout cell;
  const pc::BodyModel body = pc::default_body();
  const pc::SkeletonTrajectory person = load_operator(o, cell, log);
  const auto t_ik = Clock::now();
  const sim::JointPath path = sim::make_joint_path(cs);
  log("path " + o.path_file + ": " + std::to_string(path.grid_tau().size()) + " IK samples, T = " +
      fmt("%.3f", path.duration()) + " s, min sigma_min " + fmt("%.3f", path.report().min_sigma_min) + " (" +
      fmt("%.1f", seconds_since(t_ik)) + " s)");
  pc::write_skeleton_csv(person, o.out + "/operator.csv");

  sim::CaseStudyOptions sim_options;
  sim_options.t_comm = o.t_comm;
  sim_options.t_react = o.t_react;
  sim_options.resume_distance = o.resume_distance;
  sim_options.lookahead = o.lookahead;
  sim_options.human_motion = human_motion_options(o.human_motion);
  std::vector<LawInstance> laws;
  for (const LawSpec& s : specs) laws.push_back(make_law(s, path.robot(), sim_options, body.size()));
  // Productivity is against the nominal law: run it once (without a person it is the same).
  const double nominal_time = nominal_completion_time(path, body, sim_options);

  const Bench bench{path, body, sim_options, laws, nominal_time, log};
  run_operator(o, bench, person);
  if (o.monte_carlo > 0) run_monte_carlo(o, bench, cell);
  log("done in " + fmt("%.1f", seconds_since(t_start)) + " s; files in " + o.out);
  return kExitOk;
}

}  // namespace pathsafe::cli

#else  // without pathsafe::sim (Ceres): the command exists and says why it cannot run

namespace pathsafe::cli {

CLI::App* add_case_study_command(CLI::App& app, CaseStudyOptions& o) {
  CLI::App* cmd = app.add_subcommand("case-study", "The case study of section IV (not in this build: needs pathsafe::sim, Ceres).");
  cmd->allow_extras();
  (void)o;
  return cmd;
}

int run_case_study(const CaseStudyOptions&) {
  throw UsageError("case-study: not in this build (pathsafe::sim needs Ceres; configure with PATHSAFE_WITH_CERES=ON)");
}

}  // namespace pathsafe::cli

#endif
