#include "dual_simplex.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace pathsafe::native {

namespace {

// Tolerances. Basis rows are scaled to unit norm, so pivots and multipliers are comparable
// across rows of different units (m² for the safety rows, rad/s for the speed limits).
constexpr double kPivotRelative = 1e-9;          // pivot eligibility, relative to max(1, ‖w‖∞)
constexpr double kDualTolerance = 1e-12;         // Harris slack on the (shifted) multipliers
constexpr double kOptimalityTolerance = 1e-12;   // true multiplier below −this: a primal step
constexpr double kFinalDualTolerance = 1e-9;     // … still below −this at the end: Failed
constexpr double kFeasibilityTolerance = 1e-12;  // row violation [row units] per (1 + |h_i|)
constexpr double kRoundingFloor = 1e-15;         // × ‖G_i‖ (1 + ‖y‖∞): rounding of G_i y
constexpr double kSingularPivot = 1e-12;         // Gauss–Jordan pivot of a singular basis
// Cost shifting against dual degeneracy: a basis row whose multiplier falls below this gets
// it raised to ε ∈ [1, 2) × this, by adding (ε − λ) g_p to the objective (only λ_p moves).
// The primal phase then removes the shift exactly (the objective is e_δ again).
constexpr double kCostShift = 1e-9;
constexpr int kRefactorInterval = 16;            // rank-one updates between refactorisations
constexpr int kMaxPhaseSwitches = 8;             // dual → primal → dual … rounds

constexpr double sign_of(int pattern, int c) noexcept { return ((pattern >> c) & 1) ? -1.0 : 1.0; }

// Deterministic ε per row id (warm and cold starts see the same shifts).
double shift_for(int id) noexcept {
  std::uint32_t x = static_cast<std::uint32_t>(id) * 2654435761u + 0x9E3779B9u;
  x ^= x >> 16;
  x *= 0x45d9f3bu;
  x ^= x >> 16;
  return kCostShift * (1.0 + static_cast<double>(x) / 4294967296.0);
}

// out_i = G_i x for the first m rows, in a loop of the LP's width (a general matrix–vector product
// costs several times more at these sizes).
void row_products(const RowMatrix& G, int m, int d, const SmallVector& x, Eigen::VectorXd& out) noexcept {
  with_width(d, [&](auto fixed) {
    constexpr int W = decltype(fixed)::value;
    const int width = W > 0 ? W : d;
    const double* row = G.data();
    const Eigen::Index stride = G.cols();
    for (int i = 0; i < m; ++i, row += stride) {
      double sum = 0.0;
      for (int j = 0; j < width; ++j) sum += row[j] * x[j];
      out[i] = sum;
    }
  });
}

}  // namespace

void InequalityLp::reserve(int max_rows) {
  G.setZero(max_rows, kMaxDim);
  h.setZero(max_rows);
  scale.setZero(max_rows);
  cone_w.setZero(max_rows);
  cone_pt.setZero(max_rows);
  V.setZero(3 * kMaxLpPoints, kMaxDim + 1);
}

void DualSimplex::reserve(int max_rows) {
  B_.setZero(kMaxDim, kMaxDim);
  Binv_.setZero(kMaxDim, kMaxDim);
  work_.setZero(kMaxDim, kMaxDim);
  for (SmallVector* v : {&hW_, &y_, &g_, &wv_, &u_, &c_, &lam_, &dir_}) v->setZero(kMaxDim);
  Gy_.setZero(max_rows);
  Gd_.setZero(max_rows);
  mark_.setZero(max_rows);
  pv_.setZero(3 * kMaxLpPoints);
  pd_.setZero(3 * kMaxLpPoints);
}

bool DualSimplex::materialize(const InequalityLp& lp, int id, SmallVector& g, double& h) const noexcept {
  const int d = lp.d;
  if (id < 0) {
    const int j = -1 - id;
    if (j < 1 || j >= d) return false;
    g.setZero(d);
    g[j] = 1.0;
    h = 0.0;
    return true;
  }
  const int i = basis_row(id), pattern = basis_pattern(id);
  if (i >= lp.m || lp.scale[i] == 0.0) return false;
  g = lp.G.row(i).head(d).transpose();
  h = lp.h[i];
  if (lp.cone_w[i] > 0.0) {
    const int e = lp.cone_pt[i];
    for (int c = 0; c < 3; ++c) {
      const double ws = lp.cone_w[i] * sign_of(pattern, c);
      g += ws * lp.V.row(3 * e + c).head(d).transpose();
      h -= ws * lp.V(3 * e + c, d);
    }
  } else if (pattern != 0) {
    return false;
  }
  return true;
}

