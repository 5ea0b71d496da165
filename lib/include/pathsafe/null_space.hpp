#pragma once
// Eq. (11c) eliminated: the task equality J q̇ = δ x' + K ε through a full SVD
//   A = U Σ Vᵀ,   rank r = #{σ_i > kRankRelativeTolerance σ_1},   null(A) = span(V_{r+1..p}),
// of A = J (native) or A = A_eq = [−x'  J] (NLopt, Ipopt). One factorisation and one rank rule
// for every backend; native also splits off the directions without task authority
// (σ_i < kSingularValueMin), its documented policy. Fixed-maximum storage, no allocation in
// compute(): it runs in the 4 ms cycle.
// Why a certified mode: the Householder QR alone gives A's triangular factor R, and
// σ_min(A) = σ_min(R) ≥ 1 / ‖R⁻¹‖_F. When that bound clears both rank rules, the rank is full
// and the SVD's answer is known without it (null(A) = Q's last columns either way); the Jacobi
// SVD then runs only near the thresholds. A 6 × 6 A (a 6-joint pose task) is certified the same
// way from A⁻¹ by Gauss–Jordan elimination, cheaper than the QR at this size. Details:
// docs/solvers.md.

#include <Eigen/Core>
#include <Eigen/SVD>

#include "pathsafe/types.hpp"

namespace pathsafe {

/// The rank of a matrix from its singular values in decreasing order: those above
/// kRankRelativeTolerance × the largest (the rank rule of tolerances.hpp).
int numerical_rank(const double* sigma, int count) noexcept;
/// How many of them (decreasing) are at least kSingularValueMin: the directions with task
/// authority.
int authority_rank(const double* sigma, int count) noexcept;

/// Full SVD of an m × p matrix, m ≤ 6, p ≤ MaxCols, with its numerical rank.
/// Householder QR of the tall one of A and Aᵀ, then a Jacobi SVD of the square triangular
/// factor (≤ 6 × 6): Eigen's JacobiSVD with a QR preconditioner, without its blocked
/// Householder code (no allocation).
template <int MaxCols>
class SvdNullSpace {
 public:
  using Input = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, MaxCols>;
  using Square6 = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using SquareP = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxCols, MaxCols>;
  using Values = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;

  /// Factors A and decides its rank. noexcept, no allocation. With `certify`, the SVD of R is
  /// skipped when 1 / ‖R⁻¹‖_F (6 × 6: 1 / ‖A⁻¹‖_F) proves full rank and full authority
  /// (has_svd() is then false).
  void compute(const Input& A, bool certify = false) noexcept;

  /// Whether U, Σ and V were computed; false when full rank was certified without them.
  bool has_svd() const noexcept { return has_svd_; }
  /// x = Σ_{σ_i ≥ kSingularValueMin} V_i U_iᵀ b / σ_i: A⁺ b over the directions with task
  /// authority (with full authority, A⁺ b). Valid in both modes.
  template <class Rhs, class Out>
  void solve(const Rhs& b, Out& x) const noexcept;

  int rows() const noexcept { return m_; }
  int cols() const noexcept { return p_; }
  /// Singular values above kRankRelativeTolerance × the largest (numerical_rank).
  int rank() const noexcept { return rank_; }
  /// Singular values of at least kSingularValueMin (authority_rank); ≤ rank() for A = O(1).
  int authority() const noexcept { return authority_; }
  /// min(m, p) singular values, decreasing (has_svd() only).
  const Values& singularValues() const noexcept { return sigma_; }
  /// U and V; without has_svd() only their columns from rank() on (the null spaces of Aᵀ and A).
  const Square6& matrixU() const noexcept { return U_; }
  const SquareP& matrixV() const noexcept { return V_; }
  /// Orthonormal basis of null(A) (the last p − rank columns of V).
  auto null_basis() const noexcept { return V_.rightCols(p_ - rank_); }

 private:
  bool certified_full_rank() noexcept;
  bool certified_inverse(const Input& A) noexcept;
  void set_certified(int q) noexcept;
  /// solve() into x (p_ entries, zero), b of m_ entries: contiguous, so that it runs in the .cpp
  /// at the compile-time sizes of the common tasks.
  void solve_into(double* b, double* x) const noexcept;

  int m_ = 0, p_ = 0, rank_ = 0, authority_ = 0;
  bool has_svd_ = false, wide_ = true, inverse_ = false;
  Square6 Rinv_;  ///< certified: R⁻¹ (upper triangular, q × q), or A⁻¹ itself when inverse_
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxCols, 6> T_, H_;
  SquareP Q_, V_;
  Square6 R_, U_;
  Values sigma_;
  Eigen::JacobiSVD<Square6, Eigen::NoQRPreconditioner> small_;
};


template <int MaxCols>
template <class Rhs, class Out>
void SvdNullSpace<MaxCols>::solve(const Rhs& b, Out& x) const noexcept {
  Values t = b;
  x.setZero(p_);
  solve_into(t.data(), x.data());
}

/// Of J (m × n): native's eq. 11.
using TaskNullSpace = SvdNullSpace<kMaxJoints>;
/// Of a square J (eq. 12's J⁻¹).
using SquareTaskFactor = SvdNullSpace<6>;
/// Of A_eq = [−x'  J] (m × (1 + n)): the dense program's eq. 11 (NLopt, Ipopt).
using EqualityNullSpace = SvdNullSpace<kMaxJoints + 1>;

extern template class SvdNullSpace<6>;
extern template class SvdNullSpace<kMaxJoints>;
extern template class SvdNullSpace<kMaxJoints + 1>;

}  // namespace pathsafe
