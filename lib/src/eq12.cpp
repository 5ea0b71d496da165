#include "pathsafe/eq12.hpp"

#include "pathsafe/null_space.hpp"
#include "pathsafe/tolerances.hpp"

namespace pathsafe {

Status eq12_line(const TaskJacobian& J, const TaskVector& xdot, const TaskVector& feedback, JointVector& u,
                 JointVector& w) noexcept {
  if (J.rows() != J.cols()) return Status::Singular;
  SquareTaskFactor factor;  // SVD only when σ_min is near kSingularValueMin (null_space.hpp)
  factor.compute(J, true);
  if (factor.authority() < J.cols()) return Status::Singular;
  factor.solve(xdot, u);
  factor.solve(feedback, w);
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

bool solve_eq12_on_line(const Problem& problem, OneVariableLp::Result& result, JointVector& qdot) noexcept {
  if (problem.line_rows.data == nullptr || problem.line_u == nullptr || problem.line_w == nullptr) return false;
  result = solve_line(problem.line_rows);
  if (result.status == Status::Optimal) qdot = result.delta * *problem.line_u + *problem.line_w;
  return true;
}

}  // namespace pathsafe
