#include "glpk_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/QR>

#include "pathsafe/tolerances.hpp"

namespace pathsafe::glpk_detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Speed-limit violation an answer may show [rad/s] per (1 + q̇_max): GLPK's bounds hold to
// tol_bnd, and the interior point's projection puts a joint past its limit back on it.
constexpr double kSpeedLimitSlack = 1e-9;

template <class Derived>
bool all_finite(const Eigen::DenseBase<Derived>& m) noexcept {
  return m.allFinite();
}

}  // namespace

void set_col_bounds(glp_prob* lp, int j, double lo, double hi) noexcept {
  const bool has_lo = lo > -kInf, has_hi = hi < kInf;
  if (has_lo && has_hi) {
    glp_set_col_bnds(lp, j, lo == hi ? GLP_FX : GLP_DB, lo, hi);
  } else if (has_lo) {
    glp_set_col_bnds(lp, j, GLP_LO, lo, 0.0);
  } else if (has_hi) {
    glp_set_col_bnds(lp, j, GLP_UP, 0.0, hi);
  } else {
    glp_set_col_bnds(lp, j, GLP_FR, 0.0, 0.0);
  }
}

Model::~Model() {
  if (lp_ != nullptr) glp_delete_prob(lp_);
}

void Model::prepare(const Robot& robot, int max_rows) {
  glp_term_out(GLP_OFF);
  if (lp_ == nullptr) lp_ = glp_create_prob();
  max_rows_ = std::max(0, max_rows);
  points_ = robot.point_count();
  const int n = robot.dof();
  program_.reserve(max_rows_, n, points_);
  // Non-zeros at most: equalities 6 (1 + n); ℓ1 rows 6 per point (chain points, and a link point
  // per row at most: DenseProgram::points()), each (1 + n) + 1; safety
  // rows (1 + n) + 3 each.
  const int nx_max = 1 + n;
  const size_t nnz =
      static_cast<size_t>(6 * nx_max + 6 * (points_ + max_rows_) * (nx_max + 1) + max_rows_ * (nx_max + 3));
  ia_.assign(nnz + 1, 0);
  ja_.assign(nnz + 1, 0);
  ar_.assign(nnz + 1, 0.0);
  del_.assign(static_cast<size_t>(max_rows_) + 1, 0);
  x_.setZero(nx_max);
  // Start from an empty problem; the first load builds the layout.
  glp_erase_prob(lp_);
  layout_ = Layout{};
  layout_.nx = -1;  // no layout yet: the first load rebuilds
  safety_rows_ = 0;
}

void Model::rebuild(const Layout& layout) noexcept {
  glp_erase_prob(lp_);
  glp_set_obj_dir(lp_, GLP_MAX);
  layout_ = layout;
  safety_rows_ = 0;
  glp_add_cols(lp_, layout.columns());  // ≥ 1: δ
  glp_set_col_bnds(lp_, 1, GLP_DB, 0.0, 1.0);
  glp_set_obj_coef(lp_, 1, 1.0);
  for (int j = layout.nx + 1; j <= layout.columns(); ++j) glp_set_col_bnds(lp_, j, GLP_LO, 0.0, 0.0);
  if (layout.fixed_rows() > 0) glp_add_rows(lp_, layout.fixed_rows());
  // New rows are basic and new columns non-basic at a bound: GLPK's standard basis.
}

void Model::resize_safety_rows(int rows) noexcept {
  if (rows > safety_rows_) {
    glp_add_rows(lp_, rows - safety_rows_);  // basic: the basis stays valid
  } else if (rows < safety_rows_) {
    const int count = safety_rows_ - rows;
    for (int i = 1; i <= count; ++i) del_[static_cast<size_t>(i)] = layout_.fixed_rows() + rows + i;
    glp_del_rows(lp_, count, del_.data());
  }
  safety_rows_ = rows;
}

bool Model::basis_count_valid() const noexcept {
  const int m = glp_get_num_rows(lp_), n = glp_get_num_cols(lp_);
  int basic = 0;
  for (int i = 1; i <= m; ++i) basic += glp_get_row_stat(lp_, i) == GLP_BS;
  for (int j = 1; j <= n; ++j) basic += glp_get_col_stat(lp_, j) == GLP_BS;
  return basic == m;
}

