#pragma once
// The safety rows of eqs. (8)–(9) and the `sound` capsule rule (conventions.md, Capsule rules).
//
// For link i (r_a = P_{i−1}, r_b = P_i) and one obstacle, with f = max(d, 0)², d the
// clearance, the paper's two rows are
//   t_b,i (r_obst − r_a)ᵀ J_a q̇                          ≤ f      (s = 0)
//   t_b,i [(r_obst − r_a)ᵀ J_b − (r_b − r_a)ᵀ J_a] q̇     ≤ f      (s = 1)
// Each row is stored in point-velocity form, so that it can be evaluated from v_a = J_a q̇,
// v_b = J_b q̇ without forming E (eq. 14), or expanded into E (eq. 11):
//   row(q̇) = t_b (g_aᵀ v_a + g_bᵀ v_b) + w ‖v_e‖   ≤ f,
// where the cone term w ‖v_e‖ (w = t_b ρ) appears only in `sound` capsule rows
//   t_b [(c_k − r_e)ᵀ v_e + ρ ‖v_e‖] ≤ f_s,  k ∈ {0, 1}, e ∈ {a, b},
// with f_s = d² + 2ρd, the minimum of ‖c(u) − r_s‖² − ρ² over link and axis (d ≥ 0, else 0).

#include <vector>

#include "pathsafe/kinematics.hpp"
#include "pathsafe/obstacle.hpp"
#include "pathsafe/one_variable_lp.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe {

/// How a capsule obstacle enters the rows (conventions.md, Capsule rules).
enum class CapsuleRule {
  Nearest,  ///< the paper's practice: r_obst = surface point nearest the link; not sufficient
  Sound,    ///< four corner rows with a norm term; sufficient for every point of the capsule
};

/// Which row of a link–obstacle pair this is.
enum class RowKind : int {
  Start = 0,  ///< s = 0 row of eq. (9)
  End = 1,    ///< s = 1 row of eq. (9)
  Corner = 2, ///< `sound` corner row (capsule end k, link end e)
};

struct ConstraintRow {
  int link = 0;          ///< 1-based link index (n + 1 is the tool)
  int obstacle = 0;      ///< index into the obstacle list
  RowKind kind = RowKind::Start;
  int corner = 0;        ///< for Corner rows: 2 k + e (k capsule end, e = 0 for a, 1 for b)
  double braking_time = 0.0;  ///< t_b,i including t_react + t_comm [s]
  Vector3 g_a = Vector3::Zero();  ///< coefficient of v_a [m]
  Vector3 g_b = Vector3::Zero();  ///< coefficient of v_b [m]
  double cone_weight = 0.0;       ///< w = t_b ρ [s·m]; 0 for linear rows
  double cone_s = 0.0;            ///< the norm term acts on v(s) = (1 − s) v_a + s v_b (0: v_a, 1: v_b)
  double f = 0.0;                 ///< d², or d² + 2ρd in `sound` corner rows; d = max(clearance, 0) [m²]

  /// Linear part t_b (g_aᵀ v_a + g_bᵀ v_b) [m²].
  double linear(const Vector3& v_a, const Vector3& v_b) const noexcept {
    return braking_time * (g_a.dot(v_a) + g_b.dot(v_b));
  }
  /// Full left-hand side row(q̇) for the given link end velocities [m²].
  double lhs(const Vector3& v_a, const Vector3& v_b) const noexcept {
    return has_cone() ? cone_lhs(v_a, v_b) : linear(v_a, v_b);
  }
  /// lhs() of a row with a norm term (kept out of line: the linear rows are the hot path).
  double cone_lhs(const Vector3& v_a, const Vector3& v_b) const noexcept;
  /// Left-hand side at the chain's point velocities.
  double lhs(const PointVelocities& v) const noexcept { return lhs(v[link - 1], v[link]); }
  bool has_cone() const noexcept { return cone_weight > 0.0; }
  /// The velocity under the norm term, v(cone_s).
  Vector3 cone_velocity(const Vector3& v_a, const Vector3& v_b) const noexcept {
    return cone_s == 0.0 ? v_a : cone_s == 1.0 ? v_b : Vector3(v_a + cone_s * (v_b - v_a));
  }
};

/// Clearance bookkeeping of one assembly: the smallest clearance and where it is.
struct Clearance {
  double min_clearance = 0.0;  ///< [m]; negative when penetrating; +inf with no obstacles
  int link = 0;
  int obstacle = -1;
};

