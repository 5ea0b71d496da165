#include "pathsafe/null_space.hpp"

#include <algorithm>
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

template <int MaxCols>
void SvdNullSpace<MaxCols>::compute(const Input& A) noexcept {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  m_ = m;
  p_ = n;
  const bool wide = m <= n;  // QR of Aᵀ (n × m); else of A (m × n)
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
  // Q = H_0 ⋯ H_{q−1} (p × p), applied to the identity from the last reflector back.
  Q_.setIdentity(p, p);
  for (int k = q - 1; k >= 0; --k) {
    const auto v = H_.col(k).tail(p - k);
    if (v.squaredNorm() == 0.0) continue;
    for (int j = 0; j < p; ++j) Q_.col(j).tail(p - k) -= 2.0 * v.dot(Q_.col(j).tail(p - k)) * v;
  }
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

template class SvdNullSpace<kMaxJoints>;
template class SvdNullSpace<kMaxJoints + 1>;

}  // namespace pathsafe
