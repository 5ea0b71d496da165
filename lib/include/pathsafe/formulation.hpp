#pragma once
// The formulations of the paper (eqs. 2, 11, 12, 14). Decision δ ∈ [0, 1], maximise δ.
//   eq14  : t_b E q̇_nom δ ≤ f                         q̇ = δ q̇_nom            (controller side)
//   eq12  : t_b E q̇(δ) ≤ f,  q̇(δ) = J⁻¹(δ x' + K ε)   J square, non-singular
//   eq11  : t_b E q̇ ≤ f,  J q̇ = δ x' + K ε,  |q̇| ≤ q̇_max                 (δ and q̇ free)
//   exact : eq. (2) at every s of every link against every obstacle point, q̇ = δ q̇_nom

#include <optional>
#include <string_view>

namespace pathsafe {

enum class Formulation { Eq11, Eq12, Eq14, Exact };

constexpr std::string_view to_string(Formulation f) noexcept {
  switch (f) {
    case Formulation::Eq11: return "eq11";
    case Formulation::Eq12: return "eq12";
    case Formulation::Eq14: return "eq14";
    case Formulation::Exact: return "exact";
  }
  return "eq14";
}

inline std::optional<Formulation> parse_formulation(std::string_view s) noexcept {
  for (Formulation f : {Formulation::Eq11, Formulation::Eq12, Formulation::Eq14, Formulation::Exact})
    if (to_string(f) == s) return f;
  return std::nullopt;
}

/// True for the formulations that need a task (x', J, K ε).
constexpr bool needs_task(Formulation f) noexcept { return f == Formulation::Eq11 || f == Formulation::Eq12; }

}  // namespace pathsafe
