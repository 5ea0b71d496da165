#include "pathsafe/exact_rows.hpp"

#include <algorithm>
#include <cmath>

#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/geometry.hpp"

namespace pathsafe {

namespace {

// A sufficient row within this of its bound [m², relative to 1 + |f|] binds: its piece is split.
constexpr double kBindingSlack = 1e-9;
// The gap is closed at U − L ≤ tolerance · U + this (as the certified exact law).
constexpr double kAbsoluteGap = 1e-12;
// ‖v‖₂ ≥ ‖v‖₁ / √3: the norm weight of a relaxed row for a backend that takes norm rows
// through their ℓ1 bound, so that the row stays a relaxation.
const double kL1Relaxation = 1.0 / std::sqrt(3.0);

}  // namespace

void assemble_piece_rows(const Kinematics& kin, const BrakingTimes& tb, ObstacleView obstacles,
                         const ExactPiece* pieces, int piece_count, bool relaxed, double cone_scale,
                         ConstraintSet& rows, int* row_piece) noexcept {
  rows.clear();
  for (int p = 0; p < piece_count; ++p) {
    const ExactPiece& piece = pieces[p];
    const Obstacle& ob = obstacles(piece.link, piece.obstacle);
    const Vector3& r_a = kin.point[piece.link - 1];
    const Vector3 dr = kin.point[piece.link] - r_a, e = ob.c1 - ob.c0;
    const double s[2] = {piece.s0, piece.s1}, u[2] = {piece.u0, piece.u1};
    const Vector3 r[2] = {r_a + s[0] * dr, r_a + s[1] * dr};
    const Vector3 c[2] = {ob.c0 + u[0] * e, ob.c0 + u[1] * e};
    const double rho = ob.radius, t_b = tb.link[piece.link];
    // Sufficient: f at corner (j, k) is the tangent plane of the convex N at the piece's
    // closest points x* (where N = f_s = d² + 2ρd), T(x_c) = f_s + ∇N(x*) · (x_c − x*). T ≤ N, and
    // T ≥ f_s on the piece (x* minimises N there), so these rows allow at least the piece's `sound`
    // rows; D − T is bilinear and convex in s, so D ≤ T at the corners gives D ≤ N on the piece.
    double f[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
    if (!relaxed) {
      Vector3 r_near, c_near;
      if (ob.is_point()) {
        r_near = closest_point_on_segment(r[0], r[1], c[0]).closest;
        c_near = c[0];
      } else {
        const SegmentSegment ss = closest_points_segments(r[0], r[1], c[0], c[1]);
        r_near = ss.c1;
        c_near = ss.c2;
      }
      const Vector3 w = c_near - r_near;
      const double d = std::max(w.norm() - rho, 0.0);
      const double f_s = d * (d + 2.0 * rho);
      for (int k = 0; k < 2; ++k)
        for (int j2 = 0; j2 < 2; ++j2)
          f[k][j2] = f_s + std::max(2.0 * w.dot((c[k] - c_near) - (r[j2] - r_near)), 0.0);
    }
    ConstraintRow row;
    row.link = piece.link;
    row.obstacle = piece.obstacle;
    row.kind = RowKind::Corner;
    row.braking_time = t_b;
    row.cone_weight = t_b * rho * (relaxed ? cone_scale : 1.0);
    for (int k = 0; k < (ob.is_point() ? 1 : 2); ++k) {
      for (int j = 0; j < 2; ++j) {
        // t_b [(c_k − r_j)ᵀ v(s_j) + ρ ‖v(s_j)‖], v(s) = (1 − s) v_a + s v_b.
        const Vector3 g = c[k] - r[j];
        row.corner = 2 * k + j;
        row.g_a = (1.0 - s[j]) * g;
        row.g_b = s[j] * g;
        row.cone_s = s[j];
        row.f = relaxed ? std::max(g.squaredNorm() - rho * rho, 0.0) : f[k][j];
        if (rows.push(row) && row_piece != nullptr) row_piece[rows.size() - 1] = p;
      }
    }
  }
}

ExactRefinement::ExactRefinement(int max_pairs, int max_pieces)
    : pieces_(static_cast<size_t>(std::max({max_pairs, max_pieces, 1}))),
      row_piece_(4 * pieces_.size()),
      binding_(pieces_.size()),
      relaxed_(4 * static_cast<int>(pieces_.size())) {}

bool ExactRefinement::seed(const Problem& problem, Solution& out) noexcept {
  const Kinematics& kin = *problem.kin;
  count_ = 0;
  for (int i = 1; i <= kin.link_count(); ++i) {
    for (int o = 0; o < problem.obstacles.count(); ++o) {
      double s = 0.0;
      if (link_penetrates(kin.point[i - 1], kin.point[i], problem.obstacles(i, o), s)) {
        out.stop(kin.dof, Status::Infeasible, "an obstacle penetrates a link: eq. (2) fails at delta = 0");
        return false;
      }
      if (count_ >= static_cast<int>(pieces_.size())) {
        out.stop(kin.dof, Status::Failed, "more link-obstacle pairs than the refinement holds");
        return false;
      }
      const double u1 = problem.obstacles(i, o).is_point() ? 0.0 : 1.0;
      pieces_[static_cast<size_t>(count_++)] = ExactPiece{i, o, 0.0, 1.0, 0.0, u1};
    }
  }
  return true;
}

int ExactRefinement::mark(const Kinematics& kin, const ConstraintSet& rows, const JointVector& qdot, bool l1,
                          double slack, int also_row) noexcept {
  point_velocities(kin, qdot, v_);
  int marked = 0;
  for (int k = 0; k < rows.size(); ++k) {
    // The row as the backend solved it: its norm term, or that term's ℓ1 bound.
    const ConstraintRow& row = rows[k];
    const Vector3& v_a = v_[static_cast<size_t>(row.link - 1)];
    const Vector3& v_b = v_[static_cast<size_t>(row.link)];
    const Vector3 v_e = row.cone_velocity(v_a, v_b);
    const double norm = l1 ? v_e.lpNorm<1>() : v_e.norm();
    const double lhs = row.linear(v_a, v_b) + (row.has_cone() ? row.cone_weight * norm : 0.0);
    if (k == also_row || lhs - row.f > -slack * (1.0 + std::abs(row.f))) {
      char& b = binding_[static_cast<size_t>(row_piece_[static_cast<size_t>(k)])];
      marked += b == 0;
      b = 1;
    }
  }
  return marked;
}

void ExactRefinement::split_marked(const Kinematics& kin, ObstacleView obstacles) noexcept {
  const int before = count_;
  for (int p = 0; p < before && count_ < static_cast<int>(pieces_.size()); ++p) {
    if (!binding_[static_cast<size_t>(p)]) continue;
    ExactPiece& piece = pieces_[static_cast<size_t>(p)];
    const Obstacle& ob = obstacles(piece.link, piece.obstacle);
    const double link_length = (piece.s1 - piece.s0) * (kin.point[piece.link] - kin.point[piece.link - 1]).norm();
    const double axis_length = (piece.u1 - piece.u0) * (ob.c1 - ob.c0).norm();
    ExactPiece other = piece;
    if (link_length >= axis_length) {
      piece.s1 = other.s0 = 0.5 * (piece.s0 + piece.s1);
    } else {
      piece.u1 = other.u0 = 0.5 * (piece.u0 + piece.u1);
    }
    pieces_[static_cast<size_t>(count_++)] = other;
  }
}

void ExactRefinement::solve(Problem problem, Solver& solver, const CertifiedExactOptions& options,
                            ConstraintSet& rows, Solution& out) noexcept {
  const Kinematics& kin = *problem.kin;
  const BrakingTimes& tb = *problem.braking_times;
  out.certificate = Certificate{};
  if (!seed(problem, out)) return;
  const bool l1 = !solver.exact_norm_rows(problem.formulation);
  Certificate& cert = out.certificate;
  cert.present = true;
  double upper = 1.0;
  for (int round = 0;; ++round) {
    assemble_piece_rows(kin, tb, problem.obstacles, pieces_.data(), count_, false, 1.0, rows, row_piece_.data());
    problem.rows = &rows;
    solver.solve(problem, out);
    ++cert.evaluations;
    if (out.status != Status::Optimal) {  // a stop proves nothing about the optimum
      cert = Certificate{};
      return;
    }
    std::fill(binding_.begin(), binding_.begin() + count_, 0);
    if (mark(kin, rows, out.qdot, l1, kBindingSlack, out.binding_row) == 0) {
      upper = out.delta;  // no row limits δ: the answer is optimal under eq. (2) as well
      break;
    }
    assemble_piece_rows(kin, tb, problem.obstacles, pieces_.data(), count_, true, l1 ? kL1Relaxation : 1.0,
                        relaxed_, nullptr);
    problem.rows = &relaxed_;
    relaxed_solution_.qdot.setZero(kin.dof);
    solver.solve(problem, relaxed_solution_);
    ++cert.evaluations;
    const bool relaxed_ok = relaxed_solution_.status == Status::Optimal;
    if (relaxed_ok) upper = std::min(upper, relaxed_solution_.delta);
    upper = std::max(upper, out.delta);
    if (upper - out.delta <= options.tolerance * upper + kAbsoluteGap) break;
    // Also the pieces that keep δ from the relaxed answer: their rows fail at its q̇.
    if (relaxed_ok) mark(kin, rows, relaxed_solution_.qdot, false, 0.0, -1);
    if (round + 1 >= kMaxRounds || cert.evaluations + 2 > options.max_evaluations ||
        count_ >= static_cast<int>(pieces_.size())) {
      cert.budget_spent = true;
      break;
    }
    split_marked(kin, problem.obstacles);
  }
  cert.upper = upper;
  cert.gap = upper > 0.0 ? (upper - out.delta) / upper : 0.0;
}

}  // namespace pathsafe
