#include "pathsafe/constraints.hpp"

#include <limits>

#include "pathsafe/geometry.hpp"
#include "pathsafe/tolerances.hpp"

namespace pathsafe {

double ConstraintRow::cone_lhs(const Vector3& v_a, const Vector3& v_b) const noexcept {
  const double speed = cone_velocity(v_a, v_b).norm();
  if (speed < kMinPointSpeed) return 0.0;  // a link point this slow imposes nothing
  return linear(v_a, v_b) + cone_weight * speed;
}

int rows_needed(int links, int obstacles, CapsuleRule rule) noexcept {
  const int per_pair = rule == CapsuleRule::Sound ? 4 : 2;
  return links * obstacles * per_pair;
}

LinkObstacleGeometry link_obstacle_geometry(const Vector3& r_a, const Vector3& r_b,
                                            const Obstacle& obstacle) noexcept {
  LinkObstacleGeometry out;
  if (obstacle.is_point()) {
    const SegmentPoint sp = closest_point_on_segment(r_a, r_b, obstacle.c0);
    out.clearance = out.axis_distance = sp.distance;
    out.r_obst = obstacle.c0;
    out.s = sp.s;
    return out;
  }
  const SegmentSegment ss = closest_points_segments(r_a, r_b, obstacle.c0, obstacle.c1);
  out.s = ss.s;
  out.axis_distance = ss.distance;
  out.clearance = ss.distance - obstacle.radius;
  // Nearest rule: the capsule surface point nearest the link, or the axis point itself when
  // the link touches or penetrates the capsule (then f = 0 and only motion away is allowed).
  if (out.clearance > 0.0 && ss.distance > 0.0) {
    out.r_obst = ss.c2 + obstacle.radius * (ss.c1 - ss.c2) / ss.distance;
  } else {
    out.r_obst = ss.c2;
  }
  return out;
}

namespace {

// One linear row, every field written (the slot holds an old row).
void set_row(ConstraintRow& row, int link, int obstacle, RowKind kind, double t_b, const Vector3& g_a,
             const Vector3& g_b, double f) noexcept {
  row.link = link;
  row.obstacle = obstacle;
  row.kind = kind;
  row.corner = 0;
  row.braking_time = t_b;
  row.g_a = g_a;
  row.g_b = g_b;
  row.cone_weight = 0.0;
  row.cone_s = 0.0;
  row.f = f;
}

// The paper's two rows of eq. (9) for obstacle point r_obst, and their values at `at.v` (if any),
// t_b gᵀv_a and t_b [(r_a − r_b)ᵀ v_a + gᵀ v_b], as ConstraintRow::linear computes them.
void push_paper_rows(int link, int obstacle, double t_b, const Vector3& r_a, const Vector3& r_b,
                     const Vector3& r_obst, double f, const RowValues& at, ConstraintSet& rows) noexcept {
  const Vector3 g = r_obst - r_a, back = r_a - r_b;
  if (at.v != nullptr && rows.size() + 2 <= rows.capacity()) {
    const Vector3 &v_a = (*at.v)[static_cast<size_t>(link - 1)], &v_b = (*at.v)[static_cast<size_t>(link)];
    at.values[rows.size()] = t_b * (g.dot(v_a) + 0.0);
    at.values[rows.size() + 1] = t_b * (back.dot(v_a) + g.dot(v_b));
  }
  if (ConstraintRow* row = rows.append()) set_row(*row, link, obstacle, RowKind::Start, t_b, g, Vector3::Zero(), f);
  if (ConstraintRow* row = rows.append()) set_row(*row, link, obstacle, RowKind::End, t_b, back, g, f);
}

// The `sound` corner rows t_b [(c_k − r_e)ᵀ v_e + ρ ‖v_e‖] ≤ f_s.
void push_sound_rows(int link, int obstacle_index, double t_b, const Vector3& r_a, const Vector3& r_b,
                     const Obstacle& obstacle, double f, const RowValues& at, ConstraintSet& rows) noexcept {
  ConstraintRow row;
  row.link = link;
  row.obstacle = obstacle_index;
  row.kind = RowKind::Corner;
  row.braking_time = t_b;
  row.cone_weight = t_b * obstacle.radius;
  row.f = f;
  for (int k = 0; k < 2; ++k) {
    const Vector3& c = k == 0 ? obstacle.c0 : obstacle.c1;
    for (int e = 0; e < 2; ++e) {
      row.corner = 2 * k + e;
      row.cone_s = e;
      row.g_a = e == 0 ? Vector3(c - r_a) : Vector3::Zero();
      row.g_b = e == 1 ? Vector3(c - r_b) : Vector3::Zero();
      if (!rows.push(row)) continue;
      if (at.v != nullptr) at.values[rows.size() - 1] = row.lhs(*at.v);
    }
  }
}

}  // namespace

Clearance min_clearance(const Kinematics& kin, ObstacleView obstacles, LinkObstacleGeometry* each) noexcept {
  Clearance out{std::numeric_limits<double>::infinity(), 0, -1};
  for (int i = 1; i <= kin.link_count(); ++i)
    for (int o = 0; o < obstacles.count(); ++o) {
      const LinkObstacleGeometry g = link_obstacle_geometry(kin.point[i - 1], kin.point[i], obstacles(i, o));
      if (each != nullptr) each[(i - 1) * obstacles.count() + o] = g;
      if (g.clearance < out.min_clearance) out = Clearance{g.clearance, i, o};
    }
  return out;
}

void assemble_rows(const Kinematics& kin, const BrakingTimes& tb, ObstacleView obstacles, CapsuleRule rule,
                   ConstraintSet& rows, const RowValues& at) noexcept {
  rows.clear();
  rows.clearance = Clearance{std::numeric_limits<double>::infinity(), 0, -1};
  const int links = kin.link_count();
  for (int i = 1; i <= links; ++i) {
    const Vector3& r_a = kin.point[i - 1];
    const Vector3& r_b = kin.point[i];
    const double t_b = tb.link[i];
    for (int o = 0; o < obstacles.count(); ++o) {
      const Obstacle& obstacle = obstacles(i, o);
      const LinkObstacleGeometry g = link_obstacle_geometry(r_a, r_b, obstacle);
      if (g.clearance < rows.clearance.min_clearance) rows.clearance = Clearance{g.clearance, i, o};
      const double d = g.clearance > 0.0 ? g.clearance : 0.0;
      if (rule == CapsuleRule::Sound && !obstacle.is_point()) {
        // f_s = min over link and axis of ‖c(u) − r_s‖² − ρ² = (d + ρ)² − ρ² (conventions.md, Capsule rules).
        push_sound_rows(i, o, t_b, r_a, r_b, obstacle, d * (d + 2.0 * obstacle.radius), at, rows);
      } else {
        push_paper_rows(i, o, t_b, r_a, r_b, g.r_obst, d * d, at, rows);
      }
    }
  }
}

}  // namespace pathsafe