bool Model::finite_program() const noexcept {
  const DenseProgram& dp = program_;
  if (!all_finite(dp.A()) || !all_finite(dp.b()) || !all_finite(dp.A_eq()) || !all_finite(dp.b_eq())) return false;
  for (int j = 0; j < dp.variables(); ++j)
    if (std::isnan(dp.lower()[j]) || std::isnan(dp.upper()[j]) || dp.lower()[j] > dp.upper()[j]) return false;
  for (int e = 0; e < dp.points(); ++e)
    if (!all_finite(dp.P(e)) || !all_finite(dp.p(e))) return false;
  for (int k = 0; k < dp.rows(); ++k)
    if (!std::isfinite(dp.cone_weight(k)) || dp.cone_weight(k) < 0.0) return false;
  return true;
}

// The constraint matrix and the row bounds: the equalities (eq. 11c), the ℓ1 auxiliary rows,
// the safety rows (eqs. 8–9).
void Model::load_matrix(const Layout& layout, bool l1) noexcept {
  const DenseProgram& dp = program_;
  const int nx = dp.variables();
  ne_ = 0;
  // Equalities (eq. 11c).
  for (int i = 0; i < layout.eq; ++i) {
    for (int j = 0; j < nx; ++j) push(i + 1, j + 1, dp.A_eq()(i, j));
    glp_set_row_bnds(lp_, i + 1, GLP_FX, dp.b_eq()[i], dp.b_eq()[i]);
  }
  // ℓ1 auxiliaries: −t_e ≤ P_e x + p_e ≤ t_e, componentwise.
  for (int e = 0; e < layout.aux_points; ++e) {
    const auto P = dp.P(e);
    const auto p = dp.p(e);
    for (int c = 0; c < 3; ++c) {
      const int r_hi = layout.eq + 6 * e + 2 * c + 1, r_lo = r_hi + 1, t = nx + 3 * e + c + 1;
      for (int j = 0; j < nx; ++j) {
        push(r_hi, j + 1, P(c, j));
        push(r_lo, j + 1, P(c, j));
      }
      push(r_hi, t, -1.0);
      push(r_lo, t, 1.0);
      glp_set_row_bnds(lp_, r_hi, GLP_UP, 0.0, -p[c]);
      glp_set_row_bnds(lp_, r_lo, GLP_LO, -p[c], 0.0);
    }
  }
  // Safety rows (eqs. 8–9).
  for (int k = 0; k < dp.rows(); ++k) {
    const int r = safety_row(k);
    const double w = dp.cone_weight(k);
    const int e = dp.cone_point(k);
    if (nx == 1) {
      double a = dp.A()(k, 0);
      if (w > 0.0 && layout.formulation == Formulation::Eq14) {
        // eq14: ‖P_e δ‖ = δ ‖P_e‖ for δ ≥ 0 — the norm term folds into the coefficient; a
        // point slower than kMinPointSpeed imposes nothing (ConstraintRow::lhs).
        const double speed = dp.P(e).norm();
        a = speed < kMinPointSpeed ? 0.0 : a + w * speed;
      }
      // One-variable rows follow OneVariableLp: |a| ≤ kZeroRowCoefficient counts as 0.
      if (std::abs(a) <= kZeroRowCoefficient) a = 0.0;
      push(r, 1, a);
    } else {
      for (int j = 0; j < nx; ++j) push(r, j + 1, dp.A()(k, j));
    }
    if (w > 0.0 && l1)
      for (int c = 0; c < 3; ++c) push(r, nx + 3 * e + c + 1, w);
    glp_set_row_bnds(lp_, r, GLP_UP, 0.0, dp.b()[k]);
  }
  glp_load_matrix(lp_, ne_, ia_.data(), ja_.data(), ar_.data());
}

Status Model::load(const Problem& problem, const char*& reason) noexcept {
  rebuilt_ = false;
  resized_ = false;
  const Status built = program_.build(problem);
  if (built == Status::Singular) {
    reason = "J is not square or is singular (smallest singular value below 1e-6)";
    return Status::Singular;
  }
  if (built == Status::Unsupported) {
    reason = "glpk solves eq14, eq12 and eq11 only";
    return Status::Unsupported;
  }
  if (built != Status::Optimal) {
    reason = "more rows or chain points than prepare() reserved";
    return Status::Failed;
  }
  if (program_.dof() + 1 > x_.size() || program_.rows() > max_rows_) {
    reason = "more rows or joints than prepare() reserved";
    return Status::Failed;
  }
  if (!finite_program()) {
    reason = "non-finite row, task or bound coefficients";
    return Status::Failed;
  }
  const DenseProgram& dp = program_;
  const int nx = dp.variables();
  const bool l1 = dp.formulation() != Formulation::Eq14 && dp.has_cones();
  const Layout layout{dp.formulation(), nx, dp.equalities(), l1 ? dp.points() : 0};
  if (layout != layout_) {
    rebuild(layout);
    rebuilt_ = true;
  }
  if (dp.rows() != safety_rows_) {
    resize_safety_rows(dp.rows());
    resized_ = true;
  }

  // A joint that moves nothing (every coefficient stored as 0) is fixed at 0: free, a simplex
  // vertex may put it on its speed limit (the iiwa's flange joint in a position task at
  // −2.36 rad/s), and it changes no δ.
  for (int j = 1; j < nx; ++j) {
    const bool inert = dp.inert(j) && dp.lower()[j] <= 0.0 && dp.upper()[j] >= 0.0;
    set_col_bounds(lp_, j + 1, inert ? 0.0 : dp.lower()[j], inert ? 0.0 : dp.upper()[j]);
  }

  load_matrix(layout, l1);
  return Status::Optimal;
}

