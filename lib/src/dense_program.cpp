#include "pathsafe/dense_program.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pathsafe/eq12.hpp"
#include "pathsafe/tolerances.hpp"

namespace pathsafe {

namespace {

/// Stores entries of `m` at or below kCoefficientRoundoff · scale as exactly 0.
template <class Derived>
void zero_roundoff(Eigen::MatrixBase<Derived>&& m, double scale) noexcept {
  const double floor = kCoefficientRoundoff * scale;
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (std::abs(m(i, j)) <= floor) m(i, j) = 0.0;
}

}  // namespace

void DenseProgram::reserve(int max_rows, int dof, int points) {
  const int nx = 1 + dof;
  A_.setZero(max_rows, nx);
  b_.setZero(max_rows);
  row_scale_.setZero(max_rows);
  cone_w_.setZero(max_rows);
  cone_pt_.setZero(max_rows);
  Aeq_.setZero(6, nx);
  beq_.setZero(6);
  lo_.setZero(nx);
  hi_.setZero(nx);
  P_.setZero(3 * (points + max_rows), nx);
  p_.setZero(3 * (points + max_rows));
  Q_.setZero(dof, nx);
  q0_.setZero(dof);
}

Status DenseProgram::build(const Problem& pb) noexcept {
  const Kinematics& kin = *pb.kin;
  const ConstraintSet& rows = *pb.rows;
  formulation_ = pb.formulation;
  n_ = kin.dof;
  points_ = kin.point_count();
  points_total_ = points_;
  rows_ = 0;
  eq_ = 0;
  cones_ = false;
  if (pb.formulation == Formulation::Exact) return Status::Unsupported;
  nx_ = pb.formulation == Formulation::Eq11 ? 1 + n_ : 1;
  if (rows.size() > A_.rows() || 3 * (points_ + rows.size()) > P_.rows() || nx_ > A_.cols()) return Status::InvalidInput;

  if (velocity_map(pb) != Status::Optimal) return Status::Singular;
  set_bounds(pb);
  add_rows(rows);
  return Status::Optimal;
}

// q̇ = Q x + q0 and, per chain point, P_k = J_{P_k} Q, p_k = J_{P_k} q0; eq11's A_eq, b_eq.
// Singular for eq12 with a singular or non-square J.
Status DenseProgram::velocity_map(const Problem& pb) noexcept {
  const Kinematics& kin = *pb.kin;
  auto Q = Q_.topLeftCorner(n_, nx_);
  auto q0 = q0_.head(n_);
  switch (pb.formulation) {
    case Formulation::Eq14:
      Q.col(0) = *pb.qdot_nom;
      q0.setZero();
      for (int k = 0; k < points_; ++k) {
        P_.block(3 * k, 0, 3, 1) = (*pb.v_nom)[k];
        p_.segment<3>(3 * k).setZero();
      }
      break;
    case Formulation::Eq12:
      if (eq12_line(*pb.J, *pb.xdot, *pb.feedback, u_, w_) != Status::Optimal) return Status::Singular;
      Q.col(0) = u_;
      q0 = w_;
      point_velocities(kin, u_, v_u_);
      point_velocities(kin, w_, v_w_);
      for (int k = 0; k < points_; ++k) {
        P_.block(3 * k, 0, 3, 1) = v_u_[k];
        p_.segment<3>(3 * k) = v_w_[k];
      }
      break;
    case Formulation::Eq11: {
      Q.setZero();
      Q.rightCols(n_).setIdentity();
      q0.setZero();
      for (int k = 0; k < points_; ++k) {
        point_jacobian(kin, k, kin.point[k], Jp_);
        P_.block(3 * k, 0, 3, 1).setZero();
        P_.block(3 * k, 1, 3, n_) = Jp_;
        zero_roundoff(P_.block(3 * k, 1, 3, n_), Jp_.cwiseAbs().maxCoeff());
        p_.segment<3>(3 * k).setZero();
      }
      eq_ = static_cast<int>(pb.J->rows());
      Aeq_.block(0, 0, eq_, 1) = -*pb.xdot;
      Aeq_.block(0, 1, eq_, n_) = *pb.J;
      eq_scale_ = pb.J->cwiseAbs().maxCoeff();
      zero_roundoff(Aeq_.block(0, 1, eq_, n_), eq_scale_);
      // x' too: x' = J q̇_nom carries the same rounding (a planar chain's z row: ~1e-18, which an
      // interior point reads as −1e-18 δ = 0, i.e. δ = 0).
      zero_roundoff(Aeq_.block(0, 0, eq_, 1), pb.xdot->cwiseAbs().maxCoeff());
      eq_scale_ = std::max(eq_scale_, pb.xdot->cwiseAbs().maxCoeff());
      beq_.head(eq_) = *pb.feedback;
      break;
    }
    case Formulation::Exact: break;
  }
  return Status::Optimal;
}

// Bounds: δ ∈ [0, 1]; q̇ within the declared speed limits (eq11 only), else free.
void DenseProgram::set_bounds(const Problem& pb) noexcept {
  lo_[0] = 0.0;
  hi_[0] = 1.0;
  if (pb.formulation == Formulation::Eq11) {
    for (int j = 0; j < n_; ++j) {
      const auto& limit = pb.robot->joints[static_cast<size_t>(j)].qdot_max;
      lo_[1 + j] = limit ? -*limit : -std::numeric_limits<double>::infinity();
      hi_[1 + j] = limit ? *limit : std::numeric_limits<double>::infinity();
    }
  }
}

// The safety rows A_k x + w_k ‖P_e x + p_e‖ ≤ b_k, with s_k for verifiable() and a velocity
// map for each link point between chain points that a norm term acts on.
void DenseProgram::add_rows(const ConstraintSet& rows) noexcept {
  rows_ = rows.size();
  for (int k = 0; k < rows_; ++k) {
    const ConstraintRow& row = rows[k];
    const int a = row.link - 1, b = row.link;
    A_.row(k).head(nx_) = row.braking_time * (row.g_a.transpose() * P(a) + row.g_b.transpose() * P(b));
    b_[k] = row.f - row.braking_time * (row.g_a.dot(p(a)) + row.g_b.dot(p(b)));
    // s_k: t_b (‖g_a‖ ‖P_a‖ + ‖g_b‖ ‖P_b‖) (max-norms), the size of the products summed.
    const double g_a = row.g_a.cwiseAbs().maxCoeff(), g_b = row.g_b.cwiseAbs().maxCoeff();
    double scale = g_a * P(a).cwiseAbs().maxCoeff() + g_b * P(b).cwiseAbs().maxCoeff();
    int e = row.cone_s == 0.0 ? a : b;
    if (row.has_cone() && row.cone_s != 0.0 && row.cone_s != 1.0) {  // a link point between a and b
      e = points_total_++;
      P_.block(3 * e, 0, 3, nx_) = (1.0 - row.cone_s) * P(a) + row.cone_s * P(b);
      p_.segment<3>(3 * e) = (1.0 - row.cone_s) * p(a) + row.cone_s * p(b);
    }
    if (row.has_cone()) scale += row.cone_weight * P(e).cwiseAbs().maxCoeff();
    row_scale_[k] = 3.0 * row.braking_time * scale;
    if (formulation_ == Formulation::Eq11) zero_roundoff(A_.row(k).segment(1, n_), row_scale_[k]);
    cone_w_[k] = row.cone_weight;
    cone_pt_[k] = e;
    cones_ = cones_ || row.has_cone();
  }
}

double DenseProgram::row_excess(int k, const Eigen::Ref<const Vector>& x) const noexcept {
  double lhs = A_.row(k).head(nx_).dot(x);
  if (cone_w_[k] > 0.0) lhs += cone_w_[k] * (P(cone_pt_[k]) * x + p(cone_pt_[k])).norm();
  return lhs - b_[k];
}

bool DenseProgram::inert(int j) const noexcept {
  if (!A().col(j).isZero(0.0) || (eq_ > 0 && !A_eq().col(j).isZero(0.0))) return false;
  for (int e = 0; e < points_; ++e)
    if (!P(e).col(j).isZero(0.0)) return false;
  return true;
}

bool DenseProgram::verifiable(const Eigen::Ref<const Vector>& x, double row_tolerance,
                              double equality_tolerance) const noexcept {
  const double size = x.head(nx_).lpNorm<1>();
  if (!std::isfinite(size)) return false;
  for (int k = 0; k < rows_; ++k)
    if (!(kCoefficientRoundoff * (row_scale_[k] * size + std::abs(b_[k])) <= row_tolerance)) return false;
  if (eq_ > 0) {
    const double target = (b_eq() - A_eq().col(0) * x[0]).norm();
    if (!(kCoefficientRoundoff * (eq_scale_ * size + b_eq().lpNorm<Eigen::Infinity>()) <=
          equality_tolerance * (1.0 + target)))
      return false;
  }
  return true;
}

void DenseProgram::joint_velocity(const Eigen::Ref<const Vector>& x, JointVector& qdot) const noexcept {
  qdot = Q_.topLeftCorner(n_, nx_) * x + q0_.head(n_);
}

}  // namespace pathsafe
