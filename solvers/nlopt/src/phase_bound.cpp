// A lower bound on a phase's optimum from LP duality, so that Infeasible never rests on
// SLSQP's word that its point is optimal (SLSQP can stop anywhere; NLopt's SLSQP even reads
// uninitialised work memory, so where it stops can change from run to run).
//
// A phase is the LP  min t  s.t.  a_iᵀ z − b_i − w_i t ≤ 0  (w_i ≥ 0; rows with w_i = 0 are
// hard). For any y ≥ 0 with Σ y_i w_i = 1 and r = Σ y_i a_i, every feasible (z, t) has
//   0 ≥ Σ y_i (a_iᵀ z − b_i − w_i t) = rᵀz − yᵀb − t,   so   t ≥ −yᵀb − ‖r‖ ‖z‖
// (weak duality; r = 0 exactly at a dual optimum). y is found by non-negative least squares
// (Lawson & Hanson 1974, ch. 23) on the rows active at SLSQP's end point:
//   min ‖[Aᵀ; wᵀ] y − [0; 1]‖  s.t.  y ≥ 0,
// then scaled to Σ y_i w_i = 1; the bound is evaluated with that y, whatever its quality: a
// poor y gives a weak bound (undecided, Failed), never a wrong one.
//
// The same NNLS also finds a point of {A z ≤ b} directly (least-distance programming), which
// phase 1 uses where SLSQP stalls at a point that is neither feasible nor certified.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/QR>

#include "impl.hpp"

