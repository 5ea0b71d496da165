#include "case_study_laws.hpp"

#if PATHSAFE_HAS_CERES

#include <cmath>
#include <optional>
#include <string_view>

#include "common.hpp"
#include "registry.hpp"

namespace pathsafe::cli {

namespace {

using json = nlohmann::ordered_json;

// Preference order for eq. 11: the reference LP solver first.
constexpr const char* kEq11Solvers[] = {"glpk-simplex", "native", "ipopt", "nlopt"};

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() > tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

}  // namespace

// The laws of the comparison, in table order. The paper's laws use the closed form where it
// exists (eq. 14 is eq. 15; eq. 12 is a one-variable LP); eq. 11 needs an LP solver.
const std::vector<std::string>& standard_law_names() {
  static const std::vector<std::string> names = {
      "nominal", "zone",       "iso-ssm", "eq14-nearest",  "eq14-sound",        "exact",
      "eq12",    "eq12-exact", "eq11",    "eq11-exact",    "eq14-iso",          "eq14-iso-measured",
      "exact-iso-measured",    "eq11-iso", "eq11-iso-measured"};
  return names;
}

LawSpec paper_spec(const std::string& name, const std::string& f, const std::string& s, const std::string& rule,
                   Criterion criterion) {
  return LawSpec{name, f, s, rule, criterion};
}

namespace {

// "<law>-iso" (worst-case) and "<law>-iso-measured" (the skeleton's velocities): the paper's law
// on the grown obstacles (docs/human-motion.md) under the `sound` rule, which they need.
std::optional<LawSpec> iso_spec(const std::string& name) {
  const bool measured = ends_with(name, "-iso-measured");
  if (!measured && !ends_with(name, "-iso")) return std::nullopt;
  const std::string base = name.substr(0, name.size() - (measured ? 13 : 4));
  if (base != "eq14" && base != "exact" && base != "eq12" && base != "eq11") return std::nullopt;
  LawSpec spec = standard_spec(base == "eq14" ? "eq14-sound" : base);
  spec.name = name;
  // eq. 11 on the cycle's own LP: GLPK's ℓ1 columns for ~400 sound rows cost up to 0.2 s a cycle.
  if (base == "eq11") {
    if (!make_solver("native")) throw UsageError("--law: " + name + " needs the native backend, which is not in this build");
    spec.solver = "native";
  }
  spec.capsule_rule = "sound";
  spec.motion = measured ? HumanMotion::Measured : HumanMotion::WorstCase;
  return spec;
}

}  // namespace

LawSpec standard_spec(const std::string& name) {
  if (std::optional<LawSpec> iso = iso_spec(name)) return *iso;
  if (name == "nominal" || name == "zone" || name == "iso-ssm") return LawSpec{name, "", "", ""};
  if (name == "eq14-nearest") return paper_spec(name, "eq14", "closed-form", "nearest");
  if (name == "eq14-sound") return paper_spec(name, "eq14", "closed-form", "sound");
  if (name == "exact") {  // eq. (2) itself, certified (docs/formulations.md); the rule does not enter it
    if (!make_solver("native")) throw UsageError("--law: exact needs the native backend, which is not in this build");
    return paper_spec(name, "exact", "native", "sound");
  }
  if (name == "eq12") return paper_spec(name, "eq12", "closed-form", "nearest");
  // eq. (2) inside eq. 12 and eq. 11 (exact_rows.hpp): the one-variable form, and native's LP.
  if (name == "eq12-exact") return paper_spec(name, "eq12", "closed-form", "sound", Criterion::Exact);
  if (name == "eq11-exact") {
    if (!make_solver("native")) throw UsageError("--law: eq11-exact needs the native backend, which is not in this build");
    return paper_spec(name, "eq11", "native", "sound", Criterion::Exact);
  }
  if (name == "eq11") {
    for (const char* s : kEq11Solvers)
      if (make_solver(s)) return paper_spec(name, "eq11", s, "nearest");
    throw UsageError("--law: eq11 needs an LP backend (glpk, native, ipopt or nlopt); none is in this build");
  }
  std::vector<std::string_view> valid(standard_law_names().begin(), standard_law_names().end());
  throw UsageError("--law: unknown law '" + name + "'; valid: " + join(valid));
}

LawInstance make_law(const LawSpec& spec, const Robot& robot, const sim::CaseStudyOptions& sim_options,
                     int max_obstacles) {
  LawInstance li;
  li.spec = spec;
  if (spec.name == "nominal") {
    li.law = std::make_unique<pc::NominalLaw>(robot);
  } else if (spec.name == "zone") {
    li.law = std::make_unique<pc::ZoneLaw>(robot, pc::ZoneParameters{});
  } else if (spec.name == "iso-ssm") {
    pc::SsmParameters ssm;  // the same ISO terms as the -iso laws and the check
    ssm.reaction_time = sim_options.t_react + sim_options.t_comm;
    ssm.human_speed = sim_options.human_motion.human_speed;
    ssm.intrusion = sim_options.human_motion.margin();
    li.law = std::make_unique<pc::SsmLaw>(robot, ssm);
  } else {
    Selection sel = select(spec.formulation, spec.solver, spec.capsule_rule);
    CycleOptions options;
    options.formulation = sel.formulation;
    options.capsule_rule = sel.capsule_rule;
    options.t_react = sim_options.t_react;
    options.t_comm = sim_options.t_comm;
    options.max_obstacles = max_obstacles;
    options.criterion = spec.criterion;
    options.human_motion = sim_options.human_motion;
    options.human_motion.model = spec.motion;
    li.solver = std::move(sel.solver);
    li.law = std::make_unique<pc::PaperLaw>(spec.name, robot, options, *li.solver);
  }
  return li;
}

double nominal_completion_time(const sim::JointPath& path, const pc::BodyModel& body,
                               const sim::CaseStudyOptions& sim_options) {
  pc::NominalLaw nominal(path.robot());
  sim::CaseStudyOptions options = sim_options;
  options.record_history = false;
  return sim::simulate(path, nullptr, body, nominal, options).completion_time_s;
}

json summary_json(const LawSpec& spec, const sim::CaseStudySummary& s) {
  json j;
  j["law"] = s.law;
  if (!spec.formulation.empty()) {
    j["formulation"] = spec.formulation;
    j["solver"] = spec.solver;
    j["capsule_rule"] = spec.capsule_rule;
    if (spec.motion != HumanMotion::None) j["human_motion"] = std::string(to_string(spec.motion));
  }
  j["finished"] = s.finished;
  j["completion_time_s"] = s.completion_time_s;
  j["productivity"] = s.productivity;
  j["stops"] = s.stops;
  j["time_stopped_s"] = s.time_stopped_s;
  j["min_clearance_m"] = number_or_null(s.min_clearance_m);
  j["criterion_violations"] = s.criterion_violations;
  j["criterion_worst_margin_m"] = s.criterion_worst_margin_m;
  j["iso_violations"] = s.iso_violations;
  j["iso_worst_margin_m"] = s.iso_worst_margin_m;
  j["law_stops"] = s.law_stops;
  j["cycles"] = s.cycles;
  j["compute_us_median"] = s.compute_us_median;
  j["compute_us_p99"] = s.compute_us_p99;
  j["compute_us_max"] = s.compute_us_max;
  return j;
}


}  // namespace pathsafe::cli

#endif  // PATHSAFE_HAS_CERES
