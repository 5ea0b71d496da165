#include "equality_presolve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pathsafe::ipopt_detail {

void EqualityPresolve::reserve(int max_eq, int max_nx) {
  A.setZero(std::max(max_eq, 0), max_nx);
  b.setZero(std::max(max_eq, 0));
  x_unique.setZero(max_nx);
}

EqualityPresolve::Outcome EqualityPresolve::run(const DenseProgram& program, double tolerance) {
  const int m = program.equalities(), nx = program.variables();
  if (A.rows() < m || A.cols() < nx) reserve(std::max<int>(m, A.rows()), std::max<int>(nx, A.cols()));
  Aeq_ = program.A_eq();
  beq_ = program.b_eq();
  svd_.compute(Aeq_);  // the one rank rule (null_space.hpp)
  const auto& sigma = svd_.singularValues();
  rank = svd_.rank();
  rows = 0;
  sigma_min = rank > 0 ? sigma[rank - 1] : 0.0;

  const auto& U = svd_.matrixU();
  const auto& V = svd_.matrixV();
  const auto U_r = U.leftCols(rank);
  const auto U_perp = U.rightCols(m - rank);
  double rho2 = 0.0;  // ‖U_⊥ᵀ b_eq‖, column by column (the product form trips GCC's -Wmaybe-uninitialized)
  for (int i = rank; i < m; ++i) rho2 += U.col(i).dot(beq_) * U.col(i).dot(beq_);
  rho = std::sqrt(rho2);
  dropped = (U_perp.transpose() * Aeq_).norm();
  const auto lo = program.lower(), hi = program.upper();
  double x2 = 0.0;
  for (int j = 0; j < nx; ++j) {
    const double bound = std::max(std::abs(lo[j]), std::abs(hi[j]));
    x2 += bound * bound;
  }
  x_bound = std::sqrt(x2);  // inf when a joint has no speed limit

  if (rho > tolerance) {
    // ‖A_eq x − b_eq‖ ≥ ρ − s ‖x‖ ≥ ρ − s X for every x of the box.
    // A dropped part at the rounding of A_eq's own entries (the left null space of a 6 × 5
    // A_eq, say) is 0 for the program as computed, and needs no bound on q̇.
    const bool rounding = dropped <= kEqualityRoundoff * std::numeric_limits<double>::epsilon() * Aeq_.norm();
    const double slack = rounding ? 0.0 : dropped * x_bound;
    return rho - slack > tolerance ? Outcome::Inconsistent : Outcome::Undecided;
  }
  if (rank == m || m < nx) {
    // Independent already, or few enough for Ipopt, which copes with consistent dependent rows
    // (a singular wrist): the rows as they are, so that its answers stay what they were.
    A.topLeftCorner(m, nx) = Aeq_;
    b.head(m) = beq_;
    rows = m;
  } else {  // Σ_r V_rᵀ x = U_rᵀ b_eq: independent, and as well conditioned as A_eq's kept part
    A.topLeftCorner(rank, nx) = sigma.head(rank).asDiagonal() * V.leftCols(rank).transpose();
    b.head(rank) = U_r.transpose() * beq_;
    rows = rank;
  }
  if (rank < nx) return Outcome::Reduced;
  x_unique.head(nx) = V * (sigma.head(rank).cwiseInverse().asDiagonal() * (U_r.transpose() * beq_));
  return Outcome::Determined;
}

}  // namespace pathsafe::ipopt_detail
