// Regression against the committed references: every backend × formulation × capsule rule it
// supports, run on data/reference/scenarios/*.json and compared with the answers in
// data/reference/answers/*.json (scripts/regenerate-references.sh; see data/reference/README.md). A
// change of status, or of δ beyond the backend's stated tolerance, fails. Also: the committed set
// covers every formulation and capsule rule, the regeneration script writes what this test reads,
// and `pathsafe compare` (table, JSON, bad input).
//
// Which answer a pair is compared with (data/reference/README.md):
//   eq14, eq12, eq11 — glpk-simplex under the same capsule rule;
//   exact            — native (GLPK cannot solve it): the library's dense sampling of eq. (2)
//                      with golden-section refinement, the independent cross-check;
//   `sound` eq11/eq12 on a backend that solves the cone row exactly (ipopt, nlopt; closed-form
//                      and native for eq12) — ipopt's `sound` answer, and δ ≥ GLPK's δ − tol:
//                      GLPK and native's eq11 take the cone row through its ℓ1 bound
//                      (‖v‖₂ ≤ ‖v‖₁), sufficient and therefore never above the cone program.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pathsafe/config.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/solvers/registry.hpp"
#include "support/process.hpp"
#include "support/scenario_cycle.hpp"

namespace pathsafe {
namespace {

namespace fs = std::filesystem;
using test::cli_path;
using test::ProcessRun;
using test::run_cli;
using test::run_program;
using test::slurp;
using test::source_dir;
fs::path scratch_dir() { return test::scratch_dir("reference_test"); }
using Json = nlohmann::json;

Json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  return Json::parse(in);
}

// ---------------------------------------------------------------- backends and tolerances

/// Largest |δ − δ_ref| accepted per backend [1]. LP values compare with glpk-simplex (or
/// ipopt's cone answer), `exact` with native's. Set at 10–100 times the largest difference
/// measured on this set (in brackets; Release build, GCC 12, this machine), and never looser
/// than what the backend's own method guarantees:
///   closed-form, native, glpk-simplex: exact to rounding (≤ 3.5e-15)          → 1e-12
///   glpk-interior: interior point stopped at ~1e-8 relative gap (6.6e-9)         → 1e-7
///   ipopt: LPs polished or barrier-limited (eq11: 1.0e-11); exact (4.4e-12)    → 1e-9
///   nlopt: SLSQP + polish (eq11 `sound` cone vs ipopt: 2.7e-9)                  → 1e-7;
///          exact, BOBYQA from a grid (≤ 3e-10 at contact)                      → 1e-8
struct ReferenceTolerance {
  const char* name;
  double lp;
  double exact;
};
constexpr ReferenceTolerance kReferenceTolerances[] = {
    {"closed-form", 1e-12, 1e-12}, {"glpk-simplex", 1e-12, 1e-12}, {"glpk-interior", 1e-7, 1e-7},
    {"ipopt", 1e-9, 1e-9},         {"nlopt", 1e-7, 1e-8},          {"native", 1e-12, 1e-12},
};

struct ReferenceBackend {
  const char* name;  ///< = pathsafe::Backend::name, a literal
  std::unique_ptr<Solver> (*make)();
  double lp_tolerance;
  double exact_tolerance;
  bool exact_cone;  ///< solves `sound` cone rows exactly in eq11 (eq12: every backend but GLPK)
};

/// The registry's backends (pathsafe/solvers/registry.hpp), each with its tolerance here.
const std::vector<ReferenceBackend>& reference_backends() {
  static const std::vector<ReferenceBackend> list = [] {
    std::vector<ReferenceBackend> out;
    for (const pathsafe::Backend& b : pathsafe::backends()) {
      for (const ReferenceTolerance& t : kReferenceTolerances) {
        if (b.name != t.name) continue;
        out.push_back({t.name, b.make, t.lp, t.exact, b.eq11_sound == NormModel::Exact});
      }
    }
    return out;
  }();
  return list;
}

TEST(ReferenceRegressionSetUp, EveryBackendOfTheBuildHasATolerance) {
  EXPECT_EQ(reference_backends().size(), pathsafe::backends().size());
}

/// Whether this backend solves the `sound` cone row of formulation f exactly (so that its
/// reference is ipopt's cone answer, not GLPK's ℓ1 bound).
bool solves_cone(const ReferenceBackend& b, Formulation f) {
  const std::string name = b.name;
  if (f == Formulation::Eq12) return name != "glpk-simplex" && name != "glpk-interior";
  if (f == Formulation::Eq11) return b.exact_cone;
  return false;
}

/// Known deviations from the references, found by this test: each gives a *safer* answer than
/// the reference (a stop, or a smaller δ), so it is accepted — and printed — rather than
/// hidden in a tolerance. Findings for the backend's owner; the reference itself or any safer
/// answer passes, an answer above the reference fails as everywhere else.
struct KnownDeviation {
  const char* backend;
  const char* scenario;  ///< stem of data/reference/scenarios/<scenario>.json
  const char* formulation;
  const char* what;
};
// None open. Fixed: ipopt `exact` on irb140_contact_forearm (pair solves at the contact kink
// hit the iteration limit), nlopt eq11 there (SLSQP at contact).
constexpr std::array<KnownDeviation, 0> kKnownDeviations{};

const KnownDeviation* known_deviation(const std::string& backend, const std::string& scenario,
                                      const std::string& formulation) {
  for (const KnownDeviation& d : kKnownDeviations)
    if (backend == d.backend && fs::path(scenario).stem() == d.scenario && formulation == d.formulation) return &d;
  return nullptr;
}

// ---------------------------------------------------------------- the committed set

struct Answer {
  std::string command, formulation, solver, capsule_rule, status;
  double delta = 0.0;
  std::vector<double> qdot;
  /// A certified `exact` answer's bound (δ ≤ δ* ≤ exact_upper); absent in the other answers.
  std::optional<double> exact_upper;
};

struct ReferenceFile {
  fs::path path;
  Json json;
  std::string scenario;  ///< relative to the repository root
  std::vector<Answer> answers;

