#pragma once
// `ipopt`: every formulation of SPEC §2 through COIN-OR Ipopt (interior point, EPL-2.0), as
// TNLPs built from data this backend owns. No Ipopt type appears here (pimpl), so a consumer
// of this header needs neither Ipopt's headers nor its include path.
//
// LPs (eq14, eq12, eq11) — one TNLP over the DenseProgram (dense_program.hpp), x_0 = δ:
//   min −x_0 + (μ/2)‖q̇‖²  s.t.  A_k x + w_k ‖P_e x + p_e‖ ≤ b_k,  A_eq x = b_eq,  lo ≤ x ≤ hi.
//   - μ = 1e-8 (eq11 only): picks the least-norm q̇ among the optimal ones, so that q̇
//     directions no row sees (a redundant or singular J without speed limits) stay bounded;
//     it does not move an optimal vertex of the LP.
//   - Presolve: a `sound` norm term of a one-variable program with p_e = 0 (eq14 always, eq12
//     without K ε) is w_k ‖P_e‖ δ for δ ≥ 0 and is folded into the linear coefficient;
//     coefficients |a| ≤ 1e-12 are 0 (SPEC §2); rows left empty are dropped (or, with a
//     negative right-hand side, make the problem Infeasible).
//   - Equality presolve (eq11; equality_presolve.hpp): Ipopt takes no more independent
//     equalities than variables, and a 6-D pose task on fewer than 5 joints has more. The SVD
//     of A_eq = [−x' J] keeps its independent rows; a dependent part b_eq cannot meet is
//     `Infeasible` only when a residual bound proves that no x of the box meets it within the
//     equality tolerance (otherwise `Failed`); rows that fix x leave Ipopt out: the unique x
//     is checked like any answer, and is `Infeasible` only when a bound or row fails by more
//     than the equality tolerance can move x.
//   - Any other norm term is smoothed as w_k (√(‖y‖² + ε_k²) − ε_k), y = P_e x + p_e, which
//     never exceeds w_k ‖y‖ and falls short of it by at most w_k ε_k = 1e-10 m², and which
//     keeps δ = 0, q̇ = 0 feasible at contact. Exact Hessian.
//   - bound_relax_factor = 0, so that the active row is met from the feasible side and δ's
//     error is ~ the final barrier parameter, not relax · |b| / slope. A solve that fails (or
//     reports infeasibility) is repeated once with bound_relax_factor = 1e-10: that is how a
//     feasible set without interior (contact under `sound` rows) gets solved.
//   - One-variable programs (eq14, eq12) are then polished against the true rows: δ is moved
//     onto the nearest active row (Newton on that convex row) or onto 1, and backed off if
//     that overshoots, so that their answers satisfy every true row to rounding (~1e-16 m²)
//     and agree with the closed form to ~1e-12. eq11 answers are re-checked, not moved.
//
// exact — for every link × obstacle pair a bound-constrained TNLP over the link parameter
//   s ∈ [0, 1] and the capsule axis parameter u ∈ [0, 1] (u absent for a point or a sphere):
//     min φ(s, u) = N / D,  N = ‖c(u) − r_s‖² − ρ²,  D = t_b[(c(u) − r_s)ᵀ v_s + ρ ‖v_s‖],
//   over the region D > 0 (exact_criterion.hpp), exact Hessian, started from up to three local
//   minima (along s) of a 16 × 8 grid with φ < 2. Ipopt is a local method: a minimum that the
//   grid does not bracket can be missed. δ = min(1, grid values, Ipopt's minima). The answer
//   is then checked with exact_criterion_margin (64 samples + golden section, as the cycle
//   does); a margin below −1e-9 m restarts Ipopt from the worst point found (up to 3 times),
//   and a check still failing after that is `Failed`. A capsule that penetrates a link
//   (N < 0 somewhere, i.e. negative clearance) is `Infeasible`, as in solve_exact; a clearance
//   within its rounding (kMotionRoundoff ε (1 m + ‖c‖ + ‖r‖)) of 0 is contact, where δ = 0
//   satisfies eq. (2). A D within its rounding of 0 (that of h and v, and 1e6 × that of N)
//   is no motion toward the obstacle, as in lib's exact_delta_at: beside a point that does
//   not move φ is then its limit there, not rounding over rounding (a pair solve that stops at
//   the edge of that gap keeps its point).
//
// Statuses: Ipopt's Solve_Succeeded and Solved_To_Acceptable_Level are `Optimal` only when the
// answer passes this backend's re-check (rows ≤ 5e-9 m², task equality ≤ 1e-8 relative);
// Infeasible_Problem_Detected is `Infeasible`; eq12 with a non-square or singular J is
// `Singular`; every other return code (iteration limit, restoration failure, step computation
// failure, invalid numbers, exceptions) is `Failed` (for `exact`, a pair problem ending with
// Search_Direction_Becomes_Too_Small still counts, its point being a real point of the pair).
//
// Tolerance (tolerance()): 1e-8 m². What an answer may show: with bound_relax_factor = 0 the
// linear rows hold to Ipopt's constr_viol_tol (1e-10) and in practice to rounding; smoothed
// rows add ≤ 1e-10 m²; the relaxed fallback adds ≤ 1e-10 · max(1, |b|). This backend rejects
// anything above 5e-9 m² itself, leaving room for the cycle's re-evaluation through point
// velocities. `exact` answers are checked by the cycle in metres (margin ≥ −1e-7 m); this
// backend checks them at −1e-9 m.
//
// Cost: Ipopt allocates in every solve (accepted for this backend; only closed-form and native
// are allocation-free). Its IpoptApplications (LP, LP with relaxed bounds, and the 1- and
// 2-variable pair problems) are created and initialised once, in prepare(); when a TNLP has
// the structure (n, m, non-zeros) of the previous solve on its application, ReOptimizeTNLP
// reruns the algorithm objects already built (MUMPS instance included). Every solve starts
// from the same fixed point (δ = 1/2, q̇ = 0; exact: the grid), so an answer depends only on
// its problem, never on the previous cycle: no warm start from the previous answer (an
// interior-point method gains little from one, and the cycle keeps answers reproducible).
// Terminal output is off: no console journal, print_level 0, banner suppressed, no file.