Status Model::finish_x(int binding, double tolerance, double equality_tolerance, bool project, Solution& out,
                       const char*& reason) noexcept {
  const DenseProgram& dp = program_;
  const int nx = layout_.nx;
  auto x = x_.head(nx);
  if (!x.allFinite()) {
    reason = "GLPK returned a non-finite answer";
    return Status::Failed;
  }
  x[0] = std::min(1.0, std::max(0.0, x[0]));
  // J q̇ − (δ x' + K ε) = A_eq x − b_eq; the target δ x' + K ε = b_eq − A_eq(:, 0) δ.
  const auto equality_holds = [&] {
    const double residual = (dp.A_eq() * x - dp.b_eq()).norm();
    const double target = (dp.b_eq() - dp.A_eq().col(0) * x[0]).norm();
    return residual <= equality_tolerance * (1.0 + target);
  };
  // The simplex's basis solve is refined the same way when it misses the equality (an
  // ill-conditioned basis can; docs/solvers.md, "GLPK's restarts").
  if (dp.equalities() > 0 && (project || !equality_holds())) {
    // Interior point: J q̇ − (δ x' + K ε) is only ~1e-8 relative; the least-norm correction
    // of q̇ (J's complete orthogonal decomposition, so a rank-deficient J is fine) removes it.
    // A joint the correction pushes past its speed limit is put on the limit and left out of
    // the next correction (at most n rounds: each fixes one more joint or ends).
    const int n = dp.dof();
    Eigen::MatrixXd J = dp.A_eq().rightCols(n);
    for (int round = 0; round <= n; ++round) {
      const Eigen::VectorXd residual = dp.A_eq() * x - dp.b_eq();
      x.tail(n) -= J.completeOrthogonalDecomposition().solve(residual);
      bool clamped = false;
      for (int j = 0; j < n; ++j) {
        const double v = x[1 + j], lo = dp.lower()[1 + j], hi = dp.upper()[1 + j];
        if (v >= lo && v <= hi) continue;
        x[1 + j] = std::min(hi, std::max(lo, v));
        J.col(j).setZero();
        clamped = true;
      }
      if (!clamped) break;
    }
  }
  for (int j = 1; j < nx; ++j) {
    const double lo = dp.lower()[j], hi = dp.upper()[j];
    if (!(x[j] >= lo - kSpeedLimitSlack * (1.0 - lo) && x[j] <= hi + kSpeedLimitSlack * (1.0 + hi))) {
      reason = "GLPK's answer violates a joint speed limit beyond the backend's tolerance";
      return Status::Failed;
    }
  }
  if (!dp.verifiable(x, tolerance, equality_tolerance)) {
    reason = "GLPK's answer is too large to check in double precision (joint velocity ~ 1/rounding)";
    return Status::Failed;
  }
  // The backend's own re-check, with the true norm in every `sound` row.
  double worst = 0.0;
  for (int k = 0; k < dp.rows(); ++k) {
    const double excess = dp.row_excess(k, x);
    if (!(excess <= worst)) worst = excess;  // NaN counts as a violation
  }
  last_violation_ = worst;
  if (!(worst <= tolerance)) {
    reason = "GLPK's answer violates the safety rows beyond the backend's tolerance";
    return Status::Failed;
  }
  if (dp.equalities() > 0 && !equality_holds()) {
    reason = "GLPK's answer violates the task equality beyond the backend's tolerance";
    return Status::Failed;
  }
  out.status = Status::Optimal;
  out.delta = x[0];
  dp.joint_velocity(x, out.qdot);
  out.binding_row = x[0] >= 1.0 ? -1 : binding;
  out.reason = "";
  return Status::Optimal;
}

