#include "pathsafe/eq12.hpp"

#include <Eigen/SVD>

#include "pathsafe/tolerances.hpp"

namespace pathsafe {

Status eq12_line(const TaskJacobian& J, const TaskVector& xdot, const TaskVector& feedback, JointVector& u,
                 JointVector& w) noexcept {
  if (J.rows() != J.cols()) return Status::Singular;
  using Square = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  const Square A = J;
  // J is square here: no QR preconditioner is needed (and GCC's -O2 flow analysis warns on
  // the unused one's fixed-size storage).
  const Eigen::JacobiSVD<Square, Eigen::NoQRPreconditioner> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& sigma = svd.singularValues();
  if (!(sigma.minCoeff() >= kSingularValueMin)) return Status::Singular;
  u = svd.solve(xdot);
  w = svd.solve(feedback);
  return Status::Optimal;
}

OneVariableLp::Result solve_eq12(const ConstraintSet& rows, const PointVelocities& v_u,
                                 const PointVelocities& v_w) noexcept {
  OneVariableLp lp;
  for (int k = 0; k < rows.size(); ++k) {
    const ConstraintRow& row = rows[k];
    const Vector3 &ua = v_u[row.link - 1], &ub = v_u[row.link];
    const Vector3 &wa = v_w[row.link - 1], &wb = v_w[row.link];
    const double alpha = row.linear(ua, ub);
    const double beta = row.linear(wa, wb) - row.f;
    if (!row.has_cone()) {
      lp.add(alpha, -beta, k);
    } else {
      lp.add(convex_row_interval(alpha, beta, row.cone_weight, row.cone_velocity(ua, ub), row.cone_velocity(wa, wb)), k);
    }
  }
  return lp.solve();
}

}  // namespace pathsafe
