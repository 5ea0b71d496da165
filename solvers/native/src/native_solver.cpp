#include "pathsafe/solvers/native.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <vector>

#include "dual_simplex.hpp"
#include "pathsafe/eq12.hpp"
#include "pathsafe/eq14.hpp"
#include "pathsafe/certified_exact.hpp"
#include "pathsafe/null_space.hpp"
#include "pathsafe/one_variable_lp.hpp"

namespace pathsafe {

namespace {

using native::InequalityLp;
using native::kMaxDim;
using native::kMaxLpPoints;
using native::LpStatus;
using native::PointMatrix;
using native::with_width;

// Relative tolerance of the task equality after a solve: half the cycle's, so that an answer
// this solver returns always passes the cycle's own check.
constexpr double kEqualityCheck = 0.5 * kCycleEqualityTolerance;
// Speed-limit violation accepted by the self-check [rad/s] per (1 + q̇_max).
constexpr double kSpeedCheck = 1e-9;
// The self-check's verdict on a safety row beyond kRowCheckTolerance (the cycle's own re-check
// bound), one message for the line and the rows-at-q̇ checks.
constexpr const char* kRowDefect = "native: answer violates a safety row beyond 1e-9 m^2 (ill-conditioned)";
// Violation [m²] per (1 + f) up to which row generation leaves a safety row out of the LP: the
// dual simplex's own feasibility tolerance (1e-12), far below the cycle's re-check (1e-9 m²).
constexpr double kGenerationSlack = 1e-12;
// Violation [row units] per (1 + |h|) of a zero row (d ≥ 2) that still counts as satisfied.
constexpr double kZeroRowSlack = 1e-12;
// Null-space speed [rad/s] beyond which an eq. 11 vertex is re-checked here, and, if the check
// fails, the box |z_j| ≤ this on every null-space coordinate of a re-solve. Where the LP's
// optimal face is unbounded in z (no speed limits), the simplex can stop at a vertex of 10⁷
// rad/s that no row check resolves in double precision, while another vertex with the same δ
// moves at tens; no joint reaches 10³ rad/s, and there rounding of a row stays ~1e-12 m².
constexpr double kNullMotionBox = 1e3;
// Bound rows besides the safety rows: δ ≤ hi, −δ ≤ −lo, 2 per joint (speed limits), 2 per
// null-space coordinate (its box: small σ, or a re-solve's), at most dof of them.
constexpr int extra_rows(int dof) noexcept { return 2 + 4 * dof; }

/// n × (d + 1): q̇(y) = Mq.leftCols(d) y + Mq.col(d).
using ColumnMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxDim + 1>;

struct Signature {
  Formulation formulation = Formulation::Eq14;
  CapsuleRule rule = CapsuleRule::Nearest;
  int d = 0, m = 0, safety = 0, rank = 0, limited = 0, boxes = 0;  // m: the bound rows
  bool operator==(const Signature& o) const noexcept {
    return formulation == o.formulation && rule == o.rule && d == o.d && m == o.m && safety == o.safety &&
           rank == o.rank && limited == o.limited && boxes == o.boxes;
  }
};

// The verdict of eq14's and eq12's one-variable LP into `out`: the binding row, and δ when
// Optimal (true; the caller sets q̇ along its line), else a stop with the status's reason.
bool take_line_result(const OneVariableLp::Result& r, int n, Solution& out) noexcept {
  out.binding_row = r.binding;
  if (r.status != Status::Optimal) {
    out.stop(n, r.status, r.status == Status::Infeasible ? "no delta in [0, 1] satisfies the rows"
                                                            : "non-finite row coefficients");
    return false;
  }
  out.status = Status::Optimal;
  out.delta = r.delta;
  return true;
}

// The safety rows: the caller's pairs' (row k of pair k / 2), else its stored rows.
int safety_rows(const Problem& pb) noexcept {
  return pb.paper_pairs.given() ? pb.paper_pairs.rows() : pb.rows->size();
}
// Safety row k: stored, or built from its pair into `local`.
const ConstraintRow& safety_row(const Problem& pb, int k, ConstraintRow& local) noexcept {
  if (!pb.paper_pairs.given()) return (*pb.rows)[k];
  local = paper_row(*pb.kin, *pb.braking_times, pb.paper_pairs, k);
  return local;
}

// The recursion of point_velocities() for the cols = d + 1 columns of Mq at once, into V's first
// 3 · point_count() rows: V_k = V_{k−1} + Ω_k × (P_k − P_{k−1}) [+ z_{k−1} Mq_{k−1,:} if
// prismatic], Ω_k = Σ_{revolute j ≤ k} z_{j−1} Mq_{j−1,:}. W = cols when known at compile time
// (with_width), else 0; each row is kept in registers as it is carried to the next point.
template <int W>
void chain_columns(const Kinematics& kin, const ColumnMatrix& Mq, int cols, PointMatrix& V) noexcept {
  constexpr int C = W > 0 ? W : Eigen::Dynamic;
  using Row = Eigen::Matrix<double, 1, C, Eigen::RowMajor, 1, (W > 0 ? W : kMaxDim + 1)>;
  Row wx = Row::Zero(cols), wy = Row::Zero(cols), wz = Row::Zero(cols);  // Ω's rows
  Row vx = Row::Zero(cols), vy = Row::Zero(cols), vz = Row::Zero(cols);  // V at the last point
  const auto store = [&](int k) {
    V.template block<1, C>(3 * k, 0, 1, cols) = vx;
    V.template block<1, C>(3 * k + 1, 0, 1, cols) = vy;
    V.template block<1, C>(3 * k + 2, 0, 1, cols) = vz;
  };
  const auto advance = [&](const Vector3& dp) {
    vx = vx + dp.z() * wy - dp.y() * wz;
    vy = vy + dp.x() * wz - dp.z() * wx;
    vz = vz + dp.y() * wx - dp.x() * wy;
  };
  store(0);
  const int n = kin.dof;
  for (int k = 1; k <= n; ++k) {
    const Vector3& z = kin.z[static_cast<size_t>(k - 1)];
    const Row m = Mq.template block<1, C>(k - 1, 0, 1, cols);
    const bool prismatic = kin.is_prismatic(k - 1);
    if (!prismatic) {
      wx += z.x() * m;
      wy += z.y() * m;
      wz += z.z() * m;
    }
    advance(kin.point[static_cast<size_t>(k)] - kin.point[static_cast<size_t>(k - 1)]);
    if (prismatic) {
      vx += z.x() * m;
      vy += z.y() * m;
      vz += z.z() * m;
    }
    store(k);
  }
  if (kin.has_tool) {
    advance(kin.point[static_cast<size_t>(n + 1)] - kin.point[static_cast<size_t>(n)]);
    store(n + 1);
  }
}

}  // namespace

struct NativeSolver::Impl {
  bool warm_enabled = true;
  NativeStats stats;
  int dof = -1;          // prepared robot's joints (−1: not prepared)
  int max_rows = 0;      // safety rows the workspace holds
  // exact
  CertifiedExact certified;
  // eq12
  JointVector u, w;
  PointVelocities v_u{}, v_w{}, v_check{};  // eq12, and eq11 with d = 1
  // eq11
  TaskNullSpace svd;
  ColumnMatrix Mq;
  JointVector column;
  InequalityLp lp;
  native::DualSimplex simplex;
  Eigen::VectorXi source;  // LP row → safety row (safety_row's k; −1: a bound row)
  native::SmallVector y;
  TaskVector target;
  // d = 1: the rows on the line δ u + w (the caller's, or own_line when no row has a norm term),
  // which check_answer reads as δ a ≤ b; none: it checks the rows at q̇.
  EvaluatedRows line;
  std::vector<EvaluatedRow> own_line;
  // Row generation (eq11 with d ≥ 2): the LP holds the bound rows, then only the safety
  // rows that the last basis held or that a round's answer violated; held[k] marks row k.
  std::vector<unsigned char> held;
  std::vector<int> joining;  // the rows joining the LP in one round
  std::vector<double> excess;  // every row's excess at a round's q̇, from Problem::paper_pairs
  int bound_rows = 0;        // LP rows before the safety rows
  // Set when the answer came from generation: at least the largest excess of the rows left out, at the
  // last round's q̇ (check_answer's), which that round evaluated.
  bool generated_answer = false;
  double left_out_excess = 0.0;
  // warm start
  bool have_basis = false;
  Signature basis_signature;
  std::array<int, kMaxDim> basis{};
  std::array<int, kMaxDim> basis_source{};  // the basis position's safety row, −1 none

