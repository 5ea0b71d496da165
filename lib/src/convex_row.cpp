#include "pathsafe/convex_row.hpp"

#include <algorithm>

#include "golden_section.hpp"
#include "pathsafe/tolerances.hpp"

namespace pathsafe {

namespace {

constexpr int kBisectionSteps = 60;  // halves [0, 1] below 1e-18: exact to rounding

// Root of a convex g on [a, b] with g(feasible) ≤ 0 < g(infeasible); returns the feasible end.
template <class G>
double bisect(const G& g, double feasible, double infeasible) noexcept {
  for (int k = 0; k < kBisectionSteps; ++k) {
    const double mid = 0.5 * (feasible + infeasible);
    if (mid == feasible || mid == infeasible) break;
    (g(mid) <= 0.0 ? feasible : infeasible) = mid;
  }
  return feasible;
}

RowInterval linear_interval(double alpha, double beta) noexcept {
  // α δ ≤ −β, the one-variable rule (conventions.md).
  RowInterval out;
  if (alpha > kZeroRowCoefficient) {
    out.upper = -beta / alpha;
    out.upper_slope = alpha;
  } else if (alpha < -kZeroRowCoefficient) {
    out.lower = -beta / alpha;
  } else if (beta > 0.0) {
    out.empty = true;
  }
  if (out.upper > 1.0) out.upper = 1.0;
  if (out.lower < 0.0) out.lower = 0.0;
  if (out.lower > out.upper) out.empty = true;
  return out;
}

}  // namespace

RowInterval convex_row_interval(double alpha, double beta, double c, const Vector3& p, const Vector3& r) noexcept {
  if (c <= 0.0 || (c * p.norm() <= kZeroRowCoefficient && c * r.norm() <= kZeroRowCoefficient)) {
    return linear_interval(alpha, beta + c * r.norm());
  }
  const auto g = [&](double d) { return alpha * d + beta + c * (d * p + r).norm(); };
  RowInterval out;
  const double g0 = g(0.0), g1 = g(1.0);
  if (g0 <= 0.0 && g1 <= 0.0) return out;
  if (g0 <= 0.0) {
    out.upper = bisect(g, 0.0, 1.0);
    out.upper_slope = alpha + c * p.norm();  // ‖(δ + Δ) p + r‖ ≤ ‖δ p + r‖ + Δ ‖p‖
    return out;
  }
  if (g1 <= 0.0) {
    out.lower = bisect(g, 1.0, 0.0);
    return out;
  }
  // Both ends infeasible: feasible only around the minimum of the convex g (golden section).
  const detail::GoldenPair m =
      detail::golden_section(g, 0.0, 1.0, 90, [](double g1, double g2) { return !(g1 > 0.0 && g2 > 0.0); });
  const double x1 = m.x1, g_1 = m.f1, x2 = m.x2, g_2 = m.f2;
  double inside;
  if (g_1 <= 0.0) inside = x1;
  else if (g_2 <= 0.0) inside = x2;
  else {
    const double best = g_1 < g_2 ? x1 : x2;
    if (std::min(g_1, g_2) <= kRowSlack) {  // rounding at contact: the one point
      out.lower = out.upper = best;
      out.upper_slope = alpha + c * p.norm();
      return out;
    }
    out.empty = true;
    return out;
  }
  out.lower = bisect(g, inside, 0.0);
  out.upper = bisect(g, inside, 1.0);
  out.upper_slope = alpha + c * p.norm();
  return out;
}

}  // namespace pathsafe
