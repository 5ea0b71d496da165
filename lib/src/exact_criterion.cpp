#include "pathsafe/exact_criterion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "golden_section.hpp"
#include "pathsafe/geometry.hpp"

namespace pathsafe {

double exact_margin_at(const Vector3& r_a, const Vector3& r_b, const Vector3& v_a, const Vector3& v_b,
                       double braking_time, const Obstacle& obstacle, double s) noexcept {
  const Vector3 r_s = r_a + s * (r_b - r_a);
  const Vector3 v_s = v_a + s * (v_b - v_a);
  const Vector3 centre = r_s + 0.5 * braking_time * v_s;
  const double ball_radius = 0.5 * braking_time * v_s.norm();
  const double axis_distance = closest_point_on_segment(obstacle.c0, obstacle.c1, centre).distance;
  return axis_distance - obstacle.radius - ball_radius;
}

namespace {

// min over s of μ for one link and obstacle: `samples` + 1 values, golden section around the worst.
ExactMargin pair_margin(const Vector3& r_a, const Vector3& r_b, const Vector3& v_a, const Vector3& v_b, double t_b,
                        const Obstacle& obstacle, int samples) noexcept {
  const double h = 1.0 / samples;
  auto mu = [&](double s) { return exact_margin_at(r_a, r_b, v_a, v_b, t_b, obstacle, s); };
  int best = 0;
  double best_mu = mu(0.0);
  for (int k = 1; k <= samples; ++k) {
    const double m = mu(k * h);
    if (m < best_mu) {
      best_mu = m;
      best = k;
    }
  }
  double best_s = best * h;
  const detail::GoldenPair g =
      detail::golden_section(mu, std::max(0.0, (best - 1) * h), std::min(1.0, (best + 1) * h), 40);
  if (g.f1 < best_mu) { best_mu = g.f1; best_s = g.x1; }
  if (g.f2 < best_mu) { best_mu = g.f2; best_s = g.x2; }
  return ExactMargin{best_mu, 0, -1, best_s};
}

// The pair's `sound` rows at these velocities (conventions.md, Capsule rules: sufficient for eq. 2 on the whole link
// against the whole obstacle): t_b [(c_k − r_e)ᵀ v_e + ρ ‖v_e‖] ≤ d² + 2ρd at the four corners, d = `dist` − ρ.
bool sound_rows_hold(const Vector3& r_a, const Vector3& r_b, const Vector3& v_a, const Vector3& v_b, double t_b,
                     const Obstacle& ob, double dist) noexcept {
  const double d = dist - ob.radius;
  if (!(d > 0.0)) return false;
  const double cone_a = ob.radius * v_a.norm(), cone_b = ob.radius * v_b.norm();
  double max_d = -std::numeric_limits<double>::infinity();
  for (const Vector3* c : {&ob.c0, &ob.c1}) {
    max_d = std::max(max_d, (*c - r_a).dot(v_a) + cone_a);
    max_d = std::max(max_d, (*c - r_b).dot(v_b) + cone_b);
  }
  // The rounding of a rigid link's Δrᵀ Δv = 0 can bulge D inside the link (certified_exact.cpp).
  max_d += 0.25 * std::max((r_b - r_a).dot(v_b - v_a), 0.0);
  return t_b * max_d <= d * (d + 2.0 * ob.radius);
}

template <class Skip>
ExactMargin worst_margin(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                         ObstacleView obstacles, int samples, Skip skip) noexcept {
  ExactMargin worst;
  worst.margin = std::numeric_limits<double>::infinity();
  samples = std::max(samples, 2);
  for (int i = 1; i <= kin.link_count(); ++i) {
    const Vector3 &r_a = kin.point[i - 1], &r_b = kin.point[i];
    const Vector3 &v_a = v[i - 1], &v_b = v[i];
    for (int o = 0; o < obstacles.count(); ++o) {
      if (skip(i, o, r_a, r_b, v_a, v_b, tb.link[i], obstacles(i, o))) continue;
      ExactMargin m = pair_margin(r_a, r_b, v_a, v_b, tb.link[i], obstacles(i, o), samples);
      if (m.margin < worst.margin) worst = ExactMargin{m.margin, i, o, m.s};
    }
  }
  return worst;
}

}  // namespace

ExactMargin exact_criterion_margin(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                                   ObstacleView obstacles, int samples) noexcept {
  const auto none = [](int, int, const Vector3&, const Vector3&, const Vector3&, const Vector3&, double,
                       const Obstacle&) { return false; };
  return worst_margin(kin, v, tb, obstacles, samples, none);
}

ExactMargin exact_criterion_check(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                                  ObstacleView obstacles, int samples, const LinkObstacleGeometry* geometry) noexcept {
  const auto proven = [&](int i, int o, const Vector3& r_a, const Vector3& r_b, const Vector3& v_a, const Vector3& v_b,
                          double t_b, const Obstacle& ob) {
    const double dist = geometry != nullptr ? geometry[pair_index(i, o, obstacles.count())].axis_distance
                                            : link_obstacle_geometry(r_a, r_b, ob).axis_distance;
    return sound_rows_hold(r_a, r_b, v_a, v_b, t_b, ob, dist);
  };
  return worst_margin(kin, v, tb, obstacles, samples, proven);
}

}  // namespace pathsafe