  void solve_eq14(const Problem& pb, Solution& out) noexcept;
  void solve_eq12(const Problem& pb, Solution& out) noexcept;
  void solve_exact(const Problem& pb, Solution& out) noexcept;
  void solve_eq11(const Problem& pb, Solution& out) noexcept;
  void finish_eq11(const char* defect, int n, Solution& out) noexcept;
  // The steps of solve_eq11.
  bool consistent_deltas(const TaskVector& xdot, const TaskVector& fb, int rank, double& lo, double& hi) const noexcept;
  void eliminate_task(const TaskVector& xdot, const TaskVector& fb, int rank, int n) noexcept;
  bool solve_line(const Problem& pb, double lo, double hi, Solution& out) noexcept;
  bool take_line_solution(const OneVariableLp::Result& res, int lp_rows, int n, Solution& out) noexcept;
  bool solve_simplex(const Problem& pb, int d, int m, const int* warm, Solution& out) noexcept;
  Signature signature(const Problem& pb, int d, int bounds, int rank, int limited) const noexcept;
  const int* seed_rows(const Problem& pb, const Signature& sig, int& m) noexcept;
  int add_violated_rows(const Problem& pb, int d, int m) noexcept;
  int join_rows(const Problem& pb, int count, double worst, int d, int m) noexcept;
  void keep_basis(const Signature& sig) noexcept;
  bool solve_boxed(const Problem& pb, int d, double lo, double hi, int rank, int boxes_to, double null_box,
                   Solution& out) noexcept;
  bool solve_rounds(const Problem& pb, int d, double lo, double hi, int& m, const int* warm, Solution& out) noexcept;
  // The LP point of link `link` at s ∈ (0, 1), made once per build: V's rows (1 − s) V_a + s V_b.
  std::array<int, native::kMaxLinkPoints> link_point_link{};
  std::array<double, native::kMaxLinkPoints> link_point_s{};
  int link_point(int link, double s, int cols) noexcept;
  int build_bounds(const Problem& pb, int d, double lo, double hi, int rank, int boxes_to, double null_box,
                   int& limited) noexcept;
  void column_velocities(const Kinematics& kin, int cols) noexcept;
  int add_safety_rows(const Problem& pb, const int* which, int count, int d, int m) noexcept;
  const char* check_answer(const Problem& pb, int d, bool check_rows, Solution& out) noexcept;
};

NativeSolver::NativeSolver() : impl_(std::make_unique<Impl>()) {}
NativeSolver::~NativeSolver() = default;
NativeSolver::NativeSolver(NativeSolver&&) noexcept = default;
NativeSolver& NativeSolver::operator=(NativeSolver&&) noexcept = default;

bool NativeSolver::supports(Formulation f, CapsuleRule rule) const noexcept {
  (void)rule;  // eq11 `sound` through the ℓ1 bound; the others exactly
  return f == Formulation::Eq14 || f == Formulation::Eq12 || f == Formulation::Eq11 || f == Formulation::Exact;
}

void NativeSolver::prepare(const Robot& robot, int max_rows) {
  Impl& s = *impl_;
  const int n = robot.dof();
  s.dof = n;
  s.max_rows = std::max(max_rows, 0);
  s.certified = CertifiedExact(s.max_rows);  // rows ≥ link–obstacle pairs under either rule
  const int cap = s.max_rows + extra_rows(n);
  s.u.setZero(n);
  s.column.setZero(n);
  s.w.setZero(n);
  s.Mq.setZero(n, kMaxDim + 1);
  s.lp.reserve(cap);
  s.own_line.resize(static_cast<size_t>(s.max_rows));
  s.held.assign(static_cast<size_t>(s.max_rows), 0);
  s.joining.assign(static_cast<size_t>(s.max_rows), 0);
  s.excess.assign(static_cast<size_t>(s.max_rows), 0.0);
  s.simplex.reserve(cap);
  s.source.setConstant(cap, -1);
  s.y.setZero(kMaxDim);
  s.target.setZero(6);
  // Run the SVD once so that every member has been shaped (fixed maximum sizes: no heap).
  s.svd.compute(TaskJacobian::Identity(std::min(6, std::max(n, 1)), std::max(n, 1)));
  s.have_basis = false;
  s.stats = NativeStats{};
}

void NativeSolver::set_warm_start(bool enabled) noexcept {
  impl_->warm_enabled = enabled;
  if (!enabled) impl_->have_basis = false;
}

void NativeSolver::reset_warm_start() noexcept { impl_->have_basis = false; }

const NativeStats& NativeSolver::last_stats() const noexcept { return impl_->stats; }

void NativeSolver::solve(const Problem& pb, Solution& out) noexcept {
  Impl& s = *impl_;
  const int n = pb.robot != nullptr ? pb.robot->dof() : 0;
  s.stats = NativeStats{};
  out.binding_row = -1;
  out.reason = "";
  try {
    if (pb.robot == nullptr || pb.kin == nullptr || pb.rows == nullptr || pb.kin->dof != n ||
        (pb.paper_pairs.given() && pb.braking_times == nullptr)) {
      out.stop(n, Status::Failed, "native: incomplete problem");
      return;
    }
    if (s.dof != n || safety_rows(pb) > s.max_rows) {
      out.stop(n, Status::Failed, "native: not prepared for this robot or row count");
      return;
    }
    switch (pb.formulation) {
      case Formulation::Eq14: return s.solve_eq14(pb, out);
      case Formulation::Eq12: return s.solve_eq12(pb, out);
      case Formulation::Exact: return s.solve_exact(pb, out);
      case Formulation::Eq11: return s.solve_eq11(pb, out);
    }
    out.stop(n, Status::Failed, "native: unknown formulation");
  } catch (...) {
    out.stop(n, Status::Failed, "native: internal error");
  }
}

void NativeSolver::Impl::solve_eq14(const Problem& pb, Solution& out) noexcept {
  const int n = pb.robot->dof();
  if (pb.qdot_nom == nullptr || pb.v_nom == nullptr || pb.qdot_nom->size() != n) {
    out.stop(n, Status::Failed, "native: eq14 needs the nominal joint velocity");
    return;
  }
  const OneVariableLp::Result r = pathsafe::solve_eq14(pb);
  if (take_line_result(r, n, out)) out.qdot = r.delta * *pb.qdot_nom;
}

void NativeSolver::Impl::solve_eq12(const Problem& pb, Solution& out) noexcept {
  const int n = pb.robot->dof();
  if (pb.J == nullptr || pb.xdot == nullptr || pb.feedback == nullptr) {
    out.stop(n, Status::Failed, "native: eq12 needs J, x' and K eps");
    return;
  }
  OneVariableLp::Result on_line;
  if (solve_eq12_on_line(pb, on_line, out.qdot)) {  // the caller's u, w and rows on their line
    take_line_result(on_line, n, out);
    return;
  }
  if (eq12_line(*pb.J, *pb.xdot, *pb.feedback, u, w) != Status::Optimal) {
    out.stop(n, Status::Singular, "J is not square or is singular (smallest singular value below 1e-6)");
    return;
  }
  point_velocities(*pb.kin, u, v_u);
  point_velocities(*pb.kin, w, v_w);
  const OneVariableLp::Result r = pathsafe::solve_eq12(*pb.rows, v_u, v_w);
  if (take_line_result(r, n, out)) out.qdot = r.delta * u + w;
}

void NativeSolver::Impl::solve_exact(const Problem& pb, Solution& out) noexcept {
  const int n = pb.robot->dof();
  if (pb.qdot_nom == nullptr || pb.v_nom == nullptr || pb.braking_times == nullptr ||
      pb.qdot_nom->size() != n || !pb.obstacles.valid()) {
    out.stop(n, Status::Failed, "native: exact needs q'_nom, braking times and obstacles");
    return;
  }
  const CertifiedExactResult r = certified.solve(*pb.kin, *pb.v_nom, *pb.braking_times, pb.obstacles, pb.exact, pb.pair_geometry);
  out.certificate = Certificate{true, r.upper, r.gap, r.evaluations, r.budget_spent};
  if (r.status != Status::Optimal || !std::isfinite(r.delta)) {
    out.stop(n, r.status == Status::Optimal ? Status::Failed : r.status,
             r.status == Status::Infeasible ? "an obstacle penetrates a link: eq. (2) fails at delta = 0"
                                            : "native: exact solve failed");
    return;
  }
  out.status = Status::Optimal;
  out.delta = r.delta;
  out.qdot = r.delta * *pb.qdot_nom;
}

int NativeSolver::Impl::link_point(int link, double s, int cols) noexcept {
  const int first = lp.points - lp.link_points;
  for (int k = 0; k < lp.link_points; ++k)
    if (link_point_link[static_cast<size_t>(k)] == link && link_point_s[static_cast<size_t>(k)] == s) return first + k;
  if (lp.link_points >= native::kMaxLinkPoints || lp.points >= kMaxLpPoints) return -1;
  const int e = lp.points++;
  link_point_link[static_cast<size_t>(lp.link_points)] = link;
  link_point_s[static_cast<size_t>(lp.link_points)] = s;
  ++lp.link_points;
  auto& V = lp.V;
  V.block(3 * e, 0, 3, cols) = (1.0 - s) * V.block(3 * (link - 1), 0, 3, cols) + s * V.block(3 * link, 0, 3, cols);
  return e;
}

// The LP's bound rows (see the header): δ ≤ hi, −δ ≤ −lo, the speed limits, the boxes of the
// null-space coordinates; and the point velocities of q̇(y)'s columns, which the safety rows
// read. Returns the row count.
int NativeSolver::Impl::build_bounds(const Problem& pb, int d, double lo, double hi, int rank, int boxes_to,
                                     double null_box, int& limited) noexcept {
  const Kinematics& kin = *pb.kin;
  const int n = kin.dof, cols = d + 1;
  int m = 0;
  limited = 0;
  with_width(d, [&](auto fixed) {  // rows of d entries, unrolled for the common d
    constexpr int C = decltype(fixed)::value > 0 ? decltype(fixed)::value : Eigen::Dynamic;
    const auto g_row = [&](int row) { return lp.G.template block<1, C>(row, 0, 1, d); };
    const auto other = [&](double scale) {  // a row's entries besides G's
      lp.scale[m] = scale;
      lp.cone_w[m] = 0.0;
      source[m] = -1;
      ++m;
    };
    const auto bound_row = [&](int j, double sign, double h) {
      g_row(m).setZero();
      lp.G(m, j) = sign;
      lp.h[m] = h;
      other(1.0);
    };
    bound_row(0, 1.0, hi);  // row 0: y_0 ≤ hi (the dual simplex's cold basis)
    bound_row(0, -1.0, -lo);
    for (int j = 0; j < n; ++j) {
      const auto& limit = pb.robot->joints[static_cast<size_t>(j)].qdot_max;
      if (!limit) continue;
      ++limited;
      const auto q = Mq.template block<1, C>(j, 0, 1, d);
      const double scale = q.norm();  // both signs'
      for (int sign = 1; sign >= -1; sign -= 2) {
        g_row(m) = sign * q;
        lp.h[m] = *limit - sign * Mq(j, d);
        other(scale);
      }
    }
    // Coordinate c = 1 + (i − rank) moves along V's column i: within kNullMotionTaskBudget / σ_i
    // for the small singular directions i ∈ [rank, boxes_to) (exactly zero: true null-space
    // motion), within null_box for all when it is > 0.
    const auto& sigma = svd.singularValues();
    for (int i = rank; i < rank + d - 1; ++i) {
      double bound = std::numeric_limits<double>::infinity();
      if (i < boxes_to && sigma[i] > 0.0) bound = kNullMotionTaskBudget / sigma[i];
      if (null_box > 0.0) bound = std::min(bound, null_box);
      if (!(bound < std::numeric_limits<double>::infinity())) continue;
      bound_row(1 + (i - rank), 1.0, bound);
      bound_row(1 + (i - rank), -1.0, bound);
    }
  });

  column_velocities(kin, cols);
  lp.d = d;
  lp.has_cones = false;
  bound_rows = m;
  return m;
}

// Point velocities of every column of Mq, for all columns at once (chain_columns).
void NativeSolver::Impl::column_velocities(const Kinematics& kin, int cols) noexcept {
  with_width(cols, [&](auto fixed) { chain_columns<decltype(fixed)::value>(kin, Mq, cols, lp.V); });
  lp.points = kin.point_count();
  lp.link_points = 0;
}

namespace {

// Σ_k g_k V(3 p + k, c) for the `cols` columns c of point p (V row-major with `stride`), into
// out; W = cols when known at compile time (with_width), else 0.
template <int W>
void point_terms(const double* V, Eigen::Index stride, int p, const Vector3& g, int cols, double* out) noexcept {
  const int width = W > 0 ? W : cols;
  const double* x = V + 3 * p * stride;
  const double *y = x + stride, *z = y + stride;
  for (int c = 0; c < width; ++c) out[c] = g.x() * x[c] + g.y() * y[c] + g.z() * z[c];
}

bool nonzero(const Vector3& g) noexcept { return g.x() != 0.0 || g.y() != 0.0 || g.z() != 0.0; }

// t_b (g_aᵀ V_a + g_bᵀ V_b) for each of the cols = d + 1 columns of V: the first d into g_row,
// the last (at v0) into `value`; returns the norm of the first d. A zero g (the s = 0 row's
// g_b, a corner row's other end) is skipped.
template <int W>
double linear_row(const ConstraintRow& row, const PointMatrix& V, int cols, double* g_row, double& value) noexcept {
  const int width = W > 0 ? W : cols;
  const int a = row.link - 1, b = row.link;
  std::array<double, kMaxDim + 1> terms{};
  if (nonzero(row.g_a)) point_terms<W>(V.data(), V.cols(), a, row.g_a, cols, terms.data());
  if (nonzero(row.g_b)) {
    std::array<double, kMaxDim + 1> more;
    point_terms<W>(V.data(), V.cols(), b, row.g_b, cols, more.data());
    for (int c = 0; c < width; ++c) terms[static_cast<size_t>(c)] += more[static_cast<size_t>(c)];
  }
  double scale2 = 0.0;
  for (int c = 0; c + 1 < width; ++c) {
    g_row[c] = row.braking_time * terms[static_cast<size_t>(c)];
    scale2 += g_row[c] * g_row[c];
  }
  value = row.braking_time * terms[static_cast<size_t>(width - 1)];
  return std::sqrt(scale2);
}

}  // namespace

// Safety rows `which[0 … count)` after the first m LP rows; returns the new row count (−1: more
// norm-term link points than the LP holds).
int NativeSolver::Impl::add_safety_rows(const Problem& pb, const int* which, int count, int d, int m) noexcept {
  const int cols = d + 1;
  auto& V = lp.V;
  return with_width(cols, [&](auto fixed) {
    constexpr int W = decltype(fixed)::value;
    ConstraintRow local;
    for (int t = 0; t < count; ++t) {
      const int k = which[t];
      const ConstraintRow& row = safety_row(pb, k, local);
      double value = 0.0;
      double scale = linear_row<W>(row, V, cols, &lp.G(m, 0), value);
      lp.h[m] = row.f - value;
      if (row.has_cone()) {
        int e = row.cone_s == 0.0 ? row.link - 1 : row.link;
        if (row.cone_s != 0.0 && row.cone_s != 1.0) e = link_point(row.link, row.cone_s, cols);
        if (e < 0) return -1;
        lp.cone_w[m] = row.cone_weight;
        lp.cone_pt[m] = e;
        scale += row.cone_weight * V.block(3 * e, 0, 3, d).norm();
        lp.has_cones = true;
      } else {
        lp.cone_w[m] = 0.0;
      }
      lp.scale[m] = scale;
      source[m] = k;
      ++m;
    }
    return m;
  });
}

void NativeSolver::Impl::solve_eq11(const Problem& pb, Solution& out) noexcept {
  const int n = pb.kin->dof;
  line = EvaluatedRows{};
  generated_answer = false;
  if (pb.J == nullptr || pb.xdot == nullptr || pb.feedback == nullptr) {
    out.stop(n, Status::Failed, "native: eq11 needs J, x' and K eps");
    return;
  }
  const TaskJacobian& J = *pb.J;
  const int mt = static_cast<int>(J.rows());
  if (J.cols() != n || pb.xdot->size() != mt || pb.feedback->size() != mt || mt < 1) {
    out.stop(n, Status::Failed, "native: task sizes do not match the robot");
    return;
  }
  if (!J.allFinite() || !pb.xdot->allFinite() || !pb.feedback->allFinite()) {
    out.stop(n, Status::Failed, "native: non-finite task");
    return;
  }
  if (pb.line_rows.data != nullptr && pb.line_u != nullptr && pb.line_w != nullptr) {
    // J square and regular: the task equality leaves q̇ = δ u + w, eq. 12's line, given with its
    // rows on it; eq. 11 is then eq. 12 with the speed rows (d = 1 below, without the SVD).
    stats.dimension = 1;
    Mq.setZero(n, 2);
    Mq.col(0) = *pb.line_u;
    Mq.col(1) = *pb.line_w;
    if (solve_line(pb, 0.0, 1.0, out)) finish_eq11(check_answer(pb, 1, false, out), n, out);
    return;
  }

  // J = U Σ Vᵀ; directions below kSingularValueMin have no task authority (null_space.hpp):
  // they join the null space, boxed, and the equality must hold without them.
  svd.compute(J, true);
  const int rank = svd.authority();
  double lo = 0.0, hi = 1.0;
  if (!consistent_deltas(*pb.xdot, *pb.feedback, rank, lo, hi)) {
    out.stop(n, Status::Infeasible, "task equality J qdot = delta x' + K eps has no solution (J rank-deficient)");
    return;
  }
  const int d = 1 + (n - rank);
  stats.dimension = d;
  eliminate_task(*pb.xdot, *pb.feedback, rank, n);

  bool solved = false;
  if (d == 1) {
    solved = solve_line(pb, lo, hi, out);
  } else {
    solved = solve_boxed(pb, d, lo, hi, rank, std::min(mt, n), 0.0, out);
  }
  if (!solved) return;
  y[0] = std::min(hi, std::max(lo, y[0]));
  const bool far = d > 1 && y.segment(1, d - 1).lpNorm<Eigen::Infinity>() > kNullMotionBox;
  const char* defect = check_answer(pb, d, far, out);
  if (defect != nullptr && far) {  // a far vertex of an unbounded optimal face: box it
    if (!solve_boxed(pb, d, lo, hi, rank, std::min(mt, n), kNullMotionBox, out)) return;
    y[0] = std::min(hi, std::max(lo, y[0]));
    defect = check_answer(pb, d, true, out);
  }
  finish_eq11(defect, n, out);
}

// The checked answer y (check_answer's defect, or none): Optimal, or a stop.
void NativeSolver::Impl::finish_eq11(const char* defect, int n, Solution& out) noexcept {
  if (defect != nullptr) {
    out.stop(n, Status::Failed, defect);
    return;
  }
  out.status = Status::Optimal;
  out.delta = y[0];
}

// The LP of d ≥ 2 variables (null_box > 0: every null-space coordinate boxed) through the
// dual simplex; sets y. False after a stop.
bool NativeSolver::Impl::solve_boxed(const Problem& pb, int d, double lo, double hi, int rank, int boxes_to,
                                     double null_box, Solution& out) noexcept {
  int limited = 0;
  int m = build_bounds(pb, d, lo, hi, rank, boxes_to, null_box, limited);
  const Signature sig = signature(pb, d, m, rank, limited);
  const int* warm = seed_rows(pb, sig, m);
  stats.iterations = 0;
  bool solved = m >= 0 && solve_rounds(pb, d, lo, hi, m, warm, out);
  if (warm != nullptr && !stats.warm_started) {
    // The seeds' basis did not hold: start again without them, so that the answer is the one a
    // cold start finds (a warm start must not change the outcome).
    m = bound_rows;
    std::fill_n(held.begin(), sig.safety, static_cast<unsigned char>(0));
    solved = solve_rounds(pb, d, lo, hi, m, nullptr, out);
  }
  if (m < 0) out.stop(pb.kin->dof, Status::Failed, "native: more norm-term link points than the LP holds");
  if (!solved) {
    have_basis = false;
    return false;
  }
  stats.lp_rows = m;
  generated_answer = true;
  keep_basis(sig);
  return true;
}

// The LP by row generation (docs/solvers.md, Row generation): the dual simplex on its m rows from
// `warm`, y_0 clamped to [lo, hi] (as the answer will be), then rounds that add the rows the
// answer violates until it violates none (each round warm from the last: rows were only added, so
// its basis stays dual feasible). m: the LP's rows, updated (−1: more norm-term link points than
// the LP holds). False after a stop.
bool NativeSolver::Impl::solve_rounds(const Problem& pb, int d, double lo, double hi, int& m, const int* warm,
                                      Solution& out) noexcept {
  std::array<int, kMaxDim> round_basis{};
  for (int round = 0;; ++round) {
    lp.m = m;
    const int before = stats.iterations;
    const bool solved = solve_simplex(pb, d, m, warm, out);
    stats.iterations += before;
    if (round == 0) stats.warm_started = simplex.warm_used();
    if (!solved) return false;
    y[0] = std::min(hi, std::max(lo, y[0]));
    const int grown = add_violated_rows(pb, d, m);
    if (grown == m) return true;
    m = grown;
    if (m < 0) return false;
    round_basis = simplex.basis();
    warm = round_basis.data();
  }
}

Signature NativeSolver::Impl::signature(const Problem& pb, int d, int bounds, int rank, int limited) const noexcept {
  Signature sig;
  sig.formulation = pb.formulation;
  sig.rule = pb.capsule_rule;
  sig.d = d;
  sig.m = bounds;
  sig.safety = safety_rows(pb);
  sig.rank = rank;
  sig.limited = limited;
  sig.boxes = bounds - 2 - 2 * limited;
  return sig;
}

// Generation's first rows: the safety rows of the previous basis when its LP had this
// signature (then that basis, renumbered, is returned as the warm start), else none. m: the
// LP's rows, updated.
const int* NativeSolver::Impl::seed_rows(const Problem& pb, const Signature& sig, int& m) noexcept {
  std::fill_n(held.begin(), sig.safety, static_cast<unsigned char>(0));
  if (!(warm_enabled && have_basis && sig == basis_signature)) return nullptr;
  int count = 0;
  for (int p = 0; p < sig.d; ++p) {
    const int k = basis_source[static_cast<size_t>(p)];
    if (k < 0) continue;
    // A `sound` row can be in the basis with two sign patterns: one LP row for both.
    int t = 0;
    while (t < count && joining[static_cast<size_t>(t)] != k) ++t;
    if (t == count) {
      joining[static_cast<size_t>(count++)] = k;
      held[static_cast<size_t>(k)] = 1;
    }
    basis[static_cast<size_t>(p)] = native::basis_id(m + t, native::basis_pattern(basis[static_cast<size_t>(p)]));
  }
  m = add_safety_rows(pb, joining.data(), count, sig.d, m);
  return basis.data();
}

// Rank-deficient J: the equality needs U_⊥ᵀ(δ x' + K ε) = 0 to kTaskConsistencyTolerance,
// i.e. a δ² + 2 b δ + c ≤ 0, which narrows [lo, hi]. False when no δ ∈ [0, 1] satisfies it.
bool NativeSolver::Impl::consistent_deltas(const TaskVector& xdot, const TaskVector& fb, int rank, double& lo,
                                           double& hi) const noexcept {
  const int mt = static_cast<int>(xdot.size());
  if (rank >= mt) return true;
  const auto& U = svd.matrixU();
  double a = 0.0, b = 0.0, c = 0.0;
  for (int i = rank; i < mt; ++i) {
    const double e = U.col(i).dot(xdot), g = U.col(i).dot(fb);
    a += e * e;
    b += e * g;
    c += g * g;
  }
  c -= kTaskConsistencyTolerance * kTaskConsistencyTolerance;
  if (a <= 0.0) return !(c > 0.0);
  const double disc = b * b - a * c;
  if (disc < 0.0) return false;
  const double root = std::sqrt(disc);
  lo = std::max(lo, (-b - root) / a);
  hi = std::min(hi, (-b + root) / a);
  return !(lo > hi);
}

// q̇(y) = δ J⁺x' + J⁺K ε + N z into Mq (J⁺ over the directions with task authority, N = V's
// last n − rank columns).
void NativeSolver::Impl::eliminate_task(const TaskVector& xdot, const TaskVector& fb, int rank, int n) noexcept {
  const int r = n - rank, d = 1 + r;
  Mq.setZero(n, d + 1);
  svd.solve(xdot, column);
  Mq.col(0) = column;
  svd.solve(fb, column);
  Mq.col(d) = column;
  for (int j = 0; j < r; ++j) Mq.col(1 + j) = svd.matrixV().col(rank + j);
}

// d = 1 (no null space): q̇(δ) = δ u + w, so every row is linear in δ through the point
// velocities of u and w (no E formed); the one-variable rule (conventions.md), as eq. 12, with
// each ℓ1 norm row as its 8 linear rows. Sets y; false after a stop.
bool NativeSolver::Impl::solve_line(const Problem& pb, double lo, double hi, Solution& out) noexcept {
  const Kinematics& kin = *pb.kin;
  const int n = kin.dof;
  OneVariableLp lp1;
  lp1.add(1.0, hi);
  lp1.add(-1.0, -lo);
  int lp_rows = 2;
  for (int j = 0; j < n; ++j) {
    const auto& limit = pb.robot->joints[static_cast<size_t>(j)].qdot_max;
    if (!limit) continue;
    lp1.add(Mq(j, 0), *limit - Mq(j, 1));
    lp1.add(-Mq(j, 0), *limit + Mq(j, 1));
    lp_rows += 2;
  }
  if (pb.line_rows.data != nullptr) {  // the caller's rows on this line (solve_eq11)
    line = pb.line_rows;
    for (int k = 0; k < pb.line_rows.count; ++k) {
      const EvaluatedRow& row = pb.line_rows.data[k];
      lp1.add(row.a, row.b, row.row);
    }
    return take_line_solution(lp1.solve(), lp_rows + pb.line_rows.count, n, out);
  }
  point_velocities(kin, Mq.col(0), v_u);
  point_velocities(kin, Mq.col(1), v_w);
  bool linear = true;
  int kept = 0;  // own_line's entries: the rows that can_bind (no other can bind or fail)
  const auto add_row = [&](const ConstraintRow& row, int k) noexcept {
    const Vector3 &ua = v_u[row.link - 1], &ub = v_u[row.link];
    const Vector3 &wa = v_w[row.link - 1], &wb = v_w[row.link];
    const double a = row.linear(ua, ub), b = row.f - row.linear(wa, wb);
    if (!row.has_cone()) {
      if (can_bind(a, b)) {
        lp1.add(a, b, k);
        own_line[static_cast<size_t>(kept++)] = EvaluatedRow{a, b, k, row.link, row.obstacle};
      }
      return;
    }
    linear = false;
    const Vector3 cu = row.cone_velocity(ua, ub), cw = row.cone_velocity(wa, wb);
    for (int pattern = 0; pattern < 8; ++pattern) {
      double ap = a, bp = b;
      for (int c = 0; c < 3; ++c) {
        const double ws = row.cone_weight * (((pattern >> c) & 1) ? -1.0 : 1.0);
        ap += ws * cu[c];
        bp -= ws * cw[c];
      }
      lp1.add(ap, bp, k);
    }
  };
  const int total = safety_rows(pb);
  if (pb.paper_pairs.given()) {
    for (int k = 0; k < total; ++k) add_row(paper_row(kin, *pb.braking_times, pb.paper_pairs, k), k);
  } else {
    for (int k = 0; k < total; ++k) add_row((*pb.rows)[k], k);
  }
  if (linear) line = EvaluatedRows{own_line.data(), kept};
  return take_line_solution(lp1.solve(), lp_rows + total, n, out);
}

// solve_line's result: y = δ, or a stop (false).
bool NativeSolver::Impl::take_line_solution(const OneVariableLp::Result& res, int lp_rows, int n,
                                            Solution& out) noexcept {
  stats.lp_rows = lp_rows;
  out.binding_row = res.binding;
  if (res.status != Status::Optimal) {
    out.stop(n, res.status, res.status == Status::Infeasible ? "no delta in [0, 1] satisfies the rows"
                                                              : "non-finite row coefficients");
    return false;
  }
  y.setZero(1);
  y[0] = res.delta;
  return true;
}

// d ≥ 2: zero rows decided first, then the dual simplex (from `warm`, or cold). Sets y and the
// binding row; false after a stop.
bool NativeSolver::Impl::solve_simplex(const Problem& pb, int d, int m, const int* warm, Solution& out) noexcept {
  const int n = pb.kin->dof;
  // Zero rows (all coefficients ≤ kZeroRowCoefficient): satisfied or a certificate of infeasibility.
  for (int i = 0; i < m; ++i) {
    if (lp.scale[i] > kZeroRowCoefficient) continue;
    double constant = -lp.h[i];
    if (lp.cone_w[i] > 0.0) constant += lp.cone_w[i] * lp.V.block(3 * lp.cone_pt[i], d, 3, 1).lpNorm<1>();
    if (constant > kZeroRowSlack * (1.0 + std::abs(lp.h[i]))) {
      out.binding_row = source[i];
      out.stop(n, Status::Infeasible, "a row that no joint velocity changes is violated (K eps)");
      return false;
    }
    lp.scale[i] = 0.0;
  }
  const native::LpResult res = simplex.solve(lp, warm);
  stats.iterations = res.iterations;
  if (res.status != LpStatus::Optimal) {
    if (res.status == LpStatus::Infeasible) {
      out.binding_row = res.infeasible_row >= 0 ? source[res.infeasible_row] : -1;
      out.stop(n, Status::Infeasible, "no delta in [0, 1] and joint velocity satisfy the rows (eq. 11)");
    } else {
      out.stop(n, Status::Failed, res.reason);
    }
    return false;
  }
  y = simplex.y().head(d);
  // The binding row: the safety row of the basis with the largest multiplier.
  double best = 0.0;
  for (int p = 0; p < d; ++p) {
    const int id = simplex.basis()[static_cast<size_t>(p)];
    if (id < 0) continue;
    const int row = source[native::basis_row(id)];
    const double lambda = simplex.multiplier(p);
    if (row >= 0 && lambda > best) {
      best = lambda;
      out.binding_row = row;
    }
  }
  return true;
}

// One round of generation: every safety row not in the LP that q̇(y) violates beyond
// kGenerationSlack joins it; the largest excess of the others into left_out_excess. Returns the
// new row count (m when none joins).
int NativeSolver::Impl::add_violated_rows(const Problem& pb, int d, int m) noexcept {
  column.noalias() = Mq.leftCols(d) * y.head(d);
  column += Mq.col(d);
  point_velocities(*pb.kin, column, v_check);
  // Pointers, and held marked after the loop: a char store may alias anything, so inside the loop
  // it would make the compiler reload every pointer on each row.
  const unsigned char* in_lp = held.data();
  int* joins = joining.data();
  int count = 0;
  double worst = 0.0;
  if (pb.paper_pairs.given()) {
    const PaperPairs pairs = pb.paper_pairs;
    // Most rounds add no row: their largest excess is known without writing each.
    const double largest = paper_excess(*pb.kin, *pb.braking_times, pairs, v_check);
    if (largest <= kGenerationSlack) return join_rows(pb, 0, largest, d, m);  // none joins (slack ≥ this)
    paper_excess(*pb.kin, *pb.braking_times, pairs, v_check, excess.data());
    const double* e = excess.data();
    for (int k = 0; k < pairs.rows(); ++k) {
      if (in_lp[k] != 0) continue;
      if (e[k] <= kGenerationSlack * (1.0 + std::abs(pairs.f[k / 2]))) {  // a NaN joins, as below
        worst = std::max(worst, e[k]);
        continue;
      }
      joins[count++] = k;
    }
    return join_rows(pb, count, worst, d, m);
  }
  const ConstraintSet& rows = *pb.rows;
  const ConstraintRow* row = rows.begin();
  const int total = rows.size();
  for (int k = 0; k < total; ++k, ++row) {
    if (in_lp[k] != 0) continue;
    const Vector3 &v_a = v_check[row->link - 1], &v_b = v_check[row->link];
    // linear(), both dot products in one reduction (rounded differently, far inside the slack)
    double excess = row->braking_time * (row->g_a.cwiseProduct(v_a) + row->g_b.cwiseProduct(v_b)).sum() - row->f;
    if (row->has_cone()) excess += row->cone_weight * row->cone_velocity(v_a, v_b).lpNorm<1>();  // the LP's ℓ1 row
    if (excess <= kGenerationSlack * (1.0 + std::abs(row->f))) {  // a NaN joins: the LP's pricing fails on it
      worst = std::max(worst, excess);
      continue;
    }
    joins[count++] = k;
  }
  return join_rows(pb, count, worst, d, m);
}

// The `count` rows of joining[] into the LP after its m rows, worst: the largest excess of the
// others; returns the new row count (m when none joins).
int NativeSolver::Impl::join_rows(const Problem& pb, int count, double worst, int d, int m) noexcept {
  for (int t = 0; t < count; ++t) held[static_cast<size_t>(joining[static_cast<size_t>(t)])] = 1;
  left_out_excess = worst;
  return count == 0 ? m : add_safety_rows(pb, joining.data(), count, d, m);
}

// The solved basis for the next warm start, with each position's safety row, so that the next LP
// can hold those rows first and renumber the basis (seed_rows).
void NativeSolver::Impl::keep_basis(const Signature& sig) noexcept {
  basis = simplex.basis();
  basis_signature = sig;
  have_basis = warm_enabled;
  for (int p = 0; p < sig.d; ++p) {
    const int id = basis[static_cast<size_t>(p)];
    basis_source[static_cast<size_t>(p)] = id >= 0 ? source[native::basis_row(id)] : -1;
  }
}

// q̇ from y (into out.qdot), then the rows (when the caller does not re-check them, or
// `check_rows`), the speed limits and the task equality at q̇, as the cycle will check them.
// Returns the violation found (an answer beyond this solver's tolerance is never returned as
// Optimal), nullptr if none.
const char* NativeSolver::Impl::check_answer(const Problem& pb, int d, bool check_rows, Solution& out) noexcept {
  const Kinematics& kin = *pb.kin;
  const int n = kin.dof;
  out.qdot.resize(n);
  out.qdot.noalias() = Mq.leftCols(d) * y.head(d);
  out.qdot += Mq.col(d);
  if (!out.qdot.allFinite() || !std::isfinite(y[0])) return "native: non-finite answer";
  if (line.data != nullptr) {  // d = 1, rows on the line: δ a ≤ b, as the cycle checks a line
    if (!pb.rows_rechecked) {
      for (int k = 0; k < line.count; ++k)
        if (!(y[0] * line.data[k].a - line.data[k].b <= kRowCheckTolerance)) return kRowDefect;
    }
  } else if ((!pb.rows_rechecked || check_rows) && generated_answer) {
    // The rows left out were evaluated at this q̇ by the last round of generation; the LP's own
    // rows are checked here.
    if (!(left_out_excess <= kRowCheckTolerance)) return kRowDefect;
    point_velocities(kin, out.qdot, v_check);
    ConstraintRow local;
    for (int i = bound_rows; i < lp.m; ++i) {
      const ConstraintRow& row = safety_row(pb, source[i], local);
      if (!(row.lhs(v_check) - row.f <= kRowCheckTolerance)) return kRowDefect;
    }
  } else if (!pb.rows_rechecked || check_rows) {
    point_velocities(kin, out.qdot, v_check);
    if (pb.paper_pairs.given()) {
      if (!(paper_excess(kin, *pb.braking_times, pb.paper_pairs, v_check) <= kRowCheckTolerance)) return kRowDefect;
    } else {
      for (const ConstraintRow& row : *pb.rows)
        if (!(row.lhs(v_check) - row.f <= kRowCheckTolerance)) return kRowDefect;
    }
  }
  for (int j = 0; j < n; ++j) {
    const auto& limit = pb.robot->joints[static_cast<size_t>(j)].qdot_max;
    if (limit && !(std::abs(out.qdot[j]) - *limit <= kSpeedCheck * (1.0 + *limit)))
      return "native: answer violates a joint speed limit (ill-conditioned)";
  }
  target = y[0] * *pb.xdot + *pb.feedback;
  if (!((*pb.J * out.qdot - target).norm() <= kEqualityCheck * (1.0 + target.norm())))
    return "native: answer violates the task equality (ill-conditioned J)";
  return nullptr;
}

}  // namespace pathsafe