bool DualSimplex::refactor(int d) noexcept {
  return with_width(d, [&](auto fixed) { return refactor_width<decltype(fixed)::value>(d); });
}

template <int W>
bool DualSimplex::refactor_width(int d) noexcept {
  // Gauss–Jordan with partial pivoting: B⁻¹ from the stored (unit-norm) basis rows. Row
  // operations only, so a fixed width changes no rounding.
  constexpr int N = W > 0 ? W : Eigen::Dynamic;
  const auto row = [d](SmallMatrix& M, int r) { return M.row(r).template head<N>(d); };
  since_refactor_ = 0;
  work_.topLeftCorner(d, d) = B_.topLeftCorner(d, d);
  Binv_.topLeftCorner(d, d).setIdentity();
  for (int c = 0; c < d; ++c) {
    int pivot = c;
    for (int r = c + 1; r < d; ++r)
      if (std::abs(work_(r, c)) > std::abs(work_(pivot, c))) pivot = r;
    if (!(std::abs(work_(pivot, c)) > kSingularPivot)) return false;
    if (pivot != c) {
      row(work_, pivot).swap(row(work_, c));
      row(Binv_, pivot).swap(row(Binv_, c));
    }
    const double inv = 1.0 / work_(c, c);
    row(work_, c) *= inv;
    row(Binv_, c) *= inv;
    for (int r = 0; r < d; ++r) {
      if (r == c) continue;
      const double f = work_(r, c);
      if (f == 0.0) continue;
      row(work_, r) -= f * row(work_, c);
      row(Binv_, r) -= f * row(Binv_, c);
    }
  }
  return true;
}

void DualSimplex::update_point(int d) noexcept {
  y_.head(d).noalias() = Binv_.topLeftCorner(d, d) * hW_.head(d);
}

void DualSimplex::multipliers(int d) noexcept {
  lam_.head(d).noalias() = Binv_.topLeftCorner(d, d).transpose() * c_.head(d);
}

void DualSimplex::shift_costs(int d) noexcept {
  multipliers(d);
  for (int p = 0; p < d; ++p) {
    if (ids_[p] < 0 || lam_[p] >= kCostShift) continue;
    const double eps = shift_for(ids_[p]);
    c_.head(d) += (eps - lam_[p]) * B_.row(p).head(d).transpose();
    lam_[p] = eps;
  }
}

void DualSimplex::cold_basis(const InequalityLp& lp) noexcept {
  const int d = lp.d;
  ids_[0] = basis_id(0, 0);
  for (int j = 1; j < d; ++j) ids_[j] = -1 - j;
  B_.topLeftCorner(d, d).setIdentity();
  Binv_.topLeftCorner(d, d).setIdentity();
  since_refactor_ = 0;
  hW_.head(d).setZero();
  hW_[0] = lp.h[0] / lp.scale[0];
  update_point(d);
}

bool DualSimplex::load_basis(const InequalityLp& lp, const int* ids) noexcept {
  const int d = lp.d;
  for (int p = 0; p < d; ++p) {
    double h = 0.0;
    if (!materialize(lp, ids[p], g_, h)) return false;
    const double norm = g_.head(d).norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) return false;
    B_.row(p).head(d) = g_.head(d).transpose() / norm;
    hW_[p] = h / norm;
    ids_[p] = ids[p];
  }
  if (!refactor(d)) return false;
  update_point(d);
  return true;
}

bool DualSimplex::dual_feasible(int d, double tol, std::uint64_t skip) const noexcept {
  for (int p = 0; p < d; ++p) {
    if (skip >> p & 1u) continue;
    const double lambda = Binv_(0, p);
    if (ids_[p] < 0 ? std::abs(lambda) > tol : lambda < -tol) return false;
  }
  return true;
}

void DualSimplex::set_marks(const InequalityLp& lp) noexcept {
  mark_.head(lp.m).setZero();
  for (int p = 0; p < lp.d; ++p)
    if (ids_[p] >= 0) mark_[basis_row(ids_[p])] |= 1 << basis_pattern(ids_[p]);
}

