#pragma once
// `glpk-simplex` (the project's reference LP solver) and `glpk-interior`: eqs. (14), (12) and
// (11) as the DenseProgram's LP (dense_program.hpp), max δ s.t. the rows of eqs. 8–9, eq. 11c
// and eq. 11d. GLPK (GPL-3) types stay in the sources (pimpl), so this header needs only the
// core. `sound` norm terms of eq11 / eq12 go through their ℓ1 bound with auxiliary columns:
// sufficient, never a larger δ than the cone program. Every status but Optimal is a stop;
// `binding_row` is the active safety row with the largest dual value. The glp_prob is built
// in prepare() and updated in place; solve() allocates only inside GLPK. Details:
// docs/solvers.md.

#include <memory>
#include <string_view>

#include "pathsafe/solver.hpp"

namespace pathsafe {

/// Largest row violation [m²] accepted from glpk-simplex. The simplex answer is a vertex
/// (basis solve, exact to rounding) and the primal feasibility tolerance is set to
/// kGlpkSimplexFeasibilityTolerance (relative, GLPK's tol_bnd), so that a non-binding row
/// can be over by at most ~1e-11 (1 + |b_k|); kRowCheckTolerance leaves room for that.
inline constexpr double kGlpkSimplexTolerance = 1e-9;
/// GLPK's tol_bnd for the simplex [relative]: the default (1e-7) would let a row be over by
/// 1e-7 m², far beyond kGlpkSimplexTolerance (docs/solvers.md, "GLPK's tolerances").
inline constexpr double kGlpkSimplexFeasibilityTolerance = 1e-11;
/// GLPK's tol_dj [relative]. Optimality only (a safe δ either way); 1e-11 here made the primal
/// simplex stall on degenerate eq11 `sound` LPs (iteration limit), 1e-9 does not.
inline constexpr double kGlpkSimplexOptimalityTolerance = 1e-9;
/// Largest row violation [m²] accepted from glpk-interior. GLPK's interior point method stops
/// at a relative primal infeasibility and gap of about 1e-8 and may end slightly outside the
/// binding rows; x is read from the dual's row duals (see GlpkInteriorSolver). (1 mm)² keeps a
/// factor of ten over the largest violation measured on random states (docs/solvers.md,
/// "GLPK's tolerances"). The backend re-checks its answer against it (beyond → simplex
/// fall-back).
inline constexpr double kGlpkInteriorTolerance = 1e-6;

struct GlpkOptions {
  int iteration_limit = 20000;  ///< simplex iterations per solve (GLPK's it_lim); reached → Failed
  int time_limit_ms = 0;        ///< per solve (GLPK's tm_lim); 0 = none (results stay deterministic)
  /// glpk-interior only: when glp_interior fails (no convergence, numerical instability, an
  /// empty problem after its transformation) or its answer fails the re-check, solve the same
  /// glp_prob by the simplex (GlpkStats::fallback) instead of a Failed stop.
  bool interior_simplex_fallback = true;
};

/// Counters of the last solve, for tests and benchmarks.
struct GlpkStats {
  int iterations = 0;      ///< simplex iterations of the last solve (0 for interior point)
  bool warm_start = false; ///< the last solve started from the previous cycle's basis
  bool rebuilt = false;    ///< the last solve rebuilt the glp_prob's structure
  int restarts = 0;        ///< fall-backs to an advanced / standard basis in the last solve
  bool fallback = false;   ///< glpk-interior: the answer came from the simplex fall-back
  const char* interior_failure = "";  ///< glpk-interior: why glp_interior's answer was not used
};

/// What the two GLPK solvers share: the primal glp_prob (glpk_model.hpp), the formulations
/// they accept, the options and the counters of the last solve.
class GlpkSolver : public Solver {
 public:
  ~GlpkSolver() override;
  GlpkSolver(const GlpkSolver&) = delete;
  GlpkSolver& operator=(const GlpkSolver&) = delete;

  bool supports(Formulation f, CapsuleRule rule) const noexcept final;
  void prepare(const Robot& robot, int max_rows) final;
  const GlpkStats& last_stats() const noexcept;

 protected:
  explicit GlpkSolver(GlpkOptions options);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Primal simplex, warm-started from the previous cycle's basis (presolve off). When the
/// number of safety rows changes, rows are added or deleted at the end and the basis is kept
/// if it is still a valid basis (else glp_adv_basis); when the layout (formulation, variables,
/// equalities, ℓ1 columns) changes, the problem is rebuilt from GLPK's standard basis. GLPK
/// trouble is met by restarts, each counted in GlpkStats::restarts:
///   - an invalid, singular or ill-conditioned basis → glp_adv_basis, then glp_std_basis;
///   - the iteration limit or GLP_EFAIL (a stall: these LPs need a few dozen iterations) →
///     the dual simplex from the standard basis;
///   - "no primal feasible solution" → confirmed first with tol_bnd = 1e-9, then by glp_exact
///     (rational arithmetic), because the floating simplex can declare a feasible, degenerate
///     eq11 LP infeasible. Only a confirmed verdict is `Infeasible`.
/// Tolerance kGlpkSimplexTolerance, enforced by the backend's own re-check.
class GlpkSimplexSolver final : public GlpkSolver {
 public:
  explicit GlpkSimplexSolver(GlpkOptions options = {});

  std::string_view name() const noexcept override { return "glpk-simplex"; }
  double tolerance() const noexcept override { return kGlpkSimplexTolerance; }
  void solve(const Problem& problem, Solution& out) noexcept override;
};

/// GLPK's primal-dual interior point method (glp_interior), no warm start. The primal
/// glp_prob is built and kept as for the simplex; glp_interior is run on its DUAL (one row per
/// primal column, one column per row side and bound), rebuilt every cycle: GLPK factors the
/// m × m normal matrix of the LP it is given, dense here (δ is in every safety row), so the
/// primal costs O(m³) per iteration (13 ms for eq14 with 180 rows, 130 ms for eq11 `sound`);
/// the dual's is nx × nx. x is the dual's row duals, a row's dual value its column's primal.
/// The answer's q̇ is projected onto J q̇ = δ x' + K ε (least norm) and re-checked; when
/// glp_interior fails (no convergence, instability) or its answer is over the tolerance, the
/// simplex solves the primal instead (GlpkOptions::interior_simplex_fallback, on by default;
/// GlpkStats::fallback says when). Tolerance kGlpkInteriorTolerance.
class GlpkInteriorSolver final : public GlpkSolver {
 public:
  explicit GlpkInteriorSolver(GlpkOptions options = {});
  ~GlpkInteriorSolver() override;

  std::string_view name() const noexcept override { return "glpk-interior"; }
  double tolerance() const noexcept override { return kGlpkInteriorTolerance; }
  void solve(const Problem& problem, Solution& out) noexcept override;

 private:
  struct Interior;  // glp_interior's parameters and the dual program
  std::unique_ptr<Interior> interior_;
};

}  // namespace pathsafe
