#pragma once
// A dense dual simplex for the small inequality-form LP left by eliminating the task
// equality of eq. (11) (see pathsafe/solvers/native.hpp for the formulation):
//
//   max y_0   s.t.   G_i y + w_i ‖V_{e_i} y + v0_{e_i}‖₁ ≤ h_i,   i = 0 … m−1,   y ∈ R^d,
//
// where rows with w_i = 0 are linear and rows with w_i > 0 stand for the 8 linear rows
// G_i y + w_i sᵀ(V_e y + v0_e) ≤ h_i, s ∈ {±1}³ (the ℓ1 bound of a `sound` corner row).
// Row 0 must be y_0 ≤ h_0 (the δ upper bound): the cold basis {row 0, z_1 = 0, …} is dual
// feasible. Rows with scale_i = 0 are skipped (the caller has already judged them).
//
// A basis is d ids: id ≥ 0 is (row << 3 | sign pattern) — the pattern is 0 for linear rows;
// id < 0 is the artificial row y_j = 0, j = −1 − id ≥ 1 (a free direction not yet needed).
// Storage is sized by reserve(); solve() allocates nothing.

#include <array>
#include <cstdint>
#include <type_traits>

#include <Eigen/Core>

#include "pathsafe/types.hpp"

namespace pathsafe::native {

inline constexpr int kMaxDim = kMaxJoints + 1;  ///< d = 1 + r ≤ 1 + n

/// Basis ids (above): row and ℓ1 sign pattern of an id ≥ 0.
constexpr int basis_id(int row, int pattern) noexcept { return (row << 3) | pattern; }
constexpr int basis_row(int id) noexcept { return id >> 3; }
constexpr int basis_pattern(int id) noexcept { return id & 7; }

using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDim, kMaxDim>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDim, 1>;
/// Points with a velocity map: the chain's, and link points between two chain points that a norm
/// term acts on (ConstraintRow::cone_s ∉ {0, 1}), at most this many.
inline constexpr int kMaxLinkPoints = 128;
inline constexpr int kMaxLpPoints = kMaxPoints + kMaxLinkPoints;
/// Sized once in reserve() (too large for fixed-size storage); only blocks are written per cycle.
/// Row-major: a point coordinate's d + 1 column values are contiguous, as a row of G is.
using PointMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using PointVector = Eigen::VectorXd;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// f(std::integral_constant<int, W>{}) with W = `width` for 1 ≤ width ≤ 9, else with W = 0 (the
/// width only at run time): the LP's short row loops, unrolled for the common sizes (d ≤ 8).
template <class F>
auto with_width(int width, F&& f) {
  switch (width) {
    case 1: return f(std::integral_constant<int, 1>{});
    case 2: return f(std::integral_constant<int, 2>{});
    case 3: return f(std::integral_constant<int, 3>{});
    case 4: return f(std::integral_constant<int, 4>{});
    case 5: return f(std::integral_constant<int, 5>{});
    case 6: return f(std::integral_constant<int, 6>{});
    case 7: return f(std::integral_constant<int, 7>{});
    case 8: return f(std::integral_constant<int, 8>{});
    case 9: return f(std::integral_constant<int, 9>{});
    default: return f(std::integral_constant<int, 0>{});
  }
}

/// The LP's data; the caller fills it every cycle within the reserved sizes.
struct InequalityLp {
  int d = 0;       ///< variables, y = (δ, z)
  int m = 0;       ///< rows
  int points = 0;  ///< chain points, then link points (V has 3·points rows)
  int link_points = 0;  ///< of them, link points between two chain points (the last ones)
  bool has_cones = false;
  RowMatrix G;             ///< m × d (capacity rows × kMaxDim)
  Eigen::VectorXd h;       ///< right-hand sides
  Eigen::VectorXd scale;   ///< a norm of row i (ℓ1 rows: an upper bound over patterns); 0: skip
  Eigen::VectorXd cone_w;  ///< w_i (0: linear row)
  Eigen::VectorXi cone_pt; ///< chain point e_i of an ℓ1 row
  PointMatrix V;           ///< 3·points × (d + 1): point velocities of y's columns, then v0

