#pragma once
// `nlopt`: every formulation through NLopt (SPEC §3). NLopt's types stay in the source files
// (pimpl), so this header needs only pathsafe's own.
//
// eq14, eq12, eq11 — the dense program of dense_program.hpp,
//   max x_0  s.t.  A_k x + w_k ‖P_e x + p_e‖ ≤ b_k,   A_eq x = b_eq,   lo ≤ x ≤ hi,
// solved by SLSQP (NLOPT_LD_SLSQP) with the rows and the equalities as vector-valued
// constraints with analytic gradients. The `sound` rule's norm term is a cone row, smoothed
// to w_k sqrt(‖P_e x + p_e‖² + ε²) with ε = 1e-9 m/s (an over-estimate: conservative), and
// folded into the linear coefficient when it is linear (eq. 14: p_e = 0, δ ≥ 0) or constant
// (a point that never moves). Every answer is then polished against the exact rows:
//   eq14 / eq12 (x = [δ]): every row is convex in δ, so the feasible set is an interval;
//     from a feasible point (SLSQP's answer, or δ = 0, or phase 1) its upper end is found by
//     bisection on the exact rows — δ is then exact to rounding, like closed-form.
//   eq11 (x = [δ; q̇]): the equality is restored by a minimum-norm correction of q̇; an answer
//     whose rows exceed 1e-11 m² is pulled back along the segment to a feasible point (the
//     set is convex), or failed when that would lose more than 1e-6 in δ.
// NLopt cannot prove infeasibility: a phase 1 (min t s.t. every row ≤ t, the equalities and
// bounds) decides it — Infeasible only with an LP dual certificate that bounds every row
// excess above 1e-9 m² (formed by NNLS at SLSQP's end point or from the Farkas direction, and
// evaluated, so SLSQP's word is never taken for it); where SLSQP stalls (its runs depend on
// uninitialised work memory inside NLopt), phase 1 takes a point of the cut rows from
// least-distance programming; a phase 1 that does not settle the question → Failed, never a
// guess. eq11's cut program likewise accepts a feasible answer within 1e-6 of a dual bound.
//
// exact — per link × obstacle pair, min over (s, u) ∈ [0, 1]² of min(1, N/D) (see
// exact_criterion.hpp), by BOBYQA (NLOPT_LN_BOBYQA, derivative-free, bound-constrained)
// from the best local minima of a 33 × 9 grid (33 × 1 for points and spheres); pairs that
// provably cannot bind (N > D everywhere by a distance bound) are skipped. A link that
// penetrates an obstacle → Infeasible, as solve_exact; a distance within its rounding
// (kMotionRoundoff ε (1 m + ‖c‖ + ‖r‖)) of ρ is contact, where δ = 0 satisfies eq. (2).
//
// Statuses: an iteration limit (except eq14/eq12/one-variable eq11 when the feasible
// interval ends within the polish's first bracket of its start: then SLSQP is not run), an
// NLopt error or exception (except roundoff_limited, whose
// point is checked like any other), or a non-finite input gives Failed; on every status but
// Optimal, δ = 0 and q̇ = 0.
//
// tolerance(): 1e-9 m². Answers are polished to at most 1e-11 m² (eq14/eq12: 0 up to
// rounding); the stated value leaves room for the cycle's own evaluation of the rows.
//
// Warm start (eq11, eq12, eq14): SLSQP starts from the previous cycle's answer (x for eq11,
// δ for eq12/eq14) when the formulation and size match; `exact` starts from its grid.
// NLopt allocates inside every optimisation, so this backend allocates per solve.

#include <memory>
#include <string_view>

#include "pathsafe/solver.hpp"

namespace pathsafe {

struct NloptOptions {
  bool warm_start = true;      ///< start SLSQP from the previous answer
  int max_evaluations = 1000;  ///< per NLopt run; reaching it → Failed (SLSQP) [evaluations]
};

class NloptSolver final : public Solver {
 public:
  /// Largest row violation an answer may show [m²] (see the header comment).
  static constexpr double kTolerance = 1e-9;

  /// What the last solve did (for tests and benchmarks).
  struct Stats {
    int evaluations = 0;       ///< objective evaluations over every NLopt run
    int runs = 0;              ///< NLopt runs (main, phase 1, restarts, per exact pair)
    bool warm_started = false; ///< SLSQP started from the previous answer
    bool phase1 = false;       ///< a phase 1 was needed
    bool pulled_back = false;  ///< eq11: the answer was pulled back to the feasible set
  };

  explicit NloptSolver(NloptOptions options = {});
  ~NloptSolver() override;
  NloptSolver(NloptSolver&&) noexcept;
  NloptSolver& operator=(NloptSolver&&) noexcept;
  NloptSolver(const NloptSolver&) = delete;
  NloptSolver& operator=(const NloptSolver&) = delete;

  std::string_view name() const noexcept override { return "nlopt"; }
  /// eq14, eq12, eq11 and exact, under both capsule rules.
  bool supports(Formulation f, CapsuleRule rule) const noexcept override;
  bool exact_norm_rows(Formulation) const noexcept override { return true; }
  double tolerance() const noexcept override { return kTolerance; }
  /// Creates the NLopt objects and reserves the dense program (allocates).
  void prepare(const Robot& robot, int max_rows) override;
  void solve(const Problem& problem, Solution& out) noexcept override;

  const Stats& last_stats() const noexcept;
  /// Forgets the previous answer: the next solve starts cold.
  void reset_warm_start() noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pathsafe
