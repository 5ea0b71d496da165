// The command line (README, "Command line"), run as a separate process: exit codes, the JSON of
// `eval`, one-line error messages naming file and field, and the CSV of `region`.

#include <gtest/gtest.h>
#include "support/backends.hpp"
#include "support/process.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

using pathsafe::test::cli_path;
using pathsafe::test::slurp;
using pathsafe::test::source_dir;
using CliRun = pathsafe::test::ProcessRun;
fs::path scratch_dir() { return pathsafe::test::scratch_dir("cli_test"); }
/// Runs the CLI from the repository root (so that relative paths in messages stay short).
CliRun run_cli(const std::vector<std::string>& args) { return pathsafe::test::run_cli(args); }

std::vector<std::string> eval_args(const std::string& scenario, const std::string& formulation = "eq14",
                                   const std::string& solver = "closed-form") {
  return {"eval", scenario, "--formulation", formulation, "--solver", solver, "--json"};
}

Json eval_json(const std::string& scenario, const std::string& formulation = "eq14",
               const std::string& solver = "closed-form") {
  const CliRun r = run_cli(eval_args(scenario, formulation, solver));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  try {
    return Json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON: " << e.what() << "\n" << r.out;
    return Json::object();
  }
}

/// q̇_nom of a scenario file in rad/s, read independently of the library's loader.
std::vector<double> nominal_qdot(const std::string& scenario) {
  const Json j = Json::parse(slurp(fs::path(source_dir()) / scenario));
  std::vector<double> out;
  for (const Json& v : j.at("qdot_deg_s")) out.push_back(v.get<double>() * kPi / 180.0);
  return out;
}

size_t lines(const std::string& s) { return static_cast<size_t>(std::count(s.begin(), s.end(), '\n')); }

// ---------------------------------------------------------------- eval

TEST(CliEval, Fig3JsonHasEverySpecField) {
  PATHSAFE_REQUIRE_CLI();
  const std::string scenario = "data/scenarios/fig3.json";
  const Json j = eval_json(scenario);
  for (const char* key : {"formulation", "solver", "capsule_rule", "status", "delta", "qdot", "min_distance",
                          "solve_time_us", "binding", "robot"}) {
    EXPECT_TRUE(j.contains(key)) << key << " missing in " << j.dump();
  }
  EXPECT_EQ(j.value("formulation", ""), "eq14");
  EXPECT_EQ(j.value("solver", ""), "closed-form");
  EXPECT_EQ(j.value("capsule_rule", ""), "nearest");
  EXPECT_EQ(j.value("status", ""), "optimal");
  EXPECT_FALSE(j.contains("reason"));
  const double delta = j.value("delta", -1.0);
  EXPECT_GE(delta, 0.0);
  EXPECT_LE(delta, 1.0);
  EXPECT_LT(delta, 1.0);  // obstacle 0 binds at this state
  const std::vector<double> qdot_nom = nominal_qdot(scenario);
  ASSERT_TRUE(j["qdot"].is_array());
  ASSERT_EQ(j["qdot"].size(), qdot_nom.size());
  for (size_t i = 0; i < qdot_nom.size(); ++i) EXPECT_NEAR(j["qdot"][i].get<double>(), delta * qdot_nom[i], 1e-12);
  ASSERT_TRUE(j["min_distance"].is_number());
  EXPECT_GT(j["min_distance"].get<double>(), 0.0);
  EXPECT_GE(j.value("solve_time_us", -1.0), 0.0);
  ASSERT_TRUE(j["binding"].is_object());
  EXPECT_GE(j["binding"].value("link", 0), 1);
  EXPECT_EQ(j["binding"].value("obstacle", -1), 0);
  EXPECT_GE(j["binding"].value("row", -1), 0);
}

TEST(CliEval, FreeSpaceGivesFullSpeed) {
  PATHSAFE_REQUIRE_CLI();
  const Json j = eval_json("data/scenarios/free_space.json");
  EXPECT_EQ(j.value("status", ""), "optimal");
  EXPECT_EQ(j.value("delta", -1.0), 1.0);
  EXPECT_TRUE(j["binding"].is_null());
  EXPECT_NEAR(j.value("min_distance", -1.0), 5.0, 1e-12);
  const std::vector<double> qdot_nom = nominal_qdot("data/scenarios/free_space.json");
  for (size_t i = 0; i < qdot_nom.size(); ++i) EXPECT_NEAR(j["qdot"][i].get<double>(), qdot_nom[i], 1e-12);
}