namespace pathsafe::nlopt_backend {

namespace {

/// Lawson–Hanson NNLS: y ≥ 0 minimising ‖M y − d‖ (M small and dense).
Eigen::VectorXd nnls(const Eigen::MatrixXd& M, const Eigen::VectorXd& d) {
  const Eigen::Index m = M.cols();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(m);
  std::vector<bool> passive(static_cast<size_t>(m), false);
  const double tol = 1e-12 * (1.0 + M.cwiseAbs().maxCoeff());
  for (int outer = 0; outer < 3 * static_cast<int>(m) + 10; ++outer) {
    const Eigen::VectorXd grad = M.transpose() * (d - M * y);
    Eigen::Index best = -1;
    for (Eigen::Index j = 0; j < m; ++j)
      if (!passive[static_cast<size_t>(j)] && grad[j] > tol && (best < 0 || grad[j] > grad[best])) best = j;
    if (best < 0) break;
    passive[static_cast<size_t>(best)] = true;
    for (int inner = 0; inner < 3 * static_cast<int>(m) + 10; ++inner) {
      std::vector<Eigen::Index> P;
      for (Eigen::Index j = 0; j < m; ++j)
        if (passive[static_cast<size_t>(j)]) P.push_back(j);
      Eigen::MatrixXd MP(M.rows(), static_cast<Eigen::Index>(P.size()));
      for (size_t k = 0; k < P.size(); ++k) MP.col(static_cast<Eigen::Index>(k)) = M.col(P[k]);
      const Eigen::VectorXd zP = MP.colPivHouseholderQr().solve(d);
      if (zP.minCoeff() > 0.0) {
        y.setZero();
        for (size_t k = 0; k < P.size(); ++k) y[P[k]] = zP[static_cast<Eigen::Index>(k)];
        break;
      }
      // Step from y toward zP until a passive component reaches 0; it leaves the set.
      double alpha = 1.0;
      for (size_t k = 0; k < P.size(); ++k) {
        const double zk = zP[static_cast<Eigen::Index>(k)];
        if (zk <= 0.0) alpha = std::min(alpha, y[P[k]] / (y[P[k]] - zk));
      }
      for (size_t k = 0; k < P.size(); ++k) {
        const Eigen::Index j = P[k];
        y[j] += alpha * (zP[static_cast<Eigen::Index>(k)] - y[j]);
        if (y[j] <= 0.0) {
          y[j] = 0.0;
          passive[static_cast<size_t>(j)] = false;
        }
      }
    }
  }
  return y;
}

/// The bound of a dual vector y ≥ 0 on rows `index` (weak duality, see the top).
PhaseBound bound_of(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                    const Eigen::Ref<const Eigen::VectorXd>& w, const Eigen::Ref<const Eigen::VectorXd>& scale,
                    const std::vector<Eigen::Index>& index, Eigen::VectorXd y, double reach) {
  PhaseBound out;
  const Eigen::Index m = static_cast<Eigen::Index>(index.size());
  double yw = 0.0;
  for (Eigen::Index k = 0; k < m; ++k) yw += y[k] * w[index[static_cast<size_t>(k)]];
  if (!(yw > 0.0) || !y.allFinite()) return out;
  y /= yw;
  Eigen::VectorXd r = Eigen::VectorXd::Zero(A.cols());
  double yb = 0.0, smallest = HUGE_VAL;
  for (Eigen::Index k = 0; k < m; ++k) {
    if (!(y[k] > 0.0)) continue;
    const Eigen::Index i = index[static_cast<size_t>(k)];
    r += y[k] * A.row(i).transpose();
    yb += y[k] * b[i];
    if (w[i] > 0.0) smallest = std::min(smallest, scale[i]);
  }
  out.t_lower = -yb - r.norm() * reach;
  out.valid = std::isfinite(out.t_lower) && smallest < HUGE_VAL;
  // Some row with y_i w_i > 0 has (a_iᵀz − b_i) / w_i ≥ t_lower at every z (a weighted mean).
  if (out.valid) out.excess = out.t_lower > 0.0 ? out.t_lower * smallest : out.t_lower;
  return out;
}

/// y from the rows within `active_tol` (relative) of their bound at (z, t): NNLS on the
/// stationarity of the phase LP there.
PhaseBound bound_from(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                      const Eigen::Ref<const Eigen::VectorXd>& w, const Eigen::Ref<const Eigen::VectorXd>& scale,
                      const Eigen::Ref<const Eigen::VectorXd>& z, double t, double reach, double active_tol) {
  const Eigen::Index rows = A.rows(), nz = A.cols();
  std::vector<Eigen::Index> active;
  for (Eigen::Index i = 0; i < rows; ++i) {
    const double slack = b[i] + w[i] * t - A.row(i).dot(z);
    if (slack <= active_tol * (1.0 + std::abs(b[i]) + std::abs(w[i] * t))) active.push_back(i);
  }
  if (active.empty()) return PhaseBound{};
  const Eigen::Index m = static_cast<Eigen::Index>(active.size());
  Eigen::MatrixXd M(nz + 1, m);
  for (Eigen::Index k = 0; k < m; ++k) {
    M.col(k).head(nz) = A.row(active[static_cast<size_t>(k)]).transpose();
    M(nz, k) = w[active[static_cast<size_t>(k)]];
  }
  Eigen::VectorXd d = Eigen::VectorXd::Zero(nz + 1);
  d[nz] = 1.0;
  return bound_of(A, b, w, scale, active, nnls(M, d), reach);
}

/// y from the whole system, without a point: the Farkas direction of {A z ≤ b} that the
/// least-distance NNLS finds, min ‖[−Aᵀ; −bᵀ] u − e_{n+1}‖, u ≥ 0 (Aᵀu ≈ 0, bᵀu ≈ −1 when
/// the rows have no common point).
PhaseBound bound_farkas(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                        const Eigen::Ref<const Eigen::VectorXd>& w, const Eigen::Ref<const Eigen::VectorXd>& scale,
                        double reach) {
  const Eigen::Index rows = A.rows(), nz = A.cols();
  if (rows == 0) return PhaseBound{};
  Eigen::MatrixXd E(nz + 1, rows);
  E.topRows(nz) = -A.transpose();
  E.row(nz) = -b.transpose();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(nz + 1);
  f[nz] = 1.0;
  std::vector<Eigen::Index> all(static_cast<size_t>(rows));
  for (Eigen::Index i = 0; i < rows; ++i) all[static_cast<size_t>(i)] = i;
  return bound_of(A, b, w, scale, all, nnls(E, f), reach);
}

}  // namespace

PhaseBound phase_lower_bound(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                             const Eigen::Ref<const Eigen::VectorXd>& w, const Eigen::Ref<const Eigen::VectorXd>& scale,
                             const Eigen::Ref<const Eigen::VectorXd>& z, double t, double reach) {
  // Which rows are active at SLSQP's point is a guess: several are tried, the best bound kept.
  // SLSQP can also stall far from the optimum: the Farkas direction needs no point.
  PhaseBound best = bound_farkas(A, b, w, scale, reach);
  for (double active_tol : kActiveRows) {
    const PhaseBound bound = bound_from(A, b, w, scale, z, t, reach, active_tol);
    if (bound.valid && (!best.valid || bound.excess > best.excess)) best = bound;
  }
  return best;
}

double lp_upper_bound(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                      const Eigen::Ref<const Eigen::VectorXd>& c, const Eigen::Ref<const Eigen::VectorXd>& z,
                      double reach) {
  // For y ≥ 0 and every z with A z ≤ b and ‖z‖ ≤ reach:
  //   cᵀz = yᵀA z + (c − Aᵀy)ᵀz ≤ yᵀb + ‖c − Aᵀy‖ reach;
  // y by NNLS, min ‖Aᵀy − c‖, on the rows active at z (several guesses, the best bound kept).
  const Eigen::Index rows = A.rows(), nz = A.cols();
  double best = HUGE_VAL;
  for (double active_tol : kActiveRows) {
    std::vector<Eigen::Index> active;
    for (Eigen::Index i = 0; i < rows; ++i)
      if (b[i] - A.row(i).dot(z) <= active_tol * (1.0 + std::abs(b[i]))) active.push_back(i);
    if (active.empty()) continue;
    const Eigen::Index m = static_cast<Eigen::Index>(active.size());
    Eigen::MatrixXd M(nz, m);
    for (Eigen::Index k = 0; k < m; ++k) M.col(k) = A.row(active[static_cast<size_t>(k)]).transpose();
    const Eigen::VectorXd y = nnls(M, c);
    if (!y.allFinite()) continue;
    Eigen::VectorXd r = -c;
    double yb = 0.0;
    for (Eigen::Index k = 0; k < m; ++k) {
      if (!(y[k] > 0.0)) continue;
      r += y[k] * A.row(active[static_cast<size_t>(k)]).transpose();
      yb += y[k] * b[active[static_cast<size_t>(k)]];
    }
    const double bound = yb + r.norm() * reach;
    if (bound < best) best = bound;
  }
  return best;
}

bool least_distance_point(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                          Eigen::VectorXd& z) {
  // Lawson & Hanson's LDP (ch. 23): min ‖z‖ s.t. G z ≥ g, with G = −A, g = −b: the NNLS
  //   min ‖[Gᵀ; gᵀ] u − e_{n+1}‖,  u ≥ 0,
  // leaves the residual r; r = 0 means no z exists, otherwise z = −r_{1..n} / r_{n+1}.
  const Eigen::Index rows = A.rows(), nz = A.cols();
  if (rows == 0) {
    z.setZero(nz);
    return true;
  }
  Eigen::MatrixXd E(nz + 1, rows);
  E.topRows(nz) = -A.transpose();
  E.row(nz) = -b.transpose();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(nz + 1);
  f[nz] = 1.0;
  const Eigen::VectorXd u = nnls(E, f);
  const Eigen::VectorXd r = E * u - f;
  if (!r.allFinite() || !(r[nz] < -kLdpResidual)) return false;
  z = -r.head(nz) / r[nz];
  return z.allFinite();
}

}  // namespace pathsafe::nlopt_backend
