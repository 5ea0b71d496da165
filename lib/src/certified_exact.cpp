#include "pathsafe/certified_exact.hpp"

#include "box_quadratic.hpp"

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

// Refinement of the second-order bound stops when its bracket [lo, hi] on the piece's δ is
// this narrow relative to hi: a hundredth of the default tolerance, so the piece bound never
// keeps the gap open on its own.
constexpr double kPieceBracket = 1e-5;
constexpr int kPieceIterations = 12;

using detail::BoxMinimum;
using detail::BoxQuadratic;

// N and D̄ ≥ D over a piece in its local coordinates σ, τ ∈ [0, 1] (docs/formulations.md):
// w = c(τ) − r(σ) = w0 + τ E − σ R, v(σ) = v0 + σ V, N = ‖w‖² − ρ², and
// D̄ = t_b [wᵀ v + ρ ((1 − σ) ‖v0‖ + σ ‖v1‖)] (the chord bounds the convex ρ ‖v(σ)‖).
struct PieceQuadratics {
  BoxQuadratic N, D;
};
PieceQuadratics piece_quadratics(const Vector3& r0, const Vector3& R, const Vector3& v0, const Vector3& V,
                                 const Vector3& c0, const Vector3& E, double rho, double t_b) noexcept {
  const Vector3 w0 = c0 - r0;
  PieceQuadratics q;
  q.N = {R.squaredNorm(), E.squaredNorm(), -2.0 * E.dot(R), -2.0 * w0.dot(R), 2.0 * w0.dot(E),
         w0.squaredNorm() - rho * rho};
  const double n0 = v0.norm(), n1 = (v0 + V).norm();
  q.D = {-t_b * R.dot(V), 0.0, t_b * E.dot(V), t_b * (w0.dot(V) - R.dot(v0) + rho * (n1 - n0)), t_b * E.dot(v0),
         t_b * (w0.dot(v0) + rho * n0)};
  return q;
}

// The largest δ ∈ [lo, 1] with min over the box of N − δ D̄ ≥ 0, from below: g(δ) = that
// minimum is concave (a minimum of functions affine in δ) with g(lo) ≥ 0, so the chord root of a
// bracket [lo, hi] keeps g ≥ 0 (a lower bound), and Newton from hi (the active point's −D̄ is a
// supergradient) closes it from above. Returns lo; `sigma` is hi's minimiser (for U).
double second_order_lower(const PieceQuadratics& q, double lo, double& sigma) noexcept {
  BoxMinimum m_lo = detail::box_minimum(q.N.minus(lo, q.D));
  sigma = m_lo.sigma;
  if (!(m_lo.value >= 0.0)) return lo;
  double hi = 1.0;
  BoxMinimum m_hi = detail::box_minimum(q.N.minus(hi, q.D));
  if (m_hi.value >= 0.0) {
    sigma = m_hi.sigma;
    return 1.0;
  }
  for (int it = 0; it < kPieceIterations && hi - lo > kPieceBracket * hi; ++it) {
    const double chord = lo + m_lo.value * (hi - lo) / (m_lo.value - m_hi.value);
    const BoxMinimum m_c = detail::box_minimum(q.N.minus(chord, q.D));
    if (m_c.value >= 0.0 && chord > lo) {
      lo = chord;
      m_lo = m_c;
    } else if (chord < hi) {
      hi = chord;
      m_hi = m_c;
    }
    const double slope = -q.D(m_hi.sigma, m_hi.tau);
    if (slope < 0.0) {
      const double newton = hi - m_hi.value / slope;
      if (newton > lo && newton < hi) {
        const BoxMinimum m_n = detail::box_minimum(q.N.minus(newton, q.D));
        if (m_n.value >= 0.0) {
          lo = newton;
          m_lo = m_n;
        } else {
          hi = newton;
          m_hi = m_n;
        }
      }
    }
  }
  sigma = m_hi.sigma;
  return lo;
}

// A piece's end point: an end at 0 or 1 is the link's (axis') own point, so that the whole
// pair's piece has the pair's own distance (min_clearance's, which the cycle shares).
Vector3 at(const Vector3& a, const Vector3& b, const Vector3& ab, double t) noexcept {
  return t == 0.0 ? a : t == 1.0 ? b : Vector3(a + t * ab);
}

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
  const Vector3 &r_a = kin.point[p.link - 1], &r_b = kin.point[p.link];
  const Vector3 dr = r_b - r_a, e = ob.c1 - ob.c0;
  const Vector3 r0 = at(r_a, r_b, dr, p.s0), r1 = at(r_a, r_b, dr, p.s1);
  const Vector3 c0 = at(ob.c0, ob.c1, e, p.u0), c1 = at(ob.c0, ob.c1, e, p.u1);
  bound(kin, v, tb, ob, p,
        ob.is_point() ? closest_point_on_segment(r0, r1, c0).distance : closest_points_segments(r0, r1, c0, c1).distance);
}