TEST(CliEval, ContactGivesAStop) {
  PATHSAFE_REQUIRE_CLI();
  const Json j = eval_json("data/scenarios/contact_forearm.json");
  EXPECT_EQ(j.value("status", ""), "optimal");  // δ = 0 is the solution here, not a failure
  EXPECT_EQ(j.value("delta", -1.0), 0.0);
  EXPECT_NEAR(j.value("min_distance", -1.0), 0.0, 1e-12);
  for (const Json& v : j["qdot"]) EXPECT_EQ(v.get<double>(), 0.0);
  EXPECT_TRUE(j["binding"].is_object());
}

TEST(CliEval, NoObstaclesGivesNullDistance) {
  PATHSAFE_REQUIRE_CLI();
  const fs::path file = scratch_dir() / "no_obstacles.json";
  std::ofstream(file) << R"({"robot": ")" << source_dir() << R"(/data/robots/abb_irb140.json",
    "q_deg": [20, -20, 40, 0, 0, 0], "qdot_deg_s": [100, 20, 50, 0, 10, 10], "obstacles": []})";
  const Json j = eval_json(file.string());
  EXPECT_TRUE(j["min_distance"].is_null()) << j.dump();
  EXPECT_EQ(j.value("delta", -1.0), 1.0);
}

TEST(CliEval, AStopIsAResultAndExitsZero) {
  PATHSAFE_REQUIRE_CLI();
  // q5 = 0 is a wrist singularity of the Table I chain: eq. 12 must stop with `singular`.
  const CliRun r = run_cli(eval_args("data/scenarios/fig3.json", "eq12", "closed-form"));
  if (r.code == 2 && r.err.find("no solver") != std::string::npos) GTEST_SKIP() << "eq12/closed-form not built";
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j.value("status", ""), "singular");
  EXPECT_EQ(j.value("delta", -1.0), 0.0);
  for (const Json& v : j["qdot"]) EXPECT_EQ(v.get<double>(), 0.0);
  EXPECT_FALSE(j.value("reason", "").empty());
}

