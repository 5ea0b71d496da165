// `pathsafe study`: reruns the measurements the README reports on seeded
// random states (study_states.hpp), every answer through the cycle (SafetyCycle: rows, solve,
// fail-safe re-check).
//
// 1. Conservatism of eq. (7) on the ABB IRB 140 (Table I): δ_exact − δ_eq14 over states
//    with point obstacles only, and over states with capsules only under the `sound` rule
//    (eq. 7 is sufficient for both, so the difference is ≥ 0); mean and worst. On the
//    capsule states, how often and by how much eq14 under `nearest` exceeds δ_exact (the
//    rule is not sufficient, conventions.md). eq14 by closed-form (eq. 15), exact by native
//    (certified: never above the exact δ, within 1e-3 of it; its bound, gap and bound
//    evaluations are reported; its time is the benchmarks' business). The capsule states also give eq14 under the
//    first revision's `sound` rows (f = d² instead of d² + 2ρd), and the gaps relative to exact.
// 2. Redundancy gain of eq. (11): the KUKA iiwa (7 DOF) with a pose task and the IRB 140
//    with a position task, x' = J q̇_prog, K ε towards a desired pose near the current one;
//    mean δ of eq11 (joint speed limits of the data sheets, `nearest` rule) against eq14
//    with the minimum-norm nominal velocity q̇_nom = J⁺(x' + K ε). A stop counts as δ = 0.
//    Once with K ε and once with ε = 0 (no desired pose: then q̇ = δ q̇_nom is feasible for
//    eq11 whenever q̇_nom is within the limits, so eq11 ≥ eq14 there). eq11 by glpk-simplex
//    (the reference) when built, else native; every eq11 answer is also computed by native
//    and the disagreements counted. On the same states, eq11 (native) under the `sound` rows and
//    under the exact criterion (CycleOptions::criterion): what eq. (2) itself gains over the rows.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/eq14.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/task.hpp"
#include "registry.hpp"
#include "study_states.hpp"