  const Answer* find(std::string_view formulation, std::string_view solver, std::string_view rule) const {
    for (const Answer& a : answers)
      if (a.formulation == formulation && a.solver == solver && a.capsule_rule == rule) return &a;
    return nullptr;
  }
};

/// Reads one answers file in the format of scripts/regenerate-references.sh (every field
/// this test uses is required; a missing one is a test failure, not a skip).
ReferenceFile parse_reference(const fs::path& path) {
  ReferenceFile r;
  r.path = path;
  r.json = read_json(path);
  r.scenario = r.json.at("scenario").get<std::string>();
  for (const Json& a : r.json.at("answers")) {
    Answer x;
    x.command = a.at("command").get<std::string>();
    x.formulation = a.at("formulation").get<std::string>();
    x.solver = a.at("solver").get<std::string>();
    x.capsule_rule = a.at("capsule_rule").get<std::string>();
    x.status = a.at("status").get<std::string>();
    x.delta = a.at("delta").get<double>();
    x.qdot = a.at("qdot").get<std::vector<double>>();
    if (a.contains("exact_upper")) x.exact_upper = a.at("exact_upper").get<double>();
    r.answers.push_back(std::move(x));
  }
  return r;
}

std::vector<ReferenceFile> reference_files() {
  std::vector<fs::path> paths;
  for (const auto& e : fs::directory_iterator(fs::path(source_dir()) / "data/reference/answers"))
    if (e.path().extension() == ".json") paths.push_back(e.path());
  std::sort(paths.begin(), paths.end());
  std::vector<ReferenceFile> files;
  for (const fs::path& p : paths) files.push_back(parse_reference(p));
  return files;
}

/// The (formulation, solver, rule) triples every answers file holds, in the script's order.
const std::vector<std::array<const char*, 3>>& expected_answers() {
  static const std::vector<std::array<const char*, 3>> list = {
      {"eq14", "glpk-simplex", "nearest"}, {"eq14", "glpk-simplex", "sound"}, {"eq12", "glpk-simplex", "nearest"},
      {"eq12", "glpk-simplex", "sound"},   {"eq11", "glpk-simplex", "nearest"}, {"eq11", "glpk-simplex", "sound"},
      {"eq12", "ipopt", "sound"},          {"eq11", "ipopt", "sound"},          {"exact", "native", "nearest"},
      {"exact", "native", "sound"}};
  return list;
}

TEST(ReferenceSet, EveryFileHasTheFormatTheRegenerationScriptWrites) {
  const std::vector<ReferenceFile> files = reference_files();
  ASSERT_FALSE(files.empty()) << "no data/reference/answers/*.json";
  std::set<std::string> scenarios_with_answers;
  for (const ReferenceFile& f : files) {
    SCOPED_TRACE(f.path.string());
    EXPECT_EQ(f.json.value("generator", ""), "scripts/regenerate-references.sh");
    for (const char* key : {"pathsafe_version", "glpk_version", "ipopt_version"}) {
      ASSERT_TRUE(f.json.contains(key) && f.json[key].is_string()) << key;
      EXPECT_NE(f.json[key].get<std::string>(), "unknown") << key;
    }
    EXPECT_EQ(f.json.at("references").value("lp", ""), "glpk-simplex");
    EXPECT_EQ(f.json.at("references").value("exact", ""), "native");
    EXPECT_EQ(f.json.at("references").value("sound_cone", ""), "ipopt");
    EXPECT_EQ(fs::path(f.scenario).stem(), f.path.stem()) << "answers file named after its scenario";
    EXPECT_TRUE(fs::exists(fs::path(source_dir()) / f.scenario)) << f.scenario;
    scenarios_with_answers.insert(fs::path(f.scenario).filename().string());

    ASSERT_EQ(f.answers.size(), expected_answers().size());
    const Scenario sc = load_scenario((fs::path(source_dir()) / f.scenario).string());
    for (size_t k = 0; k < f.answers.size(); ++k) {
      const Answer& a = f.answers[k];
      const auto& [formulation, solver, rule] = expected_answers()[k];
      EXPECT_EQ(a.formulation, formulation);
      EXPECT_EQ(a.solver, solver);
      EXPECT_EQ(a.capsule_rule, rule);
      EXPECT_EQ(a.command, "pathsafe eval " + f.scenario + " --formulation " + formulation + " --solver " + solver +
                               " --capsule-rule " + rule + " --json");
      EXPECT_EQ(static_cast<int>(a.qdot.size()), sc.robot.dof());
      EXPECT_GE(a.delta, 0.0);
      EXPECT_LE(a.delta, 1.0);
      if (a.status != "optimal") {
        EXPECT_EQ(a.delta, 0.0) << "a stop";
        for (double v : a.qdot) EXPECT_EQ(v, 0.0);
      }
    }
  }
  // Every committed scenario has its answers.
  for (const auto& e : fs::directory_iterator(fs::path(source_dir()) / "data/reference/scenarios"))
    if (e.path().extension() == ".json") {
      EXPECT_TRUE(scenarios_with_answers.count(e.path().filename().string())) << e.path();
    }
}

TEST(ReferenceSet, CoversEveryKindOfState) {
  // IRB 140 and the 7-DOF arm; pose and position tasks; feasible, infeasible (K ε), contact
  // (δ = 0), near-singular and singular J, free space (δ = 1); points and capsules.
  std::set<std::string> robots, spaces, lp_statuses;
  bool contact_stop = false, free_space = false, points = false, capsules = false, near_singular = false;
  bool infeasible_by_feedback = false, reaction_times = false;
  for (const ReferenceFile& f : reference_files()) {
    const Scenario sc = load_scenario((fs::path(source_dir()) / f.scenario).string());
    robots.insert(std::to_string(sc.robot.dof()));
    ASSERT_TRUE(sc.task) << f.scenario;
    spaces.insert(sc.task->space == TaskSpace::Pose ? "pose" : "position");
    for (const Obstacle& o : sc.obstacles) (o.is_point() ? points : capsules) = true;
    reaction_times |= sc.t_react > 0.0 || sc.t_comm > 0.0;
    const Answer* eq14 = f.find("eq14", "glpk-simplex", "nearest");
    const Answer* eq11 = f.find("eq11", "glpk-simplex", "nearest");
    const Answer* eq12 = f.find("eq12", "glpk-simplex", "nearest");
    ASSERT_TRUE(eq14 && eq11 && eq12);
    for (const Answer& a : f.answers)
      if (a.solver == "glpk-simplex") lp_statuses.insert(a.status);
    contact_stop |= eq14->status == "optimal" && eq14->delta == 0.0;
    free_space |= eq14->delta == 1.0 && eq11->delta == 1.0;
    infeasible_by_feedback |= eq14->status == "optimal" && eq14->delta > 0.0 && eq11->status == "infeasible";
    near_singular |= sc.robot.dof() == 6 && sc.task->space == TaskSpace::Pose && eq12->status == "optimal" &&
                     f.scenario.find("near_singular") != std::string::npos;
  }
  EXPECT_EQ(robots, (std::set<std::string>{"6", "7"}));
  EXPECT_EQ(spaces, (std::set<std::string>{"pose", "position"}));
  EXPECT_EQ(lp_statuses, (std::set<std::string>{"optimal", "infeasible", "singular"}));
  EXPECT_TRUE(contact_stop);
  EXPECT_TRUE(free_space);
  EXPECT_TRUE(infeasible_by_feedback);
  EXPECT_TRUE(near_singular);
  EXPECT_TRUE(points);
  EXPECT_TRUE(capsules);
  EXPECT_TRUE(reaction_times);
}

// ---------------------------------------------------------------- every backend against them

struct Outcome {
  Status status = Status::Failed;
  double delta = 0.0;
  JointVector qdot;
};

/// Two cycles of one pair at the scenario's state, on a fresh solver: the first (cold) and
/// the second (the backend's warm start, if it has one).
std::vector<Outcome> run_cycles(const Scenario& sc, Formulation f, CapsuleRule rule, Solver& solver) {
  test::ScenarioCycle cycle(sc, f, rule, solver);
  std::vector<Outcome> outcomes;
  for (int k = 0; k < 2; ++k) {
    const CycleOutput out = cycle.update();
    outcomes.push_back({out.status, out.delta, out.qdot});
  }
  return outcomes;
}

class ReferenceRegression : public ::testing::TestWithParam<size_t> {};

TEST_P(ReferenceRegression, StatusAndDeltaMatchTheCommittedAnswers) {
  const ReferenceBackend& backend = reference_backends()[GetParam()];
  const std::unique_ptr<Solver> probe = backend.make();
  int compared = 0;
  for (const ReferenceFile& file : reference_files()) {
    const Scenario sc = load_scenario((fs::path(source_dir()) / file.scenario).string());
    double qdot_scale = 1.0;  // |q̇_nom|∞: q̇ − q̇_ref = (δ − δ_ref) q̇_nom for eq14, eq12, exact
    for (Eigen::Index i = 0; i < sc.qdot.size(); ++i) qdot_scale = std::max(qdot_scale, std::abs(sc.qdot[i]));
    for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact}) {
      for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
        if (!probe->supports(f, rule)) continue;
        const std::string fname(to_string(f));
        const std::string rname = rule == CapsuleRule::Sound ? "sound" : "nearest";
        const bool cone = rule == CapsuleRule::Sound && solves_cone(backend, f);
        const char* ref_solver = f == Formulation::Exact ? "native" : cone ? "ipopt" : "glpk-simplex";
        const Answer* ref = file.find(fname, ref_solver, rname);
        const Answer* l1 = cone ? file.find(fname, "glpk-simplex", rname) : nullptr;
        SCOPED_TRACE(file.scenario + ": " + fname + "/" + backend.name + " (" + rname + ") against " + ref_solver +
                     "\n  regenerate: " + (ref ? ref->command : std::string("(missing answer)")));
        ASSERT_NE(ref, nullptr);
        const double tol = f == Formulation::Exact ? backend.exact_tolerance : backend.lp_tolerance;

        const std::unique_ptr<Solver> solver = backend.make();
        const std::vector<Outcome> outcomes = run_cycles(sc, f, rule, *solver);
        for (size_t k = 0; k < outcomes.size(); ++k) {
          const Outcome& o = outcomes[k];
          SCOPED_TRACE(k == 0 ? "first cycle" : "second (warm) cycle");
          ++compared;
          const bool matches = std::string(to_string(o.status)) == ref->status && std::abs(o.delta - ref->delta) <= tol;
          if (const KnownDeviation* d = known_deviation(backend.name, file.scenario, fname); d != nullptr && !matches) {
            const bool stop = o.status != Status::Optimal && o.delta == 0.0 && o.qdot.isZero(0.0);
            const bool smaller = std::string(to_string(o.status)) == ref->status && o.delta <= ref->delta + tol;
            EXPECT_TRUE(stop || smaller) << "a known deviation must stay on the safe side: " << to_string(o.status)
                                         << ", delta " << o.delta;
            std::printf("[ KNOWN    ] %s %s/%s (%s): %s (got %s, delta %.3g; reference %s, delta %.3g)\n",
                        file.scenario.c_str(), fname.c_str(), backend.name, rname.c_str(), d->what,
                        std::string(to_string(o.status)).c_str(), o.delta, ref->status.c_str(), ref->delta);
            continue;
          }
          EXPECT_EQ(std::string(to_string(o.status)), ref->status);
          if (ref->exact_upper && backend.name != std::string(ref_solver)) {
            // The certificate bounds δ* in [δ_ref, exact_upper]: a backend that finds δ* itself
            // lies there, to its own tolerance.
            EXPECT_GE(o.delta, ref->delta - tol);
            EXPECT_LE(o.delta, *ref->exact_upper + tol);
            continue;
          }
          EXPECT_NEAR(o.delta, ref->delta, tol);
          if (l1 != nullptr && o.status == Status::Optimal) {
            EXPECT_GE(o.delta, l1->delta - tol) << "the cone program allows at least what its ℓ1 bound allows";
          }
          ASSERT_EQ(static_cast<size_t>(o.qdot.size()), ref->qdot.size());
          if (o.status != Status::Optimal) {
            EXPECT_EQ(o.delta, 0.0);
            for (Eigen::Index i = 0; i < o.qdot.size(); ++i) EXPECT_EQ(o.qdot[i], 0.0);
          } else if (f != Formulation::Eq11 || backend.name == std::string(ref_solver)) {
            // eq11's q̇ is not unique across backends; the reference backend's own is compared.
            for (Eigen::Index i = 0; i < o.qdot.size(); ++i)
              EXPECT_NEAR(o.qdot[i], ref->qdot[static_cast<size_t>(i)], tol * qdot_scale + 1e-12) << "qdot[" << i << "]";
          }
        }
      }
    }
  }
  EXPECT_GT(compared, 0) << backend.name << " supports no formulation?";
}

