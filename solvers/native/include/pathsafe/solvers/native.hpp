#pragma once
// `native`: the project's own solver for the 4 ms control cycle. Exact to rounding,
// warm-startable, no heap allocation in solve() (prepare() sizes everything), noexcept.
//
//   eq14  : eq. (15), delegated to solve_eq14 (lib).
//   eq12  : eq12_line + solve_eq12 (lib): exact for both capsule rules.
//   exact : CertifiedExact (lib): δ never above eq. (2)'s exact δ, within Problem::exact's gap.
//   eq11  : the task equality J q̇ = δ x' + K ε is eliminated through J's null space,
//             J = U Σ Vᵀ (SVD),  q̇(y) = δ J⁺x' + J⁺K ε + N z,  y = (δ, z) ∈ R^{1+r},
//           N = an orthonormal basis of null(J) (r = n − rank J columns), leaving the LP
//             max δ  s.t.  t_b E q̇(y) ≤ f (eqs. 8–9),  −q̇_max ≤ q̇(y) ≤ q̇_max (declared
//                   limits only),  lo ≤ δ ≤ hi  (0 ≤ lo ≤ hi ≤ 1, see below),  z free,
//           solved exactly: r = 0 by the one-variable rule (SPEC §2); r ≥ 1 by a dense dual
//           simplex in inequality form (a vertex is d = 1 + r active rows).
//
// Rank-deficient J (singular values below kSingularValueMin count as 0, SPEC §2): the
// equality is solvable only where U_⊥ᵀ(δ x' + K ε) = 0 (U_⊥: the left singular vectors of
// the zero singular values). That gives the interval lo ≤ δ ≤ hi of δ with
// ‖U_⊥ᵀ(δ x' + K ε)‖ ≤ kConsistencyTolerance (empty: Infeasible), and the right singular
// vectors of the small singular values join N. Motion along such a vector v_i still
// moves the task by σ_i z_i, so each is boxed, |z_i| ≤ kNullMotionTaskBudget / σ_i: the
// task residual stays below 4e-8 + 6 × 1e-9, inside the cycle's check (1e-7 (1 + ‖x‖)). So
// a singular direction has no task authority (no 1/σ amplification, as eq. 12's `singular`),
// while x' with a component σ_i (v_iᵀ q̇) ≤ 4e-8 along it still counts as consistent.
//
// The `sound` capsule rule in eq11: the norm term t_b ρ ‖v_e‖ is bounded by t_b ρ ‖v_e‖₁
// (SPEC §2, the same ℓ1 LP as GLPK's auxiliary variables): a corner row is the 8 linear
// rows t_b (c_k − r_e)ᵀ v_e + t_b ρ sᵀ v_e ≤ f, s ∈ {±1}³. They are never stored: the dual
// simplex prices a corner row by its ℓ1 value and brings in only the sign pattern that is
// violated. The answer is sufficient for the true norm rows (‖v‖₂ ≤ ‖v‖₁), conservative by
// at most √3.
//
// The dual simplex (r ≥ 1). Rows are scaled to unit norm. A basis is d rows of the LP, or
// "artificial" rows z_j = 0 that stand for free null-space directions and leave the basis
// as soon as a violated row needs that direction (they never re-enter). Cold start: the
// basis {δ ≤ hi, z_1 = 0, …, z_r = 0} is dual feasible (its multipliers are e_δ), i.e. the
// relaxed optimum δ = hi, q̇ = J⁺(hi x' + K ε); each step adds the most violated row (an
// ℓ1 corner row enters by its violated sign pattern) and drops the basis row given by the
// dual ratio test (Harris two-pass), until no row is violated, or until the entering row
// has no eligible partner (a Farkas certificate: Infeasible). The objective is δ alone, so
// most basis rows have a zero multiplier (dual degeneracy, where the plain dual simplex
// stalls or cycles on the long chains): every basis row whose multiplier falls below 1e-9
// gets it raised to ε ∈ [1, 2) · 1e-9 by adding ε g_p to the objective (cost shifting), and
// a primal simplex phase with the true objective e_δ then removes the shift from the
// primal-feasible vertex it ends at — the answer is optimal for max δ itself (multipliers
// ≥ −1e-12), not for a perturbed LP. Bland's rule is the fall-back after a run of
// degenerate steps in either phase; an iteration limit (10 (m + d) + 100) is Failed. Free
// directions nobody asks for stay at z = 0, so the LP is never unbounded in z and q̇
// carries no null-space motion the rows do not need.
// Warm start: the previous cycle's basis, when the row structure is the same (formulation,
// rule, d, row count, speed limits, rank) and the basis is still dual feasible at the new
// rows; else a cold start. Anything but Optimal from a warm start is re-solved cold, so a
// warm start can change the pivot count and (where the optimum is not unique) z, never the
// status or δ (the LP's value).
//
// Every answer is re-checked against the original rows (ConstraintRow::lhs at the returned
// q̇), the speed limits and δ ∈ [0, 1] before it is returned; a violation beyond tolerance()
// is Failed. Tolerance: kRowCheckTolerance = 1e-9 m² (the simplex stops at 1e-12 m² plus
// rounding; the bound leaves room for ill-conditioned J near the singular threshold).

#include <memory>
#include <string_view>

#include "pathsafe/solver.hpp"

namespace pathsafe {

/// Counters of the last solve (for tests and benchmarks).
struct NativeStats {
  int iterations = 0;         ///< dual simplex pivots (0 for the one-variable forms)
  bool warm_started = false;  ///< the previous basis was used
  int dimension = 0;          ///< d = 1 + r for eq11 (0 for the other formulations)
  int lp_rows = 0;            ///< LP rows (safety rows + bounds) for eq11
};

class NativeSolver final : public Solver {
 public:
  /// ‖U_⊥ᵀ(δ x' + K ε)‖ up to which a rank-deficient task equality counts as consistent
  /// [m/s, rad/s].
  static constexpr double kConsistencyTolerance = 4e-8;
  /// Largest task motion σ_i |z_i| [m/s, rad/s] allowed along a right singular vector
  /// whose σ_i < kSingularValueMin is treated as null-space motion.
  static constexpr double kNullMotionTaskBudget = 1e-9;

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