bool DualSimplex::pivot(int d, int leave, int enter, double hq) noexcept {
  // B' = B with row `leave` replaced by g:  B'⁻¹ = B⁻¹ − u (w − e_leave)ᵀ / w_leave,
  // u = B⁻¹ e_leave, w = g B⁻¹ (in wv_).
  const double pivot = wv_[leave];
  if (!(std::abs(pivot) > 0.0)) return false;
  u_.head(d) = Binv_.col(leave).head(d);
  for (int j = 0; j < d; ++j) {
    const double coef = (wv_[j] - (j == leave ? 1.0 : 0.0)) / pivot;
    if (coef != 0.0) Binv_.col(j).head(d) -= coef * u_.head(d);
  }
  if (ids_[leave] >= 0) mark_[basis_row(ids_[leave])] &= ~(1 << basis_pattern(ids_[leave]));
  mark_[basis_row(enter)] |= 1 << basis_pattern(enter);
  ids_[leave] = enter;
  B_.row(leave).head(d) = g_.head(d).transpose();
  hW_[leave] = hq;
  if (++since_refactor_ >= kRefactorInterval && !refactor(d)) return false;
  update_point(d);
  return true;
}

void DualSimplex::price(const InequalityLp& lp, bool bland, int& enter, double& best) noexcept {
  // The most violated row (violation over its scale), or the first under Bland's rule.
  // best < 0 on return flags a non-finite row.
  const int d = lp.d, m = lp.m, pv_rows = 3 * lp.points;
  const double ynorm = y_.head(d).lpNorm<Eigen::Infinity>();
  row_products(lp.G, m, d, y_, Gy_);
  if (lp.has_cones) {
    pv_.head(pv_rows).noalias() = lp.V.topLeftCorner(pv_rows, d) * y_.head(d);
    pv_.head(pv_rows) += lp.V.col(d).head(pv_rows);
  }
  enter = -1;
  best = 0.0;
  for (int i = 0; i < m; ++i) {
    const double scale = lp.scale[i];
    if (scale == 0.0) continue;
    double violation = Gy_[i] - lp.h[i];
    int pattern = 0;
    if (lp.cone_w[i] > 0.0) {
      const int e = lp.cone_pt[i];
      double l1 = 0.0;
      for (int c = 0; c < 3; ++c) {
        const double v = pv_[3 * e + c];
        l1 += std::abs(v);
        if (v < 0.0) pattern |= 1 << c;
      }
      violation += lp.cone_w[i] * l1;
    }
    const double tau = kFeasibilityTolerance * (1.0 + std::abs(lp.h[i])) + kRoundingFloor * scale * (1.0 + ynorm);
    if (violation <= tau) continue;
    if (!std::isfinite(violation)) {
      enter = basis_id(i, 0);
      best = -1.0;
      return;
    }
    if (mark_[i] & (1 << pattern)) continue;  // in the basis: rounding only
    const double score = violation / scale;
    if (bland) {
      enter = basis_id(i, pattern);
      best = score;
      return;
    }
    if (score > best) {
      best = score;
      enter = basis_id(i, pattern);
    }
  }
}

// The dual ratio test: the basis position that leaves for the entering row (w = g B⁻¹ in wv_),
// −1 when none is eligible. Artificial rows leave first: their multiplier must stay 0.
int DualSimplex::dual_leaving(int d, double piv, bool bland) const noexcept {
  int leave = -1;
  double amax = piv;
  for (int p = 0; p < d; ++p) {
    if (ids_[p] < 0 && std::abs(wv_[p]) > amax) {
      amax = std::abs(wv_[p]);
      leave = p;
    }
  }
  if (leave < 0) {
    // Harris: the largest pivot among the rows whose ratio is within the relaxed minimum.
    double mu_max = std::numeric_limits<double>::infinity();
    double mu_min = std::numeric_limits<double>::infinity();
    for (int p = 0; p < d; ++p) {
      if (ids_[p] < 0 || !(wv_[p] > piv)) continue;
      const double lambda = std::max(lam_[p], 0.0);
      mu_max = std::min(mu_max, (lambda + kDualTolerance) / wv_[p]);
      mu_min = std::min(mu_min, lambda / wv_[p]);
    }
    double wbest = 0.0;
    for (int p = 0; p < d && mu_max < std::numeric_limits<double>::infinity(); ++p) {
      if (ids_[p] < 0 || !(wv_[p] > piv)) continue;
      const double ratio = std::max(lam_[p], 0.0) / wv_[p];
      if (bland) {  // exact minimum ratio, smallest id among ties
        if (ratio <= mu_min * (1.0 + 1e-12) && (leave < 0 || ids_[p] < ids_[leave])) leave = p;
      } else if (ratio <= mu_max && wv_[p] > wbest) {
        wbest = wv_[p];
        leave = p;
      }
    }
  }
  return leave;
}