TEST(CliEval, HumanReadableSummaryHasTheSameFacts) {
  PATHSAFE_REQUIRE_CLI();
  const Json j = eval_json("data/scenarios/fig3.json");
  const CliRun r = run_cli({"eval", "data/scenarios/fig3.json", "--formulation", "eq14", "--solver", "closed-form"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* word : {"status", "optimal", "delta", "qdot", "min distance", "binding", "solve time", "eq14",
                           "closed-form"}) {
    EXPECT_NE(r.out.find(word), std::string::npos) << word << "\n" << r.out;
  }
  char delta[32];
  std::snprintf(delta, sizeof delta, "%.6f", j.value("delta", -1.0));
  EXPECT_NE(r.out.find(delta), std::string::npos) << r.out;
}

TEST(CliEval, SoundCapsuleRuleIsAccepted) {
  PATHSAFE_REQUIRE_CLI();
  const CliRun r = run_cli({"eval", "data/scenarios/fig3.json", "--formulation", "eq14", "--solver", "closed-form",
                     "--capsule-rule", "sound", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j.value("capsule_rule", ""), "sound");
  EXPECT_LE(j.value("delta", 2.0), eval_json("data/scenarios/fig3.json").value("delta", -1.0) + 1e-12)
      << "sound rows are at least as strict as the nearest rule here";
}

// --human-motion: worst-case equals the paper's law on obstacles grown by hand (v_h t_b + Z_d;
// every link of Table I has t_b = 0.377 s), and the measured velocity lies between the two.
TEST(CliEval, HumanMotionGrowsTheObstaclesAndIsReported) {
  PATHSAFE_REQUIRE_CLI();
  const std::string scenario = "data/scenarios/fig3_moving.json";
  const auto delta = [&](const std::string& model, const std::string& file) {
    std::vector<std::string> args = eval_args(file);
    for (const char* a : {"--capsule-rule", "sound", "--human-motion"}) args.push_back(a);
    args.push_back(model);
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.code, 0) << r.err;
    const Json j = Json::parse(r.out);
    EXPECT_EQ(j.contains("human_motion"), model != "none");
    if (model != "none") {
      EXPECT_EQ(j["human_motion"]["model"], model);
    }
    return j["delta"].get<double>();
  };
  const double paper = delta("none", scenario), worst = delta("worst-case", scenario);
  const double measured = delta("measured", scenario);
  EXPECT_EQ(paper, 1.0);
  EXPECT_GT(worst, 0.0);
  EXPECT_LT(worst, measured);
  EXPECT_LT(measured, paper);

  Json grown = Json::parse(slurp(fs::path(source_dir()) / scenario));
  grown["robot"] = (fs::path(source_dir()) / "data/robots/abb_irb140.json").string();
  const double extra = 1.6 * 0.377 + 0.05;
  for (Json& o : grown["obstacles"]) {
    if (o.contains("point")) {
      o = Json{{"capsule", {{"a", o["point"]}, {"b", o["point"]}, {"radius", extra}}}};
    } else {
      o["capsule"]["radius"] = o["capsule"]["radius"].get<double>() + extra;
    }
  }
  const fs::path file = scratch_dir() / "fig3_grown_by_hand.json";
  std::ofstream(file) << grown.dump(2);
  EXPECT_NEAR(delta("none", file.string()), worst, 1e-12);
}

TEST(CliVersion, PrintsTheVersion) {
  PATHSAFE_REQUIRE_CLI();
  const CliRun r = run_cli({"--version"});
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out.rfind("pathsafe ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("eq14/closed-form"), std::string::npos) << r.out;
}

TEST(CliEval, UrdfRobotGivesTheManufacturerDhDelta) {
  PATHSAFE_REQUIRE_CLI();
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"eq14", "closed-form"}, {"eq14", "native"}, {"eq12", "closed-form"}, {"eq11", "native"},
      {"eq11", "glpk-simplex"}, {"exact", "native"}};
  for (const auto& [formulation, solver] : pairs) {
    if (pathsafe::test::find_backend(solver) == nullptr) continue;
    SCOPED_TRACE(formulation + "/" + solver);
    const Json dh = eval_json("data/scenarios/irb140_manufacturer_pose.json", formulation, solver);
    const Json urdf = eval_json("data/scenarios/irb140_urdf_pose.json", formulation, solver);
    EXPECT_EQ(urdf.value("status", "?"), dh.value("status", "!"));
    EXPECT_NEAR(urdf.value("delta", -1.0), dh.value("delta", -2.0), 1e-9);
    EXPECT_GT(dh.value("delta", 0.0), 0.0);
  }
}

// ---------------------------------------------------------------- bad input: exit 2, one line

struct BadCase {
  std::string name;
  std::vector<std::string> args;
  std::vector<std::string> expected;  // substrings of the one stderr line (file, field, …)
};

void expect_bad(const BadCase& c) {
  SCOPED_TRACE(c.name);
  const CliRun r = run_cli(c.args);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << "exactly one line on stderr:\n" << r.err;
  EXPECT_EQ(r.out, "") << "no result on stdout";
  for (const std::string& s : c.expected) EXPECT_NE(r.err.find(s), std::string::npos) << "'" << s << "' in: " << r.err;
}

std::vector<std::string> eval_bad(const std::string& fixture) {
  return eval_args("tests/data/bad/" + fixture);
}

