#pragma once
// `native`: the project's own solver for the 4 ms control cycle — exact to rounding,
// warm-startable, noexcept, no heap allocation in solve() (prepare() sizes everything).
//   eq14, eq12, exact: lib's solve_eq14, eq12_line + solve_eq12, CertifiedExact.
//   eq11: J q̇ = δ x' + K ε (eq. 11c) eliminated through null(J) (null_space.hpp), leaving
//         max δ over y = (δ, z) ∈ R^{1+r} of eqs. 8–9 and the speed limits (eq. 11d), solved
//         by the one-variable rule (r = 0) or a dense dual simplex with warm start (r ≥ 1),
//         whose LP takes the safety rows by generation (only those an answer violates);
//         `sound` norm terms through their ℓ1 bound (sufficient, conservative by ≤ √3).
// Every answer is re-checked against the rows, the speed limits and the task equality before
// it is returned: a violation beyond tolerance() (kRowCheckTolerance [m²]) is Failed, because
// the cycle must never receive a δ it would reject. Derivations: docs/solvers.md.

#include <memory>
#include <string_view>

#include "pathsafe/solver.hpp"

namespace pathsafe {

/// Counters of the last solve (for tests and benchmarks).
struct NativeStats {
  int iterations = 0;         ///< dual simplex pivots (0 for the one-variable forms)
  bool warm_started = false;  ///< the previous basis was used
  int dimension = 0;          ///< d = 1 + r for eq11 (0 for the other formulations)
  int lp_rows = 0;            ///< LP rows (bounds + the safety rows it held) for eq11
};

class NativeSolver final : public Solver {
 public:
  /// ‖U_⊥ᵀ(δ x' + K ε)‖ up to which a rank-deficient task equality counts as consistent
  /// [m/s, rad/s] (the library's kTaskConsistencyTolerance).
  static constexpr double kConsistencyTolerance = kTaskConsistencyTolerance;

  NativeSolver();
  ~NativeSolver() override;
  NativeSolver(const NativeSolver&) = delete;
  NativeSolver& operator=(const NativeSolver&) = delete;
  NativeSolver(NativeSolver&&) noexcept;
  NativeSolver& operator=(NativeSolver&&) noexcept;

  std::string_view name() const noexcept override { return "native"; }
  /// eq14, eq12, exact: both rules. eq11: both rules (`sound` through the ℓ1 bound).
  bool supports(Formulation f, CapsuleRule rule) const noexcept override;
  /// Exact in eq12 and eq14; eq11 takes norm rows through their ℓ1 bound.
  bool exact_norm_rows(Formulation f) const noexcept override { return f != Formulation::Eq11; }
  /// eq14, and eq12 under `nearest`, solve from the rows on their line when given them.
  bool reads_rows(Formulation f, CapsuleRule rule) const noexcept override { return !rows_on_a_line(f, rule); }
  double tolerance() const noexcept override { return kRowCheckTolerance; }
  /// Sizes every workspace for `robot` and `max_rows` safety rows (allocates).
  void prepare(const Robot& robot, int max_rows) override;
  void solve(const Problem& problem, Solution& out) noexcept override;

  /// Warm start on (default) or off (every eq11 solve starts cold).
  void set_warm_start(bool enabled) noexcept;
  /// Forgets the stored basis; the next eq11 solve starts cold.
  void reset_warm_start() noexcept;
  const NativeStats& last_stats() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pathsafe
