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

// R⁻¹ of the upper-triangular q × q factor by back substitution, and whether 1 / ‖R⁻¹‖_F
// (≤ σ_min) clears both rank rules with kCertifiedRankMargin to spare.
template <int MaxCols>
bool SvdNullSpace<MaxCols>::certified_full_rank() noexcept {
  const int q = wide_ ? m_ : p_;
  const auto R = T_.topRows(q);
  Rinv_.setZero(q, q);
  for (int j = 0; j < q; ++j) {
    for (int i = j; i >= 0; --i) {
      double x = i == j ? 1.0 : 0.0;
      for (int k = i + 1; k <= j; ++k) x -= R(i, k) * Rinv_(k, j);
      Rinv_(i, j) = x / R(i, i);
    }
  }
  double r_norm2 = 0.0;  // ‖R‖_F = ‖A‖_F ≥ σ_1
  for (int j = 0; j < q; ++j) r_norm2 += R.col(j).head(j + 1).squaredNorm();
  const double inverse_norm = Rinv_.norm();
  const double floor = std::max(kSingularValueMin, kRankRelativeTolerance * std::sqrt(r_norm2));
  return std::isfinite(inverse_norm) && inverse_norm > 0.0 && 1.0 / inverse_norm >= kCertifiedRankMargin * floor;
}

template <int MaxCols>
void SvdNullSpace<MaxCols>::compute(const Input& A, bool certify) noexcept {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  m_ = m;
  p_ = n;
  const bool wide = m <= n;  // QR of Aᵀ (n × m); else of A (m × n)
  wide_ = wide;
  const int p = wide ? n : m, q = wide ? m : n;
  T_.resize(p, q);
  if (wide) T_ = A.transpose();
  else T_ = A;
  H_.setZero(p, q);
  for (int k = 0; k < q; ++k) {
    const double alpha = T_.col(k).tail(p - k).norm();
    if (alpha == 0.0) continue;
    auto v = H_.col(k).tail(p - k);
    v = T_.col(k).tail(p - k);
    v[0] += v[0] >= 0.0 ? alpha : -alpha;
    v /= v.norm();
    for (int j = k; j < q; ++j) T_.col(j).tail(p - k) -= 2.0 * v.dot(T_.col(j).tail(p - k)) * v;
  }
  // Q = H_0 ⋯ H_{q−1} (p × p): only its last p − q columns (the null space) when certified.
  const bool certified = certify && certified_full_rank();
  Q_.setZero(p, p);
  for (int j = certified ? q : 0; j < p; ++j) {
    Q_(j, j) = 1.0;
    auto column = Q_.col(j);
    apply_q(column);
  }
  if (certified) {  // rank = authority = q; null(A) = span(Q2) as below
    has_svd_ = false;
    rank_ = authority_ = q;
    sigma_.setConstant(q, std::numeric_limits<double>::quiet_NaN());  // not computed
    // Only the null columns of V (wide) and of U (tall) are set, as the SVD would set them.
    V_.resize(n, n);
    U_.resize(m, m);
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

template class SvdNullSpace<6>;
template class SvdNullSpace<kMaxJoints>;
template class SvdNullSpace<kMaxJoints + 1>;

}  // namespace pathsafe
