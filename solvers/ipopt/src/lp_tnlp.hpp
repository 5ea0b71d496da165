#pragma once
// The LP formulations (eq14, eq12, eq11) as an Ipopt TNLP over a DenseProgram
// (dense_program.hpp). Private to the backend: Ipopt types stay out of the public header.
//
//   min −x_0 + (μ/2) Σ_{j ≥ 1} x_j²  s.t.  g_i(x) ≤ c_i (safety rows),  A_eq x = b_eq,  lo ≤ x ≤ hi,
//   g_i(x) = a_iᵀ x + w_i (√(‖y_i‖² + ε_i²) − ε_i),  y_i = P_e x + p_e   (smoothed rows only).
//
// Presolve, row by row of the program (A_k x + w_k ‖P_e x + p_e‖ ≤ b_k):
//   - a norm term of a one-variable program with p_e = 0 is w_k ‖P_e‖ δ for δ ≥ 0: folded into
//     a_i; one with P_e = 0 is the constant w_k ‖p_e‖: moved into c_i;
//   - coefficients |a_ij| ≤ kZeroRowCoefficient are 0 (the one-variable rule of conventions.md;
//     for eq11 it removes the rounding noise of rows that vanish identically, e.g. the s = 1 row
//     of a rigid link touching a point at its end, ~1e-18);
//   - a row left with no coefficient and no norm term is dropped when c_i ≥ 0 (vacuous) and
//     makes the program infeasible when c_i < 0 (conventions.md).
// Ipopt then runs with bound_relax_factor = 0, so such noise can no longer cut the feasible set.
//
// μ (eq11 only, on q̇) picks the least-norm q̇ among the optimal ones: without speed limits a
// redundant or singular J leaves q̇ directions that no row or equality sees (e.g. q̇_6 of a
// position task with the TCP on axis 6), along which Ipopt would otherwise drift without bound.
// For an LP a small enough quadratic term does not move the optimal vertex; at μ = 1e-8 the
// objective's δ-slope changes by μ q̇ᵀ ∂q̇/∂δ ~ 1e-7 ≪ 1.

#include <vector>

#include <Eigen/Core>

#include "dense_tnlp.hpp"
#include "pathsafe/dense_program.hpp"

namespace pathsafe::ipopt_detail {

/// Largest amount [m²] by which the smoothed norm term may fall short of w_k ‖y‖.
inline constexpr double kNormSmoothingError = 1e-10;
/// Weight μ of the least-norm regulariser on q̇ (eq11) [1 / (rad/s)²].
inline constexpr double kVelocityRegularisation = 1e-8;

class LpTnlp final : public DenseTnlp {
 public:
  /// Storage for up to `max_rows` rows of a program with `max_nx` variables.
  void reserve(int max_rows, int max_nx);

  /// Presolves the program's rows (the program must outlive the solve) and takes the initial
  /// point. The task equality is passed as its `eq` independent rows A_eq x = b_eq (the top rows
  /// of the given matrices, which must outlive the solve too; see equality_presolve.hpp).
  void set_program(const DenseProgram& program, const Eigen::VectorXd& x_start, const Eigen::MatrixXd& A_eq,
                   const Eigen::VectorXd& b_eq, int eq);

  /// A row reduced to 0 ≤ c with c < 0: no x satisfies the program (conventions.md).
  bool trivially_infeasible() const noexcept { return trivially_infeasible_; }
  bool has_smoothed_rows() const noexcept { return smoothed_rows_ > 0; }
  /// True when the Hessian has entries (smoothed rows or the q̇ regulariser).
  bool has_hessian() const noexcept { return smoothed_rows_ > 0 || nx_ > 1; }
  /// Rows passed to Ipopt after the presolve.
  int kept_rows() const noexcept { return rows_; }
  /// The solution that finalize_solution received (valid after OptimizeTNLP).
  const Eigen::VectorXd& x() const noexcept { return x_; }
 private:
  Size size() const noexcept override { return {nx_, rows_ + eq_, has_hessian()}; }
  void bounds(Number* x_l, Number* x_u, Number* g_l, Number* g_u) const noexcept override;
  void start(Number* x) const noexcept override;
  bool objective(const Number* x, Number& f) const noexcept override;
  bool gradient(const Number* x, Number* grad) const noexcept override;
  bool rows(const Number* x, Number* g) const noexcept override;
  bool jacobian(const Number* x, Number* values) const noexcept override;
  bool hessian(const Number* x, Number obj_factor, const Number* lambda, Number* values) noexcept override;
  void take(const Number* x) noexcept override;

  // y_i = P_e x + p_e of kept row i.
  Eigen::Vector3d cone_vector(int i, const Number* x) const noexcept;

  const DenseProgram* program_ = nullptr;
  const Eigen::MatrixXd* A_eq_ = nullptr;  // independent equality rows (top eq_ rows)
  const Eigen::VectorXd* b_eq_ = nullptr;
  int nx_ = 0, rows_ = 0, eq_ = 0, smoothed_rows_ = 0;
  bool trivially_infeasible_ = false;
  Eigen::MatrixXd a_;            // kept rows' linear coefficients (max_rows × max_nx)
  std::vector<double> c_;        // kept rows' right-hand sides
  std::vector<double> w_, eps_;  // norm weight and smoothing of smoothed rows (0 otherwise)
  std::vector<int> point_;       // chain point of smoothed rows
  Eigen::VectorXd x_start_, x_;
  Eigen::MatrixXd hess_;         // nx × nx workspace
};

}  // namespace pathsafe::ipopt_detail
