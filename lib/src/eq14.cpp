#include "pathsafe/eq14.hpp"

namespace pathsafe {

OneVariableLp::Result solve_eq14(const ConstraintSet& rows, const PointVelocities& v_nom,
                                 const double* row_nominal) noexcept {
  OneVariableLp lp;
  for (int k = 0; k < rows.size(); ++k) lp.add(row_nominal != nullptr ? row_nominal[k] : rows[k].lhs(v_nom), rows[k].f, k);
  return lp.solve();
}

}  // namespace pathsafe
