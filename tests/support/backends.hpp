#pragma once
// Every backend of this build as one list, for tests that run the same check over every
// solver (STYLE §8: "the same typed test run over every backend"). A backend that was not
// compiled (PATHSAFE_HAS_<X> = 0) is simply absent: no stub, no skip inside a test.
//
// Each entry states what the cross-validation suite (tests/crossval_test.cpp) may expect of
// the backend: how far its δ may be from glpk-simplex's on the same program, and how it
// represents the `sound` rule's norm term t_b ρ ‖v_e‖ in eq. (11) and eq. (12) — exactly
// (a convex 1-D row or a second-order cone) or by the sufficient ℓ1 bound ‖v‖₂ ≤ ‖v‖₁
// (SPEC §2, "Capsule rules").

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pathsafe/formulation.hpp"
#include "pathsafe/solver.hpp"

namespace pathsafe::test {

/// How a backend takes the `sound` norm term.
enum class NormModel {
  Exact,  ///< the true norm: convex 1-D row (eq12) or second-order-cone row (eq11)
  L1,     ///< ‖v‖₁ in its place: sufficient, conservative by at most √3 in the norm term
};

struct Backend {
  std::string_view name;                 ///< = Solver::name()
  std::unique_ptr<Solver> (*make)();     ///< a new, unprepared instance
  /// |δ − δ(glpk-simplex)| accepted on the same program (same formulation, rule and norm
  /// model). Not a row tolerance: Solver::tolerance() states that [m²].
  double delta_tolerance;
  /// Milliseconds per solve (interior point with per-solve set-up): tests give it fewer cases.
  bool slow;
  NormModel eq11_sound;  ///< norm model of eq11 under `sound`
  NormModel eq12_sound;  ///< norm model of eq12 under `sound`
  /// eq11 at a singular J (σ_min < kSingularValueMin): true when the backend gives the singular
  /// directions no task authority (native.hpp), false when it solves the LP as stated (1/σ).
  bool eq11_drops_singular_directions = false;

  NormModel sound_model(Formulation f) const noexcept {
    return f == Formulation::Eq11 ? eq11_sound : f == Formulation::Eq12 ? eq12_sound : NormModel::Exact;
  }
};

/// The backends of this build; glpk-simplex (the reference) first when it is built.
const std::vector<Backend>& backends();
/// The named backend, or nullptr when it is not in this build.
const Backend* find_backend(std::string_view name);
/// The names of backends(), e.g. for ::testing::ValuesIn.
std::vector<std::string> backend_names();
/// A GoogleTest-safe parameter name ("glpk-simplex" → "glpk_simplex").
std::string backend_test_name(const std::string& name);

}  // namespace pathsafe::test