namespace {

// Relative residual allowed in J q̇ = δ x' + K ε: the simplex answer is a basis solve.
constexpr double kSimplexEqualityTolerance = 1e-9;

// A restart from another starting basis can help with these; the others are final.
bool basis_trouble(int ret) noexcept {
  return ret == GLP_EBADB || ret == GLP_ESING || ret == GLP_ECOND || ret == GLP_EFAIL;
}

// glp_simplex with `parm`; if that stalls (iteration limit or basis trouble), once more with
// `fallback` from the standard basis on the scaled problem: at a degenerate contact, rows of
// size 1e-7 beside rows of size 0.1 can make both simplex methods cycle, and GLPK's row and
// column scaling equilibrates them (docs/solvers.md, "GLPK's restarts"). Only on this path, so every
// other answer and its time are those of the unscaled problem; the scale factors are reset at
// once (the solution is kept in the problem's own units).
int simplex_or_scaled(glp_prob* lp, const glp_smcp& parm, const glp_smcp& fallback, GlpkStats& stats) noexcept {
  int ret = glp_simplex(lp, &parm);
  if (!basis_trouble(ret) && ret != GLP_EITLIM) return ret;
  glp_scale_prob(lp, GLP_SF_AUTO);
  glp_std_basis(lp);
  ++stats.restarts;
  ret = glp_simplex(lp, &fallback);
  glp_unscale_prob(lp);
  return ret;
}

}  // namespace

void init_simplex_parameters(const GlpkOptions& options, glp_smcp& parm) noexcept {
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  // Primal simplex: GLP_DUALP was faster but, with the tight tol_bnd, declared feasible eq11
  // LPs (δ = 0, q̇ = 0 feasible) infeasible on a few random states.
  parm.meth = GLP_PRIMAL;
  parm.presolve = GLP_OFF;
  parm.tol_bnd = kGlpkSimplexFeasibilityTolerance;
  parm.tol_dj = kGlpkSimplexOptimalityTolerance;
  parm.it_lim = options.iteration_limit > 0 ? options.iteration_limit : 1;
  if (options.time_limit_ms > 0) parm.tm_lim = options.time_limit_ms;
}

void run_simplex(Model& model, const glp_smcp& parm, double tolerance, int n, Solution& out,
                 GlpkStats& stats) noexcept {
  glp_prob* lp = model.lp();
  const int iterations_before = glp_get_it_cnt(lp);
  int ret = glp_simplex(lp, &parm);
  if (basis_trouble(ret) && ret != GLP_EFAIL) {
    glp_adv_basis(lp, 0);
    stats.warm_start = false;
    ++stats.restarts;
    ret = glp_simplex(lp, &parm);
  }
  if (basis_trouble(ret) || ret == GLP_EITLIM) {
    // Our LPs have at most a few hundred rows and 1 + n (+ 3 per point) columns: a simplex
    // that reaches the iteration limit is stalling on degeneracy (eq11 `sound` with the tight
    // tol_bnd can), not working. Restart on another path: the standard basis (B = I, never
    // singular) and the dual simplex.
    glp_std_basis(lp);
    stats.warm_start = false;
    ++stats.restarts;
    glp_smcp other = parm;
    other.meth = GLP_DUAL;
    ret = simplex_or_scaled(lp, other, parm, stats);
  }
  int status = ret == 0 ? glp_get_status(lp) : GLP_UNDEF;
  if (ret == 0 && (status == GLP_NOFEAS || glp_get_prim_stat(lp) == GLP_NOFEAS)) {
    // Confirm an infeasibility verdict: with tol_bnd = 1e-11 phase 1 can stop on rounding-level
    // infeasibilities of a degenerate feasible LP (an eq11 position task where δ = 0, q̇ = 0 is
    // feasible, say). Re-solve with tol_bnd = 1e-9; an optimum found there still
    // has to pass the re-check against `tolerance` in finish().
    glp_std_basis(lp);
    ++stats.restarts;
    glp_smcp relaxed = parm;
    relaxed.tol_bnd = kGlpkSimplexTolerance;
    ret = simplex_or_scaled(lp, relaxed, parm, stats);
    status = ret == 0 ? glp_get_status(lp) : GLP_UNDEF;
    if (ret == 0 && (status == GLP_NOFEAS || glp_get_prim_stat(lp) == GLP_NOFEAS)) {
      // Still "infeasible" (which a feasible eq11 position task can also give): the verdict is
      // a stop, so it is settled by GLPK's exact rational simplex, exact for the given data.
      ++stats.restarts;
      ret = glp_exact(lp, &parm);
      status = ret == 0 ? glp_get_status(lp) : GLP_UNDEF;
    }
  }
  stats.iterations = glp_get_it_cnt(lp) - iterations_before;
  if (ret != 0) return stop(out, n, Status::Failed, failure_reason(ret, Method::Simplex));

  if (status == GLP_OPT) {
    const char* reason = "";
    const Status s = model.finish([lp](int j) { return glp_get_col_prim(lp, j); },
                                  [lp](int i) { return glp_get_row_dual(lp, i); }, tolerance,
                                  kSimplexEqualityTolerance, false, out, reason);
    if (s != Status::Optimal) stop(out, n, s, reason);
    return;
  }
  // Presolve is off, so infeasibility is reported by the status rather than a return code.
  if (status == GLP_NOFEAS || glp_get_prim_stat(lp) == GLP_NOFEAS)
    return stop(out, n, Status::Infeasible, "no delta in [0, 1] satisfies the rows (GLPK: no primal feasible solution)");
  if (status == GLP_UNBND)
    return stop(out, n, Status::Failed, "GLPK reports an unbounded LP (impossible with delta <= 1)");
  return stop(out, n, Status::Failed, "GLPK simplex ended without an optimal or infeasible verdict");
}

