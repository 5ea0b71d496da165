#pragma once
// Every LP formulation as one dense program over decision variables x, with x_0 = δ:
//   max x_0  s.t.  A_k x + w_k ‖P_{e(k)} x + p_{e(k)}‖ ≤ b_k   (safety rows, eqs. 8–9; w_k = 0
//                                                                 except `sound` rows)
//                  A_eq x = b_eq                                (eq. 11c)
//                  lo ≤ x ≤ hi                                  (eq. 11d, |q̇| ≤ q̇_max)
// with the joint velocity affine in x, q̇ = Q x + q0:
//   eq14: x = [δ],       Q = q̇_nom,   q0 = 0
//   eq12: x = [δ],       Q = J⁻¹ x',  q0 = J⁻¹ K ε       (J square, non-singular)
//   eq11: x = [δ; q̇],   Q = [0 I],   q0 = 0,  A_eq = [−x'  J],  b_eq = K ε
// A_k = t_b (g_aᵀ P_a + g_bᵀ P_b), b_k = f_k − t_b (g_aᵀ p_a + g_bᵀ p_b), where
// P_k = J_{P_k} Q and p_k = J_{P_k} q0 for every chain point k. This is what the LP backends
// (GLPK, Ipopt, NLopt) read; storage is reserved once, builds allocate nothing.
//
// In eq11's J, x' and point Jacobians, an entry within
// kCoefficientRoundoff of the size of the terms it was computed from is rounding, not motion
// (a wrist joint's column in a position task whose tool point lies on its axis is ~1e-17), and
// is stored as exactly 0: a simplex would otherwise pivot on it and return q̇ ~ 1e17 rad/s.

#include <Eigen/Core>

#include "pathsafe/solver.hpp"

namespace pathsafe {

class DenseProgram {
 public:
  using Matrix = Eigen::MatrixXd;
  using Vector = Eigen::VectorXd;

  /// Reserves storage for `max_rows` safety rows of a robot with `dof` joints and `points`
  /// chain points (and a link point per row for the norm terms).
  void reserve(int max_rows, int dof, int points);

  /// Builds the program of problem.formulation. Returns Singular (eq12 with a non-square or
  /// singular J), Unsupported (exact), InvalidInput (capacity exceeded) or Optimal (built).
  Status build(const Problem& problem) noexcept;

  Formulation formulation() const noexcept { return formulation_; }
  int variables() const noexcept { return nx_; }
  int rows() const noexcept { return rows_; }
  int equalities() const noexcept { return eq_; }
  int dof() const noexcept { return n_; }
  bool has_cones() const noexcept { return cones_; }

  Eigen::Block<const Matrix> A() const noexcept { return A_.topLeftCorner(rows_, nx_); }
  Eigen::VectorBlock<const Vector> b() const noexcept { return b_.head(rows_); }
  Eigen::Block<const Matrix> A_eq() const noexcept { return Aeq_.topLeftCorner(eq_, nx_); }
  Eigen::VectorBlock<const Vector> b_eq() const noexcept { return beq_.head(eq_); }
  Eigen::VectorBlock<const Vector> lower() const noexcept { return lo_.head(nx_); }
  Eigen::VectorBlock<const Vector> upper() const noexcept { return hi_.head(nx_); }

  /// Norm-term weight w_k of row k (0 for linear rows) and its point.
  double cone_weight(int k) const noexcept { return cone_w_[k]; }
  int cone_point(int k) const noexcept { return cone_pt_[k]; }
  /// Points with a velocity map: the chain's, then one per row whose norm term acts on a link
  /// point between two chain points (ConstraintRow::cone_s ∉ {0, 1}).
  int points() const noexcept { return points_total_; }
  /// P_k (3 × nx) and p_k of point k: its velocity is P_k x + p_k.
  Eigen::Block<const Matrix> P(int point) const noexcept { return P_.block(3 * point, 0, 3, nx_); }
  Eigen::VectorBlock<const Vector, 3> p(int point) const noexcept { return p_.segment<3>(3 * point); }

  /// Left-hand side of row k minus b_k at x (≤ 0 when the row holds) [m²].
  double row_excess(int k, const Eigen::Ref<const Vector>& x) const noexcept;
  /// Whether variable j enters no row, no equality and no point velocity (all its stored
  /// coefficients are 0, e.g. a joint whose motion is rounding-sized only): it can be fixed at 0.
  bool inert(int j) const noexcept;
  /// q̇ = Q x + q0.
  void joint_velocity(const Eigen::Ref<const Vector>& x, JointVector& qdot) const noexcept;

  /// Whether an answer x can be checked at all in double precision: the error bound
  /// kCoefficientRoundoff (s_k ‖x‖₁ + |b_k|) of every row's evaluation (s_k: the size of the
  /// terms row k was computed from, which also bounds what the zeroed entries could add) is
  /// within `row_tolerance` [m²], and that of the task equality within `equality_tolerance`
  /// (1 + ‖δ x' + K ε‖). An answer that fails this is too large to verify: a stop, never δ.
  bool verifiable(const Eigen::Ref<const Vector>& x, double row_tolerance, double equality_tolerance) const noexcept;

 private:
  Status velocity_map(const Problem& problem) noexcept;
  void set_bounds(const Problem& problem) noexcept;
  void add_rows(const ConstraintSet& rows) noexcept;

  Formulation formulation_ = Formulation::Eq14;
  int n_ = 0, nx_ = 0, rows_ = 0, eq_ = 0, points_ = 0, points_total_ = 0;
  bool cones_ = false;
  Matrix A_, Aeq_, P_, Q_;
  Vector b_, beq_, lo_, hi_, p_, q0_;
  Vector row_scale_;  // s_k of verifiable()
  double eq_scale_ = 0.0;
  Eigen::VectorXd cone_w_;
  Eigen::VectorXi cone_pt_;
  PointJacobian Jp_;
  JointVector u_, w_;
  PointVelocities v_u_{}, v_w_{};
};

}  // namespace pathsafe