INSTANTIATE_TEST_SUITE_P(Reference, ReferenceRegression, ::testing::Range<size_t>(0, reference_backends().size()),
                         [](const ::testing::TestParamInfo<size_t>& info) {
                           std::string name = reference_backends()[info.param].name;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

// ---------------------------------------------------------------- the command line

// The references are glpk-simplex's, ipopt's and native's answers: the script needs GLPK and
// Ipopt.
#if PATHSAFE_HAS_GLPK && PATHSAFE_HAS_IPOPT
TEST(ReferenceRegeneration, ScriptOutputIsWhatThisTestReads) {
  PATHSAFE_REQUIRE_CLI();
  if (std::system("command -v jq >/dev/null 2>&1") != 0) GTEST_SKIP() << "jq not installed (the script needs it)";
  // One small scenario (a point on the forearm: every solver is fast there).
  const std::string scenario = "data/reference/scenarios/irb140_contact_forearm.json";
  const fs::path out = scratch_dir() / "answers";
  fs::remove_all(out);
  const ProcessRun r = run_program("bash scripts/regenerate-references.sh",
                            {"--cli", cli_path(), "--out", out.string(), scenario});
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path produced = out / "irb140_contact_forearm.json";
  ASSERT_TRUE(fs::exists(produced)) << r.out;
  const ReferenceFile fresh = parse_reference(produced);
  const ReferenceFile committed = parse_reference(fs::path(source_dir()) / "data/reference/answers/irb140_contact_forearm.json");
  EXPECT_EQ(fresh.scenario, committed.scenario);
  for (const char* key : {"generator", "references"}) EXPECT_EQ(fresh.json.at(key), committed.json.at(key)) << key;
  std::set<std::string> keys_fresh, keys_committed;
  for (const auto& [k, v] : fresh.json.items()) keys_fresh.insert(k);
  for (const auto& [k, v] : committed.json.items()) keys_committed.insert(k);
  EXPECT_EQ(keys_fresh, keys_committed);
  ASSERT_EQ(fresh.answers.size(), committed.answers.size());
  for (size_t k = 0; k < fresh.answers.size(); ++k) {
    const Answer &a = fresh.answers[k], &b = committed.answers[k];
    SCOPED_TRACE(b.command);
    EXPECT_EQ(a.command, b.command);
    EXPECT_EQ(a.status, b.status);
    EXPECT_NEAR(a.delta, b.delta, 1e-12);
    std::set<std::string> ka, kb;
    for (const auto& [key, v] : fresh.json["answers"][k].items()) ka.insert(key);
    for (const auto& [key, v] : committed.json["answers"][k].items()) kb.insert(key);
    EXPECT_EQ(ka, kb);
    EXPECT_FALSE(ka.count("solve_time_us")) << "timing would make every regeneration differ";
  }
}
#endif  // PATHSAFE_HAS_GLPK && PATHSAFE_HAS_IPOPT

// `pathsafe compare` ------------------------------------------------------------------------

size_t lines(const std::string& s) { return static_cast<size_t>(std::count(s.begin(), s.end(), '\n')); }

/// "eq14/closed-form" … of this build, from the second line of --version.
std::vector<std::string> built_pairs() {
  const ProcessRun v = run_cli({"--version"});
  std::string list = v.out.substr(v.out.find(':') + 1);
  std::vector<std::string> pairs;
  std::istringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    item.erase(0, item.find_first_not_of(" \n"));
    item.erase(item.find_last_not_of(" \n") + 1);
    if (!item.empty()) pairs.push_back(item);
  }
  return pairs;
}

TEST(CliCompare, JsonHasEveryPairAndAgreesWithTheReference) {
  PATHSAFE_REQUIRE_CLI();
  const std::string scenario = "data/reference/scenarios/irb140_contact_forearm.json";
  const ProcessRun r = run_cli({"compare", scenario, "--json", "--repeat", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j.value("scenario", ""), scenario);
  EXPECT_EQ(j.at("timing").value("max_repeats", 0), 2);
  std::set<std::string> seen;
  for (const Json& e : j.at("results")) {
    const std::string pair = e.at("formulation").get<std::string>() + "/" + e.at("solver").get<std::string>();
    SCOPED_TRACE(pair + " (" + e.at("capsule_rule").get<std::string>() + ")");
    seen.insert(pair + " " + e.at("capsule_rule").get<std::string>());
    EXPECT_EQ(e.value("repeats", 0), 2);
    EXPECT_GE(e.value("solve_time_us", -1.0), 0.0);
    for (const char* key : {"status", "delta", "qdot", "min_distance", "binding", "reference", "status_match",
                            "delta_difference", "expect", "unstable_repeats", "delta_spread"})
      EXPECT_TRUE(e.contains(key)) << key;
    if (!e.at("reference").is_object()) {  // the reference backend is not in this build
      EXPECT_TRUE(e.at("status_match").is_null());
      continue;
    }
    const bool exact = e.at("formulation") == "exact";
    EXPECT_EQ(e.at("reference").value("solver", ""), exact ? "native" : "glpk-simplex");
    const double diff = e.value("delta_difference", 1.0);
    const std::string solver = e.at("solver").get<std::string>();
    if (known_deviation(solver, scenario, e.at("formulation").get<std::string>()) != nullptr &&
        !e.value("status_match", false)) {
      EXPECT_EQ(e.value("status", ""), "failed") << "only a stop is a known deviation here";
      EXPECT_EQ(e.value("delta", 1.0), 0.0);
      continue;
    }
    EXPECT_TRUE(e.value("status_match", false));
    EXPECT_NEAR(diff, e.at("delta").get<double>() - e.at("reference").value("delta", 9.0), 1e-15);
    if (e.value("expect", "") == "at_least") {
      EXPECT_GE(diff, -1e-7);
    } else {
      EXPECT_LE(std::abs(diff), 1e-7);
    }
  }
  const std::vector<std::string> pairs = built_pairs();
  ASSERT_FALSE(pairs.empty());
  for (const std::string& p : pairs)
    for (const char* rule : {"nearest", "sound"}) EXPECT_TRUE(seen.count(p + " " + rule)) << p << " " << rule;
  EXPECT_EQ(seen.size(), 2 * pairs.size());
}

TEST(CliCompare, TableHasOneLinePerPairAndMarksTheCaveats) {
  PATHSAFE_REQUIRE_CLI();
  const ProcessRun r = run_cli({"compare", "data/scenarios/fig3_wrist_bent.json", "--capsule-rule", "sound", "--repeat", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  std::vector<const char*> words = {"formulation", "solver", "status", "delta", "median_us", "agreement", "reference"};
#if PATHSAFE_HAS_GLPK
  words.push_back("glpk-simplex: status same");  // the LPs' reference
#else
  words.push_back("no glpk-simplex in this build");
#endif
#if PATHSAFE_HAS_IPOPT || PATHSAFE_HAS_NLOPT
  words.push_back("native: status same");  // another `exact` backend against native's
#endif
  for (const char* word : words) EXPECT_NE(r.out.find(word), std::string::npos) << word << "\n" << r.out;
  size_t sound_lines = 0;
  std::istringstream in(r.out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find(" sound ") == std::string::npos) continue;
    ++sound_lines;
    EXPECT_EQ(line.find("nearest"), std::string::npos);
    // eq11/ipopt solves the cone row; GLPK its ℓ1 bound: flagged as "≥ expected".
    if (line.rfind("eq11        ipopt", 0) == 0) { EXPECT_NE(line.find("≥ 0 expected"), std::string::npos) << line; }
  }
  EXPECT_EQ(sound_lines, built_pairs().size());
}

TEST(CliCompare, ScenarioWithoutTaskSkipsEq11AndEq12) {
  PATHSAFE_REQUIRE_CLI();
  const fs::path file = scratch_dir() / "compare_no_task.json";
  std::ofstream(file) << R"({"robot": ")" << source_dir() << R"(/data/robots/abb_irb140.json",
    "q_deg": [20, -20, 40, 0, 30, 0], "qdot_deg_s": [100, 20, 50, 0, 10, 10],
    "obstacles": [{"point": [0.5, 0.48, -0.48]}]})";
  const ProcessRun r = run_cli({"compare", file.string(), "--json", "--repeat", "1", "--capsule-rule", "nearest"});
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  for (const Json& e : j.at("results")) {
    EXPECT_NE(e.at("formulation"), "eq11");
    EXPECT_NE(e.at("formulation"), "eq12");
  }
  ASSERT_FALSE(j.at("skipped").empty());
  for (const Json& s : j.at("skipped")) EXPECT_EQ(s.value("reason", ""), "the scenario has no task");
}

TEST(CliCompare, BadInputExitsTwoWithOneLine) {
  PATHSAFE_REQUIRE_CLI();
  struct Case {
    std::string name;
    std::vector<std::string> args;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {"missing file", {"compare", "data/reference/scenarios/does_not_exist.json"}, {"does_not_exist.json", "file"}},
      {"malformed JSON", {"compare", "tests/data/bad/malformed.json"}, {"malformed.json", "JSON"}},
      {"negative radius", {"compare", "tests/data/bad/negative_radius.json"},
       {"negative_radius.json", "obstacles[1].capsule.radius"}},
      {"bad capsule rule", {"compare", "data/scenarios/fig3.json", "--capsule-rule", "farthest"},
       {"--capsule-rule", "farthest", "nearest", "sound", "both"}},
      {"repeat 0", {"compare", "data/scenarios/fig3.json", "--repeat", "0"}, {"--repeat", "at least 1"}},
      {"repeat not a number", {"compare", "data/scenarios/fig3.json", "--repeat", "many"}, {"--repeat"}},
      {"missing scenario", {"compare", "--json"}, {"SCENARIO"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const ProcessRun r = run_cli(c.args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_EQ(r.out, "");
    for (const std::string& s : c.expected) EXPECT_NE(r.err.find(s), std::string::npos) << "'" << s << "' in: " << r.err;
  }
}

}  // namespace
}  // namespace pathsafe
