#pragma once
// One safety row along a line of joint velocities q̇(δ) = δ u + w, δ ∈ [0, 1] (eq. 12):
//   g(δ) = α δ + β + c ‖δ p + r‖ ≤ 0,
// with α = row_lin(u), β = row_lin(w) − f, c = t_b ρ (the `sound` norm term, 0 otherwise),
// p = J_e u, r = J_e w. g is convex, so {g ≤ 0} ∩ [0, 1] is an interval, found here exactly
// (to rounding): linear rows in closed form, norm rows by bisection on the convex g, which
// keeps the feasible end so that g(upper) ≤ 0 holds for the returned bound.
// Rounding at contact (as OneVariableLp, kRowSlack): where g > 0 on all of [0, 1] but its minimum
// is at most kRowSlack [m²], the interval is that one point (a moving-away K ε can make the
// feasible set a single δ at which the link point stands still, and rounding loses it).

#include <cmath>

#include "pathsafe/types.hpp"

namespace pathsafe {

struct RowInterval {
  bool empty = false;
  double lower = 0.0;
  double upper = 1.0;
  /// L with g(upper + Δ) ≤ g(upper) + L Δ for Δ ≥ 0 (α + c ‖p‖; HUGE_VAL: the bound δ ≤ 1):
  /// what a δ just above `upper` costs this row, for OneVariableLp's rounding rule.
  double upper_slope = HUGE_VAL;
};

/// {δ ∈ [0, 1] : α δ + β + c ‖δ p + r‖ ≤ 0}.
RowInterval convex_row_interval(double alpha, double beta, double c, const Vector3& p, const Vector3& r) noexcept;

}  // namespace pathsafe
