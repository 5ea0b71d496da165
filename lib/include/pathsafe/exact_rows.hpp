#pragma once
// The exact criterion inside eq. 11 and eq. 12 (conventions.md, Certified exact):
// q̇ stays free (eq. 11) or on eq. 12's line, and eq. (2) at every s and every obstacle point
// enters as rows of pieces [s0, s1] × [u0, u1] of link and axis:
//   sufficient: each piece's rows at its link ends and axis ends, bounded by the tangent plane of
//               N at the piece's closest points (never below its `sound` rows' f_s = d² + 2ρd) —
//               the solution δ_L satisfies eq. (2) everywhere;
//   relaxed:    eq. (2) at each piece's corner points (f = N there), the norm term weighted
//               ρ/√3 unless the backend solves norm rows exactly (‖v‖₂ ≥ ‖v‖₁/√3) — a finite
//               subset of eq. (2), so its δ_U bounds the exact optimum from above.
// Pieces whose sufficient rows bind, or fail at the relaxed answer, are halved (the longer side)
// and both programs solved again, until δ_U − δ_L ≤ tolerance · δ_U, or the rounds or the pieces
// run out (the answer is δ_L either way, with the gap). Sized once; solve() allocates nothing and throws nothing.

#include <optional>
#include <string_view>
#include <vector>

#include "pathsafe/solver.hpp"

namespace pathsafe {

/// What a safety row stands for in eq. 11 and eq. 12: the paper's rows (eqs. 8–9, with the
/// capsule rule), or the exact criterion of eq. (2) through refined pieces.
enum class Criterion { Rows, Exact };

constexpr std::string_view to_string(Criterion c) noexcept { return c == Criterion::Exact ? "exact" : "rows"; }
inline std::optional<Criterion> parse_criterion(std::string_view s) noexcept {
  if (s == "rows") return Criterion::Rows;
  if (s == "exact") return Criterion::Exact;
  return std::nullopt;
}

/// A piece of link × capsule axis (a point obstacle has u0 = u1 = 0).
struct ExactPiece {
  int link = 1, obstacle = 0;
  double s0 = 0.0, s1 = 1.0, u0 = 0.0, u1 = 1.0;
};

/// Rows of `pieces` into `rows` (cleared first): `sufficient` rows, or the `relaxed` corner rows
/// with the norm term scaled by `cone_scale`. `row_piece[k]` is row k's piece (nullptr: not kept).
void assemble_piece_rows(const Kinematics& kin, const BrakingTimes& tb, ObstacleView obstacles,
                         const ExactPiece* pieces, int piece_count, bool relaxed, double cone_scale,
                         ConstraintSet& rows, int* row_piece) noexcept;

class ExactRefinement {
 public:
  /// Rounds of refinement at most (each solves both programs once).
  static constexpr int kMaxRounds = 24;

  /// `max_pairs`: links × obstacles; `max_pieces`: pieces the refinement may make in all.
  ExactRefinement(int max_pairs, int max_pieces);

  /// Rows a ConstraintSet needs to hold the pieces' rows.
  int max_rows() const noexcept { return 4 * static_cast<int>(pieces_.size()); }

  /// Solves `problem` (eq11 or eq12; its rows are replaced) under the exact criterion with
  /// `solver`. On return `rows` holds the sufficient rows the answer was solved with (for the
  /// cycle's re-check) and out.certificate the bound: δ ≤ optimum ≤ upper.
  void solve(Problem problem, Solver& solver, const CertifiedExactOptions& options, ConstraintSet& rows,
             Solution& out) noexcept;

 private:
  /// One piece per link–obstacle pair; false (and a stop in `out`) on penetration.
  bool seed(const Problem& problem, Solution& out) noexcept;
  /// Marks the pieces of rows within `slack` (relative to 1 + |f|) of their bound or over it at
  /// `qdot`, the norm as a backend with the ℓ1 bound takes it when `l1`, and row `also_row`.
  int mark(const Kinematics& kin, const ConstraintSet& rows, const JointVector& qdot, bool l1, double slack,
           int also_row) noexcept;
  /// Halves every marked piece along its longer side (metric length) while pieces are left.
  void split_marked(const Kinematics& kin, ObstacleView obstacles) noexcept;

  std::vector<ExactPiece> pieces_;
  std::vector<int> row_piece_;  ///< the piece of each sufficient row
  std::vector<char> binding_;
  ConstraintSet relaxed_;
  Solution relaxed_solution_;
  PointVelocities v_{};
  int count_ = 0;
};

}  // namespace pathsafe