/// Rows for one cycle, in storage reserved once: assembling never allocates once
/// `capacity()` is large enough (see `rows_needed`).
class ConstraintSet {
 public:
  ConstraintSet() = default;
  explicit ConstraintSet(int capacity) { reserve(capacity); }
  void reserve(int capacity) { rows_.resize(static_cast<size_t>(capacity)); }
  int capacity() const noexcept { return static_cast<int>(rows_.size()); }
  int size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  bool overflowed() const noexcept { return overflowed_; }
  void clear() noexcept {
    size_ = 0;
    overflowed_ = false;
  }
  /// Appends a row; returns false (and marks the set overflowed) when full.
  bool push(const ConstraintRow& row) noexcept {
    ConstraintRow* slot = append();
    if (slot != nullptr) *slot = row;
    return slot != nullptr;
  }
  /// The next row's storage, to be filled in place (every field: it holds an old row), or
  /// nullptr (and the set marked overflowed) when full.
  ConstraintRow* append() noexcept {
    if (size_ >= capacity()) {
      overflowed_ = true;
      return nullptr;
    }
    return &rows_[static_cast<size_t>(size_++)];
  }
  const ConstraintRow& operator[](int k) const noexcept { return rows_[static_cast<size_t>(k)]; }
  const ConstraintRow* begin() const noexcept { return rows_.data(); }
  const ConstraintRow* end() const noexcept { return rows_.data() + size_; }

  Clearance clearance;

 private:
  std::vector<ConstraintRow> rows_;
  int size_ = 0;
  bool overflowed_ = false;
};

/// Upper bound on the rows for `links` links and `obstacles` obstacles under `rule`.
int rows_needed(int links, int obstacles, CapsuleRule rule) noexcept;

/// Clearance d between link segment [r_a, r_b] and an obstacle (negative when penetrating),
/// with r_obst of the `nearest` rule (the surface point nearest the link, or the axis point
/// when d ≤ 0).
struct LinkObstacleGeometry {
  double clearance = 0.0;           ///< d [m]
  Vector3 r_obst = Vector3::Zero();  ///< nearest-rule obstacle point [m]
  double s = 0.0;                    ///< link parameter of the closest point
  double axis_distance = 0.0;        ///< link–axis (or link–point) distance, d + ρ before rounding [m]
};
LinkObstacleGeometry link_obstacle_geometry(const Vector3& r_a, const Vector3& r_b,
                                            const Obstacle& obstacle) noexcept;

/// Where pair (link i, obstacle o) of `count` obstacles sits in a link-major list (min_clearance's
/// `each`): (i − 1) · count + o.
constexpr int pair_index(int link, int obstacle, int count) noexcept { return (link - 1) * count + obstacle; }

/// Optionally, the pairs' rows evaluated at the chain's point velocities v while they are
/// assembled, as evaluate_rows does: `values` holds `capacity` entries.
struct RowValues {
  const PointVelocities* v = nullptr;
  EvaluatedRow* values = nullptr;
  int capacity = 0;
};

struct RowEvaluation {
  Clearance clearance;      ///< as ConstraintSet::clearance
  int count = 0;            ///< entries written (those that can_bind)
  bool overflowed = false;  ///< more rows or entries than there is storage for
};

/// Assembles every row for every link against every obstacle (eqs. 8–9, conventions.md rules),
/// and with `at.v` also evaluates them as evaluate_rows does. Obstacles are passed as a view so
/// that callers keep their own storage.
RowEvaluation assemble_rows(const Kinematics& kin, const BrakingTimes& tb, ObstacleView obstacles, CapsuleRule rule,
                            ConstraintSet& rows, const RowValues& at = RowValues{}) noexcept;
inline void assemble_rows(const Kinematics& kin, const BrakingTimes& tb, const Obstacle* obstacles,
                          int obstacle_count, CapsuleRule rule, ConstraintSet& rows) noexcept {
  assemble_rows(kin, tb, ObstacleView(obstacles, obstacle_count), rule, rows);
}

/// The rows of assemble_rows, in its order, on the line q̇(δ) = δ q̇_nom (eq14) without being
/// stored: v = J_P q̇_nom. A pair's rows share b = f, so at δ ≥ 0 they hold together exactly
/// when the largest does: one entry per pair, a = max_k row_k(q̇_nom) (NaN if any is). A pair
/// that cannot bind on [0, 1] (can_bind) is left out: no solve or re-check reads anything there.
RowEvaluation evaluate_rows(const Kinematics& kin, const BrakingTimes& tb, ObstacleView obstacles, CapsuleRule rule,
                            const PointVelocities& v, EvaluatedRow* values, int capacity) noexcept;