LpStatus DualSimplex::dual_phase(const InequalityLp& lp, LpResult& result) noexcept {
  const int d = lp.d, m = lp.m;
  const long cap = static_cast<long>(kIterationFactor) * (m + d) + 100;
  int degenerate_run = 0;
  bool bland = false, fresh = since_refactor_ == 0;
  for (;;) {
    int enter = -1;
    double score = 0.0;
    price(lp, bland, enter, score);
    if (score < 0.0) {
      result.reason = "native: non-finite LP row";
      return LpStatus::Failed;
    }
    if (enter < 0) {
      if (!fresh) {  // confirm on a freshly factorised basis before leaving the phase
        if (!refactor(d)) break;
        update_point(d);
        fresh = true;
        continue;
      }
      return LpStatus::Optimal;
    }

    // The entering row, scaled to unit norm, in the basis' coordinates: w = g B⁻¹.
    double hq = 0.0;
    if (!materialize(lp, enter, g_, hq)) {
      result.reason = "native: bad row id";
      return LpStatus::Failed;
    }
    const double norm = g_.head(d).norm();
    if (!(norm > 0.0)) {  // 0ᵀy ≤ h with h < 0: no y satisfies it
      result.infeasible_row = basis_row(enter);
      return LpStatus::Infeasible;
    }
    g_.head(d) /= norm;
    hq /= norm;
    const double violation = g_.head(d).dot(y_.head(d)) - hq;
    wv_.head(d).noalias() = Binv_.topLeftCorner(d, d).transpose() * g_.head(d);
    multipliers(d);
    const double piv = kPivotRelative * std::max(1.0, wv_.head(d).lpNorm<Eigen::Infinity>());

    const int leave = dual_leaving(d, piv, bland);
    if (leave < 0) {
      if (!fresh) {
        if (!refactor(d)) break;
        update_point(d);
        fresh = true;
        continue;
      }
      // Farkas: the entering row is a non-positive combination of the basis rows, and the
      // constant it would need is not met (its violation at this vertex).
      result.infeasible_row = basis_row(enter);
      return LpStatus::Infeasible;
    }

    const bool artificial = ids_[leave] < 0;  // leaves at most once: cannot cycle
    const double decrease = std::max(lam_[leave], 0.0) / wv_[leave] * violation;
    if (!pivot(d, leave, enter, hq)) break;
    fresh = since_refactor_ == 0;
    shift_costs(d);
    if (++result.iterations > cap) {
      result.reason = "native: iteration limit";
      return LpStatus::Failed;
    }
    if (!artificial) {
      if (decrease <= 1e-15) {
        if (++degenerate_run > 2 * d + 8) bland = true;
      } else {
        degenerate_run = 0;
        bland = false;
      }
    }
  }
  result.reason = "native: singular basis";
  return LpStatus::Failed;
}

// The basis row the primal phase relaxes: a negative multiplier, or an artificial row whose
// multiplier is not 0 (first), except the positions in `settled`; −1 at the optimum.
int DualSimplex::primal_leaving(int d, bool bland, std::uint64_t settled) const noexcept {
  int leave = -1;
  double worst = 0.0;
  for (int p = 0; p < d; ++p) {
    if (settled >> p & 1u) continue;
    const double lambda = Binv_(0, p);
    double badness = ids_[p] < 0 ? std::abs(lambda) : -lambda;
    if (badness <= kOptimalityTolerance) continue;
    if (ids_[p] < 0) badness += 1.0;  // artificial rows first
    if (bland ? (leave < 0 || ids_[p] < ids_[leave]) : badness > worst) {
      worst = badness;
      leave = p;
    }
  }
  return leave;
}