namespace {

// GLPK's return codes as each method words them (nullptr: the method does not return it).
struct ReturnCode {
  int code;
  const char* simplex;
  const char* interior;
};

constexpr ReturnCode kReturnCodes[] = {
    {GLP_EITLIM, "GLPK simplex reached its iteration limit", "GLPK interior point reached its iteration limit"},
    {GLP_ETMLIM, "GLPK simplex reached its time limit", nullptr},
    {GLP_EFAIL, "GLPK simplex failed (numerical difficulties)",
     "GLPK interior point: the problem has no rows or columns after its transformation"},
    {GLP_ESING, "GLPK simplex: the basis matrix is singular", nullptr},
    {GLP_ECOND, "GLPK simplex: the basis matrix is ill-conditioned", nullptr},
    {GLP_EBADB, "GLPK simplex: the initial basis is invalid", nullptr},
    {GLP_EBOUND, "GLPK simplex: a variable has incorrect bounds", "GLPK interior point: a variable has incorrect bounds"},
    {GLP_EOBJLL, "GLPK simplex stopped at an objective limit", nullptr},
    {GLP_EOBJUL, "GLPK simplex stopped at an objective limit", nullptr},
    {GLP_ENOCVG, nullptr, "GLPK interior point: no convergence"},
    {GLP_EINSTAB, nullptr, "GLPK interior point: numerical instability"},
};

}  // namespace

const char* failure_reason(int ret, Method method) noexcept {
  const bool simplex = method == Method::Simplex;
  for (const ReturnCode& r : kReturnCodes) {
    const char* reason = simplex ? r.simplex : r.interior;
    if (r.code == ret && reason != nullptr) return reason;
  }
  return simplex ? "GLPK simplex returned an unknown error code" : "GLPK interior point returned an unknown error code";
}

}  // namespace pathsafe::glpk_detail

namespace pathsafe {

namespace {
bool glpk_formulation(Formulation f) noexcept {
  return f == Formulation::Eq14 || f == Formulation::Eq12 || f == Formulation::Eq11;
}
}  // namespace

GlpkSolver::GlpkSolver(GlpkOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  glpk_detail::init_simplex_parameters(options, impl_->simplex);
}

GlpkSolver::~GlpkSolver() = default;

bool GlpkSolver::supports(Formulation f, CapsuleRule) const noexcept { return glpk_formulation(f); }

void GlpkSolver::prepare(const Robot& robot, int max_rows) { impl_->model.prepare(robot, max_rows); }

const GlpkStats& GlpkSolver::last_stats() const noexcept { return impl_->stats; }

bool GlpkSolver::Impl::begin(const Problem& problem, int n, const char* unprepared, Solution& out) noexcept {
  stats = GlpkStats{};
  glp_term_out(GLP_OFF);
  if (!model.prepared()) {
    glpk_detail::stop(out, n, Status::Failed, unprepared);
    return false;
  }
  if (!glpk_formulation(problem.formulation)) {
    glpk_detail::stop(out, n, Status::Unsupported, "glpk solves eq14, eq12 and eq11 only");
    return false;
  }
  const char* reason = "";
  const Status loaded = model.load(problem, reason);
  if (loaded != Status::Optimal) {
    glpk_detail::stop(out, n, loaded, reason);
    return false;
  }
  stats.rebuilt = model.rebuilt();
  return true;
}

}  // namespace pathsafe
