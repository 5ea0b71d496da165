// eq14, eq12, eq11 through SLSQP on the reduced program of impl.hpp, with the polish, the
// pull-back and the phases 0/1 described in pathsafe/solvers/nlopt.hpp.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "impl.hpp"

namespace pathsafe {

namespace nlopt_backend {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Safety rows A'_k z + w_k (sqrt(‖P'z + p'‖² + ε²) − ε) − b'_k (− t) ≤ 0, gradients row-major.
void rows_constraint(unsigned m, double* result, unsigned nv, const double* z, double* grad, void* data) {
  const Callback& cb = *static_cast<const Callback*>(data);
  const RowModel& M = *cb.model;
  const int nz = M.nz;
  const Eigen::Map<const Eigen::VectorXd> zv(z, nz);
  for (unsigned k = 0; k < m; ++k) {
    const auto a = M.A.row(k).head(nz);
    double value = a.dot(zv) - M.b[k];
    double* g = grad ? grad + static_cast<size_t>(k) * nv : nullptr;
    if (g) Eigen::Map<Eigen::RowVectorXd>(g, nz) = a;
    if (M.w[k] > 0.0) {
      const auto P = M.P.block(3 * M.pt[k], 0, 3, nz);
      const Vector3 v = P * zv + M.p.segment<3>(3 * M.pt[k]);
      const double s = std::sqrt(v.squaredNorm() + kConeSmoothing * kConeSmoothing);
      value += M.w[k] * (s - kConeSmoothing);
      if (g) Eigen::Map<Eigen::RowVectorXd>(g, nz) += (M.w[k] / s) * (v.transpose() * P);
    }
    if (cb.with_t) {
      value -= z[nz];
      if (g) g[nz] = -1.0;
    }
    result[k] = value;
  }
}

// Box rows A z − b (− t (1 + |b|)) ≤ 0: the bounds of x in z.
void box_constraint(unsigned m, double* result, unsigned nv, const double* z, double* grad, void* data) {
  const Callback& cb = *static_cast<const Callback*>(data);
  const RowModel& M = *cb.model;
  const int nz = M.nz;
  const Eigen::Map<const Eigen::VectorXd> zv(z, nz);
  for (unsigned j = 0; j < m; ++j) {
    const int k = M.rows + static_cast<int>(j);
    double value = M.A.row(k).head(nz).dot(zv) - M.b[k];
    double* g = grad ? grad + static_cast<size_t>(j) * nv : nullptr;
    if (g) Eigen::Map<Eigen::RowVectorXd>(g, nz) = M.A.row(k).head(nz);
    if (cb.with_t) {
      value -= z[nz] * (1.0 + std::abs(M.b[k]));
      if (g) g[nz] = -(1.0 + std::abs(M.b[k]));
    }
    result[j] = value;
  }
}

// Cut rows L z − h (− t) ≤ 0.
void cut_constraint(unsigned m, double* result, unsigned nv, const double* z, double* grad, void* data) {
  const CutCallback& cb = *static_cast<const CutCallback*>(data);
  const CutSystem& C = *cb.cuts;
  const int nz = C.nz;
  const Eigen::Map<const Eigen::VectorXd> zv(z, nz);
  for (unsigned k = 0; k < m; ++k) {
    double value = C.L.row(k).head(nz).dot(zv) - C.h[k];
    double* g = grad ? grad + static_cast<size_t>(k) * nv : nullptr;
    if (g) Eigen::Map<Eigen::RowVectorXd>(g, nz) = C.L.row(k).head(nz);
    if (cb.with_t) {
      value -= z[nz];
      if (g) g[nz] = -1.0;
    }
    result[k] = value;
  }
}

// Largest t ∈ [lo, hi] with g(t) ≤ level, given g(lo) ≤ level < g(hi) and {g ≤ level} an
// interval (g convex): the feasible end is kept, so g(result) ≤ level holds.
template <class G>
double bisect(const G& g, double lo, double hi, double level) {
  for (int k = 0; k < kBisectionSteps; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    (g(mid) <= level ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

double maximise_delta(unsigned n, const double* x, double* grad, void* data) {
  const Eigen::VectorXd& c = *static_cast<const Eigen::VectorXd*>(data);
  const int m = static_cast<int>(c.size());
  if (grad) {
    std::fill(grad, grad + n, 0.0);
    for (int j = 0; j < m; ++j) grad[j] = c[j];
  }
  return Eigen::Map<const Eigen::VectorXd>(x, m).dot(c);
}

double minimise_t(unsigned n, const double* x, double* grad, void*) {
  if (grad) {
    std::fill(grad, grad + n, 0.0);
    grad[n - 1] = 1.0;
  }
  return x[n - 1];
}

void CutSystem::add(const Eigen::Ref<const Eigen::RowVectorXd>& row, double rhs) {
  const double norm = row.head(nz).norm();
  // A row without a gradient (a point that cannot move) that holds within the acceptance
  // is no constraint; kept, a rounding-level rhs < 0 makes SLSQP's QP incompatible.
  if (norm <= kZeroGradient && rhs >= -kAcceptExcess) return;
  // Rows are stored divided by their gradient norm: the same set, and SLSQP (whose phase 1
  // compares rows through one t) is far better conditioned with rows of comparable scale.
  const double scale = norm > kZeroGradient ? 1.0 / norm : 1.0;
  // Duplicates (zero-length links repeat their neighbours' rows) make SLSQP's active set
  // rank-deficient: keep one.
  for (int k = 0; k < count; ++k) {
    if (std::abs(h[k] - scale * rhs) <= kDuplicateRow * (1.0 + std::abs(h[k])) &&
        (L.row(k).head(nz) - scale * row.head(nz)).norm() <= kDuplicateRow)
      return;
  }
  if (count >= L.rows()) {  // grow (this backend may allocate)
    const Eigen::Index rows = std::max<Eigen::Index>(16, 2 * L.rows());
    L.conservativeResize(rows, std::max<Eigen::Index>(L.cols(), nz));
    h.conservativeResize(rows);
    norms.conservativeResize(rows);
  }
  if (L.cols() < nz) L.conservativeResize(L.rows(), nz);
  L.row(count).head(nz) = scale * row.head(nz);
  h[count] = scale * rhs;
  norms[count] = norm > kZeroGradient ? norm : 1.0;
  ++count;
}

double CutSystem::worst(const double* z) const noexcept {
  const Eigen::Map<const Eigen::VectorXd> zv(z, nz);
  double out = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < count; ++k) {
    const double e = L.row(k).head(nz).dot(zv) - h[k];
    if (!(e <= out)) out = e;
  }
  return out;
}

double RowModel::excess(int k, const double* z) const noexcept {
  const Eigen::Map<const Eigen::VectorXd> zv(z, nz);
  double value = A.row(k).head(nz).dot(zv) - b[k];
  if (w[k] > 0.0) value += w[k] * (P.block(3 * pt[k], 0, 3, nz) * zv + p.segment<3>(3 * pt[k])).norm();
  return value;
}

double RowModel::worst(const double* z, int* arg) const noexcept {
  double out = -std::numeric_limits<double>::infinity();
  int at = -1;
  for (int k = 0; k < rows; ++k) {
    const double e = excess(k, z);
    if (!(e <= out)) {  // NaN counts as the worst
      out = e;
      at = k;
      if (!(e == e)) break;
    }
  }
  if (arg) *arg = at;
  return out;
}

double RowModel::box_worst(const double* z) const noexcept {
  const Eigen::Map<const Eigen::VectorXd> zv(z, nz);
  double out = -std::numeric_limits<double>::infinity();
  for (int k = rows; k < rows + box; ++k) {
    const double e = (A.row(k).head(nz).dot(zv) - b[k]) / (1.0 + std::abs(b[k]));
    if (!(e <= out)) out = e;
  }
  return out;
}

RunResult run(nlopt::opt& opt, std::vector<double>& x, NloptSolver::Stats& stats) noexcept {
  RunResult r;
  try {
    // NLopt refuses a start outside the bounds; a computed start may sit an ulp beyond one.
    const std::vector<double> lo = opt.get_lower_bounds(), hi = opt.get_upper_bounds();
    for (size_t j = 0; j < x.size() && j < lo.size() && j < hi.size(); ++j) x[j] = std::clamp(x[j], lo[j], hi[j]);
    const nlopt::result code = opt.optimize(x, r.value);
    r.usable = true;
    r.limit = code == nlopt::MAXEVAL_REACHED || code == nlopt::MAXTIME_REACHED;
  } catch (const nlopt::roundoff_limited&) {
    r.usable = true;  // x is NLopt's best point: checked like any other
    r.roundoff = true;
  } catch (const nlopt::forced_stop&) {
    r.usable = false;
  } catch (const std::invalid_argument&) {
    r.usable = false;
  } catch (const std::runtime_error&) {
    // NLOPT_FAILURE (SLSQP: an incompatible or stalled QP subproblem): NLopt leaves its best
    // point in x, worth a restart or a check, never taken as converged.
    r.usable = true;
    r.failed = true;
  } catch (...) {
    r.usable = false;  // bad_alloc and anything else
  }
  try {
    stats.evaluations += opt.get_numevals();
  } catch (...) {
  }
  ++stats.runs;
  for (double v : x) r.usable = r.usable && std::isfinite(v);
  return r;
}

}  // namespace nlopt_backend

using namespace nlopt_backend;

void NloptSolver::Impl::load(nlopt::opt& opt, bool rows, bool rows_with_t, bool box_with_t, double lo, double hi) {
  opt.remove_inequality_constraints();
  opt.remove_equality_constraints();
  if (rows && model.rows > 0) {
    row_tol.assign(static_cast<size_t>(model.rows), kNloptConstraintTol);
    opt.add_inequality_mconstraint(rows_constraint, rows_with_t ? &rows_t : &rows_plain, row_tol);
  }
  if (model.box > 0) {
    box_tol.assign(static_cast<size_t>(model.box), kNloptConstraintTol);
    opt.add_inequality_mconstraint(box_constraint, box_with_t ? &box_t : &box_plain, box_tol);
  }
  const bool with_t = (rows && rows_with_t) || box_with_t;
  lower.assign(static_cast<size_t>(model.nz), lo);
  upper.assign(static_cast<size_t>(model.nz), hi);
  if (with_t) {
    lower.push_back(-kPhase1Floor);
    upper.push_back(HUGE_VAL);
  }
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
}

bool NloptSolver::Impl::warm_start_z(std::vector<double>& z) {
  const int nx = dp.variables();
  if (!(options.warm_start && have_last && last_formulation == dp.formulation() && last_x.size() == nx)) return false;
  const Eigen::VectorXd zw = N.transpose() * (last_x - x_p);  // N has orthonormal columns
  z.assign(zw.data(), zw.data() + zw.size());
  return true;
}

void NloptSolver::Impl::answer(const std::vector<double>& z, Solution& out) {
  const Eigen::Map<const Eigen::VectorXd> zv(z.data(), model.nz);
  const Eigen::VectorXd x = x_p + N * zv;
  int arg = -1;
  const double worst = model.worst(z.data(), &arg);
  out.status = Status::Optimal;
  // δ = x_p[0] + c · z: at the upper end of the line it is 1 up to rounding; say 1.
  out.delta = x[0] > 1.0 - kSnapToBound ? 1.0 : std::clamp(x[0], 0.0, 1.0);
  dp.joint_velocity(x, out.qdot);
  // The row that limits δ: the most nearly active one, when δ < 1 and it is active.
  out.binding_row = (out.delta < 1.0 && arg >= 0 && worst >= -kInfeasibleMargin) ? arg : -1;
  out.reason = "";
  last_x = x;
  last_formulation = dp.formulation();
  have_last = true;
}

void NloptSolver::Impl::solve_lp(const Problem& pb, Solution& out) {
  const int n = pb.kin->dof;
  if (!build_program(pb, out)) return;
  const int nx = dp.variables();
  if (nx > 1 && !eliminate_equality(out)) return;  // eq11
  if (nx == 1) {                                    // eq14, eq12: z = δ
    x_p.setZero(1);
    N.setOnes(1, 1);
  }
  reduce_rows();
  c = N.row(0).transpose();
  if (nx == 1) return solve_line(0.0, 1.0, out);
  if (!add_box_rows(out)) return;

  if (model.nz == 1 && std::abs(c[0]) > kZeroRowCoefficient) {
    double lo = 0.0, hi = 0.0;
    if (!box_interval(lo, hi)) {
      stop(out, n, Status::Infeasible, "the task cannot be met within the joint speed limits for any delta in [0, 1]");
      return;
    }
    return solve_line(lo, hi, out);
  }
  // A warm start sits on the previous optimum, often a degenerate vertex of the cuts made
  // there, where SLSQP can stall: a Failed stop from it is retried from the cold start.
  solve_general(out, true);
  if (out.status == Status::Failed && stats.warm_started) solve_general(out, false);
}

// The dense program of pb (prepared again when it is larger than prepared). false after a stop.
bool NloptSolver::Impl::build_program(const Problem& pb, Solution& out) {
  const int n = pb.kin->dof;
  Status built = dp.build(pb);
  if (built == Status::InvalidInput) {  // larger than prepared: prepare again (this backend may allocate)
    prepare(n, std::max(pb.rows->size(), capacity), pb.kin->point_count());
    built = dp.build(pb);
  }
  if (built == Status::Singular) {
    stop(out, n, Status::Singular, "J is not square or is singular (smallest singular value below 1e-6)");
    return false;
  }
  if (built != Status::Optimal) {
    stop(out, n, Status::Failed, "the dense program could not be built");
    return false;
  }
  bool finite = dp.A().allFinite() && dp.b().allFinite() && dp.A_eq().allFinite() && dp.b_eq().allFinite();
  for (int k = 0; k < dp.points(); ++k) finite = finite && dp.P(k).allFinite() && dp.p(k).allFinite();
  if (!finite) {
    stop(out, n, Status::Failed, "non-finite row coefficients");
    return false;
  }
  return true;
}

// eq11: x = x_p + N z with x_p = A_eq⁺ b_eq and N the null basis of A_eq (null_space.hpp), so
// that the task equality holds for every z. false (Infeasible) when x_p misses it.
bool NloptSolver::Impl::eliminate_equality(Solution& out) {
  const int nx = dp.variables();
  aeq = dp.A_eq();
  equality.compute(aeq);  // the one rank rule
  const int rank = equality.rank();
  const auto& sigma = equality.singularValues();
  x_p.setZero(nx);  // A_eq⁺ b_eq over the kept singular values
  for (int i = 0; i < rank; ++i)
    x_p += (equality.matrixU().col(i).dot(dp.b_eq()) / sigma[i]) * equality.matrixV().col(i);
  if ((dp.A_eq() * x_p - dp.b_eq()).norm() > kEqualityInfeasible * (1.0 + dp.b_eq().norm())) {
    stop(out, dp.dof(), Status::Infeasible, "the task equality J qdot = delta x' + K eps has no solution");
    return false;
  }
  N = equality.null_basis();
  return true;
}

// The safety rows in z (the comment at the top of impl.hpp), with the norm terms that are
// constant or linear folded into the row.
void NloptSolver::Impl::reduce_rows() {
  const int nx = dp.variables();
  const int nz = static_cast<int>(N.cols());
  model.nz = nz;
  model.rows = dp.rows();
  model.box = 0;
  for (int k = 0; k < dp.points(); ++k) {
    model.P.block(3 * k, 0, 3, nz) = dp.P(k) * N;
    model.p.segment<3>(3 * k) = dp.P(k) * x_p + dp.p(k);
  }
  for (int k = 0; k < model.rows; ++k) {
    model.A.row(k).head(nz) = dp.A().row(k) * N;
    model.b[k] = dp.b()[k] - dp.A().row(k).dot(x_p);
    model.w[k] = dp.cone_weight(k);
    model.pt[k] = dp.cone_point(k);
    if (model.w[k] > 0.0) {
      const auto P = model.P.block(3 * model.pt[k], 0, 3, nz);
      const auto p = model.p.segment<3>(3 * model.pt[k]);
      if (P.isZero(0.0)) {  // a point that never moves: the norm term is the constant w ‖p‖
        model.b[k] -= model.w[k] * p.norm();
        model.w[k] = 0.0;
      } else if (nx == 1 && p.isZero(0.0)) {  // eq. 14: w ‖P δ‖ = w ‖P‖ δ for δ ≥ 0
        model.A(k, 0) += model.w[k] * P.norm();
        model.w[k] = 0.0;
      }
    }
    if (nx == 1) {
      // The one-variable rule (conventions.md; as OneVariableLp and convex_row_interval): a norm
      // term below kZeroRowCoefficient in both parts is its constant, and |a_k| ≤
      // kZeroRowCoefficient counts as 0 (b_k ≥ 0: no constraint; b_k < 0: infeasible).
      if (model.w[k] > 0.0) {
        const double wp = model.w[k] * model.P.block(3 * model.pt[k], 0, 3, 1).norm();
        const double wr = model.w[k] * model.p.segment<3>(3 * model.pt[k]).norm();
        if (wp <= kZeroRowCoefficient && wr <= kZeroRowCoefficient) {
          model.b[k] -= wr;
          model.w[k] = 0.0;
        }
      }
      if (model.w[k] == 0.0 && std::abs(model.A(k, 0)) <= kZeroRowCoefficient) model.A(k, 0) = 0.0;
    }
  }
}

// eq11: the bounds lo ≤ x_p + N z ≤ hi (δ ∈ [0, 1], |q̇_j| ≤ q̇_max) as box rows in z. false
// (Infeasible) when the task fixes a variable outside its bounds.
bool NloptSolver::Impl::add_box_rows(Solution& out) {
  const int n = dp.dof(), nx = dp.variables(), nz = model.nz;
  for (int j = 0; j < nx; ++j) {
    const double lo = dp.lower()[j], hi = dp.upper()[j];
    if (N.row(j).norm() <= 1e-14) {  // x_j is fixed by the task
      const double slack = kBoxSlack * (1.0 + std::abs(x_p[j]));
      if (x_p[j] < lo - slack || x_p[j] > hi + slack) {
        stop(out, n, Status::Infeasible,
             j == 0 ? "the task fixes delta outside [0, 1]" : "the task fixes a joint speed beyond its limit");
        return false;
      }
      continue;
    }
    for (double sign : {1.0, -1.0}) {
      const double bound = sign > 0 ? hi : -lo;
      if (!std::isfinite(bound)) continue;
      const int k = model.rows + model.box++;
      model.A.row(k).head(nz) = sign * N.row(j);
      model.b[k] = bound - sign * x_p[j];
    }
  }
  return true;
}

// One variable (a square, non-singular J): the box rows are an interval [lo, hi] of z, and the
// axis is turned so that δ grows with z. false when the interval is empty beyond kBoxSlack.
bool NloptSolver::Impl::box_interval(double& lo, double& hi) {
  if (c[0] < 0.0) {
    N = -N;
    c = -c;
    model.P.col(0) *= -1.0;
    model.A.col(0) *= -1.0;
  }
  lo = -HUGE_VAL;
  hi = HUGE_VAL;
  for (int k = model.rows; k < model.rows + model.box; ++k) {
    const double a = model.A(k, 0), r = model.b[k] / a;
    if (a > 0.0) hi = std::min(hi, r);
    if (a < 0.0) lo = std::max(lo, r);
  }
  model.box = 0;
  if (lo > hi) {
    if (lo - hi > kBoxSlack * (1.0 + std::abs(lo) + std::abs(hi))) return false;
    hi = lo;
  }
  return true;
}

// --- one variable: z ∈ [lo, hi], δ increasing in z ------------------------------------------

void NloptSolver::Impl::solve_line(double lo, double hi, Solution& out) {
  const int n = dp.dof();
  const double length = std::max(hi - lo, 0.0);
  const auto g = [&](double z) { return model.worst(&z); };

  // 1. A feasible point zf.
  double zf = kNaN;
  double level = 0.0;  // the polish keeps every row ≤ level (0 unless phase 1 found ~one point)
  if (!line_feasible_point(lo, hi, zf, level, out)) return;

  // 2. SLSQP from the feasible point — unless the interval {G ≤ level} ends within the polish's
  //    first bracket of it (δ = 0 at a contact, say): the bisection of step 3 then finds the
  //    end on its own, where SLSQP, on a set of (almost) one point, can wander to its
  //    evaluation limit (docs/solvers.md, nlopt).
  const double near_end = std::min(hi, zf + kPolishBracket * length);
  if (!(g(near_end) <= level)) {
    zp.assign(1, bisect(g, zf, near_end, level));
    answer(zp, out);
    return;
  }
  zs.assign(1, zf);
  load(*line, true, false, false, lo, hi);
  const RunResult r = run(*line, zs, stats);
  if (r.limit) {
    stop(out, n, Status::Failed, "NLopt SLSQP reached its evaluation limit");
    return;
  }
  const double ds = r.usable ? std::clamp(zs[0], lo, hi) : zf;
  zp.assign(1, line_polish(lo, hi, zf, ds, level));
  answer(zp, out);
}

// 1. of solve_line: the previous answer (warm), the lower end (δ smallest: δ = 0 for
//    eq14/eq12; checked, not assumed), or phase 1. false after a stop.
bool NloptSolver::Impl::line_feasible_point(double lo, double hi, double& zf, double& level, Solution& out) {
  const int n = dp.dof();
  const double length = std::max(hi - lo, 0.0);
  const auto g = [&](double z) { return model.worst(&z); };
  stats.warm_started = warm_start_z(z0);
  const double warm = stats.warm_started ? std::clamp(z0[0], lo, hi) : lo;
  if (g(warm) <= 0.0) {
    zf = warm;
    return true;
  }
  if (g(lo) <= 0.0) {
    zf = lo;
    return true;
  }
  // Phase 1, min t s.t. g_k(z) ≤ t, from several starts. Infeasible only with a certificate
  // (line_infeasible), never on SLSQP's word alone.
  stats.phase1 = true;
  load(*line_p1, true, true, false, lo, hi);
  bool infeasible = false, ran = false;
  for (double start : {warm, lo, hi, 0.5 * (lo + hi)}) {
    y.assign({start, std::max(g(start), -kPhase1Floor)});
    const RunResult p = run(*line_p1, y, stats);
    if (!p.usable || p.limit) continue;
    ran = true;
    double m = std::clamp(y[0], lo, hi);
    if (g(m) <= kAcceptExcess) {  // feasible, or a feasible set of (almost) one point
      zf = m;
      level = std::max(0.0, g(m));
      break;
    }
    if (m < lo + kSnapToBound * (1.0 + length)) m = lo;  // SLSQP leaves 1e-16 for a bound it reached
    if (m > hi - kSnapToBound * (1.0 + length)) m = hi;
    if (line_infeasible(m, lo, hi)) {
      infeasible = true;
      break;
    }
  }
  if (std::isfinite(zf)) return true;
  if (infeasible) {
    stop(out, n, Status::Infeasible, "no delta in [0, 1] satisfies the rows (phase 1, certified)");
  } else {
    stop(out, n, Status::Failed, ran ? "phase 1 could not decide feasibility" : "NLopt SLSQP failed in phase 1");
  }
  return false;
}

// Whether phase 1's point m proves the line infeasible. Every row is convex in z, so a row
// within τ of G(m) = max_k g_k(m) with a subgradient ≥ −τ / length bounds G(z) ≥ G(m) − 2τ for
// z > m, and one with a subgradient ≤ τ / length does so for z < m; with τ = (G(m) −
// kInfeasibleMargin) / 3 both together prove min G > kInfeasibleMargin.
bool NloptSolver::Impl::line_infeasible(double m, double lo, double hi) const {
  const double length = std::max(hi - lo, 0.0);
  const double Gm = model.worst(&m);
  if (!(Gm > kInfeasibleMargin)) return false;
  const double tau = (Gm - kInfeasibleMargin) / 3.0;
  const double slope = length > 0.0 ? tau / length : HUGE_VAL;
  bool right = m >= hi, left = m <= lo;
  for (int k = 0; k < model.rows && !(right && left); ++k) {
    if (!(model.excess(k, &m) >= Gm - tau)) continue;
    double s_lo = model.A(k, 0), s_hi = s_lo;  // the row's subgradients at m
    if (model.w[k] > 0.0) {
      const auto P = model.P.block(3 * model.pt[k], 0, 3, 1);
      const Vector3 v = P * m + model.p.segment<3>(3 * model.pt[k]);
      const double speed = v.norm();
      if (speed > 0.0) {
        s_lo = s_hi = s_lo + model.w[k] * P.col(0).dot(v) / speed;
      } else {
        s_lo -= model.w[k] * P.norm();
        s_hi += model.w[k] * P.norm();
      }
    }
    right = right || s_hi >= -slope;
    left = left || s_lo <= slope;
  }
  return right && left;
}

// 3. of solve_line, the polish: every row is convex in z, so {G ≤ level} is an interval
//    containing zf, and the answer is its upper end, found on the exact rows by bisection
//    from SLSQP's bracket (ds: SLSQP's answer).
double NloptSolver::Impl::line_polish(double lo, double hi, double zf, double ds, double level) const {
  const double length = std::max(hi - lo, 0.0);
  const auto g = [&](double z) { return model.worst(&z); };
  if (g(hi) <= level) return hi;
  double a = zf, b = hi;
  const double bracket = kPolishBracket * length;
  if (ds > zf && !(g(ds) <= level)) {  // SLSQP overshot: the end is in [zf, ds)
    b = ds;
    const double t = ds - bracket;
    if (t > a && g(t) <= level) a = t;
  } else {  // SLSQP's answer is feasible: the end is at or above it
    a = std::max(zf, ds);
    const double t = std::min(hi, a + bracket);
    if (g(t) <= level) a = t; else b = t;
  }
  return a < b ? bisect(g, a, b, level) : a;
}

// --- several variables: eq11 with a redundant or singular J -------------------------------

void NloptSolver::Impl::load_cuts(nlopt::opt& opt, bool with_t, bool box_with_t) {
  opt.remove_inequality_constraints();
  opt.remove_equality_constraints();
  if (with_t || !box_with_t) {
    if (cuts.count > 0) {
      row_tol.assign(static_cast<size_t>(cuts.count), kNloptConstraintTol);
      opt.add_inequality_mconstraint(cut_constraint, with_t ? &cuts_t : &cuts_plain, row_tol);
    }
  }
  if (model.box > 0) {
    box_tol.assign(static_cast<size_t>(model.box), kNloptConstraintTol);
    opt.add_inequality_mconstraint(box_constraint, box_with_t ? &box_t : &box_plain, box_tol);
  }
  lower.assign(static_cast<size_t>(model.nz), -HUGE_VAL);
  upper.assign(static_cast<size_t>(model.nz), HUGE_VAL);
  if (with_t || box_with_t) {
    lower.push_back(-kPhase1Floor);
    upper.push_back(HUGE_VAL);
  }
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
}

int NloptSolver::Impl::add_cuts(const double* z, double level) {
  const int nz = model.nz;
  const Eigen::Map<const Eigen::VectorXd> zv(z, nz);
  int added = 0;
  for (int k = 0; k < model.rows; ++k) {
    if (!(model.w[k] > 0.0) || !(model.excess(k, z) > level)) continue;
    const auto P = model.P.block(3 * model.pt[k], 0, 3, nz);
    const auto p = model.p.segment<3>(3 * model.pt[k]);
    const Vector3 v = P * zv + p;
    const double speed = v.norm();
    if (!(speed > 0.0)) continue;  // at the apex the cut is the linear part, already a row
    const Vector3 u = v / speed;
    cuts.add(model.A.row(k).head(nz) + model.w[k] * (u.transpose() * P), model.b[k] - model.w[k] * u.dot(p));
    ++added;
  }
  return added;
}

void NloptSolver::Impl::solve_general(Solution& out, bool warm) {
  const int nz = model.nz;
  make_general_optimisers(nz);
  general_reach = reach_of_box();

  // The safety rows as linear rows: the linear ones, and one cut per cone row at the start.
  stats.warm_started = warm && warm_start_z(z0);
  if (!stats.warm_started) z0.assign(static_cast<size_t>(nz), 0.0);
  cuts.clear(nz);
  for (int k = 0; k < model.rows; ++k)
    if (!(model.w[k] > 0.0)) cuts.add(model.A.row(k).head(nz), model.b[k]);
  add_cuts(z0.data(), -HUGE_VAL);

  // 1. A feasible point zf; 2. cutting planes from it; 3. the pull-back to it.
  if (!find_feasible_point(out)) return;
  double upper_bound = HUGE_VAL;
  if (cutting_planes(out, upper_bound)) return;
  pull_back(out, upper_bound);
}

// SLSQP objects for nz variables (main; phases 1 and 0 with t), made when the size changes.
void NloptSolver::Impl::make_general_optimisers(int nz) {
  if (gen_size == nz) return;
  const int evals = std::max(options.max_evaluations, 1);
  for (auto* o : {&gen, &gen_p1, &gen_p0}) {
    const int size = nz + (o == &gen ? 0 : 1);
    *o = std::make_unique<nlopt::opt>(nlopt::LD_SLSQP, static_cast<unsigned>(size));
    (*o)->set_xtol_rel(kXtolRel);
    // The optimum of an LP is often a face, not a vertex: SLSQP then wanders along it with
    // an unchanged objective until the evaluation limit. A run whose objective stalls ends;
    // the restarts (a run must confirm the one before it) keep a stall from passing as done.
    (*o)->set_ftol_abs(kFtolAbs);
    (*o)->set_maxeval(o == &gen ? evals : std::min(evals, kPhaseRunEvaluations));
  }
  gen->set_max_objective(maximise_delta, &c);
  gen_p1->set_min_objective(minimise_t, nullptr);
  gen_p1->set_stopval(-0.5 * kPhase1Floor);
  gen_p0->set_min_objective(minimise_t, nullptr);
  gen_p0->set_stopval(-0.5 * kPhase1Floor);
  gen_size = nz;
}

bool NloptSolver::Impl::acceptable(const std::vector<double>& z) const {
  return model.worst(z.data()) <= kAcceptExcess && model.box_worst(z.data()) <= kBoxSlack;
}

double NloptSolver::Impl::delta_of(const std::vector<double>& z) const {
  return x_p[0] + Eigen::Map<const Eigen::VectorXd>(z.data(), model.nz).dot(c);
}

// A bound on ‖z‖ = ‖x − x_p‖ over the box when every joint has a limit, else kUnlimitedReach.
double NloptSolver::Impl::reach_of_box() const {
  double sum = 0.0;
  for (int j = 0; j < dp.variables(); ++j) {
    const double m = std::max(std::abs(dp.lower()[j]), std::abs(dp.upper()[j]));
    sum = std::isfinite(m) && std::isfinite(sum) ? sum + m * m : HUGE_VAL;
  }
  return std::isfinite(sum) ? std::sqrt(sum) + x_p.norm() : kUnlimitedReach;
}

// A phase: min t over [z, t] from z0 on the cut rows (or on the box rows), restarted from
// its own end point until it settles. false on an NLopt failure; `t` is its optimum.
bool NloptSolver::Impl::run_phase(nlopt::opt& opt, bool box_phase, double& t, bool& settled) {
  const int nz = model.nz;
  const auto excess = [&](const double* z) { return box_phase ? model.box_worst(z) - kBoxSlack : cuts.worst(z); };
  y.assign(z0.begin(), z0.end());
  y.push_back(std::max(excess(y.data()), -kPhase1Floor));
  load_cuts(opt, !box_phase, box_phase);
  double previous = HUGE_VAL;
  settled = false;
  for (int k = 0; k < kPhase1Runs; ++k) {
    const RunResult p = run(opt, y, stats);
    if (!p.usable) return false;
    t = excess(y.data());
    // A run stopped by its (short) evaluation limit goes on from where it stopped, with a
    // fresh quasi-Newton model: on these linear programs that is what SLSQP needs.
    if (t <= -kPhase1Floor * 0.5 ||
        (!p.roundoff && !p.failed && !p.limit && t >= previous - kPhase1Progress * (1.0 + std::abs(t)))) {
      settled = true;
      break;
    }
    previous = t;
    y[nz] = std::max(y[nz], std::max(t, -kPhase1Floor));
  }
  z0.assign(y.begin(), y.begin() + nz);
  return true;
}

// A dual certificate for a phase that ended at (z0, t) (phase_bound.cpp): `cut_rows` adds
// the cut rows with t (phase 1), the box rows are hard (phase 1) or carry t relative to
// 1 + |b| (phase 0).
PhaseBound NloptSolver::Impl::certify_phase(bool cut_rows, double t) const {
  const int nz = model.nz;
  const int cut_count = cut_rows ? cuts.count : 0;
  const int total = cut_count + model.box;
  Eigen::MatrixXd A(total, nz);
  Eigen::VectorXd b(total), w(total), scale(total);
  for (int k = 0; k < cut_count; ++k) {
    A.row(k) = cuts.L.row(k).head(nz);
    b[k] = cuts.h[k];
    w[k] = 1.0;
    scale[k] = cuts.norms[k];  // back to m² from the normalised rows
  }
  for (int j = 0; j < model.box; ++j) {
    A.row(cut_count + j) = model.A.row(model.rows + j).head(nz);
    b[cut_count + j] = model.b[model.rows + j];
    w[cut_count + j] = cut_rows ? 0.0 : 1.0 + std::abs(model.b[model.rows + j]);
    scale[cut_count + j] = 1.0;  // phase 0: relative excess, as box_worst
  }
  return phase_lower_bound(A, b, w, scale, Eigen::Map<const Eigen::VectorXd>(z0.data(), nz), t, general_reach);
}

// The cut rows and the box rows stacked as A z ≤ b, the cut rows shifted inward by `margin`.
void NloptSolver::Impl::stack_cut_rows(double margin, Eigen::MatrixXd& A, Eigen::VectorXd& b) const {
  const int nz = model.nz;
  const int total = cuts.count + model.box;
  A.resize(total, nz);
  b.resize(total);
  for (int k = 0; k < cuts.count; ++k) {
    A.row(k) = cuts.L.row(k).head(nz);
    b[k] = cuts.h[k] - margin;
  }
  for (int j = 0; j < model.box; ++j) {
    A.row(cuts.count + j) = model.A.row(model.rows + j).head(nz);
    b[cuts.count + j] = model.b[model.rows + j];
  }
}

// A point of the cut rows (shifted inward by a margin) and the box rows by least-distance
// programming, into z0 when one is found that holds them.
void NloptSolver::Impl::least_distance_start() {
  Eigen::MatrixXd A;
  Eigen::VectorXd b, z;
  for (double margin : kLdpMargins) {
    stack_cut_rows(margin, A, b);
    if (!least_distance_point(A, b, z)) continue;
    if (!(cuts.worst(z.data()) <= kAcceptExcess) || !(model.box_worst(z.data()) <= kBoxSlack)) continue;
    z0.assign(z.data(), z.data() + model.nz);
    return;
  }
}

// 1. A feasible point zf: the start (warm, or z = 0: x = x_p, the least-norm solution of the
//    task equality), or phase 0 (box rows) then phase 1 (safety rows, with cuts until the
//    true rows hold). Infeasible only with a dual certificate (certify_phase): the cut rows
//    are an outer approximation, so a phase-1 bound above kInfeasibleMargin on them proves the
//    true problem infeasible; SLSQP's own end point proves nothing. false after a stop.
bool NloptSolver::Impl::find_feasible_point(Solution& out) {
  const int n = dp.dof();
  zf = z0;
  if (acceptable(zf)) return true;
  stats.phase1 = true;
  double t = 0.0;
  bool settled = false;
  if (model.box_worst(z0.data()) > kBoxSlack) {
    if (!run_phase(*gen_p0, true, t, settled)) {
      stop(out, n, Status::Failed, "NLopt SLSQP failed on the speed limits (phase 0)");
      return false;
    }
    if (model.box_worst(z0.data()) > kBoxSlack) {
      // For every z some box row's relative excess is ≥ t_lower.
      const PhaseBound bound = certify_phase(false, t);
      const bool proven = bound.valid && bound.excess > kBoxSlack;
      stop(out, n, proven ? Status::Infeasible : Status::Failed,
           proven ? "the task cannot be met within the joint speed limits (phase 0, certified)"
                  : "phase 0 could not decide whether the task fits the speed limits");
      return false;
    }
  }
  for (int round = 0; round < kCutRounds; ++round) {
    if (!run_phase(*gen_p1, false, t, settled)) {
      stop(out, n, Status::Failed, "NLopt SLSQP failed in phase 1 (feasibility)");
      return false;
    }
    // t is in the cut rows' normalised units (excess / gradient norm): at every z one of
    // the certificate's cut rows has a normalised excess ≥ t_lower, so its true row (which
    // implies the cut) exceeds t_lower × the smallest gradient norm among them.
    if (t > 0.0) {
      const PhaseBound bound = certify_phase(true, t);
      if (bound.valid && bound.excess > kInfeasibleMargin) {
        stop(out, n, Status::Infeasible,
             "no (delta, qdot) satisfies the rows, the task and the speed limits (phase 1, certified)");
        return false;
      }
    }
    // SLSQP ended above the cut rows without a certificate: it stalled (it can stop at a
    // point that is not optimal). A point of the cut rows then comes from least-distance
    // programming instead, as far inside them as it can be had.
    if (t > 0.0 && !acceptable(z0)) least_distance_start();
    zf = z0;
    if (acceptable(zf)) return true;
    if (add_cuts(zf.data(), kAcceptExcess) == 0) break;
  }
  stop(out, n, Status::Failed, "phase 1 could not decide feasibility within its tolerance");
  return false;
}

// One linear program over the cuts from zs: runs until one confirms (no improvement over the
// run before it). false after kMainRuns runs without; `hard_error` (and a stop) on an NLopt
// failure.
bool NloptSolver::Impl::solve_cut_program(Solution& out, bool& hard_error) {
  bool confirmed = false;
  for (int k = 0; k < kMainRuns && !confirmed; ++k) {
    z0 = zs;
    const RunResult r = run(*gen, zs, stats);
    // δ ≤ 1 bounds the program: a point at δ = 1 needs no second run to confirm it (from
    // there SLSQP can only wander along the optimal face); the caller checks the rows.
    if (r.usable && delta_of(zs) >= 1.0 - kRestartProgress && model.box_worst(zs.data()) <= kBoxSlack) return true;
    if (r.limit) {
      // SLSQP's quasi-Newton model can crawl along a degenerate face of the cuts: its
      // point is a start like any other (a run that ends by itself must still confirm it).
      if (!(model.box_worst(zs.data()) <= 1.0)) zs = z0;
      continue;
    }
    if (!r.usable) {
      stop(out, dp.dof(), Status::Failed, "NLopt SLSQP failed");
      hard_error = true;
      return false;
    }
    if (r.failed) {  // restart from NLopt's best point, if it is usable as a start
      if (!(model.box_worst(zs.data()) <= 1.0)) zs = z0;
      continue;
    }
    confirmed = !r.roundoff && k > 0 && delta_of(zs) <= delta_of(z0) + kRestartProgress;
    if (r.roundoff && delta_of(zs) <= delta_of(z0) + kRestartProgress) break;  // stuck here
  }
  return confirmed;
}

// A bound on δ over the cut rows and the box from a dual vector guessed at z (valid whatever
// the guess; SLSQP need not have converged): the cuts are an outer approximation, so it
// bounds the true program too.
double NloptSolver::Impl::dual_bound(const std::vector<double>& z) const {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  stack_cut_rows(0.0, A, b);
  return x_p[0] + lp_upper_bound(A, b, c, Eigen::Map<const Eigen::VectorXd>(z.data(), model.nz), general_reach);
}

// 2. Cutting planes: SLSQP on the linear program over the cuts (restarted from each answer
//    until δ stops improving: a fresh quasi-Newton model each time), a cut at every cone row
//    its answer violates, until the true rows hold. The program is an outer approximation,
//    so a converged answer bounds the optimum from above (`upper_bound`), and is the optimum
//    once feasible. true when `out` is decided (an answer or a stop); false: pull back.
bool NloptSolver::Impl::cutting_planes(Solution& out, double& upper_bound) {
  zp.resize(static_cast<size_t>(model.nz));
  zs = zf;
  bool hard_error = false;
  for (int round = 0; round < kCutRounds; ++round) {
    load_cuts(*gen, false, false);
    bool confirmed = solve_cut_program(out, hard_error);
    if (hard_error) return true;
    if (!confirmed) {  // stuck: once more from the feasible point
      zs = zf;
      confirmed = solve_cut_program(out, hard_error);
      if (hard_error) return true;
    }
    if (!confirmed) {
      // Not converged, but feasible and within kMaxPullBackLoss of the bound (SLSQP's last
      // confirmed one, or the dual bound at this point): good enough.
      if (acceptable(zs) && delta_of(zs) >= std::min(upper_bound, dual_bound(zs)) - kMaxPullBackLoss) {
        answer(zs, out);
        return true;
      }
      // Its point still shows where the cuts are loose: cut there and go on (the last
      // converged answer and its bound stay; more cuts only lower the program's optimum).
      if (model.box_worst(zs.data()) > kBoxSlack || add_cuts(zs.data(), kAcceptExcess) == 0) break;
      continue;
    }
    xs_confirmed = zs;
    upper_bound = delta_of(zs);
    if (acceptable(zs)) {
      answer(zs, out);
      return true;
    }
    if (model.box_worst(zs.data()) > kBoxSlack || add_cuts(zs.data(), kAcceptExcess) == 0) break;
  }
  if (!(upper_bound < HUGE_VAL)) {
    stop(out, dp.dof(), Status::Failed, "NLopt SLSQP did not converge on the cut program");
    return true;
  }
  return false;
}

// 3. Not feasible yet: pull the last converged answer back along the segment to the feasible
//    zf (the set is convex), if that costs at most kMaxPullBackLoss in δ against its upper
//    bound. The last (unconfirmed) point of the cut program is pulled back too: any feasible
//    point within kMaxPullBackLoss of the bound will do.
void NloptSolver::Impl::pull_back(Solution& out, double upper_bound) {
  const int nz = model.nz;
  const std::vector<double> last_z = zs;
  for (const std::vector<double>* target : {static_cast<const std::vector<double>*>(&xs_confirmed), &last_z}) {
    const auto point = [&](double theta) {
      for (int j = 0; j < nz; ++j) zp[j] = zf[j] + theta * ((*target)[j] - zf[j]);
      return std::max(model.worst(zp.data()) - kAcceptExcess, model.box_worst(zp.data()) - kBoxSlack);
    };
    point(bisect(point, 0.0, 1.0, 0.0));
    if (upper_bound - delta_of(zp) <= kMaxPullBackLoss && acceptable(zp)) {
      stats.pulled_back = true;
      answer(zp, out);
      return;
    }
  }
  stop(out, dp.dof(), Status::Failed, "the cutting planes did not reach the feasible set");
}

}  // namespace pathsafe