// Every row's value G y and rate G dir along the direction dir_ (and the norm terms' points).
void DualSimplex::along_direction(const InequalityLp& lp) noexcept {
  const int d = lp.d, m = lp.m, pv_rows = 3 * lp.points;
  row_products(lp.G, m, d, y_, Gy_);
  row_products(lp.G, m, d, dir_, Gd_);
  if (lp.has_cones) {
    pv_.head(pv_rows).noalias() = lp.V.topLeftCorner(pv_rows, d) * y_.head(d);
    pv_.head(pv_rows) += lp.V.col(d).head(pv_rows);
    pd_.head(pv_rows).noalias() = lp.V.topLeftCorner(pv_rows, d) * dir_.head(d);
  }
}

// One pass of the primal ratio test over every row (and ℓ1 sign pattern) not in the basis:
// pass 0 sets the relaxed minimum ratio t_max and the exact one t_min; pass 1 returns the row id
// with the largest scaled pivot within t_max (Bland: the first at t_min), −1 for none.
int DualSimplex::primal_ratio_pass(const InequalityLp& lp, int pass, bool bland, double ynorm, double dnorm,
                                   double& t_max, double& t_min) const noexcept {
  const int m = lp.m;
  double abest = 0.0;
  int enter = -1;
  for (int i = 0; i < m; ++i) {
    const double scale = lp.scale[i];
    if (scale == 0.0) continue;
    const double tau =
        kFeasibilityTolerance * (1.0 + std::abs(lp.h[i])) + kRoundingFloor * scale * (1.0 + ynorm);
    const int patterns = lp.cone_w[i] > 0.0 ? 8 : 1;
    for (int s = 0; s < patterns; ++s) {
      if (mark_[i] & (1 << s)) continue;
      double alpha = Gd_[i], value = Gy_[i] - lp.h[i];
      if (patterns == 8) {
        const int e = lp.cone_pt[i];
        for (int c = 0; c < 3; ++c) {
          const double ws = lp.cone_w[i] * sign_of(s, c);
          alpha += ws * pd_[3 * e + c];
          value += ws * pv_[3 * e + c];
        }
      }
      if (!(alpha > kPivotRelative * scale * dnorm)) continue;
      const double slack = std::max(-value, 0.0);
      if (pass == 0) {
        t_max = std::min(t_max, (slack + tau) / alpha);
        t_min = std::min(t_min, slack / alpha);
        continue;
      }
      const double ratio = slack / alpha;
      if (bland) {
        if (ratio <= t_min * (1.0 + 1e-12) && enter < 0) enter = basis_id(i, s);
      } else if (ratio <= t_max && alpha / scale > abest) {
        abest = alpha / scale;
        enter = basis_id(i, s);
      }
    }
  }
  return enter;
}

