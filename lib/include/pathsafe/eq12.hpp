#pragma once
// Reduced LP, eq. (12): with J square and non-singular,
//   q̇(δ) = J⁻¹ (δ x' + K ε) = δ u + w,   u = J⁻¹ x',  w = J⁻¹ K ε,
//   max δ  s.t.  t_b,i E_i q̇(δ) ≤ f_i,  0 ≤ δ ≤ 1.
// Every paper row is linear in δ: (E u) δ ≤ f − E w; a `sound` row adds t_b ρ ‖J_e q̇(δ)‖ and
// stays convex in δ, so its feasible set is an interval (convex_row.hpp). A non-square J, or one
// whose smallest singular value is below kSingularValueMin, is `Singular` (never a silent
// pseudo-inverse).

#include "pathsafe/constraints.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/one_variable_lp.hpp"
#include "pathsafe/solver.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe {

/// u = J⁻¹ x' and w = J⁻¹ K ε; returns Singular (u, w untouched) when J is not square or
/// its smallest singular value is below kSingularValueMin, else Optimal.
Status eq12_line(const TaskJacobian& J, const TaskVector& xdot, const TaskVector& feedback, JointVector& u,
                 JointVector& w) noexcept;

/// δ of eq. (12) given point velocities v_u = J_P u and v_w = J_P w.
OneVariableLp::Result solve_eq12(const ConstraintSet& rows, const PointVelocities& v_u,
                                 const PointVelocities& v_w) noexcept;

/// A backend's eq12 from the caller's line (problem.line_rows, line_u, line_w): the result, and
/// q̇ = δ u + w when it is Optimal. False, nothing written, when the problem has no line.
bool solve_eq12_on_line(const Problem& problem, OneVariableLp::Result& result, JointVector& qdot) noexcept;

}  // namespace pathsafe
