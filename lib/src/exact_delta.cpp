#include <algorithm>
#include <cmath>
#include <limits>

#include "golden_section.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/geometry.hpp"
#include "pathsafe/tolerances.hpp"

namespace pathsafe {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

double exact_delta_at(const Vector3& r_s, const Vector3& v_s, double t_b, const Obstacle& ob) noexcept {
  // c(u) = c0 + u e;  N(u) = ‖c(u) − r_s‖² − ρ² = A u² + B u + C;  D(u) = t_b[(c(u) − r_s)ᵀ v_s + ρ‖v_s‖] = E u + F.
  const Vector3 e = ob.c1 - ob.c0;
  const Vector3 h = ob.c0 - r_s;
  const double rho = ob.radius;
  const double A = e.squaredNorm(), B = 2.0 * e.dot(h), C = h.squaredNorm() - rho * rho;
  const double E = t_b * e.dot(v_s), F = t_b * (h.dot(v_s) + rho * v_s.norm());
  const auto N = [&](double u) { return (A * u + B) * u + C; };
  const auto D = [&](double u) { return E * u + F; };
  // Penetration: some sphere of the obstacle contains r_s, so eq. (2) fails even at δ = 0. N is
  // computed to within its rounding: that of the distance, e_d = kMotionRoundoff ε (1 m + ‖c0‖ +
  // ‖e‖ + ‖r_s‖), squared as (ρ ± e_d)² − ρ², and that of the quadratic form itself. A point
  // touching the obstacle (N ≈ −1e-17 m²) is contact, where δ = 0 satisfies eq. (2) (0 ≥ 0).
  const double u_near = A > 0.0 ? std::clamp(-B / (2.0 * A), 0.0, 1.0) : 0.0;
  const double eps = std::numeric_limits<double>::epsilon();
  const double e_d = kMotionRoundoff * eps * (1.0 + ob.c0.norm() + e.norm() + r_s.norm());
  const double n_roundoff = e_d * (2.0 * rho + e_d) + kMotionRoundoff * eps * (A + std::abs(B) + std::abs(C));
  if (N(u_near) < -n_roundoff) return -kInf;
  // D carries the rounding of c(u) − r_s (≈ ε (‖c‖ + ‖r_s‖) m) times t_b ‖v_s‖: within that of
  // 0 the point does not move toward the obstacle. Kept, a point touching a link that moves
  // tangentially (N ~ d², D ~ rounding) gives a spurious δ ≈ 0; ignored, eq. (2) is off by at
  // most δ times this (~1e-15 m²).
  const double noise = kMotionRoundoff * std::numeric_limits<double>::epsilon() * t_b * v_s.norm() *
                       (1.0 + ob.c0.norm() + e.norm() + r_s.norm());
  double best = kInf;
  const auto consider = [&](double u) {
    if (u < 0.0 || u > 1.0) return;
    const double d = D(u);
    if (d > noise) best = std::min(best, std::max(0.0, N(u)) / d);
  };
  consider(0.0);
  consider(1.0);
  // Stationary points of N/D: A E u² + 2 A F u + (B F − C E) = 0.
  const double qa = A * E, qb = 2.0 * A * F, qc = B * F - C * E;
  if (std::abs(qa) > 1e-300) {
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc >= 0.0) {
      const double sq = std::sqrt(disc);
      const double qq = -0.5 * (qb + std::copysign(sq, qb));
      consider(qq / qa);
      if (qq != 0.0) consider(qc / qq);
    }
  } else if (std::abs(qb) > 1e-300) {
    consider(-qc / qb);
  }
  return best;
}

bool link_penetrates(const Vector3& r_a, const Vector3& r_b, const Obstacle& ob,
                     const LinkObstacleGeometry& geometry) noexcept {
  if (!(geometry.axis_distance < ob.radius)) return false;  // the rounding allowance e_d is ≥ 0
  const double e_d = kMotionRoundoff * std::numeric_limits<double>::epsilon() *
                     (1.0 + ob.c0.norm() + (ob.c1 - ob.c0).norm() + r_a.norm() + (r_b - r_a).norm());
  return geometry.axis_distance < ob.radius - e_d;
}

bool link_penetrates(const Vector3& r_a, const Vector3& r_b, const Obstacle& ob, double& s) noexcept {
  const LinkObstacleGeometry g = link_obstacle_geometry(r_a, r_b, ob);
  s = g.s;
  return link_penetrates(r_a, r_b, ob, g);
}

ExactDelta solve_exact(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                       ObstacleView obstacles, int samples) noexcept {
  ExactDelta out;
  out.status = Status::Optimal;
  out.delta = 1.0;
  samples = std::max(samples, 2);
  const double h = 1.0 / samples;
  for (int i = 1; i <= kin.link_count(); ++i) {
    const Vector3 &r_a = kin.point[i - 1], &r_b = kin.point[i];
    const Vector3 &v_a = v[i - 1], &v_b = v[i];
    for (int o = 0; o < obstacles.count(); ++o) {
      const Obstacle& ob = obstacles(i, o);
      // Penetration anywhere on the link, not only at the samples (a capsule 6e-7 m into a
      // link between two samples was missed): the link–axis distance in closed form, against ρ
      // less its rounding (as exact_delta_at's N, and the NLopt backend's check).
      double s_in = 0.0;
      if (link_penetrates(r_a, r_b, ob, s_in)) return ExactDelta{Status::Infeasible, 0.0, i, o, s_in};
      const auto phi = [&](double s) {
        return exact_delta_at(r_a + s * (r_b - r_a), v_a + s * (v_b - v_a), tb.link[i], ob);
      };
      double prev2 = kInf, prev = phi(0.0);
      if (prev == -kInf) return ExactDelta{Status::Infeasible, 0.0, i, o, 0.0};
      double pair_best = prev, pair_s = 0.0;
      for (int k = 1; k <= samples + 1; ++k) {
        const double cur = k <= samples ? phi(k * h) : kInf;
        if (cur == -kInf) return ExactDelta{Status::Infeasible, 0.0, i, o, k * h};
        if (k <= samples && cur < pair_best) { pair_best = cur; pair_s = k * h; }
        // A local minimum of the samples at k−1: refine inside [(k−2) h, k h].
        if (prev < kInf && prev <= prev2 && prev <= cur) {
          const detail::GoldenPair g =
              detail::golden_section(phi, std::max(0.0, (k - 2) * h), std::min(1.0, k * h), 50);
          if (g.f1 < pair_best) { pair_best = g.f1; pair_s = g.x1; }
          if (g.f2 < pair_best) { pair_best = g.f2; pair_s = g.x2; }
        }
        prev2 = prev;
        prev = cur;
      }
      if (pair_best < out.delta) {
        out.delta = std::max(0.0, pair_best);
        out.link = i;
        out.obstacle = o;
        out.s = pair_s;
      }
    }
  }
  return out;
}

}  // namespace pathsafe