TEST(CliBadInput, EveryKindExitsTwoWithOneLineNamingFileAndField) {
  PATHSAFE_REQUIRE_CLI();
  const std::vector<BadCase> cases = {
      {"missing file", eval_bad("does_not_exist.json"), {"does_not_exist.json", "file"}},
      {"malformed JSON", eval_bad("malformed.json"), {"malformed.json", "JSON", "byte"}},
      {"q_deg with 5 values", eval_bad("q_deg_five_values.json"), {"q_deg_five_values.json", "q_deg", "6 values"}},
      {"Inf (1e999)", eval_bad("infinite_number.json"), {"infinite_number.json", "obstacles[0].point[1]", "finite"}},
      {"negative radius", eval_bad("negative_radius.json"), {"negative_radius.json", "obstacles[1].capsule.radius"}},
      {"negative braking time (inline robot)", eval_bad("negative_braking_time.json"),
       {"negative_braking_time.json", "robot.joints[2].braking_time"}},
      {"negative braking time (robot file)", eval_bad("uses_bad_robot_file.json"),
       {"robot_negative_braking_time.json", "joints[1].braking_time"}},
      {"missing robot file", eval_bad("missing_robot_file.json"), {"missing_robot_file.json", "robot"}},
      {"negative t_comm", eval_bad("negative_t_comm.json"), {"negative_t_comm.json", "t_comm"}},
      {"unknown key", eval_bad("unknown_key.json"), {"unknown_key.json", "t_reacct", "unknown key"}},
      {"empty key (found by fuzzing)", eval_bad("empty_key.json"), {"empty_key.json", ": \"\": unknown key"}},
      {"newline in a key (found by fuzzing)", eval_bad("newline_in_key.json"),
       {"newline_in_key.json", "t_react\\x0aq_deg", "unknown key"}},
      {"duplicate key", eval_bad("duplicate_key.json"), {"duplicate_key.json", "q_deg", "duplicate"}},
      {"point and capsule", eval_bad("point_and_capsule.json"), {"point_and_capsule.json", "obstacles[0]"}},
      {"zero quaternion", eval_bad("zero_quaternion.json"), {"zero_quaternion.json", "task.x_des.quaternion_wxyz"}},
      {"wrong type", eval_bad("wrong_type.json"), {"wrong_type.json", "qdot_deg_s"}},
      {"unknown formulation", eval_args("data/scenarios/fig3.json", "eq99"),
       {"--formulation", "eq99", "eq11", "eq12", "eq14", "exact"}},
      {"unknown solver", eval_args("data/scenarios/fig3.json", "eq14", "cplex"),
       {"--solver", "cplex", "closed-form", "glpk-simplex"}},
      {"unknown capsule rule",
       {"eval", "data/scenarios/fig3.json", "--formulation", "eq14", "--solver", "closed-form", "--capsule-rule",
        "farthest"},
       {"--capsule-rule", "farthest", "nearest", "sound"}},
      {"unknown criterion",
       {"eval", "data/scenarios/fig3_position.json", "--formulation", "eq11", "--solver", "native", "--criterion",
        "sampled"},
       {"--criterion", "sampled", "rows", "exact"}},
      {"exact criterion for eq14",
       {"eval", "data/scenarios/fig3.json", "--formulation", "eq14", "--solver", "native", "--criterion", "exact"},
       {"--criterion", "eq11", "eq12"}},
      {"exact tolerance out of range",
       {"eval", "data/scenarios/fig3.json", "--formulation", "exact", "--solver", "native", "--exact-tol", "0"},
       {"--exact-tol"}},
      {"infinite obstacle velocity", eval_bad("infinite_velocity.json"),
       {"infinite_velocity.json", "obstacles[0].velocity[1]", "finite"}},
      {"one capsule end velocity", eval_bad("capsule_one_velocity.json"),
       {"capsule_one_velocity.json", "obstacles[0].capsule.velocity_b"}},
      {"unknown human motion",
       {"eval", "data/scenarios/fig3.json", "--formulation", "eq14", "--solver", "closed-form", "--human-motion",
        "walking"},
       {"--human-motion", "walking", "none", "worst-case", "measured"}},
      {"negative human speed",
       {"eval", "data/scenarios/fig3.json", "--formulation", "eq14", "--solver", "closed-form", "--human-speed", "-1"},
       {"--human-speed", ">= 0"}},
      {"NaN intrusion",
       {"eval", "data/scenarios/fig3.json", "--formulation", "eq14", "--solver", "closed-form", "--intrusion", "nan"},
       {"--intrusion", "finite"}},
      {"non-numeric sensing uncertainty",
       {"compare", "data/scenarios/fig3.json", "--sensing-uncertainty", "abc"}, {"--sensing-uncertainty", "abc"}},
      {"floating joint in a URDF", eval_bad("uses_floating_joint_urdf.json"),
       {"floating_joint.urdf", "joint \"j2\".type", "floating"}},
      {"URDF sidecar without braking times", eval_bad("urdf_missing_braking_time.json"),
       {"urdf_missing_braking_time.json", "robot.braking_time", "missing"}},
      {"missing argument", {"eval", "--formulation", "eq14", "--solver", "closed-form"}, {"SCENARIO"}},
      {"missing subcommand", {}, {"subcommand"}},
      {"unknown option", {"eval", "data/scenarios/fig3.json", "--formulation", "eq14", "--solver", "closed-form",
                          "--jsn"},
       {"--jsn"}},
  };
  for (const BadCase& c : cases) expect_bad(c);
}