LpStatus DualSimplex::primal_phase(const InequalityLp& lp, LpResult& result) noexcept {
  // From a primal feasible vertex, with the true objective e_δ: relax a basis row whose
  // multiplier is negative (or an artificial one whose multiplier is not 0) and move to the
  // first row that blocks (Harris ratio test).
  const int d = lp.d, m = lp.m;
  const long cap = static_cast<long>(kIterationFactor) * (m + d) + 100;
  int degenerate_run = 0;
  bool bland = false;
  std::uint64_t& settled = settled_;
  settled = 0;
  for (;;) {
    const int leave = primal_leaving(d, bland, settled);
    if (leave < 0) return LpStatus::Optimal;
    const double sign = ids_[leave] < 0 ? (Binv_(0, leave) > 0.0 ? 1.0 : -1.0) : -1.0;
    dir_.head(d) = sign * Binv_.col(leave).head(d);
    const double rate = dir_[0];  // objective increase per unit step

    const double dnorm = dir_.head(d).lpNorm<Eigen::Infinity>();
    if (rate <= kPivotRelative * dnorm) {
      // δ rises along dir by less than the pivot test resolves: a rounding-sized multiplier,
      // or a direction that buys δ only with motions of ~10⁵ rad/s per 10⁻⁵ of δ (a wrist
      // near its singularity, no speed limits). Either way this vertex is optimal along it,
      // as GLPK's tolerances have it; try the other positions.
      settled |= std::uint64_t{1} << leave;
      continue;
    }
    along_direction(lp);
    const double ynorm = y_.head(d).lpNorm<Eigen::Infinity>();
    // Pass 1: the relaxed minimum ratio; pass 2: the largest (scaled) pivot within it.
    double t_max = std::numeric_limits<double>::infinity(), t_min = t_max;
    primal_ratio_pass(lp, 0, bland, ynorm, dnorm, t_max, t_min);
    if (!(t_max < std::numeric_limits<double>::infinity())) {  // the δ row would block
      result.reason = "native: LP unbounded (numerical)";
      return LpStatus::Failed;
    }
    const int enter = primal_ratio_pass(lp, 1, bland, ynorm, dnorm, t_max, t_min);
    if (enter < 0) {
      result.reason = "native: primal ratio test found no row (numerical)";
      return LpStatus::Failed;
    }
    double hq = 0.0;
    if (!materialize(lp, enter, g_, hq)) {
      result.reason = "native: bad row id";
      return LpStatus::Failed;
    }
    const double norm = g_.head(d).norm();
    g_.head(d) /= norm;
    hq /= norm;
    wv_.head(d).noalias() = Binv_.topLeftCorner(d, d).transpose() * g_.head(d);
    const bool artificial = ids_[leave] < 0;
    if (!pivot(d, leave, enter, hq)) {
      result.reason = "native: singular basis";
      return LpStatus::Failed;
    }
    settled = 0;
    if (++result.iterations > cap) {
      result.reason = "native: iteration limit";
      return LpStatus::Failed;
    }
    if (!artificial) {
      if (t_min * rate <= 1e-15) {
        if (++degenerate_run > 2 * d + 8) bland = true;
      } else {
        degenerate_run = 0;
        bland = false;
      }
    }
  }
}

LpResult DualSimplex::solve(const InequalityLp& lp, const int* warm) noexcept {
  warm_used_ = false;
  if (lp.d < 1 || lp.d > kMaxDim || lp.m < 1 || lp.m > Gy_.size() || lp.scale[0] != 1.0)
    return {LpStatus::Failed, "native: LP outside its prepared sizes", 0, -1};
  if (warm != nullptr && load_basis(lp, warm) && dual_feasible(lp.d, kDualTolerance)) {
    warm_used_ = true;
  } else {
    cold_basis(lp);
  }
  set_marks(lp);
  LpResult result = run(lp);
  if (warm_used_ && result.status != LpStatus::Optimal) {
    // A warm start must never change the outcome: confirm anything but Optimal from cold.
    const int spent = result.iterations;
    warm_used_ = false;
    cold_basis(lp);
    set_marks(lp);
    result = run(lp);
    result.iterations += spent;
  }
  return result;
}

LpResult DualSimplex::run(const InequalityLp& lp) noexcept {
  const int d = lp.d;
  LpResult result;
  c_.head(d).setZero();
  c_[0] = 1.0;
  for (int round = 0; round < kMaxPhaseSwitches; ++round) {
    shift_costs(d);
    LpStatus status = dual_phase(lp, result);
    if (status != LpStatus::Optimal) {
      result.status = status;
      return result;
    }
    const int dual_pivots = result.iterations;
    status = primal_phase(lp, result);
    if (status != LpStatus::Optimal) {
      result.status = status;
      return result;
    }
    // Both phases agree on a fresh factorisation: primal feasible, and dual feasible for e_δ.
    // Without a primal pivot the dual phase has just priced this very factorisation (it
    // leaves only on a fresh one), so factorising and pricing again would find the same.
    int enter = -1;
    double score = 0.0;
    if (result.iterations != dual_pivots) {
      if (!refactor(d)) {
        result.reason = "native: singular basis";
        return result;
      }
      update_point(d);
      price(lp, false, enter, score);
    }
    if (enter < 0 && score >= 0.0) {
      if (!dual_feasible(d, kFinalDualTolerance, settled_)) {
        result.reason = "native: optimum not dual feasible (numerical)";
        return result;
      }
      result.status = LpStatus::Optimal;
      return result;
    }
    c_.head(d).setZero();
    c_[0] = 1.0;
  }
  result.reason = "native: dual and primal phases did not settle";
  return result;
}

}  // namespace pathsafe::native
