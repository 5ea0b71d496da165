#include "registry.hpp"

#include <algorithm>

#include "common.hpp"

namespace pathsafe::cli {

const std::vector<std::string_view>& formulation_names() {
  static const std::vector<std::string_view> names = {to_string(Formulation::Eq11), to_string(Formulation::Eq12),
                                                      to_string(Formulation::Eq14), to_string(Formulation::Exact)};
  return names;
}

std::vector<Pair> available_pairs() {
  std::vector<Pair> pairs;
  for (std::string_view fname : formulation_names()) {
    const Formulation f = *parse_formulation(fname);
    for (const Backend& entry : backends()) {
      const std::unique_ptr<Solver> s = entry.make();
      if (s->supports(f, CapsuleRule::Nearest) || s->supports(f, CapsuleRule::Sound)) pairs.push_back({f, entry.name});
    }
  }
  return pairs;
}

std::string describe_pairs(std::optional<Formulation> formulation, std::string_view solver) {
  const std::vector<Pair> pairs = available_pairs();
  const auto related = [&](const Pair& p) { return p.formulation == formulation || p.solver == solver; };
  const bool any_related = std::any_of(pairs.begin(), pairs.end(), related);
  std::string out;
  for (const Pair& p : pairs) {
    if (any_related && !related(p)) continue;
    if (!out.empty()) out += ", ";
    out += std::string(to_string(p.formulation)) + "/" + std::string(p.solver);
  }
  return out.empty() ? "none" : out;
}

std::optional<CapsuleRule> parse_capsule_rule(std::string_view name) noexcept {
  if (name == "nearest") return CapsuleRule::Nearest;
  if (name == "sound") return CapsuleRule::Sound;
  return std::nullopt;
}

std::string_view to_string(CapsuleRule rule) noexcept { return rule == CapsuleRule::Sound ? "sound" : "nearest"; }

const std::vector<std::string_view>& capsule_rule_names() {
  static const std::vector<std::string_view> names = {"nearest", "sound"};
  return names;
}

Selection select(std::string_view formulation, std::string_view solver, std::string_view capsule_rule) {
  Selection sel;
  const std::optional<Formulation> f = parse_formulation(formulation);
  if (!f) {
    throw UsageError("--formulation: unknown formulation '" + std::string(formulation) +
                     "'; valid: " + join(formulation_names()));
  }
  sel.formulation = *f;
  const auto& known = known_backend_names();
  if (std::find(known.begin(), known.end(), solver) == known.end()) {
    throw UsageError("--solver: unknown solver '" + std::string(solver) + "'; valid: " + join(known));
  }
  const std::optional<CapsuleRule> rule = parse_capsule_rule(capsule_rule);
  if (!rule) {
    throw UsageError("--capsule-rule: unknown capsule rule '" + std::string(capsule_rule) +
                     "'; valid: " + join(capsule_rule_names()));
  }
  sel.capsule_rule = *rule;
  sel.solver = make_solver(solver);
  if (!sel.solver ||
      !(sel.solver->supports(sel.formulation, CapsuleRule::Nearest) || sel.solver->supports(sel.formulation, CapsuleRule::Sound))) {
    throw UsageError("no solver '" + std::string(solver) + "' for formulation '" + std::string(formulation) +
                     "' in this build; available: " + describe_pairs(sel.formulation, solver));
  }
  if (!sel.solver->supports(sel.formulation, sel.capsule_rule)) {
    throw UsageError("unsupported: solver '" + std::string(solver) + "' cannot represent formulation '" +
                     std::string(formulation) + "' under capsule rule '" + std::string(capsule_rule) + "'");
  }
  return sel;
}

}  // namespace pathsafe::cli