namespace pathsafe::cli {

namespace {

// The state distribution (README, "Study"): q̇ within this share of the speed limits,
// 1–4 obstacles at 2–50 cm from a random link point and ≥ 1 mm from the whole chain.
constexpr double kSpeedShare = 0.9;
constexpr int kMaxObstacles = 4;
constexpr double kMinGap = 0.02, kMaxGap = 0.5;  // [m]
constexpr double kMinClearance = 1e-3;           // [m]
// Desired pose of the task: within 1 cm and 0.02 rad of the current TCP pose, gain K [1/s].
constexpr double kPoseOffset = 0.01, kPoseAngle = 0.02, kGain = 5.0;
// δ differences below this count as equal when counting "higher" / "lower" / "exceeds".
constexpr double kSameDelta = 1e-6;
constexpr int kMaxCount = 1000000;

/// Mean and worst of a sample, and how many entries were counted.
struct Spread {
  int count = 0;
  double sum = 0.0, worst = 0.0;
  void add(double x) {
    worst = count == 0 ? x : std::max(worst, x);
    ++count;
    sum += x;
  }
  double mean() const { return count ? sum / count : 0.0; }
};

/// One cycle of `formulation` on a fresh SafetyCycle (allocates; the study is not timed).
CycleOutput run_cycle(const Robot& robot, Formulation formulation, CapsuleRule rule, Solver& solver,
                      const CycleInput& input, Criterion criterion = Criterion::Rows) {
  CycleOptions options;
  options.formulation = formulation;
  options.capsule_rule = rule;
  options.criterion = criterion;
  options.max_obstacles = std::max(1, input.obstacle_count);
  SafetyCycle cycle(robot, options, solver);
  CycleOutput out;
  cycle.update(input, out);
  return out;
}

std::unique_ptr<Solver> solver_named(std::string_view name) {
  std::unique_ptr<Solver> s = make_solver(name);
  if (!s) throw UsageError("study: solver '" + std::string(name) + "' is not in this build");
  return s;
}

// --- output -----------------------------------------------------------------------------------

std::string fixed(double x, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

std::string percent(int part, int whole) { return whole ? fixed(100.0 * part / whole, 1) + "%" : "n/a"; }

nlohmann::ordered_json spread_json(const Spread& s) {
  return {{"count", s.count}, {"mean", s.mean()}, {"worst", s.count ? nlohmann::ordered_json(s.worst) : nullptr}};
}

// --- 1. conservatism of eq. (7) ---------------------------------------------------------------

/// One state of one measurement, for --states-csv (NaN where a quantity does not apply).
struct StateRow {
  std::string measurement;
  int state = 0;
  double eq14_sound = NAN, eq14_nearest = NAN, exact = NAN, eq11 = NAN, eq14 = NAN;
  double eq14_sound_rev1 = NAN, exact_upper = NAN;
};

struct Conservatism {
  int states = 0;
  Spread gap;            ///< δ_exact − δ_eq14 (the obstacles' sufficient rule)
  int binding = 0;       ///< states with δ_eq14 < 1
  int stops = 0;         ///< states where a cycle did not return Optimal (excluded)
  // capsule states only: eq14 under `nearest` against exact
  int nearest_exceeds = 0;
  Spread nearest_excess;
  // relative gaps (δ_exact − δ_eq14) / δ_exact over states with δ_exact > 0
  Spread relative_gap;
  Spread gap_rev1, relative_gap_rev1;  ///< capsules: the first revision's `sound` rows (f = d²)
  // the certified exact answer
  Spread certified_gap, bound_evaluations;
  int budget_spent = 0;
};

/// eq. 14 under the first revision's `sound` rows: the same corner rows with f = d² instead of
/// d² + 2ρd (conventions.md), d recovered from the row as √(ρ² + f) − ρ, ρ = cone weight / t_b.
double eq14_sound_rev1(const Robot& robot, Solver& solver, const CycleInput& in) {
  CycleOptions options;
  options.formulation = Formulation::Eq14;
  options.capsule_rule = CapsuleRule::Sound;
  options.max_obstacles = std::max(1, in.obstacle_count);
  SafetyCycle cycle(robot, options, solver);
  CycleOutput out;
  cycle.update(in, out);
  ConstraintSet rows(cycle.rows().size());
  for (ConstraintRow row : cycle.rows()) {
    if (row.kind == RowKind::Corner && row.braking_time > 0.0) {
      const double rho = row.cone_weight / row.braking_time;
      const double d = std::sqrt(rho * rho + row.f) - rho;
      row.f = d * d;
    }
    rows.push(row);
  }
  const OneVariableLp::Result r = solve_eq14(rows, cycle.nominal_point_velocities());
  return r.status == Status::Optimal ? r.delta : 0.0;
}

Conservatism measure_conservatism(const StudyOptions& o, bool capsules, std::vector<StateRow>* rows) {
  const Robot robot = study_irb140();
  std::unique_ptr<Solver> eq14 = solver_named("closed-form");
  std::unique_ptr<Solver> exact = solver_named("native");
  Conservatism c;
  for (int k = 0; k < o.count; ++k) {
    StudySampler rnd(o.seed, capsules ? "conservatism-capsules" : "conservatism-points", static_cast<std::uint64_t>(k));
    CycleInput in;
    in.q = rnd.joint_positions(robot.dof());
    in.qdot_nom = rnd.joint_velocity(robot, kSpeedShare);
    Kinematics kin;
    forward_kinematics(robot, in.q, kin);
    const int count = 1 + static_cast<int>(rnd.uniform(0.0, kMaxObstacles)) % kMaxObstacles;
    const std::vector<Obstacle> obstacles = rnd.obstacles(kin, count, capsules ? 1.0 : 0.0, kMinGap, kMaxGap, kMinClearance);
    in.obstacles = obstacles.data();
    in.obstacle_count = static_cast<int>(obstacles.size());
    ++c.states;
    const CycleOutput sound = run_cycle(robot, Formulation::Eq14, CapsuleRule::Sound, *eq14, in);
    const CycleOutput ex = run_cycle(robot, Formulation::Exact, CapsuleRule::Sound, *exact, in);
    if (sound.status != Status::Optimal || ex.status != Status::Optimal) {
      ++c.stops;
      continue;
    }
    c.gap.add(ex.delta - sound.delta);
    if (ex.delta > 0.0) c.relative_gap.add((ex.delta - sound.delta) / ex.delta);
    if (sound.delta < 1.0) ++c.binding;
    c.certified_gap.add(ex.certificate.gap);
    c.bound_evaluations.add(ex.certificate.evaluations);
    if (ex.certificate.budget_spent) ++c.budget_spent;
    StateRow row;
    row.measurement = capsules ? "conservatism capsules" : "conservatism points";
    row.state = k;
    row.eq14_sound = sound.delta;
    row.exact = ex.delta;
    row.exact_upper = ex.certificate.upper;
    if (capsules) {
      row.eq14_sound_rev1 = eq14_sound_rev1(robot, *eq14, in);
      c.gap_rev1.add(ex.delta - row.eq14_sound_rev1);
      if (ex.delta > 0.0) c.relative_gap_rev1.add((ex.delta - row.eq14_sound_rev1) / ex.delta);
      const CycleOutput nearest = run_cycle(robot, Formulation::Eq14, CapsuleRule::Nearest, *eq14, in);
      if (nearest.status == Status::Optimal) row.eq14_nearest = nearest.delta;
      if (nearest.status == Status::Optimal && nearest.delta > ex.delta + kSameDelta) {
        ++c.nearest_exceeds;
        c.nearest_excess.add(nearest.delta - ex.delta);
      }
    }
    if (rows) rows->push_back(row);
  }
  return c;
}

// --- 2. redundancy gain of eq. (11) -------------------------------------------------------------

struct Redundancy {
  std::string robot, task;
  bool feedback = true;  ///< K ε towards a desired pose (else ε = 0, no desired pose)
  int states = 0;
  Spread eq11, eq14, gain;  ///< δ (a stop as 0) and δ_eq11 − δ_eq14
  int higher = 0, lower = 0;
  int eq11_stops = 0, eq14_stops = 0;
  int cross_check_differs = 0;  ///< eq11 by native differs from the main solver (status or δ)
  Spread eq11_sound, eq11_exact;  ///< eq11 (native) under the `sound` rows and the exact criterion
  Spread exact_gap;               ///< the exact criterion's certified gap (solved states)
  int exact_closed = 0;           ///< states whose gap closed within the tolerance
};

Redundancy measure_redundancy(const StudyOptions& o, const Robot& robot, TaskSpace space, bool feedback,
                              std::string_view stream, Solver& lp, std::vector<StateRow>* rows) {
  std::unique_ptr<Solver> eq14 = solver_named("closed-form");
  std::unique_ptr<Solver> cross_check = solver_named("native");
  Redundancy r;
  r.robot = robot.name;
  r.task = space == TaskSpace::Pose ? "pose" : "position";
  r.feedback = feedback;
  for (int k = 0; k < o.count; ++k) {
    StudySampler rnd(o.seed, stream, static_cast<std::uint64_t>(k));
    const JointVector q = rnd.joint_positions(robot.dof());
    const JointVector qdot_prog = rnd.joint_velocity(robot, kSpeedShare);
    Kinematics kin;
    forward_kinematics(robot, q, kin);
    const int count = 1 + static_cast<int>(rnd.uniform(0.0, kMaxObstacles)) % kMaxObstacles;
    const std::vector<Obstacle> obstacles = rnd.obstacles(kin, count, 0.5, kMinGap, kMaxGap, kMinClearance);

    Task task;
    task.space = space;
    TaskJacobian J;
    task_jacobian(kin, task.position_only(), J);
    task.xdot = J * qdot_prog;
    const DesiredPose x_des = rnd.desired_pose_near(kin, kPoseOffset, kPoseAngle);  // drawn either way
    if (feedback) task.x_des = x_des;
    task.K = TaskVector::Constant(task.size(), kGain);
    const TaskVector feedback = task.K.cwiseProduct(task_error(task, kin));
    // q̇_nom = J⁺(x' + K ε): the minimum-norm joint velocity of the whole task velocity.
    const Eigen::MatrixXd Jd = J;
    const Eigen::VectorXd target = task.xdot + feedback;
    const Eigen::VectorXd qdot_nom = Jd.completeOrthogonalDecomposition().solve(target);

    CycleInput in;
    in.q = q;
    in.qdot_nom = qdot_nom;
    in.obstacles = obstacles.data();
    in.obstacle_count = static_cast<int>(obstacles.size());
    in.task = &task;
    ++r.states;
    const CycleOutput s11 = run_cycle(robot, Formulation::Eq11, CapsuleRule::Nearest, lp, in);
    const CycleOutput s14 = run_cycle(robot, Formulation::Eq14, CapsuleRule::Nearest, *eq14, in);
    const CycleOutput c11 = run_cycle(robot, Formulation::Eq11, CapsuleRule::Nearest, *cross_check, in);
    if (c11.status != s11.status || std::abs(c11.delta - s11.delta) > kSameDelta) ++r.cross_check_differs;
    const CycleOutput sound11 = run_cycle(robot, Formulation::Eq11, CapsuleRule::Sound, *cross_check, in);
    const CycleOutput exact11 =
        run_cycle(robot, Formulation::Eq11, CapsuleRule::Sound, *cross_check, in, Criterion::Exact);
    r.eq11_sound.add(sound11.delta);
    r.eq11_exact.add(exact11.delta);
    if (exact11.status == Status::Optimal) {
      r.exact_gap.add(exact11.certificate.gap);
      if (!exact11.certificate.budget_spent) ++r.exact_closed;
    }
    if (s11.status != Status::Optimal) ++r.eq11_stops;
    if (s14.status != Status::Optimal) ++r.eq14_stops;
    r.eq11.add(s11.delta);
    r.eq14.add(s14.delta);
    r.gain.add(s11.delta - s14.delta);
    if (s11.delta > s14.delta + kSameDelta) ++r.higher;
    if (s11.delta < s14.delta - kSameDelta) ++r.lower;
    if (rows) {
      StateRow row;
      row.measurement = "redundancy " + r.robot + " " + r.task + (r.feedback ? " K eps" : " eps = 0");
      row.state = k;
      row.eq11 = s11.delta;
      row.eq14 = s14.delta;
      rows->push_back(row);
    }
  }
  return r;
}

void write_states_csv(const std::string& path, const std::vector<StateRow>& rows) {
  std::ofstream out(path);
  if (!out) throw UsageError("--states-csv: cannot write '" + path + "'");
  out << "measurement,state,eq14_sound,eq14_nearest,exact,eq11,eq14,eq14_sound_rev1,exact_upper\n";
  const auto value = [](double x) { return std::isnan(x) ? std::string() : fixed(x, 12); };
  for (const StateRow& r : rows)
    out << '"' << r.measurement << "\"," << r.state << ',' << value(r.eq14_sound) << ',' << value(r.eq14_nearest) << ','
        << value(r.exact) << ',' << value(r.eq11) << ',' << value(r.eq14) << ',' << value(r.eq14_sound_rev1) << ','
        << value(r.exact_upper) << '\n';
  out.flush();
  if (!out) throw UsageError("--states-csv: write to '" + path + "' failed");
}

}  // namespace

CLI::App* add_study_command(CLI::App& app, StudyOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "study", "Rerun the README's measurements: conservatism of eq. (7), nearest vs exact, redundancy gain of eq. (11).");
  cmd->add_option("--count", o.count, "random states per measurement")
      ->check(CLI::Range(1, kMaxCount))
      ->capture_default_str();
  // Digits only, at most 2^64 − 1: CLI11 would wrap "-1" around and let an overflow through.
  const CLI::Validator unsigned_integer(
      [](std::string& text) {
        const std::string max = "18446744073709551615";  // 2^64 − 1
        const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        const bool fits = text.size() < max.size() || (text.size() == max.size() && text <= max);
        return digits && fits ? std::string() : "must be an unsigned 64-bit integer (got '" + text + "')";
      },
      "UINT64");
  cmd->add_option("--seed", o.seed, "seed of the random states (unsigned 64-bit)")
      ->check(unsigned_integer)
      ->capture_default_str();
  cmd->add_flag("--json", o.json, "print one JSON object instead of a summary");
  cmd->add_option("--states-csv", o.states_csv,
                  "also write every state's delta per measurement to this CSV "
                  "(measurement,state,eq14_sound,eq14_nearest,exact,eq11,eq14,eq14_sound_rev1,exact_upper;\n"
                  "empty where it does not apply)");
  cmd->footer(
      "States: q uniform in [-pi, pi], qdot within 90% of the data-sheet speed limits, 1-4 obstacles\n"
      "0.02-0.5 m from a random link point and >= 1 mm from the chain. Exit: 0 printed; 2 bad options.\n");
  return cmd;
}

namespace {

nlohmann::ordered_json conservatism_json(const Conservatism& c) {
  nlohmann::ordered_json j{{"states", c.states},
                           {"delta_exact_minus_eq14", spread_json(c.gap)},
                           {"relative_gap", spread_json(c.relative_gap)},
                           {"eq14_below_one", c.binding},
                           {"stops", c.stops},
                           {"certified_exact", {{"gap", spread_json(c.certified_gap)},
                                                {"bound_evaluations", spread_json(c.bound_evaluations)},
                                                {"budget_spent", c.budget_spent}}}};
  if (c.gap_rev1.count > 0) {
    j["delta_exact_minus_eq14_rev1"] = spread_json(c.gap_rev1);
    j["relative_gap_rev1"] = spread_json(c.relative_gap_rev1);
  }
  return j;
}

nlohmann::ordered_json redundancy_json(const Redundancy& r, const std::string& lp_name) {
  return nlohmann::ordered_json{{"robot", r.robot},
                                {"task", r.task},
                                {"feedback", r.feedback ? "K eps towards a desired pose" : "none (eps = 0)"},
                                {"eq11_solver", lp_name},
                                {"eq11_native_differs", r.cross_check_differs},
                                {"capsule_rule", "nearest"},
                                {"states", r.states},
                                {"mean_delta_eq11", r.eq11.mean()},
                                {"mean_delta_eq14", r.eq14.mean()},
                                {"mean_gain", r.gain.mean()},
                                {"eq11_higher", r.higher},
                                {"eq11_lower", r.lower},
                                {"eq11_stops", r.eq11_stops},
                                {"eq14_stops", r.eq14_stops},
                                {"exact_criterion", {{"solver", "native"},
                                                     {"mean_delta_eq11_sound", r.eq11_sound.mean()},
                                                     {"mean_delta_eq11_exact", r.eq11_exact.mean()},
                                                     {"gap", spread_json(r.exact_gap)},
                                                     {"gap_closed", r.exact_closed}}}};
}

void print_study_json(const StudyOptions& o, const std::string& command, const std::string& lp_name,
                      const Conservatism& points, const Conservatism& capsules,
                      const std::vector<Redundancy>& redundancy) {
  nlohmann::ordered_json j;
  j["command"] = command;
  j["count"] = o.count;
  j["seed"] = o.seed;
  j["conservatism"] = {{"robot", study_irb140().name},
                       {"eq14_solver", "closed-form"},
                       {"exact_solver", "native"},
                       {"points", conservatism_json(points)},
                       {"capsules_sound", conservatism_json(capsules)}};
  j["nearest_vs_exact"] = {{"states", capsules.gap.count},
                           {"exceeds", capsules.nearest_exceeds},
                           {"share", capsules.gap.count ? double(capsules.nearest_exceeds) / capsules.gap.count : 0.0},
                           {"excess", spread_json(capsules.nearest_excess)}};
  nlohmann::ordered_json red = nlohmann::ordered_json::array();
  for (const Redundancy& r : redundancy) red.push_back(redundancy_json(r, lp_name));
  j["redundancy"] = red;
  std::cout << j.dump() << '\n';
}

void print_conservatism_line(const char* what, const Conservatism& c) {
  std::cout << "  " << what << c.gap.count << " states: delta_exact - delta_eq14 mean " << fixed(c.gap.mean())
            << ", worst " << fixed(c.gap.worst) << ", relative mean " << fixed(c.relative_gap.mean())
            << " (eq14 < 1 in " << c.binding << "; stops " << c.stops << ")\n";
  if (c.gap_rev1.count > 0)
    std::cout << "  capsules, sound rev1 (f = d^2): delta_exact - delta_eq14 mean " << fixed(c.gap_rev1.mean())
              << ", worst " << fixed(c.gap_rev1.worst) << ", relative mean " << fixed(c.relative_gap_rev1.mean())
              << "\n";
  std::cout << "    certified exact: gap mean " << fixed(c.certified_gap.mean(), 6) << ", worst "
            << fixed(c.certified_gap.worst, 6) << "; bound evaluations mean " << fixed(c.bound_evaluations.mean(), 1)
            << ", worst " << fixed(c.bound_evaluations.worst, 0) << "; budget spent " << c.budget_spent << "\n";
}

void print_study_text(const std::string& command, const std::string& lp_name, const Conservatism& points,
                      const Conservatism& capsules, const std::vector<Redundancy>& redundancy) {
  std::cout << command << "\n"
            << "conservatism of eq. (7), " << study_irb140().name << ", eq14 closed-form, exact native:\n";
  print_conservatism_line("point obstacles     ", points);
  print_conservatism_line("capsules, sound     ", capsules);
  std::cout << "  capsules, nearest   eq14 exceeds exact in " << capsules.nearest_exceeds << " of " << capsules.gap.count
            << " states (" << percent(capsules.nearest_exceeds, capsules.gap.count) << "): mean excess "
            << fixed(capsules.nearest_excess.mean()) << ", worst " << fixed(capsules.nearest_excess.worst) << "\n"
            << "redundancy gain of eq. (11) (" << lp_name << ", nearest rule, speed limits) against eq14 with "
            << "qdot_nom = J+(x' + K eps):\n";
  for (const Redundancy& r : redundancy)
    std::cout << "  " << r.robot << ", " << r.task << " task, " << (r.feedback ? "with K eps" : "eps = 0") << ": "
              << r.states << " states: mean delta eq11 "
              << fixed(r.eq11.mean()) << ", eq14 " << fixed(r.eq14.mean()) << ", gain " << fixed(r.gain.mean())
              << "; eq11 higher in " << percent(r.higher, r.states) << ", lower in " << percent(r.lower, r.states)
              << "; stops eq11 " << r.eq11_stops << ", eq14 " << r.eq14_stops << "; eq11 by native differs in "
              << r.cross_check_differs << "\n"
              << "    exact criterion (native, sound capsules): mean delta eq11 rows " << fixed(r.eq11_sound.mean())
              << ", eq11 exact " << fixed(r.eq11_exact.mean()) << "; certified gap mean " << fixed(r.exact_gap.mean())
              << ", worst " << fixed(r.exact_gap.worst) << ", closed in " << r.exact_closed << "\n";
}

}  // namespace

int run_study(const StudyOptions& o) {
  if (o.count < 1 || o.count > kMaxCount) throw UsageError("study: --count must be in [1, " + std::to_string(kMaxCount) + "]");
  const std::string lp_name = make_solver("glpk-simplex") ? "glpk-simplex" : "native";
  std::unique_ptr<Solver> lp = solver_named(lp_name);

  std::vector<StateRow> state_rows;
  std::vector<StateRow>* rows = o.states_csv.empty() ? nullptr : &state_rows;
  const Conservatism points = measure_conservatism(o, false, rows);
  const Conservatism capsules = measure_conservatism(o, true, rows);
  std::vector<Redundancy> redundancy;
  for (bool feedback : {true, false}) {
    redundancy.push_back(
        measure_redundancy(o, study_iiwa(), TaskSpace::Pose, feedback, "redundancy-iiwa-pose", *lp, rows));
    redundancy.push_back(measure_redundancy(o, study_irb140(), TaskSpace::Position, feedback,
                                            "redundancy-irb140-position", *lp, rows));
  }
  if (rows) write_states_csv(o.states_csv, state_rows);
  const std::string command = "pathsafe study --count " + std::to_string(o.count) + " --seed " + std::to_string(o.seed);

  if (o.json) {
    print_study_json(o, command, lp_name, points, capsules, redundancy);
  } else {
    print_study_text(command, lp_name, points, capsules, redundancy);
  }
  return kExitOk;
}

}  // namespace pathsafe::cli
