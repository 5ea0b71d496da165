#pragma once
// The command line's view of the backend table (pathsafe/solvers/registry.hpp): the
// formulation × solver pairs this build covers, and the lookup of the names given on the
// command line. A pair exists when the backend supports the formulation under at least one
// capsule rule; whether it takes the requested rule is checked separately (`unsupported`).

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pathsafe/constraints.hpp"
#include "pathsafe/formulation.hpp"
#include "pathsafe/solver.hpp"
#include "pathsafe/solvers/registry.hpp"

namespace pathsafe::cli {

struct Pair {
  Formulation formulation;
  std::string_view solver;
};
/// The formulation × solver pairs of this build, in formulation order.
std::vector<Pair> available_pairs();
/// "eq14/closed-form, …" (or "none"): every pair, or, when a formulation or solver is given,
/// the pairs that share it (all pairs when none does).
std::string describe_pairs(std::optional<Formulation> formulation = std::nullopt, std::string_view solver = {});

/// Every formulation name ("eq11", "eq12", "eq14", "exact").
const std::vector<std::string_view>& formulation_names();

/// Capsule rules by their command-line names ("nearest", "sound").
std::optional<CapsuleRule> parse_capsule_rule(std::string_view name) noexcept;
std::string_view to_string(CapsuleRule rule) noexcept;
const std::vector<std::string_view>& capsule_rule_names();

/// Looks up the names given on the command line and the pair they form; throws UsageError
/// (unknown name, pair not in this build, capsule rule the backend cannot represent).
struct Selection {
  Formulation formulation = Formulation::Eq14;
  CapsuleRule capsule_rule = CapsuleRule::Nearest;
  std::unique_ptr<Solver> solver;
};
Selection select(std::string_view formulation, std::string_view solver, std::string_view capsule_rule);

}  // namespace pathsafe::cli
