#pragma once
// The exact criterion, eq. (2), in its ball form (conventions.md): for link point r_s with velocity
// v_s and braking time t_b, an obstacle point p is safe iff it lies outside the ball
//   B(s) = { x : ‖x − m(s)‖ < R(s) },  m = r_s + t_b v_s / 2,  R = t_b ‖v_s‖ / 2.
// A capsule (axis c0–c1, radius ρ) is safe iff dist(m(s), axis) ≥ ρ + R(s). The margin
//   μ(s) = dist(m(s), axis) − ρ − R(s)   [m]
// is ≥ 0 exactly where eq. (2) holds for every point of the obstacle. r_s and v_s follow
// eq. (1) between the link's end points. This is the checking function used by the tests and
// the case study; it is not on the eq. 14 cycle path.

#include "pathsafe/constraints.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/obstacle.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/status.hpp"

namespace pathsafe {

struct ExactMargin {
  double margin = 0.0;  ///< min over links, obstacles and s of μ(s) [m]; +inf with no obstacles
  int link = 0;
  int obstacle = -1;
  double s = 0.0;
  bool holds() const noexcept { return margin >= 0.0; }
};

/// μ at one s of one link against one obstacle.
double exact_margin_at(const Vector3& r_a, const Vector3& r_b, const Vector3& v_a, const Vector3& v_b,
                       double braking_time, const Obstacle& obstacle, double s) noexcept;

/// Worst margin over every link and obstacle: `samples` + 1 uniform values of s per link,
/// refined by golden-section search around the worst sample.
ExactMargin exact_criterion_margin(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                                   ObstacleView obstacles, int samples = 64) noexcept;
inline ExactMargin exact_criterion_margin(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                                          const Obstacle* obstacles, int obstacle_count, int samples = 64) noexcept {
  return exact_criterion_margin(kin, v, tb, ObstacleView(obstacles, obstacle_count), samples);
}

/// The cycle's re-check of an `exact` answer: as exact_criterion_margin, but a pair whose
/// `sound` rows hold at these velocities is proven safe (conventions.md, Capsule rules) and not sampled. The margin
/// is the worst over the sampled pairs (+inf when every pair is proven), so `holds()` answers
/// the same question at a fraction of the cost. `geometry`: every pair's, as min_clearance
/// writes it (distances do not depend on q̇), or null to compute them here.
ExactMargin exact_criterion_check(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                                  ObstacleView obstacles, int samples = 64,
                                  const LinkObstacleGeometry* geometry = nullptr) noexcept;

}  // namespace pathsafe

namespace pathsafe {

/// The `exact` formulation: the largest δ ∈ [0, 1] with q̇ = δ q̇_nom such that
/// eq. (2) holds at every s of every link against every point of every obstacle. For a
/// sphere (c, ρ) at link point s the condition is linear in δ,
///   δ D(s) ≤ N(s),  N = ‖c − r_s‖² − ρ²,  D = t_b [(c − r_s)ᵀ v_s + ρ ‖v_s‖],
/// so δ* = min(1, min_{s, u: D > 0} N / D) over the link parameter s and the capsule axis
/// parameter u. The minimum over u is closed form (N quadratic, D affine in u); the one over
/// s is taken on `samples` + 1 values, each local minimum refined by golden section.
/// Penetration (Infeasible) is decided by the closed-form link–axis distance, so it is found
/// between samples too; a distance within rounding of ρ is contact, where δ = 0 is feasible.
struct ExactDelta {
  Status status = Status::Failed;  ///< Optimal, or Infeasible when an obstacle penetrates a link
  double delta = 0.0;
  int link = 0;       ///< where δ* is attained (0 when δ* = 1 by its bound)
  int obstacle = -1;
  double s = 0.0;
};
ExactDelta solve_exact(const Kinematics& kin, const PointVelocities& v_nom, const BrakingTimes& tb,
                       ObstacleView obstacles, int samples = 64) noexcept;
inline ExactDelta solve_exact(const Kinematics& kin, const PointVelocities& v_nom, const BrakingTimes& tb,
                              const Obstacle* obstacles, int obstacle_count, int samples = 64) noexcept {
  return solve_exact(kin, v_nom, tb, ObstacleView(obstacles, obstacle_count), samples);
}

/// Whether an obstacle penetrates link [r_a, r_b]: the closed-form link–axis distance below ρ
/// by more than its rounding (a distance within rounding of ρ is contact). `s`: where.
bool link_penetrates(const Vector3& r_a, const Vector3& r_b, const Obstacle& obstacle, double& s) noexcept;
/// The same test on the pair's geometry (link_obstacle_geometry of [r_a, r_b] and `obstacle`).
bool link_penetrates(const Vector3& r_a, const Vector3& r_b, const Obstacle& obstacle,
                     const LinkObstacleGeometry& geometry) noexcept;

/// min over the capsule axis u ∈ [0, 1] of N/D at one link point (r_s, v_s); +inf where D ≤ 0
/// everywhere; −inf when the point lies inside the obstacle (N < 0 somewhere with D ≤ 0 or
/// at δ = 0 already violated).
double exact_delta_at(const Vector3& r_s, const Vector3& v_s, double braking_time, const Obstacle& obstacle) noexcept;

}  // namespace pathsafe
