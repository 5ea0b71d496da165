#include "pathsafe/null_space.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pathsafe/tolerances.hpp"

namespace pathsafe {

int numerical_rank(const double* sigma, int count) noexcept {
  if (count == 0) return 0;
  // Eigen's JacobiSVD::rank() rule: the threshold never falls below the smallest normal double.
  const double floor = std::max(sigma[0] * kRankRelativeTolerance, std::numeric_limits<double>::min());
  int rank = 0;
  while (rank < count && sigma[rank] > floor) ++rank;
  return rank;
}

int authority_rank(const double* sigma, int count) noexcept {
  int rank = 0;
  while (rank < count && sigma[rank] >= kSingularValueMin) ++rank;
  return rank;
}

namespace {

// Σ_{i=from}^{to−1} a_i b_i, and b_i −= s a_i over the same range: the Householder steps on
// contiguous columns. Plain loops: the ≤ 7-entry columns are too short for Eigen's vectorised
// blocks, whose set-up costs more than the arithmetic here.
double dot(const double* a, const double* b, int from, int to) noexcept {
  double s = 0.0;
  for (int i = from; i < to; ++i) s += a[i] * b[i];
  return s;
}
void subtract(double s, const double* a, double* b, int from, int to) noexcept {
  for (int i = from; i < to; ++i) b[i] -= s * a[i];
}

// The QR's loops at compile-time sizes: f(P, Q) with P = p, Q = q (std::integral_constant) for the
// tall factor of the common tasks (Jᵀ of a 3- or 6-row task on 6 or 7 joints, A_eqᵀ on 6 or 7
// joints), else with P = Q = 0 (sizes at run time). The same operations in the same order either way.
template <class F>
void with_sizes(int p, int q, F&& f) {
  using std::integral_constant;
  if (p == 6 && q == 3) return f(integral_constant<int, 6>{}, integral_constant<int, 3>{});
  if (p == 7 && q == 3) return f(integral_constant<int, 7>{}, integral_constant<int, 3>{});
  if (p == 7 && q == 6) return f(integral_constant<int, 7>{}, integral_constant<int, 6>{});
  if (p == 8 && q == 6) return f(integral_constant<int, 8>{}, integral_constant<int, 6>{});
  return f(integral_constant<int, 0>{}, integral_constant<int, 0>{});
}

// Householder QR of the p × q column-major T (leading dimension p) in place: reflector k, a unit v
// (entries k … p−1) mapping column k onto e_k, into column k of H (leading dimension p, zero).
template <int P, int Q>
void householder(double* T, double* H, int p_run, int q_run) noexcept {
  const int p = P > 0 ? P : p_run, q = Q > 0 ? Q : q_run;
  for (int k = 0; k < q; ++k) {
    double* t = T + k * p;
    const double alpha = std::sqrt(dot(t, t, k, p));
    if (alpha == 0.0) continue;
    // v = t + sign(t_k) α e_k, so ‖v‖² = 2α(α + |t_k|): scaled once, without a second sum.
    double* v = H + k * p;
    const double scale = 1.0 / std::sqrt(2.0 * alpha * (alpha + std::abs(t[k])));
    for (int i = k; i < p; ++i) v[i] = t[i] * scale;
    v[k] = (t[k] >= 0.0 ? t[k] + alpha : t[k] - alpha) * scale;
    for (int j = k; j < q; ++j) {
      double* c = T + j * p;
      subtract(2.0 * dot(v, c, k, p), v, c, k, p);
    }
  }
}

// x ← Q x = H_0 ⋯ H_{q−1} x for each of the `count` columns x of X (size p, contiguous), or
// x ← Qᵀ x; H as householder() left it. Reflector by reflector, so that the columns' dot
// products, independent, overlap; each column's operations are those of one column alone.
template <int P, int Q>
void apply_reflectors(const double* H, double* X, int count, bool transpose, int p_run, int q_run) noexcept {
  const int p = P > 0 ? P : p_run, q = Q > 0 ? Q : q_run;
  for (int i = 0; i < q; ++i) {
    const int k = transpose ? i : q - 1 - i;  // Q x: the last reflector first; Qᵀ x: the first
    const double* v = H + k * p;
    for (int c = 0; c < count; ++c) {
      double* x = X + c * p;
      subtract(2.0 * dot(v, x, k, p), v, x, k, p);
    }
  }
}

// X = R⁻¹ (q × q, column-major, zero on entry) of the upper-triangular q × q top of R (leading
// dimension p) by back substitution; returns ‖R‖_F² (= ‖A‖_F² ≥ σ_1²).
template <int P, int Q>
double triangular_inverse(const double* R, double* X, int p_run, int q_run) noexcept {
  const int ld = P > 0 ? P : p_run, q = Q > 0 ? Q : q_run;
  double inverse_diagonal[6];  // independent divisions, off the substitution's dependency chain
  for (int i = 0; i < q; ++i) inverse_diagonal[i] = 1.0 / R[i + i * ld];
  for (int j = 0; j < q; ++j) {
    for (int i = j; i >= 0; --i) {
      double x = i == j ? 1.0 : 0.0;
      for (int k = i + 1; k <= j; ++k) x -= R[i + k * ld] * X[k + j * q];
      X[i + j * q] = x * inverse_diagonal[i];
    }
  }
  double r_norm2 = 0.0;
  for (int j = 0; j < q; ++j) r_norm2 += dot(R + j * ld, R + j * ld, 0, j + 1);
  return r_norm2;
}

// Whether σ_min ≥ 1 / ‖X‖_F, X = A⁻¹ or R⁻¹ (σ(R) = σ(A)), clears both rank rules with
// kCertifiedRankMargin to spare; a_norm2 = ‖A‖_F² ≥ σ_1².
bool clears_rank_rules(double inverse_norm, double a_norm2) noexcept {
  const double floor = std::max(kSingularValueMin, kRankRelativeTolerance * std::sqrt(a_norm2));
  return std::isfinite(inverse_norm) && inverse_norm > 0.0 && 1.0 / inverse_norm >= kCertifiedRankMargin * floor;
}

using Matrix6 = Eigen::Matrix<double, 6, 6>;

// X = A⁻¹ by Gauss–Jordan elimination with partial pivoting, at a fixed size so that every
// loop is unrolled; false (X unspecified) at a zero pivot. Its rounding, like R⁻¹'s, is a small
// multiple of κ ε relative (tolerances.hpp, kCertifiedRankMargin). The row operations on A run
// as column operations on t = Aᵀ, whose columns are contiguous; they turn the identity into Xᵀ.
bool inverse_by_elimination(const Matrix6& A, Matrix6& X) noexcept {
  Matrix6 t = A.transpose(), y = Matrix6::Identity();  // column i of t, y: row i of A, X
  for (int k = 0; k < 6; ++k) {
    int pivot = k;
    double largest = std::abs(t(k, k));
    for (int i = k + 1; i < 6; ++i) {
      if (std::abs(t(k, i)) > largest) {
        largest = std::abs(t(k, i));
        pivot = i;
      }
    }
    if (!(largest > 0.0)) return false;
    if (pivot != k) {
      t.col(pivot).swap(t.col(k));
      y.col(pivot).swap(y.col(k));
    }
    const double inverse_pivot = 1.0 / t(k, k);
    t.col(k) *= inverse_pivot;
    y.col(k) *= inverse_pivot;
    for (int i = 0; i < 6; ++i) {
      if (i == k) continue;
      const double factor = t(k, i);
      t.col(i) -= factor * t.col(k);
      y.col(i) -= factor * y.col(k);
    }
  }
  X = y.transpose();
  return true;
}

}  // namespace

// A 6 × 6 A: A⁻¹ into Rinv_, and whether 1 / ‖A⁻¹‖_F clears both rank rules.
template <int MaxCols>
bool SvdNullSpace<MaxCols>::certified_inverse(const Input& A) noexcept {
  const Matrix6 a = A;
  Matrix6 X;
  if (!inverse_by_elimination(a, X)) return false;
  Rinv_ = X;
  return clears_rank_rules(X.norm(), a.squaredNorm());
}

// Full rank and full authority, proven without the SVD: rank = authority = q; null(A) = span(Q2)
// (set by the caller for a non-square A), as the SVD would give it.
template <int MaxCols>
void SvdNullSpace<MaxCols>::set_certified(int q) noexcept {
  has_svd_ = false;
  rank_ = authority_ = q;
  sigma_.setConstant(q, std::numeric_limits<double>::quiet_NaN());  // not computed
  V_.resize(p_, p_);
  U_.resize(m_, m_);
}

// R⁻¹ of the upper-triangular q × q factor by back substitution, and whether 1 / ‖R⁻¹‖_F
// (≤ σ_min) clears both rank rules with kCertifiedRankMargin to spare.
template <int MaxCols>
bool SvdNullSpace<MaxCols>::certified_full_rank() noexcept {
  const int p = static_cast<int>(T_.rows()), q = wide_ ? m_ : p_;
  Rinv_.setZero(q, q);
  double r_norm2 = 0.0;
  with_sizes(p, q, [&](auto P, auto Q) {
    r_norm2 = triangular_inverse<decltype(P)::value, decltype(Q)::value>(T_.data(), Rinv_.data(), p, q);
  });
  return clears_rank_rules(Rinv_.norm(), r_norm2);
}

template <int MaxCols>
void SvdNullSpace<MaxCols>::compute(const Input& A, bool certify) noexcept {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  m_ = m;
  p_ = n;
  const bool wide = m <= n;  // QR of Aᵀ (n × m); else of A (m × n)
  wide_ = wide;
  const int p = wide ? n : m, q = wide ? m : n;
  // 6 × 6: certified by A⁻¹ or not at all (1 / ‖R⁻¹‖_F = 1 / ‖A⁻¹‖_F would decide the same).
  const bool square6 = m == 6 && n == 6;
  inverse_ = certify && square6 && certified_inverse(A);
  if (inverse_) {
    set_certified(q);
    return;
  }
  T_.resize(p, q);
  if (wide) T_ = A.transpose();
  else T_ = A;
  H_.setZero(p, q);
  with_sizes(p, q, [&](auto P, auto Q) {
    householder<decltype(P)::value, decltype(Q)::value>(T_.data(), H_.data(), p, q);
  });
  // Q = H_0 ⋯ H_{q−1} (p × p): only its last p − q columns (the null space) when certified.
  const bool certified = certify && !square6 && certified_full_rank();
  Q_.setZero(p, p);
  const int first = certified ? q : 0;
  for (int j = first; j < p; ++j) Q_(j, j) = 1.0;
  with_sizes(p, q, [&](auto P, auto Q) {
    // Columns first … p − 1 (none when q = p), contiguous: Q_ is p × p.
    apply_reflectors<decltype(P)::value, decltype(Q)::value>(H_.data(), Q_.data() + first * p, p - first, false, p, q);
  });
  if (certified) {  // only the null columns of V (wide) and of U (tall) are set
    set_certified(q);
    if (wide) V_.rightCols(n - q) = Q_.rightCols(n - q);
    else U_.rightCols(m - q) = Q_.rightCols(m - q);
    return;
  }
  has_svd_ = true;
  // wide: A = R1ᵀ Q1ᵀ, R1ᵀ = W Σ Zᵀ  →  U = W, V = [Q1 Z, Q2].
  // tall: A = Q1 R1,   R1  = W Σ Zᵀ  →  U = [Q1 W, Q2], V = Z.
  R_ = T_.topRows(q).template triangularView<Eigen::Upper>();
  if (wide) R_.transposeInPlace();
  small_.compute(R_, Eigen::ComputeFullU | Eigen::ComputeFullV);
  sigma_ = small_.singularValues();
  if (wide) {
    U_ = small_.matrixU();
    V_.resize(n, n);
    V_.leftCols(q).noalias() = Q_.leftCols(q) * small_.matrixV();
    V_.rightCols(n - q) = Q_.rightCols(n - q);
  } else {
    V_ = small_.matrixV();
    U_.resize(m, m);
    U_.leftCols(q).noalias() = Q_.leftCols(q) * small_.matrixU();
    U_.rightCols(m - q) = Q_.rightCols(m - q);
  }
  rank_ = numerical_rank(sigma_.data(), static_cast<int>(sigma_.size()));
  authority_ = authority_rank(sigma_.data(), static_cast<int>(sigma_.size()));
}

template <int MaxCols>
void SvdNullSpace<MaxCols>::solve_into(double* b, double* x) const noexcept {
  const Eigen::Map<const Values> rhs(b, m_);
  if (has_svd_) {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxCols, 1>> out(x, p_);
    for (int i = 0; i < authority_; ++i) out += (U_.col(i).dot(rhs) / sigma_[i]) * V_.col(i);
    return;
  }
  const int q = static_cast<int>(Rinv_.rows());
  const double* Ri = Rinv_.data();  // column-major; upper triangular but when inverse_
  if (inverse_) {  // A⁻¹ b, column by column
    for (int k = 0; k < q; ++k) subtract(-b[k], Ri + k * q, x, 0, q);
    return;
  }
  const int p = static_cast<int>(H_.rows());
  with_sizes(p, q, [&](auto P, auto Q) {
    constexpr int kP = decltype(P)::value, kQ = decltype(Q)::value;
    if (wide_) {  // A = R1ᵀ Q1ᵀ: A⁺ b = Q1 R1⁻ᵀ b = Q [R1⁻ᵀ b; 0]
      for (int i = 0; i < q; ++i) x[i] = dot(Ri + i * q, b, 0, i + 1);
      apply_reflectors<kP, kQ>(H_.data(), x, 1, false, p, q);
    } else {  // A = Q1 R1: A⁺ b = R1⁻¹ Q1ᵀ b, Q1ᵀ b the first q entries of Qᵀ b
      apply_reflectors<kP, kQ>(H_.data(), b, 1, true, p, q);
      for (int i = 0; i < q; ++i) {
        double s = 0.0;
        for (int k = i; k < q; ++k) s += Ri[i + k * q] * b[k];
        x[i] = s;
      }
    }
  });
}

template class SvdNullSpace<6>;
template class SvdNullSpace<kMaxJoints>;
template class SvdNullSpace<kMaxJoints + 1>;

}  // namespace pathsafe