// Robot::link_radius: a wrong count or a negative radius stops every command that reads the robot.
TEST(CliBadInput, BadLinkRadiusExitsTwoNamingTheField) {
  PATHSAFE_REQUIRE_CLI();
  const std::string negative = "tests/data/bad/negative_link_radius.json";
  const std::string wrong_size = "tests/data/bad/link_radius_wrong_size.json";
  const std::vector<BadCase> cases = {
      {"negative link radius", eval_args(negative), {"negative_link_radius.json", "robot.link_radius[1]", "≥ 0"}},
      {"negative link radius, exact on native", eval_args(negative, "exact", "native"),
       {"negative_link_radius.json", "robot.link_radius[1]"}},
      {"link radius count", eval_args(wrong_size), {"link_radius_wrong_size.json", "robot.link_radius", "3 values"}},
      {"compare", {"compare", negative}, {"negative_link_radius.json", "robot.link_radius[1]"}},
      {"region", {"region", wrong_size}, {"link_radius_wrong_size.json", "robot.link_radius"}},
  };
  for (const BadCase& c : cases) expect_bad(c);
}

TEST(CliBadInput, FormulationThatNeedsATaskWithoutOne) {
  PATHSAFE_REQUIRE_CLI();
  const fs::path file = scratch_dir() / "no_task.json";
  std::ofstream(file) << R"({"robot": ")" << source_dir() << R"(/data/robots/abb_irb140.json",
    "q_deg": [20, -20, 40, 0, 30, 0], "qdot_deg_s": [100, 20, 50, 0, 10, 10], "obstacles": []})";
  const CliRun probe = run_cli(eval_args(file.string(), "eq12"));
  if (probe.err.find("no solver") != std::string::npos) GTEST_SKIP() << "eq12/closed-form not built";
  expect_bad({"eq12 without a task", eval_args(file.string(), "eq12"), {"no_task.json", "task"}});
}

TEST(CliBadInput, PairNotInThisBuildListsTheAvailablePairs) {
  PATHSAFE_REQUIRE_CLI();
  // The pairs of this build are on the second line of --version; pick one that is not.
  const CliRun version = run_cli({"--version"});
  const std::string pairs = version.out.substr(version.out.find('\n') + 1);
  for (const char* f : {"eq11", "eq12", "eq14", "exact"}) {
    for (const char* s : {"glpk-simplex", "glpk-interior", "ipopt", "nlopt", "native", "closed-form"}) {
      const std::string pair = std::string(f) + "/" + s;
      if (pairs.find(pair) != std::string::npos) continue;
      expect_bad({"pair " + pair, eval_args("data/scenarios/fig3.json", f, s),
                  {"no solver '" + std::string(s) + "'", "formulation '" + std::string(f) + "'", "in this build",
                   "available: "}});
      return;
    }
  }
  GTEST_SKIP() << "every formulation × solver pair is built";
}

// ---------------------------------------------------------------- region

struct RegionLine {
  double margin;
  bool exact_unsafe, rows_unsafe;
};

