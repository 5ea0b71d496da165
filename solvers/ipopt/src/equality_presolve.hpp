#pragma once
// Equality presolve of the eq11 task equality (eq. 11c) before Ipopt sees it. Private to the
// backend. Ipopt refuses more independent equalities than variables ("not enough degrees of
// freedom": a 6-D pose task on a 4-joint chain gives 6 rows in x = [δ; q̇] ∈ R⁵), so the rows
// are reduced to an independent set first, through the SVD A_eq = U Σ Vᵀ (at most 6 × 8):
//
//   independent rows (r = numerical rank):   Σ_r V_rᵀ x = U_rᵀ b_eq
// (A_eq itself when it is independent or has fewer rows than variables: Ipopt copes with
// consistent dependent rows then, and its answers stay what they were)
//   dependent part:                          U_⊥ᵀ A_eq x = U_⊥ᵀ b_eq,   ‖U_⊥ᵀ A_eq‖ = s (≈ 0)
//
// Consistency is decided with a proof, not a threshold on a guess: for every x,
//   ‖A_eq x − b_eq‖ ≥ ‖U_⊥ᵀ b_eq‖ − s ‖x‖ = ρ − s ‖x‖,
// and over the box lo ≤ x ≤ hi (δ ∈ [0, 1], |q̇| ≤ q̇_max) ‖x‖ ≤ X. When ρ − s X exceeds the
// tolerance the backend accepts on the equality, no x of the box satisfies it: Infeasible.
// s at the rounding of the SVD (kEqualityRoundoff) counts as 0, so that no speed limit is needed
// when the dependent rows are exactly dependent (more task rows than variables).
// With r = dim x the equality fixes x (x* = V Σ⁻¹ Uᵀ b_eq), and every x with residual ≤ τ lies
// within (τ + ‖A_eq x* − b_eq‖) / σ_min of x*, which is what the backend's check of x* uses.

#include <Eigen/Core>

#include "pathsafe/dense_program.hpp"
#include "pathsafe/null_space.hpp"

namespace pathsafe::ipopt_detail {

/// ‖U_⊥ᵀ A_eq‖ at most this many ε ‖A_eq‖ is the rounding of the decomposition: U_⊥ spans the
/// exact left null space of the computed A_eq, and ρ alone bounds the residual (no ‖x‖ term).
inline constexpr double kEqualityRoundoff = 64.0;

struct EqualityPresolve {
  enum class Outcome {
    Reduced,       // rank < dim x: `rows` rows in A / b, for Ipopt
    Determined,    // rank = dim x: x is x_unique (to be checked like any answer)
    Inconsistent,  // proven: no x of the box satisfies the equality within `tolerance`
    Undecided,     // inconsistent beyond the tolerance at most outside a bounded box: no proof
  };

  /// Storage for up to `max_eq` rows in `max_nx` variables (sizes are ≤ 6 × 8).
  void reserve(int max_eq, int max_nx);

  /// Reduces program.A_eq() x = program.b_eq(); `tolerance` is the residual ‖A_eq x − b_eq‖
  /// the backend accepts [same unit as b_eq].
  Outcome run(const DenseProgram& program, double tolerance);

  int rank = 0;              // numerical rank of A_eq
  int rows = 0;              // rows of A / b for Ipopt: A_eq itself when it has fewer rows than
                             // variables or is independent, else the rank independent rows
  Eigen::MatrixXd A;         // rows × nx (top rows)
  Eigen::VectorXd b;         // rows
  Eigen::VectorXd x_unique;  // Determined: the least-squares x
  double rho = 0.0;          // ‖U_⊥ᵀ b_eq‖
  double dropped = 0.0;      // s = ‖U_⊥ᵀ A_eq‖ (Frobenius, ≥ the operator norm)
  double x_bound = 0.0;      // X = ‖max(|lo|, |hi|)‖ (inf without speed limits)
  double sigma_min = 0.0;    // smallest kept singular value

 private:
  EqualityNullSpace::Input Aeq_;
  Eigen::VectorXd beq_;
  EqualityNullSpace svd_;
};

}  // namespace pathsafe::ipopt_detail