void CertifiedExact::bound(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                           const Obstacle& ob, Piece& p, double dist) noexcept {
  const Vector3 &r_a = kin.point[p.link - 1], &v_a = v[p.link - 1];
  const Vector3 dr = kin.point[p.link] - r_a, dv = v[p.link] - v_a, e = ob.c1 - ob.c0;
  const double t_b = tb.link[p.link], rho = ob.radius;
  const Vector3 r[2] = {r_a + p.s0 * dr, r_a + p.s1 * dr};
  const Vector3 vel[2] = {v_a + p.s0 * dv, v_a + p.s1 * dv};
  const Vector3 c[2] = {ob.c0 + p.u0 * e, ob.c0 + p.u1 * e};
  // N ≥ f_s on the piece: the piece's clearance d = `dist` − ρ, f_s = (d + ρ)² − ρ²
  // (conventions.md, Capsule rules).
  const double d = std::max(dist - rho, 0.0);
  const double f_s = d * (d + 2.0 * rho);
  // D ≤ its largest corner: bilinear in (s, u); in s the linear part carries −σ² Δrᵀ Δv,
  // zero for a rigid link but not in rounding, so its largest positive excess is added.
  const double speed[2] = {vel[0].norm(), vel[1].norm()};
  double max_d = -kInf;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j) max_d = std::max(max_d, (c[k] - r[j]).dot(vel[j]) + rho * speed[j]);
  const double h = p.s1 - p.s0;
  max_d = t_b * (max_d + 0.25 * h * h * std::max(dr.dot(dv), 0.0));
  // Within rounding of 0, D is no motion toward the obstacle (as exact_delta_at); the rounding
  // scale is ≥ 0, so it is needed only when D is positive.
  const auto noise = [&] {
    return kMotionRoundoff * std::numeric_limits<double>::epsilon() * t_b * std::max(speed[0], speed[1]) *
           (1.0 + ob.c0.norm() + e.norm() + std::max(r[0].norm(), r[1].norm()));
  };
  p.lower = max_d > 0.0 && max_d > noise() ? f_s / max_d : kInf;
  p.upper = kInf;
  if (p.lower >= 1.0) return;  // δ ≤ 1 binds first: the piece leaves the search, U is not needed
  // The second-order bound: exact in u, the chord of ‖v‖ its only approximation in s.
  const PieceQuadratics q = piece_quadratics(r[0], r[1] - r[0], vel[0], vel[1] - vel[0], c[0], c[1] - c[0], rho, t_b);
  double sigma = 0.5;
  p.lower = std::max(p.lower, second_order_lower(q, p.lower, sigma));
  // U: the closed-form minimum over the axis piece at the link point the bound found binding.
  const double s_at = p.s0 + sigma * (p.s1 - p.s0);
  const Obstacle sub = ob.is_point() ? ob : Obstacle::capsule(c[0], c[1], rho);
  const double u = exact_delta_at(r_a + s_at * dr, v_a + s_at * dv, t_b, sub);
  p.upper = u == -kInf ? 0.0 : u;  // inside the obstacle at rounding level: no room above 0
}

CertifiedExactResult CertifiedExact::solve(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                                           ObstacleView obstacles, const CertifiedExactOptions& options,
                                           const LinkObstacleGeometry* geometry) noexcept {
  CertifiedExactResult out;
  size_ = 0;
  double upper = 1.0;
  double dropped = kInf;  // smallest L of a piece the queue could not take: δ stays below it
  for (int i = 1; i <= kin.link_count(); ++i) {
    for (int o = 0; o < obstacles.count(); ++o) {
      const Obstacle& ob = obstacles(i, o);
      const LinkObstacleGeometry g = geometry != nullptr ? geometry[pair_index(i, o, obstacles.count())]
                                                         : link_obstacle_geometry(kin.point[i - 1], kin.point[i], ob);
      if (link_penetrates(kin.point[i - 1], kin.point[i], ob, g)) {
        out.status = Status::Infeasible;
        out.link = i;
        out.obstacle = o;
        out.s = g.s;
        return out;
      }
      Piece root;
      root.link = i;
      root.obstacle = o;
      bound(kin, v, tb, ob, root, g.axis_distance);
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
    const Obstacle& ob = obstacles(top.link, top.obstacle);
    const double link_length = (top.s1 - top.s0) * (kin.point[top.link] - kin.point[top.link - 1]).norm();
    const double axis_length = ob.is_point() ? 0.0 : (top.u1 - top.u0) * (ob.c1 - ob.c0).norm();
    if (out.evaluations + 2 > options.max_evaluations || std::max(link_length, axis_length) < kMinPieceLength ||
        size_ + 1 >= static_cast<int>(heap_.size())) {
      out.budget_spent = true;
      break;
    }
    const Piece parent = pop();
    Piece child[2] = {parent, parent};
    if (link_length >= kMinPieceLength || axis_length < kMinPieceLength) {  // the bound is exact in u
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