TEST(CliRegion, BallsShrinkWithSpeedAndRowsAreSufficient) {
  PATHSAFE_REQUIRE_CLI();
  const fs::path csv = scratch_dir() / "fig3_region.csv";
  const fs::path links = scratch_dir() / "fig3_region.links.csv";
  fs::remove(csv);
  fs::remove(links);
  // A box around the moving forearm and wrist (fast enough for Debug and sanitizer builds).
  const CliRun r = run_cli({"region", "data/scenarios/fig3.json", "--out", csv.string(), "--extent",
                            "0.1,0.9,-0.2,0.6,-0.9,-0.1", "--step", "0.08"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  ASSERT_TRUE(fs::exists(csv));
  ASSERT_TRUE(fs::exists(links)) << "sidecar FILE.links.csv";

  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "x,y,z,scale,exact_margin_m,exact_unsafe,rows_unsafe");
  std::map<std::tuple<double, double, double>, std::map<double, RegionLine>> grid;
  size_t count = 0;
  while (std::getline(in, line)) {
    double x, y, z, scale, margin;
    int exact, rows;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%d,%d", &x, &y, &z, &scale, &margin, &exact, &rows), 7)
        << line;
    grid[{x, y, z}][scale] = {margin, exact == 1, rows == 1};
    ++count;
  }
  ASSERT_EQ(grid.size(), 11u * 11u * 11u);
  EXPECT_EQ(count, 2 * grid.size()) << "one line per point per scale";
  size_t unsafe_full = 0, unsafe_half = 0;
  for (const auto& [point, by_scale] : grid) {
    ASSERT_EQ(by_scale.size(), 2u);
    ASSERT_TRUE(by_scale.count(1.0) && by_scale.count(0.5));
    const RegionLine &full = by_scale.at(1.0), &half = by_scale.at(0.5);
    unsafe_full += full.exact_unsafe;
    unsafe_half += half.exact_unsafe;
    // The balls at half speed lie inside those at full speed.
    if (half.exact_unsafe) { EXPECT_TRUE(full.exact_unsafe) << std::get<0>(point) << "," << std::get<1>(point) << "," << std::get<2>(point); }
    if (half.rows_unsafe) { EXPECT_TRUE(full.rows_unsafe); }
    // The rows are sufficient: where eq. (2) is violated, the rows flag it too.
    for (const RegionLine* l : {&full, &half}) {
      EXPECT_EQ(l->exact_unsafe, l->margin < 0.0);
      if (l->margin < -1e-9) { EXPECT_TRUE(l->rows_unsafe); }
    }
  }
  EXPECT_GT(unsafe_half, 0u);
  EXPECT_GT(unsafe_full, unsafe_half);

  std::ifstream lin(links);
  std::getline(lin, line);
  EXPECT_EQ(line, "k,x,y,z");
  size_t points = 0;
  while (std::getline(lin, line)) ++points;
  EXPECT_EQ(points, 7u) << "o_0 … o_6 of the six-joint arm";
  EXPECT_NE(r.out.find("unsafe"), std::string::npos) << r.out;
}

TEST(CliRegion, AutoExtentCoversTheChainWithPadding) {
  PATHSAFE_REQUIRE_CLI();
  const CliRun r = run_cli({"region", "data/scenarios/fig3.json", "--step", "0.4", "--scales", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
  while (std::getline(in, line)) {
    double p[3], scale, margin;
    int exact, rows;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%d,%d", &p[0], &p[1], &p[2], &scale, &margin, &exact, &rows), 7);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  }
  // Chain points of the Fig. 3 state span x [0, 0.53], y [0, 0.19], z [-0.54, 0]; ± 0.6 m.
  EXPECT_LE(lo[0], -0.6);
  EXPECT_GE(hi[0], 0.53 + 0.6 - 1e-9);
  EXPECT_LE(lo[2], -0.54 - 0.6);
  EXPECT_GE(hi[2], 0.6 - 1e-9);
}

TEST(CliRegion, ExplicitExtentAndScalesToStdout) {
  PATHSAFE_REQUIRE_CLI();
  const CliRun r = run_cli({"region", "data/scenarios/fig3.json", "--extent", "0,1,0,0.5,-0.6,-0.6", "--step", "0.1",
                     "--scales", "1,0.25,0"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("x,y,z,scale,exact_margin_m,exact_unsafe,rows_unsafe\n", 0), 0u);
  EXPECT_EQ(lines(r.out), 1u + 11u * 6u * 1u * 3u);
  EXPECT_NE(r.out.find(",0.25,"), std::string::npos);
  // At scale 0 nothing moves and nothing is unsafe.
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  size_t at_zero = 0;
  while (std::getline(in, line)) {
    double x, y, z, scale, margin;
    int exact, rows;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%d,%d", &x, &y, &z, &scale, &margin, &exact, &rows), 7);
    EXPECT_EQ(z, -0.6);
    if (scale != 0.0) continue;
    ++at_zero;
    EXPECT_EQ(exact, 0) << line;
    EXPECT_EQ(rows, 0) << line;
  }
  EXPECT_EQ(at_zero, 66u);
}

TEST(CliRegion, BadOptionsExitTwo) {
  PATHSAFE_REQUIRE_CLI();
  expect_bad({"negative step", {"region", "data/scenarios/fig3.json", "--step", "-0.1"}, {"--step"}});
  expect_bad({"bad extent", {"region", "data/scenarios/fig3.json", "--extent", "0,1,2"}, {"--extent"}});
  expect_bad({"bad scale", {"region", "data/scenarios/fig3.json", "--scales", "1,-1"}, {"--scales"}});
  expect_bad({"huge grid", {"region", "data/scenarios/fig3.json", "--step", "0.0001"}, {"too large"}});
  expect_bad({"bad scenario", {"region", "tests/data/bad/negative_radius.json"}, {"negative_radius.json"}});
}

}  // namespace
