#pragma once
// The scaling laws of the case study (docs/case-study.md) by name — nominal, zone, iso-ssm, the
// paper's laws and their -exact and -iso variants — and what their run reports: shared by
// `pathsafe case-study` and the Python module's run_case_study(), so a name means the same law
// in both and a summary has the same fields as summary.json. Needs pathsafe::sim (Ceres).

#include "pathsafe/config.hpp"

#if PATHSAFE_HAS_CERES

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pathsafe/exact_rows.hpp"
#include "pathsafe/human_motion.hpp"
#include "pathsafe/pc/scaling_law.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/sim/case_study.hpp"
#include "pathsafe/sim/joint_path.hpp"
#include "pathsafe/solver.hpp"

namespace pathsafe::cli {

/// What a law is: a baseline (empty formulation) or a paper law on a backend.
struct LawSpec {
  std::string name;
  std::string formulation, solver, capsule_rule;  // empty for the baselines
  Criterion criterion = Criterion::Rows;
  HumanMotion motion = HumanMotion::None;         // the paper's laws: none
};

/// The laws of the comparison, in table order (`--law all`).
const std::vector<std::string>& standard_law_names();

/// A paper law by its parts.
LawSpec paper_spec(const std::string& name, const std::string& f, const std::string& s, const std::string& rule,
                   Criterion criterion = Criterion::Rows);

/// The standard law of that name; UsageError naming --law for an unknown name or a law whose
/// backend is not in this build.
LawSpec standard_spec(const std::string& name);

/// A law and the solver it owns (PaperLaw keeps a reference to it).
struct LawInstance {
  LawSpec spec;
  std::unique_ptr<Solver> solver;
  std::unique_ptr<pc::ScalingLaw> law;
};

/// The law for this robot, with the loop's braking-time terms and human-motion values.
LawInstance make_law(const LawSpec& spec, const Robot& robot, const sim::CaseStudyOptions& sim_options,
                     int max_obstacles);

/// The completion time of the nominal law with nobody in the cell [s]: productivity's reference.
double nominal_completion_time(const sim::JointPath& path, const pc::BodyModel& body,
                               const sim::CaseStudyOptions& sim_options);

/// One law's row of summary.json (non-finite numbers as null).
nlohmann::ordered_json summary_json(const LawSpec& spec, const sim::CaseStudySummary& summary);

}  // namespace pathsafe::cli

#endif  // PATHSAFE_HAS_CERES
