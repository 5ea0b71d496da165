#pragma once
// The one-variable LP of eqs. (12), (14), (15) (conventions.md):
//   max δ  s.t.  a_k δ ≤ b_k (all k),  0 ≤ δ ≤ 1.
// upper = min(1, min_{a_k > 0} b_k / a_k),  lower = max(0, max_{a_k < 0} b_k / a_k);
// infeasible if some a_k ≈ 0 has b_k < 0, or lower > upper; otherwise δ* = upper.
// Rounding at contact: a violation of at most kRowSlack [m²] is no violation (a zero row with
// b ≥ −kRowSlack holds; lower > upper by no more than kRowSlack / a of the upper row gives
// δ* = lower, which violates that row by at most kRowSlack).
// With b = f ≥ 0 (eq. 14) this is the closed form of eq. (15).

#include <cmath>

#include "pathsafe/convex_row.hpp"
#include "pathsafe/status.hpp"
#include "pathsafe/tolerances.hpp"

namespace pathsafe {

/// Accumulates rows one at a time; no storage, so it can run inside the assembly loop.
class OneVariableLp {
 public:
  /// Adds the row a δ ≤ b; `index` identifies it as the binding row if it sets the bound.
  void add(double a, double b, int index = -1) noexcept {
    if (!(a == a) || !(b == b)) {  // NaN: no answer can be trusted
      non_finite_ = true;
      return;
    }
    // upper_ ≤ 1 and lower_ ≥ 0 throughout, so b / a can only set a bound when b < a (a > 0;
    // rounding is monotone) or b < 0 (a < 0): most rows then need no division.
    if (a > kZeroRowCoefficient) {
      if (b < a) {
        const double r = b / a;
        if (r < upper_) {
          upper_ = r;
          upper_a_ = a;
          binding_ = index;
        }
      }
    } else if (a < -kZeroRowCoefficient) {
      if (b < 0.0) {
        const double r = b / a;
        if (r > lower_) {
          lower_ = r;
          lower_binding_ = index;
        }
      }
    } else if (b < -kRowSlack) {
      infeasible_ = true;
      infeasible_row_ = index;
    }
  }

  /// Adds a row already reduced to its feasible interval (a convex row, eq. 12 `sound`).
  void add(const RowInterval& interval, int index = -1) noexcept {
    if (interval.empty) {
      infeasible_ = true;
      infeasible_row_ = index;
      return;
    }
    if (interval.upper < upper_) {
      upper_ = interval.upper;
      upper_a_ = interval.upper_slope;  // bounds the row's violation at a δ above upper
      binding_ = index;
    }
    if (interval.lower > lower_) {
      lower_ = interval.lower;
      lower_binding_ = index;
    }
  }

  struct Result {
    Status status = Status::Failed;
    double delta = 0.0;  ///< δ* on `Optimal`, 0 otherwise (a stop)
    int binding = -1;    ///< the row that set δ* (−1: δ* = 1 set by the bound), or the row at fault
  };

  Result solve() const noexcept {
    if (non_finite_) return {Status::Failed, 0.0, -1};
    if (infeasible_) return {Status::Infeasible, 0.0, infeasible_row_};
    if (lower_ > upper_) {
      if ((lower_ - upper_) * upper_a_ <= kRowSlack) return {Status::Optimal, lower_, binding_};
      return {Status::Infeasible, 0.0, lower_binding_};
    }
    return {Status::Optimal, upper_, binding_};
  }

  double lower() const noexcept { return lower_; }
  double upper() const noexcept { return upper_; }

 private:
  double lower_ = 0.0;
  double upper_ = 1.0;
  double upper_a_ = HUGE_VAL;  ///< a (or a convex row's slope bound) of the row that set upper_ (HUGE_VAL: δ ≤ 1)
  int binding_ = -1;
  int lower_binding_ = -1;
  int infeasible_row_ = -1;
  bool infeasible_ = false;
  bool non_finite_ = false;
};

/// A safety row on the line q̇(δ) = δ u + w of eqs. (12) and (14): row(q̇(δ)) ≤ f is a δ ≤ b
/// with a = row(u), b = f − row(w) (eq14: u = q̇_nom, w = 0; constraints.hpp evaluates them).
struct EvaluatedRow {
  double a = 0.0;    ///< [m²]
  double b = 0.0;    ///< [m²]
  int row = -1;      ///< index of the row in assembly order (eq14: the pair's largest, its binding row)
  int link = 0;      ///< as ConstraintRow::link
  int obstacle = 0;  ///< as ConstraintRow::obstacle
};

/// Whether a δ ≤ b can bind or be violated at some δ ∈ [0, 1]: not when b ≥ max(a, 0), for then
/// δ a − b ≤ 0 on all of [0, 1], also as rounded (δ a ≤ a for a ≥ 0). A NaN can.
constexpr bool can_bind(double a, double b) noexcept { return !(b >= a && b >= 0.0); }

/// A read-only list of rows on a line; `data == nullptr` means none was given.
struct EvaluatedRows {
  const EvaluatedRow* data = nullptr;
  int count = 0;
};

/// δ* of the rows on their line; `binding` is the binding entry's `row`.
inline OneVariableLp::Result solve_line(EvaluatedRows rows) noexcept {
  OneVariableLp lp;
  for (int k = 0; k < rows.count; ++k) lp.add(rows.data[k].a, rows.data[k].b, rows.data[k].row);
  return lp.solve();
}

}  // namespace pathsafe
