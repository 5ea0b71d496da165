#pragma once
// Golden-section search for the minimum of a unimodal f on [lo, hi]: the bracket shrinks by
// 1/φ per step, one evaluation each. Internal to the library's one-dimensional minimisations
// (exact_criterion.cpp, exact_delta.cpp, convex_row.cpp).

namespace pathsafe::detail {

/// The last two interior points of the bracket and f there.
struct GoldenPair {
  double x1, f1, x2, f2;
};

/// At most `iterations` steps, fewer once done(f1, f2) holds.
template <class F, class Done>
GoldenPair golden_section(F&& f, double lo, double hi, int iterations, Done&& done) noexcept {
  constexpr double kInvPhi = 0.6180339887498949;
  double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int k = 0; k < iterations && !done(f1, f2); ++k) {
    if (f1 < f2) {
      hi = x2; x2 = x1; f2 = f1;
      x1 = hi - kInvPhi * (hi - lo); f1 = f(x1);
    } else {
      lo = x1; x1 = x2; f1 = f2;
      x2 = lo + kInvPhi * (hi - lo); f2 = f(x2);
    }
  }
  return {x1, f1, x2, f2};
}

template <class F>
GoldenPair golden_section(F&& f, double lo, double hi, int iterations) noexcept {
  return golden_section(f, lo, hi, iterations, [](double, double) { return false; });
}

}  // namespace pathsafe::detail
