// `pathsafe study` (tools/pathsafe/study.cpp) run as a separate process: its JSON, that it is
// reproducible from its seed, that the measured quantities have the signs the theory gives
// (eq. 7 is sufficient for points and `sound` capsules: δ_exact − δ_eq14 ≥ 0), and that every
// bad option is exit 2 with one line on stderr.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/process.hpp"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using pathsafe::test::cli_path;
using StudyRun = pathsafe::test::ProcessRun;
fs::path scratch_dir() { return pathsafe::test::scratch_dir("study_cli_test"); }

StudyRun run_study(std::vector<std::string> args) {
  args.insert(args.begin(), "study");
  return pathsafe::test::run_cli(args);
}

TEST(CliStudy, JsonIsReproducibleAndHasTheTheorysSigns) {
  PATHSAFE_REQUIRE_CLI();
  const StudyRun a = run_study({"--count", "25", "--seed", "7", "--json"});
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.err, "");
  const Json j = Json::parse(a.out);
  EXPECT_EQ(j["count"], 25);
  EXPECT_EQ(j["seed"], 7);
  EXPECT_EQ(j["command"], "pathsafe study --count 25 --seed 7");
  for (const char* set : {"points", "capsules_sound"}) {
    const Json& c = j["conservatism"][set];
    EXPECT_EQ(c["states"], 25) << set;
    const Json& gap = c["delta_exact_minus_eq14"];
    EXPECT_EQ(gap["count"].get<int>() + c["stops"].get<int>(), 25) << set;
    EXPECT_GE(gap["mean"].get<double>(), -1e-9) << set;  // eq. (7) is sufficient here
    EXPECT_GE(gap["worst"].get<double>(), gap["mean"].get<double>()) << set;
    EXPECT_LE(gap["worst"].get<double>(), 1.0) << set;
  }
  const Json& nearest = j["nearest_vs_exact"];
  EXPECT_GE(nearest["share"].get<double>(), 0.0);
  EXPECT_LE(nearest["share"].get<double>(), 1.0);
  EXPECT_EQ(nearest["excess"]["count"], nearest["exceeds"]);
  ASSERT_EQ(j["redundancy"].size(), 4u);
  for (const Json& r : j["redundancy"]) {
    EXPECT_EQ(r["states"], 25);
    for (const char* key : {"mean_delta_eq11", "mean_delta_eq14"}) {
      EXPECT_GE(r[key].get<double>(), 0.0) << key;
      EXPECT_LE(r[key].get<double>(), 1.0) << key;
    }
    EXPECT_NEAR(r["mean_gain"].get<double>(), r["mean_delta_eq11"].get<double>() - r["mean_delta_eq14"].get<double>(),
                1e-12);
    EXPECT_LE(r["eq11_higher"].get<int>() + r["eq11_lower"].get<int>(), 25);
  }
  EXPECT_EQ(j["redundancy"][0]["task"], "pose");
  EXPECT_EQ(j["redundancy"][1]["task"], "position");
  for (int k = 2; k < 4; ++k) {  // ε = 0: eq11 is never below eq14 by much (speed limits aside)
    EXPECT_EQ(j["redundancy"][k]["feedback"], "none (eps = 0)");
    EXPECT_GE(j["redundancy"][k]["mean_gain"].get<double>(), -0.05);
  }

  const StudyRun again = run_study({"--count", "25", "--seed", "7", "--json"});
  EXPECT_EQ(again.out, a.out) << "the same seed must give the same numbers";
  const StudyRun other = run_study({"--count", "25", "--seed", "8", "--json"});
  ASSERT_EQ(other.code, 0) << other.err;
  EXPECT_NE(other.out, a.out) << "the seed must matter";
}

TEST(CliStudy, TextNamesTheCommandAndEveryMeasurement) {
  PATHSAFE_REQUIRE_CLI();
  const StudyRun r = run_study({"--count", "5"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out.rfind("pathsafe study --count 5 --seed 20130903\n", 0), 0u) << r.out;
  for (const char* what : {"point obstacles", "capsules, sound", "capsules, nearest", "pose task", "position task"})
    EXPECT_NE(r.out.find(what), std::string::npos) << what << "\n" << r.out;
}

TEST(CliStudy, StatesCsvHasEveryStateAndTheTheorysSigns) {
  PATHSAFE_REQUIRE_CLI();
  const fs::path csv = scratch_dir() / "states.csv";
  const StudyRun r = run_study({"--count", "20", "--seed", "3", "--json", "--states-csv", csv.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  std::ifstream in(csv);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "measurement,state,eq14_sound,eq14_nearest,exact,eq11,eq14,eq14_sound_rev1,exact_upper");
  int conservatism = 0, redundancy = 0;
  while (std::getline(in, line)) {
    const size_t close = line.find("\",");
    ASSERT_NE(close, std::string::npos) << line;
    const std::string measurement = line.substr(1, close - 1);
    std::vector<std::string> f;
    std::stringstream rest(line.substr(close + 2));
    for (std::string item; std::getline(rest, item, ',');) f.push_back(item);
    f.resize(8);  // state, eq14_sound, eq14_nearest, exact, eq11, eq14, eq14_sound_rev1, exact_upper
    if (measurement.rfind("conservatism", 0) == 0) {
      ++conservatism;
      ASSERT_FALSE(f[1].empty() || f[3].empty()) << line;
      EXPECT_GE(std::stod(f[3]), std::stod(f[1]) - 1e-9) << "exact below eq14 (sound): " << line;
      EXPECT_EQ(f[2].empty(), measurement == "conservatism points") << line;
      ASSERT_FALSE(f[7].empty()) << line;
      EXPECT_GE(std::stod(f[7]), std::stod(f[3])) << "the certified exact delta above its own bound: " << line;
      EXPECT_EQ(f[6].empty(), measurement == "conservatism points") << line;
      if (!f[6].empty()) {
        EXPECT_LE(std::stod(f[6]), std::stod(f[1]) + 1e-12) << "f = d^2 rows above the tightened: " << line;
      }
    } else {
      ++redundancy;
      ASSERT_FALSE(f[4].empty() || f[5].empty()) << line;
    }
  }
  const int states = j["conservatism"]["points"]["delta_exact_minus_eq14"]["count"].get<int>() +
                     j["conservatism"]["capsules_sound"]["delta_exact_minus_eq14"]["count"].get<int>();
  EXPECT_EQ(conservatism, states);
  EXPECT_EQ(redundancy, 4 * 20);
  const StudyRun bad = run_study({"--count", "2", "--states-csv", (scratch_dir() / "no" / "such" / "dir.csv").string()});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--states-csv"), std::string::npos) << bad.err;
}

TEST(CliStudy, BadOptionsAreExitTwoWithOneLine) {
  PATHSAFE_REQUIRE_CLI();
  const std::vector<std::vector<std::string>> bad = {
      {"--count", "0"},  {"--count", "-3"},   {"--count", "abc"}, {"--count", "2000000"}, {"--count"},
      {"--seed", "-1"},  {"--seed", "seven"}, {"--seed", "1e3"},  {"--seed", "18446744073709551616"},  {"--bogus"},            {"extra"}};
  for (const std::vector<std::string>& args : bad) {
    std::string shown;
    for (const std::string& a : args) shown += a + " ";
    const StudyRun r = run_study(args);
    EXPECT_EQ(r.code, 2) << shown << r.out << r.err;
    EXPECT_EQ(r.out, "") << shown;
    ASSERT_FALSE(r.err.empty()) << shown;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << shown << ": not one line: " << r.err;
  }
}

}  // namespace
