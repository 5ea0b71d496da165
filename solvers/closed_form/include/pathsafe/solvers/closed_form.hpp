#pragma once
// `closed-form`: the one-variable formulations solved without an LP solver.
//   eq14: eq. (15), δ = min(1, min over rows with a_k > 0 of f_k / a_k), a_k = t_b E_k q̇_nom.
//   eq12: q̇(δ) = δ u + w with u = J⁻¹ x', w = J⁻¹ K ε; linear rows by the one-variable rule,
//         `sound` rows by the exact convex interval (convex_row.hpp).
// eq14 and `nearest` eq12 read the rows on their line when the caller gives them (Problem::line_rows).
// Exact to rounding; allocates nothing; tolerance kRowCheckTolerance.

#include "pathsafe/kinematics.hpp"
#include "pathsafe/solver.hpp"

namespace pathsafe {

class ClosedFormSolver final : public Solver {
 public:
  std::string_view name() const noexcept override { return "closed-form"; }
  bool supports(Formulation f, CapsuleRule rule) const noexcept override;
  /// eq12's norm rows as their exact convex interval.
  bool exact_norm_rows(Formulation) const noexcept override { return true; }
  /// eq14, and eq12 under `nearest`, solve from the rows on their line when given them.
  bool reads_rows(Formulation f, CapsuleRule rule) const noexcept override { return !rows_on_a_line(f, rule); }
  void solve(const Problem& problem, Solution& out) noexcept override;

 private:
  JointVector u_, w_;
  PointVelocities v_u_{}, v_w_{};
};

}  // namespace pathsafe