/// The rows of assemble_rows, in its order, on the line q̇(δ) = δ u + w (eq12) without being
/// stored: v_u = J_P u, v_w = J_P w, one entry per row that can_bind. Only for linear rows (`nearest`): under
/// `sound` nothing is written and the result is marked overflowed.
RowEvaluation evaluate_rows_on_line(const Kinematics& kin, const BrakingTimes& tb, ObstacleView obstacles,
                                    CapsuleRule rule, const PointVelocities& v_u, const PointVelocities& v_w,
                                    EvaluatedRow* values, int capacity) noexcept;

/// Link–obstacle pairs' two `nearest` rows of eq. (9), compact: Start t_b wᵀ v_a ≤ f and End
/// t_b ((r_a − r_b)ᵀ v_a + wᵀ v_b) ≤ f, w = r_obst − r_a; r_a, r_b and t_b are the link's. Pair p
/// is assemble_rows's rows 2p (Start) and 2p + 1 (End), link-major: link 1 + p / per_link,
/// obstacle p % per_link. Held as columns (w_x, w_y, w_z, f), a sixth of the rows' storage, so
/// that two pairs are one packet, and the End row's (r_a − r_b)ᵀ v_a is evaluated once per link.
/// A read-only view; `f == nullptr` means none was given.
struct PaperPairs {
  const double* w_x = nullptr;  ///< w = r_obst − r_a per pair [m], its x (then y, z)
  const double* w_y = nullptr;
  const double* w_z = nullptr;
  const double* f = nullptr;    ///< d² per pair, d = max(clearance, 0) [m²]
  int count = 0;
  int per_link = 0;             ///< the obstacle count
  bool given() const noexcept { return f != nullptr; }
  int rows() const noexcept { return 2 * count; }
  Vector3 w(int p) const noexcept { return Vector3(w_x[p], w_y[p], w_z[p]); }
  int link(int p) const noexcept { return 1 + p / per_link; }
  int obstacle(int p) const noexcept { return p % per_link; }
};

/// Storage for the columns of up to `capacity` pairs, sized once.
class PairStorage {
 public:
  explicit PairStorage(int capacity = 0) : columns_(4 * static_cast<size_t>(capacity)), capacity_(capacity) {}
  int capacity() const noexcept { return capacity_; }
  /// Column c: 0, 1, 2 for w's x, y, z; 3 for f.
  double* column(int c) noexcept { return columns_.data() + static_cast<size_t>(c) * static_cast<size_t>(capacity_); }
  /// The first `count` pairs, `per_link` for each link.
  PaperPairs view(int count, int per_link) const noexcept {
    const double* x = columns_.data();
    const size_t n = static_cast<size_t>(capacity_);
    return PaperPairs{x, x + n, x + 2 * n, x + 3 * n, count, per_link};
  }

 private:
  std::vector<double> columns_;
  int capacity_ = 0;
};

/// The pairs of assemble_rows under `nearest`, in its order, without storing its rows, into
/// `pairs` (count: the pairs written). Under `sound` nothing is written and the result is
/// marked overflowed.
RowEvaluation assemble_pairs(const Kinematics& kin, const BrakingTimes& tb, ObstacleView obstacles, CapsuleRule rule,
                             PairStorage& pairs) noexcept;

/// Row k of the pairs (pair k / 2) as assemble_rows stores it.
ConstraintRow paper_row(const Kinematics& kin, const BrakingTimes& tb, PaperPairs pairs, int k) noexcept;

/// row(q̇) − f of every row of the pairs at the chain's point velocities v, bit for bit
/// ConstraintRow::lhs − f of the stored rows; with `excess`, each into excess[0 … pairs.rows()).
/// Returns the largest, or 0 if none is positive (NaN if any is, or if per_link < 1 with pairs).
double paper_excess(const Kinematics& kin, const BrakingTimes& tb, PaperPairs pairs, const PointVelocities& v,
                    double* excess = nullptr) noexcept;

/// The smallest link–obstacle clearance and where it is (+inf with no obstacles). With `each`,
/// also every pair's geometry, link-major (at pair_index), so that an
/// `exact` solve and its re-check need not compute the distances again.
Clearance min_clearance(const Kinematics& kin, ObstacleView obstacles, LinkObstacleGeometry* each = nullptr) noexcept;

}  // namespace pathsafe