  void reserve(int max_rows);
};

enum class LpStatus { Optimal, Infeasible, Failed };

struct LpResult {
  LpStatus status = LpStatus::Failed;
  const char* reason = "";
  int iterations = 0;
  int infeasible_row = -1;  ///< the row that proved infeasibility (Farkas), −1 if none
};

class DualSimplex {
 public:
  /// Largest pivot count, as a multiple of (m + d), before giving up (Failed).
  static constexpr int kIterationFactor = 10;

  void reserve(int max_rows);

  /// Solves from `warm` (d ids, nullptr: cold start). A warm basis that is singular or not
  /// dual feasible at this LP's rows is replaced by the cold basis; `warm_used` says which.
  LpResult solve(const InequalityLp& lp, const int* warm) noexcept;

  bool warm_used() const noexcept { return warm_used_; }
  const SmallVector& y() const noexcept { return y_; }
  const std::array<int, kMaxDim>& basis() const noexcept { return ids_; }
  /// Multiplier of basis position p for the true objective (≥ 0 for rows, 0 for artificial
  /// rows at the optimum).
  double multiplier(int p) const noexcept { return Binv_(0, p); }

 private:
  bool load_basis(const InequalityLp& lp, const int* ids) noexcept;
  void cold_basis(const InequalityLp& lp) noexcept;
  bool refactor(int d) noexcept;
  template <int W>
  bool refactor_width(int d) noexcept;  ///< refactor() with d = W known at compile time (0: not)
  void update_point(int d) noexcept;  ///< y = B⁻¹ h_W
  void set_marks(const InequalityLp& lp) noexcept;
  /// Every multiplier ≥ −tol (artificial rows: |λ| ≤ tol), except the positions in `skip`.
  bool dual_feasible(int d, double tol, std::uint64_t skip = 0) const noexcept;
  void multipliers(int d) noexcept;     ///< λ̃ = B⁻ᵀ c̃ into lam_
  void shift_costs(int d) noexcept;     ///< c̃ += (ε_p − λ̃_p) B_p for real rows with λ̃_p < ε_p
  void price(const InequalityLp& lp, bool bland, int& enter, double& violation) noexcept;
  LpStatus dual_phase(const InequalityLp& lp, LpResult& result) noexcept;
  LpStatus primal_phase(const InequalityLp& lp, LpResult& result) noexcept;
  int dual_leaving(int d, double piv, bool bland) const noexcept;
  int primal_leaving(int d, bool bland, std::uint64_t settled) const noexcept;
  void along_direction(const InequalityLp& lp) noexcept;
  int primal_ratio_pass(const InequalityLp& lp, int pass, bool bland, double ynorm, double dnorm, double& t_max,
                        double& t_min) const noexcept;
  bool pivot(int d, int leave, int enter, double hq) noexcept;  ///< basis update; false: singular
  /// Row `id` of the LP (not normalised) into g, h; false if the id is out of range.
  bool materialize(const InequalityLp& lp, int id, SmallVector& g, double& h) const noexcept;
  LpResult run(const InequalityLp& lp) noexcept;

  std::array<int, kMaxDim> ids_{};
  SmallMatrix B_, Binv_, work_;
  SmallVector hW_, y_, g_, wv_, u_, c_, lam_, dir_;
  Eigen::VectorXd Gy_, Gd_;
  PointVector pd_;
  int since_refactor_ = 0;
  Eigen::VectorXi mark_;  ///< per row: bit s set when (row, pattern s) is in the basis
  PointVector pv_;
  bool warm_used_ = false;
  /// Basis positions the last primal phase found to raise δ by less than the pivot test
  /// resolves (rate ≤ kPivotRelative ‖B⁻¹e_p‖∞), one bit each: optimal along them.
  std::uint64_t settled_ = 0;
  static_assert(kMaxDim <= 64, "one bit per basis position");
};

}  // namespace pathsafe::native