#include <memory>

#include "pathsafe/solver.hpp"

namespace pathsafe {

class IpoptSolver final : public Solver {
 public:
  /// Per-solve counters of the last solve (for tests and benchmarks).
  struct Stats {
    int ipopt_calls = 0;      ///< Ipopt solves (exact: one per start of every pair)
    int reused = 0;           ///< of which reran an already built algorithm (ReOptimizeTNLP)
    int iterations = 0;       ///< Ipopt iterations summed over those calls
    int last_return = 0;      ///< Ipopt's ApplicationReturnStatus of the last call
    double max_row_excess = 0.0;  ///< LPs: largest true-row excess of the answer [m²]
  };

  struct Options {
    /// Rerun Ipopt's built algorithm (ReOptimizeTNLP) when the structure is unchanged; off
    /// builds it anew on every call (the answers are the same; tests compare the two).
    bool reuse_algorithm = true;
  };

  IpoptSolver();
  explicit IpoptSolver(Options options);
  ~IpoptSolver() override;
  IpoptSolver(const IpoptSolver&) = delete;
  IpoptSolver& operator=(const IpoptSolver&) = delete;

  std::string_view name() const noexcept override { return "ipopt"; }
  bool supports(Formulation f, CapsuleRule rule) const noexcept override;
  bool exact_norm_rows(Formulation) const noexcept override { return true; }
  double tolerance() const noexcept override;
  /// Creates and initialises the IpoptApplication and reserves the program for `max_rows`.
  void prepare(const Robot& robot, int max_rows) override;
  void solve(const Problem& problem, Solution& out) noexcept override;

  const Stats& last_stats() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pathsafe
