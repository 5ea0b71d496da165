#pragma once
// The minimum of a quadratic q(σ, τ) = a σ² + b τ² + c σ τ + d σ + e τ + f over the unit box
// [0, 1]², exactly (to rounding): the interior stationary point when the Hessian is positive
// definite, else the minimum lies on an edge, where q is a 1-D quadratic. Internal to
// certified_exact.cpp.

#include <algorithm>

namespace pathsafe::detail {

struct BoxQuadratic {
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0, e = 0.0, f = 0.0;

  double operator()(double s, double t) const noexcept { return (a * s + c * t + d) * s + (b * t + e) * t + f; }
  /// this − k · other, coefficient by coefficient.
  BoxQuadratic minus(double k, const BoxQuadratic& o) const noexcept {
    return {a - k * o.a, b - k * o.b, c - k * o.c, d - k * o.d, e - k * o.e, f - k * o.f};
  }
};

struct BoxMinimum {
  double value = 0.0;
  double sigma = 0.0, tau = 0.0;
};

namespace box_detail {
// Minimiser of α x² + β x on [0, 1].
inline double edge_argmin(double alpha, double beta) noexcept {
  if (alpha > 0.0) return std::clamp(-beta / (2.0 * alpha), 0.0, 1.0);
  return alpha + beta < 0.0 ? 1.0 : 0.0;  // concave or linear: an end
}
}  // namespace box_detail

inline BoxMinimum box_minimum(const BoxQuadratic& q) noexcept {
  BoxMinimum best{q(0.0, 0.0), 0.0, 0.0};
  const auto consider = [&](double s, double t) {
    const double v = q(s, t);
    if (v < best.value) best = {v, s, t};
  };
  // Edges σ = 0, σ = 1 (q in τ) and τ = 0, τ = 1 (q in σ).
  consider(0.0, box_detail::edge_argmin(q.b, q.e));
  consider(1.0, box_detail::edge_argmin(q.b, q.c + q.e));
  consider(box_detail::edge_argmin(q.a, q.d), 0.0);
  consider(box_detail::edge_argmin(q.a, q.c + q.d), 1.0);
  const double det = 4.0 * q.a * q.b - q.c * q.c;
  if (q.a > 0.0 && det > 0.0) {
    const double s = (q.c * q.e - 2.0 * q.b * q.d) / det, t = (q.c * q.d - 2.0 * q.a * q.e) / det;
    if (s >= 0.0 && s <= 1.0 && t >= 0.0 && t <= 1.0) consider(s, t);
  }
  return best;
}

}  // namespace pathsafe::detail
