#pragma once
// The certified exact δ of eq. (2) (conventions.md, Certified exact), q̇ = δ q̇_nom:
//   δ* = min(1, min over links, obstacles, s, u with D > 0 of N / D),
//   N = ‖c(u) − r_s‖² − ρ²,  D = t_b [(c(u) − r_s)ᵀ v_s + ρ ‖v_s‖].
// Branch and bound over pieces [s0, s1] × [u0, u1]. On a piece, N ≥ f_s (the `sound` row's
// d² + 2ρd of the piece) and D ≤ its largest corner value (D is bilinear in (s, u) and convex
// in s for a rigid link), so L = f_s / max D bounds N / D from below; the closed-form minimum
// over the axis piece at the middle s is an attained value, an upper bound U on δ*. The answer
// δ = min(1, min L over open pieces) is never above δ*; the search ends when
// min U − min L ≤ tolerance · min U, or when the work budget is spent (then δ is still
// sufficient and `gap` says how far it may be below δ*). docs/formulations.md has the proof.
// Sizes its queue once; solve() allocates nothing and throws nothing.

#include <vector>

#include "pathsafe/constraints.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/obstacle.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/status.hpp"

namespace pathsafe {

/// Largest work budget a solve may be given (the native backend sizes its queue for it).
inline constexpr int kMaxExactEvaluations = 4096;

struct CertifiedExactOptions {
  double tolerance = 1e-3;                     ///< relative gap (U − δ) / U at which the search ends
  int max_evaluations = kMaxExactEvaluations;  ///< bound evaluations (one piece's L and U) per solve
};

struct CertifiedExactResult {
  Status status = Status::Failed;  ///< Optimal, or Infeasible when an obstacle penetrates a link
  double delta = 0.0;              ///< certified: never above δ*
  double upper = 1.0;              ///< δ* ≤ upper (an attained N / D, or 1)
  double gap = 0.0;                ///< (upper − delta) / upper; 0 when upper = 0
  int evaluations = 0;             ///< bound evaluations spent
  bool budget_spent = false;       ///< ended by the budget (or the queue), not by the gap
  int link = 0;                    ///< piece of the smallest lower bound (0: δ = 1 by its bound)
  int obstacle = -1;
  double s = 0.0;                  ///< the middle of that piece's link interval
};

class CertifiedExact {
 public:
  /// `max_pairs`: links × obstacles the solver must take; the queue holds them and every
  /// piece a full budget can make.
  explicit CertifiedExact(int max_pairs = 0, int max_evaluations = kMaxExactEvaluations);

  /// `geometry`: every pair's, as min_clearance writes it, when the caller has it (the cycle
  /// does); null: computed here. The answer is the same either way.
  CertifiedExactResult solve(const Kinematics& kin, const PointVelocities& v_nom, const BrakingTimes& tb,
                             ObstacleView obstacles, const CertifiedExactOptions& options = {},
                             const LinkObstacleGeometry* geometry = nullptr) noexcept;
  CertifiedExactResult solve(const Kinematics& kin, const PointVelocities& v_nom, const BrakingTimes& tb,
                             const Obstacle* obstacles, int obstacle_count,
                             const CertifiedExactOptions& options = {}) noexcept {
    return solve(kin, v_nom, tb, ObstacleView(obstacles, obstacle_count), options);
  }

  struct Piece {
    int link = 0, obstacle = 0;
    double s0 = 0.0, s1 = 1.0, u0 = 0.0, u1 = 1.0;
    double lower = 0.0;  ///< L [-]
    double upper = 0.0;  ///< U [-]; +inf where nothing moves toward the obstacle or L ≥ 1
  };
  /// L and U of one piece (exposed for the tests).
  static void bound(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                    const Obstacle& obstacle, Piece& piece) noexcept;

 private:
  /// bound() given the piece's link–axis distance.
  static void bound(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                    const Obstacle& obstacle, Piece& piece, double distance) noexcept;
  bool push(const Piece& piece) noexcept;
  Piece pop() noexcept;

  std::vector<Piece> heap_;  ///< min-heap on `lower`, fixed capacity
  int size_ = 0;
};

}  // namespace pathsafe
