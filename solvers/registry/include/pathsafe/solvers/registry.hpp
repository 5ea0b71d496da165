#pragma once
// Every backend of this build as one table, for the command line, the tests and the
// benchmarks alike. A backend that was not compiled (PATHSAFE_HAS_<X> = 0 in
// pathsafe/config.hpp) is absent, not a stub; closed-form and native are always built.
//
// Besides the factory, an entry states what a cross-validation may expect of the backend:
// how far its δ may be from glpk-simplex's on the same program, and how it takes the
// `sound` rule's norm term t_b ρ ‖v_e‖ in eq. (11) and eq. (12) — exactly, or by the
// sufficient bound ‖v‖₂ ≤ ‖v‖₁ (docs/formulations.md).

#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "pathsafe/formulation.hpp"
#include "pathsafe/solver.hpp"

namespace pathsafe {

/// How a backend takes the `sound` norm term.
enum class NormModel {
  Exact,  ///< the true norm: convex 1-D row (eq12) or second-order-cone row (eq11)
  L1,     ///< ‖v‖₁ in its place: sufficient, conservative by at most √3 in the norm term
};

struct Backend {
  std::string_view name;              ///< = Solver::name(), the command-line name
  std::unique_ptr<Solver> (*make)();  ///< a new, unprepared instance with default options
  /// |δ − δ(glpk-simplex)| accepted on the same program (same formulation, rule and norm
  /// model) [1]. Not a row tolerance: Solver::tolerance() states that [m²].
  double delta_tolerance;
  /// Milliseconds per solve (interior point with per-solve set-up): checks give it fewer cases.
  bool slow;
  NormModel eq11_sound;  ///< norm model of eq11 under `sound`
  NormModel eq12_sound;  ///< norm model of eq12 under `sound`
  /// eq11 at a singular J (σ_min < kSingularValueMin): true when the backend gives the
  /// singular directions no task authority, false when it solves the LP as stated (1/σ).
  bool eq11_drops_singular_directions;
  /// Whether the solver's last solve started from the previous cycle's basis; nullptr for a
  /// backend that does not say. Takes an instance this entry made.
  std::optional<bool> (*last_solve_warm_started)(const Solver&);

  NormModel sound_model(Formulation f) const noexcept {
    return f == Formulation::Eq11 ? eq11_sound : f == Formulation::Eq12 ? eq12_sound : NormModel::Exact;
  }
};

/// The backends of this build: closed-form, glpk-simplex, glpk-interior, ipopt, nlopt,
/// native, less those not built.
const std::vector<Backend>& backends();

/// Every backend name pathsafe defines, built or not, in the same order: a name outside it
/// is unknown, a name in it but not in backends() is "not in this build".
const std::vector<std::string_view>& known_backend_names();

/// The named backend, or nullptr when it is not in this build.
const Backend* find_backend(std::string_view name) noexcept;

/// A new instance of the named backend, or nullptr when it is not in this build.
std::unique_ptr<Solver> make_solver(std::string_view name);

/// Backend::last_solve_warm_started of the solver's own entry (found by Solver::name()), or
/// nullopt when the backend does not say.
std::optional<bool> last_solve_warm_started(const Solver& solver);

}  // namespace pathsafe
