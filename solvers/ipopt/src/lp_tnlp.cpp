#include "lp_tnlp.hpp"

#include <algorithm>
#include <cmath>

#include "pathsafe/tolerances.hpp"

namespace pathsafe::ipopt_detail {

namespace {
// Ipopt treats |bound| ≥ 1e19 as "no bound" (nlp_lower/upper_bound_inf).
constexpr double kNoBound = 1e20;
double finite_bound(double v) noexcept { return std::max(-kNoBound, std::min(kNoBound, v)); }
}  // namespace

void LpTnlp::reserve(int max_rows, int max_nx) {
  max_rows = std::max(max_rows, 0);
  a_.setZero(max_rows, max_nx);
  c_.assign(static_cast<size_t>(max_rows), 0.0);
  w_.assign(static_cast<size_t>(max_rows), 0.0);
  eps_.assign(static_cast<size_t>(max_rows), 0.0);
  point_.assign(static_cast<size_t>(max_rows), 0);
  x_start_.setZero(max_nx);
  x_.setZero(max_nx);
  hess_.setZero(max_nx, max_nx);
}

void LpTnlp::set_program(const DenseProgram& program, const Eigen::VectorXd& x_start, const Eigen::MatrixXd& A_eq,
                         const Eigen::VectorXd& b_eq, int eq) {
  program_ = &program;
  nx_ = program.variables();
  A_eq_ = &A_eq;
  b_eq_ = &b_eq;
  eq_ = eq;
  if (a_.rows() < program.rows() || a_.cols() < nx_)
    reserve(std::max(program.rows(), static_cast<int>(a_.rows())), std::max(nx_, static_cast<int>(a_.cols())));
  rows_ = 0;
  smoothed_rows_ = 0;
  trivially_infeasible_ = false;
  const auto A = program.A();
  const auto b = program.b();
  for (int k = 0; k < program.rows(); ++k) {
    auto a = a_.row(rows_).head(nx_);
    a = A.row(k);
    double c = b[k];
    double w = program.cone_weight(k), eps = 0.0;
    const int e = program.cone_point(k);
    if (w > 0.0) {
      const double P_norm = program.P(e).norm(), p_norm = program.p(e).norm();
      if (P_norm == 0.0) {
        c -= w * p_norm;  // a point whose velocity does not depend on x: a constant term
        w = 0.0;
      } else if (nx_ == 1 && p_norm == 0.0) {
        a[0] += w * P_norm;  // ‖P_e δ‖ = ‖P_e‖ δ for δ ≥ 0: exact, linear
        w = 0.0;
      } else {
        eps = kNormSmoothingError / w;
      }
    }
    bool any = w > 0.0;
    for (int j = 0; j < nx_; ++j) {
      if (std::abs(a[j]) <= kZeroRowCoefficient) a[j] = 0.0;
      any = any || a[j] != 0.0;
    }
    if (!any) {
      if (c < 0.0) trivially_infeasible_ = true;
      continue;  // 0 ≤ c: vacuous
    }
    c_[rows_] = c;
    w_[rows_] = w;
    eps_[rows_] = eps;
    point_[rows_] = e;
    if (w > 0.0) ++smoothed_rows_;
    ++rows_;
  }
  x_start_.head(nx_) = x_start.head(nx_);
  finalized_ = false;
}

Eigen::Vector3d LpTnlp::cone_vector(int i, const Number* x) const noexcept {
  const Eigen::Map<const Eigen::VectorXd> xv(x, nx_);
  return program_->P(point_[i]) * xv + program_->p(point_[i]);
}

void LpTnlp::bounds(Number* x_l, Number* x_u, Number* g_l, Number* g_u) const noexcept {
  const auto lo = program_->lower();
  const auto hi = program_->upper();
  for (int j = 0; j < nx_; ++j) {
    x_l[j] = finite_bound(lo[j]);
    x_u[j] = finite_bound(hi[j]);
  }
  for (int i = 0; i < rows_; ++i) {
    g_l[i] = -kNoBound;
    g_u[i] = c_[i];
  }
  for (int i = 0; i < eq_; ++i) g_l[rows_ + i] = g_u[rows_ + i] = (*b_eq_)[i];
}

void LpTnlp::start(Number* x) const noexcept {
  for (int j = 0; j < nx_; ++j) x[j] = x_start_[j];
}

bool LpTnlp::objective(const Number* x, Number& f) const noexcept {
  double q2 = 0.0;
  for (int j = 1; j < nx_; ++j) q2 += x[j] * x[j];
  f = -x[0] + 0.5 * kVelocityRegularisation * q2;
  return true;
}

bool LpTnlp::gradient(const Number* x, Number* grad) const noexcept {
  grad[0] = -1.0;
  for (int j = 1; j < nx_; ++j) grad[j] = kVelocityRegularisation * x[j];
  return true;
}

bool LpTnlp::rows(const Number* x, Number* g) const noexcept {
  const Eigen::Map<const Eigen::VectorXd> xv(x, nx_);
  for (int i = 0; i < rows_; ++i) {
    double value = a_.row(i).head(nx_).dot(xv);
    if (w_[i] > 0.0) {
      const double eps = eps_[i];
      value += w_[i] * (std::sqrt(cone_vector(i, x).squaredNorm() + eps * eps) - eps);
    }
    g[i] = value;
  }
  const Eigen::MatrixXd& A_eq = *A_eq_;
  for (int i = 0; i < eq_; ++i) g[rows_ + i] = A_eq.row(i).head(nx_).dot(xv);
  return true;
}

bool LpTnlp::jacobian(const Number* x, Number* values) const noexcept {
  Ipopt::Index idx = 0;
  for (int i = 0; i < rows_; ++i) {
    for (int j = 0; j < nx_; ++j) values[idx + j] = a_(i, j);
    if (w_[i] > 0.0) {
      // ∇ w (σ − ε) = w Pᵀ y / σ
      const Eigen::Vector3d y = cone_vector(i, x);
      const double sigma = std::sqrt(y.squaredNorm() + eps_[i] * eps_[i]);
      const auto P = program_->P(point_[i]);
      for (int j = 0; j < nx_; ++j) values[idx + j] += w_[i] * P.col(j).dot(y) / sigma;
    }
    idx += nx_;
  }
  const Eigen::MatrixXd& A_eq = *A_eq_;
  for (int i = 0; i < eq_; ++i) {
    for (int j = 0; j < nx_; ++j) values[idx + j] = A_eq(i, j);
    idx += nx_;
  }
  return true;
}

bool LpTnlp::hessian(const Number* x, Number obj_factor, const Number* lambda, Number* values) noexcept {
  // The objective contributes μ on the q̇ diagonal; smoothed rows curve as
  //   ∇² w (σ − ε) = w Pᵀ (I − y yᵀ / σ²) P / σ.
  auto H = hess_.topLeftCorner(nx_, nx_);
  H.setZero();
  for (int j = 1; j < nx_; ++j) H(j, j) = obj_factor * kVelocityRegularisation;
  for (int i = 0; i < rows_; ++i) {
    if (!(w_[i] > 0.0) || lambda[i] == 0.0) continue;
    const Eigen::Vector3d y = cone_vector(i, x);
    const double sigma = std::sqrt(y.squaredNorm() + eps_[i] * eps_[i]);
    const Eigen::Matrix3d M = (Eigen::Matrix3d::Identity() - y * y.transpose() / (sigma * sigma)) / sigma;
    const auto P = program_->P(point_[i]);
    H.noalias() += (lambda[i] * w_[i]) * (P.transpose() * M * P);
  }
  Ipopt::Index idx = 0;
  for (int i = 0; i < nx_; ++i)
    for (int j = 0; j <= i; ++j) values[idx++] = H(i, j);
  return true;
}

void LpTnlp::take(const Number* x) noexcept {
  for (int j = 0; j < nx_; ++j) x_[j] = x[j];
}

}  // namespace pathsafe::ipopt_detail
