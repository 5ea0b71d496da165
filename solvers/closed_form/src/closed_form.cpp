#include "pathsafe/solvers/closed_form.hpp"

#include "pathsafe/eq12.hpp"
#include "pathsafe/eq14.hpp"

namespace pathsafe {

bool ClosedFormSolver::supports(Formulation f, CapsuleRule) const noexcept {
  return f == Formulation::Eq14 || f == Formulation::Eq12;
}

void ClosedFormSolver::solve(const Problem& problem, Solution& out) noexcept {
  const int n = problem.robot->dof();
  OneVariableLp::Result r;
  if (problem.formulation == Formulation::Eq14) {
    r = solve_eq14(problem);
    if (r.status == Status::Optimal) out.qdot = r.delta * *problem.qdot_nom;
  } else if (problem.formulation == Formulation::Eq12) {
    if (!solve_eq12_on_line(problem, r, out.qdot)) {  // else: from the caller's line
      if (eq12_line(*problem.J, *problem.xdot, *problem.feedback, u_, w_) != Status::Optimal) {
        out.status = Status::Singular;
        out.delta = 0.0;
        out.qdot.setZero(n);
        out.reason = "J is not square or is singular (smallest singular value below 1e-6)";
        return;
      }
      point_velocities(*problem.kin, u_, v_u_);
      point_velocities(*problem.kin, w_, v_w_);
      r = solve_eq12(*problem.rows, v_u_, v_w_);
      if (r.status == Status::Optimal) out.qdot = r.delta * u_ + w_;
    }
  } else {
    out.status = Status::Unsupported;
    out.reason = "closed-form solves eq14 and eq12 only";
    return;
  }
  out.status = r.status;
  out.binding_row = r.binding;
  out.delta = r.status == Status::Optimal ? r.delta : 0.0;
  if (r.status != Status::Optimal) {
    out.qdot.setZero(n);
    out.reason = r.status == Status::Infeasible ? "no delta in [0, 1] satisfies the rows"
                                                : "non-finite row coefficients";
  }
}

}  // namespace pathsafe
