#pragma once
// Controller-side scaling, eq. (14), solved in closed form, eq. (15):
//   max δ  s.t.  t_b,i E_i q̇_nom δ ≤ f_i (every row),  0 ≤ δ ≤ 1,   q̇ = δ q̇_nom.
// Each row is evaluated from the point velocities v = J q̇_nom (no E is formed); for `sound`
// rows the norm term scales with δ ≥ 0, so every row is a_k δ ≤ f_k with
// a_k = row(q̇_nom).

#include "pathsafe/constraints.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/one_variable_lp.hpp"
#include "pathsafe/solver.hpp"

namespace pathsafe {

/// δ of eq. (15) for rows assembled at the current state, given v = J q̇_nom at every point.
/// `binding` is the index of the row that set δ, −1 when δ = 1 by the bound.
OneVariableLp::Result solve_eq14(const ConstraintSet& rows, const PointVelocities& v_nom) noexcept;
/// A backend's eq14: from problem.line_rows when given (the same δ as the rows give), else
/// its rows at v_nom.
inline OneVariableLp::Result solve_eq14(const Problem& problem) noexcept {
  return problem.line_rows.data != nullptr ? solve_line(problem.line_rows) : solve_eq14(*problem.rows, *problem.v_nom);
}

}  // namespace pathsafe
