#include "pathsafe/certified_exact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/geometry.hpp"
#include "pathsafe/tolerances.hpp"

namespace pathsafe {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A piece shorter than this on both its link and its axis side is not split again [m]: the
// bounds are then equal to rounding, and halving it further changes nothing.
constexpr double kMinPieceLength = 1e-9;

// The gap is closed when U − L ≤ tolerance · U + this: at U ≈ 0 (contact) a relative gap
// never closes, and a δ of 1e-12 is a stop for any controller.
constexpr double kAbsoluteGap = 1e-12;

bool heap_order(const CertifiedExact::Piece& a, const CertifiedExact::Piece& b) noexcept {
  return a.lower > b.lower;  // std::*_heap keep the largest first: invert for a min-heap
}

}  // namespace

CertifiedExact::CertifiedExact(int max_pairs, int max_evaluations)
    : heap_(static_cast<size_t>(std::max(max_pairs, 0) + 2 * std::max(max_evaluations, 0) + 2)) {}

bool CertifiedExact::push(const Piece& piece) noexcept {
  if (size_ >= static_cast<int>(heap_.size())) return false;
  heap_[static_cast<size_t>(size_++)] = piece;
  std::push_heap(heap_.begin(), heap_.begin() + size_, heap_order);
  return true;
}

CertifiedExact::Piece CertifiedExact::pop() noexcept {
  std::pop_heap(heap_.begin(), heap_.begin() + size_, heap_order);
  return heap_[static_cast<size_t>(--size_)];
}

void CertifiedExact::bound(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                           const Obstacle& ob, Piece& p) noexcept {
  const Vector3 &r_a = kin.point[p.link - 1], &v_a = v[p.link - 1];
  const Vector3 dr = kin.point[p.link] - r_a, dv = v[p.link] - v_a, e = ob.c1 - ob.c0;
  const double t_b = tb.link[p.link], rho = ob.radius;
  const Vector3 r[2] = {r_a + p.s0 * dr, r_a + p.s1 * dr};
  const Vector3 vel[2] = {v_a + p.s0 * dv, v_a + p.s1 * dv};
  const Vector3 c[2] = {ob.c0 + p.u0 * e, ob.c0 + p.u1 * e};
  // N ≥ f_s on the piece: the piece's clearance d, f_s = (d + ρ)² − ρ² (SPEC §2, `sound`).
  const double dist = ob.is_point() ? closest_point_on_segment(r[0], r[1], c[0]).distance
                                    : closest_points_segments(r[0], r[1], c[0], c[1]).distance;
  const double d = std::max(dist - rho, 0.0);
  const double f_s = d * (d + 2.0 * rho);
  // D ≤ its largest corner: bilinear in (s, u); in s the linear part carries −σ² Δrᵀ Δv,
  // zero for a rigid link but not in rounding, so its largest positive excess is added.
  double max_d = -kInf;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j) max_d = std::max(max_d, (c[k] - r[j]).dot(vel[j]) + rho * vel[j].norm());
  const double h = p.s1 - p.s0;
  max_d = t_b * (max_d + 0.25 * h * h * std::max(dr.dot(dv), 0.0));
  // Within rounding of 0, D is no motion toward the obstacle (as exact_delta_at).
  const double noise = kMotionRoundoff * std::numeric_limits<double>::epsilon() * t_b *
                       std::max(vel[0].norm(), vel[1].norm()) *
                       (1.0 + ob.c0.norm() + e.norm() + std::max(r[0].norm(), r[1].norm()));
  p.lower = max_d > noise ? f_s / max_d : kInf;
  p.upper = kInf;
  if (p.lower >= 1.0) return;  // δ ≤ 1 binds first: the piece leaves the search, U is not needed
  // U: the closed-form minimum over the axis piece at the middle of the link piece.
  const double s_mid = 0.5 * (p.s0 + p.s1);
  const Obstacle sub = ob.is_point() ? ob : Obstacle::capsule(c[0], c[1], rho);
  const double u = exact_delta_at(r_a + s_mid * dr, v_a + s_mid * dv, t_b, sub);
  p.upper = u == -kInf ? 0.0 : u;  // inside the obstacle at rounding level: no room above 0
}

CertifiedExactResult CertifiedExact::solve(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                                           const Obstacle* obstacles, int obstacle_count,
                                           const CertifiedExactOptions& options) noexcept {
  CertifiedExactResult out;
  size_ = 0;
  double upper = 1.0;
  double dropped = kInf;  // smallest L of a piece the queue could not take: δ stays below it
  for (int i = 1; i <= kin.link_count(); ++i) {
    for (int o = 0; o < obstacle_count; ++o) {
      double s = 0.0;
      if (link_penetrates(kin.point[i - 1], kin.point[i], obstacles[o], s)) {
        out.status = Status::Infeasible;
        out.link = i;
        out.obstacle = o;
        out.s = s;
        return out;
      }
      Piece root;
      root.link = i;
      root.obstacle = o;
      bound(kin, v, tb, obstacles[o], root);
      ++out.evaluations;
      upper = std::min(upper, root.upper);
      if (root.lower < 1.0 && !push(root)) {
        dropped = std::min(dropped, root.lower);
        out.budget_spent = true;
      }
    }
  }
  out.status = Status::Optimal;
  out.delta = 1.0;
  while (size_ > 0) {
    const Piece& top = heap_[0];
    out.delta = std::min(1.0, top.lower);
    out.link = top.link;
    out.obstacle = top.obstacle;
    out.s = 0.5 * (top.s0 + top.s1);
    if (upper - top.lower <= options.tolerance * upper + kAbsoluteGap) break;
    const Obstacle& ob = obstacles[top.obstacle];
    const double link_length = (top.s1 - top.s0) * (kin.point[top.link] - kin.point[top.link - 1]).norm();
    const double axis_length = ob.is_point() ? 0.0 : (top.u1 - top.u0) * (ob.c1 - ob.c0).norm();
    if (out.evaluations + 2 > options.max_evaluations || std::max(link_length, axis_length) < kMinPieceLength ||
        size_ + 1 >= static_cast<int>(heap_.size())) {
      out.budget_spent = true;
      break;
    }
    const Piece parent = pop();
    Piece child[2] = {parent, parent};
    if (link_length >= axis_length) {
      child[0].s1 = child[1].s0 = 0.5 * (parent.s0 + parent.s1);
    } else {
      child[0].u1 = child[1].u0 = 0.5 * (parent.u0 + parent.u1);
    }
    for (Piece& piece : child) {
      bound(kin, v, tb, ob, piece);
      ++out.evaluations;
      upper = std::min(upper, piece.upper);
      // A child's L is never below its parent's (a smaller piece); keep that in rounding too.
      piece.lower = std::max(piece.lower, parent.lower);
      if (piece.lower < 1.0 && !push(piece)) dropped = std::min(dropped, piece.lower);
    }
  }
  if (size_ == 0) {  // every piece has L ≥ 1: δ = 1 by its bound
    out.delta = 1.0;
    out.link = 0;
    out.obstacle = -1;
    out.s = 0.0;
  }
  out.delta = std::min(out.delta, dropped);
  out.upper = std::max(upper, out.delta);
  out.gap = out.upper > 0.0 ? (out.upper - out.delta) / out.upper : 0.0;
  return out;
}

}  // namespace pathsafe
