#include "pathsafe/eq14.hpp"

namespace pathsafe {

OneVariableLp::Result solve_eq14(const ConstraintSet& rows, const PointVelocities& v_nom) noexcept {
  OneVariableLp lp;
  for (int k = 0; k < rows.size(); ++k) lp.add(rows[k].lhs(v_nom), rows[k].f, k);
  return lp.solve();
}

}  // namespace pathsafe
