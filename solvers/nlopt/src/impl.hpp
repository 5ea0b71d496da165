#pragma once
// The NLopt backend's private state: the NLopt objects, the reduced program the callbacks
// read, and the warm-start memory. Only this folder's sources include it.
//
// Every LP is solved as a reduced program over z, with the dense program's x = x_p + N z:
//   eq14, eq12: z = δ (x_p = 0, N = 1), z ∈ [0, 1];
//   eq11: x_p = A_eq⁺ b_eq and N an orthonormal basis of null(A_eq), so that the task
//         equality J q̇ = δ x' + K ε holds for every z (to rounding) and SLSQP sees
//         inequalities only; the bounds lo ≤ x ≤ hi become linear "box" rows in z, or an
//         interval when z has one component (a square, non-singular J).
// Safety rows in z:  A'_k z + w_k ‖P'_e z + p'_e‖ ≤ b'_k  with A' = A N, b' = b − A x_p,
// P'_e = P_e N, p'_e = P_e x_p + p_e.

#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <nlopt.hpp>

#include "pathsafe/dense_program.hpp"
#include "pathsafe/null_space.hpp"
#include "pathsafe/solvers/nlopt.hpp"

namespace pathsafe::nlopt_backend {

// --- named tolerances, each with its reason ---------------------------------

/// ε of the smoothed norm sqrt(‖v‖² + ε²) − ε [m/s] that SLSQP sees: differentiable at
/// v = 0, exact there (so a row at contact, f = 0, still holds at q̇ = 0), and below ‖v‖ by
/// at most ε (w ε ≤ 1e-11 m² for w = t_b ρ ≤ 0.1 s·m); answers are checked with the true norm.
inline constexpr double kConeSmoothing = 1e-10;
/// Constraint tolerance handed to NLopt for every row [m²] and box row [rad/s].
inline constexpr double kNloptConstraintTol = 1e-12;
/// SLSQP stopping: relative step only. NLopt's ftol test also fires when one iteration does
/// not change the objective (a step in q̇ only, or in δ with t unchanged), far from the
/// optimum, so it is left off.
inline constexpr double kXtolRel = 1e-12;
/// Several variables: a run whose objective changes by less than this between steps ends.
inline constexpr double kFtolAbs = 1e-14;
/// Largest row excess of an accepted answer with more than one variable [m²]; the stated
/// tolerance() is 100× this. (One-variable answers are polished to 0 up to rounding.)
inline constexpr double kAcceptExcess = 1e-11;
/// A phase-1 optimum above this, certified or confirmed, means Infeasible [m²]; between
/// kAcceptExcess and this the backend cannot decide and says Failed.
inline constexpr double kInfeasibleMargin = 1e-9;
/// Phase 1 stops looking once every row holds with this margin [m²] (t ≥ −this).
inline constexpr double kPhase1Floor = 1e-6;
/// Box rows (|q̇_j| ≤ q̇_max, 0 ≤ δ ≤ 1) may be exceeded by this, relative [1].
inline constexpr double kBoxSlack = 1e-10;
/// Several variables: an answer may be pulled back to the feasible set if δ drops by at
/// most this; a larger drop means SLSQP ended far from feasible, and the backend fails.
inline constexpr double kMaxPullBackLoss = 1e-6;
/// A least residual of A_eq x = b_eq above this (relative) proves the task infeasible.
inline constexpr double kEqualityInfeasible = 1e-9;
/// Several variables, phase 0/1: at most this many runs of at most kPhaseRunEvaluations
/// evaluations, each from the last end point; a run that ends by itself and lowers the
/// largest excess by less than kPhase1Progress has settled.
inline constexpr int kPhase1Runs = 12;
inline constexpr int kPhaseRunEvaluations = 100;
inline constexpr double kPhase1Progress = 1e-9;  // relative to 1 + |t|
/// Several variables: SLSQP runs, each from the last answer, until δ improves by at most
/// kRestartProgress; still improving after kMainRuns runs → Failed (not converged).
inline constexpr int kMainRuns = 8;
inline constexpr double kRestartProgress = 1e-10;
/// A phase-1 point this close (relative) to an end of the line is taken at the end.
inline constexpr double kSnapToBound = 1e-12;
/// Two cut rows (normalised) this close are one.
inline constexpr double kDuplicateRow = 1e-12;
/// A cut row whose gradient in z is below this [m²] carries no constraint but its constant.
inline constexpr double kZeroGradient = 1e-14;
/// Several variables: a phase row within one of these (relative) of its bound at SLSQP's end
/// point enters the dual certificate of phase_bound.cpp (each is tried; the best bound counts).
inline constexpr double kActiveRows[] = {1e-9, 1e-7, 1e-5, 1e-3};
/// Least-distance programming: |r_{n+1}| at or below this means "no point found" [1].
inline constexpr double kLdpResidual = 1e-12;
/// Phase 1's least-distance point is sought this far inside each (normalised) cut row first
/// [m²/gradient], then on the rows themselves.
inline constexpr double kLdpMargins[] = {1e-6, 1e-9, 0.0};
/// Several variables, when some joint has no speed limit (z unbounded): Infeasible is proved
/// for every ‖z‖ = ‖x − x_p‖ up to this [rad/s]: joint speeds of 1e6 rad/s are no answer
/// (their rows cannot even be evaluated to kRowCheckTolerance, see
/// DenseProgram::verifiable()).
inline constexpr double kUnlimitedReach = 1e6;
/// Several variables: rounds of cuts; still violated after them → pull back or Failed.
inline constexpr int kCutRounds = 40;
/// Bisection steps on the line or on the pull-back parameter: halves the bracket to 1e-19.
inline constexpr int kBisectionSteps = 64;
/// First bracket (relative to the line's length) around SLSQP's answer when polishing.
inline constexpr double kPolishBracket = 1e-7;

// exact
inline constexpr int kGridS = 33;        ///< samples of the link parameter s
inline constexpr int kGridU = 9;         ///< samples of the capsule axis parameter u
inline constexpr int kExactStarts = 3;   ///< BOBYQA runs per pair, from the best grid minima
inline constexpr double kExactXtolAbs = 1e-11;
inline constexpr double kExactFtolAbs = 1e-15;
/// Offset in s of the evaluations beside a pair's closest point (see exact.cpp).
inline constexpr double kContactProbe = 1e-9;

/// The reduced program the SLSQP callbacks read (see the comment at the top).
struct RowModel {
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  int nz = 0;      ///< variables
  int rows = 0;    ///< safety rows: A.row(k), b[k], k < rows
  int box = 0;     ///< box rows after them: A.row(rows + j) z ≤ b[rows + j]
  RowMatrix A;
  Eigen::VectorXd b;
  Eigen::VectorXd w;   ///< norm weight of safety row k (0: linear)
  Eigen::VectorXi pt;  ///< chain point of its norm term
  RowMatrix P;         ///< 3 · points × nz: P'_k in rows 3k..3k+2
  Eigen::VectorXd p;   ///< p'_k

  /// Exact (unsmoothed) excess of safety row k at z [m²].
  double excess(int k, const double* z) const noexcept;
  /// Largest safety-row excess at z; `arg` receives its row (−1 with no rows).
  double worst(const double* z, int* arg = nullptr) const noexcept;
  /// Largest box-row excess at z, relative to 1 + |b| (−inf with no box rows).
  double box_worst(const double* z) const noexcept;
};

/// What a constraint callback reads: the model, and whether the last variable is t.
struct Callback {
  const RowModel* model = nullptr;
  bool with_t = false;
};

/// Several variables: the safety rows as linear rows L z ≤ h — the linear rows themselves
/// and, for each cone row k, tangent cuts A_k z + w_k uᵀ(P'_e z + p'_e) ≤ b_k with unit u
/// (w ‖v‖ ≥ w uᵀ v: an outer approximation, exact at the v = ‖v‖ u it was cut at), each
/// stored divided by its gradient norm.
struct CutSystem {
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMatrix L;
  Eigen::VectorXd h;
  Eigen::VectorXd norms;  ///< each row's gradient norm before normalisation
  int count = 0;
  int nz = 0;
  void clear(int variables) noexcept {
    count = 0;
    nz = variables;
  }
  void add(const Eigen::Ref<const Eigen::RowVectorXd>& row, double rhs);
  /// Largest L z − h (−inf with no rows).
  double worst(const double* z) const noexcept;
};

/// A lower bound on a phase's optimum t (see phase_bound.cpp), valid when a dual certificate
/// was formed: at every z with ‖z‖ ≤ reach, some row with w_i > 0 has (a_iᵀz − b_i) / w_i ≥
/// t_lower, so its excess in the units of `scale` is ≥ `excess` (t_lower × the smallest
/// scale among the certificate's rows when t_lower > 0; t_lower otherwise).
struct PhaseBound {
  bool valid = false;
  double t_lower = -HUGE_VAL;
  double excess = -HUGE_VAL;
};
/// Rows a_iᵀz − b_i − w_i t ≤ 0 (A: rows × nz), each row's `scale` (used where w_i > 0),
/// SLSQP's end point (z, t), and a bound `reach` on ‖z‖ over the phase's domain.
PhaseBound phase_lower_bound(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                             const Eigen::Ref<const Eigen::VectorXd>& w, const Eigen::Ref<const Eigen::VectorXd>& scale,
                             const Eigen::Ref<const Eigen::VectorXd>& z, double t, double reach);

/// An upper bound on max cᵀz over {A z ≤ b, ‖z‖ ≤ reach} from a dual vector guessed at z
/// (phase_bound.cpp); +inf when none was formed.
double lp_upper_bound(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                      const Eigen::Ref<const Eigen::VectorXd>& c, const Eigen::Ref<const Eigen::VectorXd>& z,
                      double reach);
/// A point of {A z ≤ b} (the one nearest 0), by least-distance programming (phase_bound.cpp);
/// false when none was found (the caller decides nothing from that).
bool least_distance_point(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                          Eigen::VectorXd& z);

struct CutCallback {
  const CutSystem* cuts = nullptr;
  bool with_t = false;
};

}  // namespace pathsafe::nlopt_backend

namespace pathsafe {

struct NloptSolver::Impl {
  explicit Impl(NloptOptions o) : options(o) {}

  NloptOptions options;
  Stats stats;
  int dof = -1;
  int capacity = -1;
  int points = 0;

  DenseProgram dp;
  nlopt_backend::RowModel model;
  nlopt_backend::Callback rows_plain{&model, false}, rows_t{&model, true}, box_plain{&model, false},
      box_t{&model, true};
  nlopt_backend::CutSystem cuts;
  nlopt_backend::CutCallback cuts_plain{&cuts, false}, cuts_t{&cuts, true};
  std::vector<double> row_tol, box_tol;
  std::vector<double> lower, upper;

  // x = x_p + N z, and δ = x_0 = x_p[0] + c · z.
  Eigen::VectorXd x_p, c;
  Eigen::MatrixXd N;
  EqualityNullSpace equality;  // eq11: A_eq = U Σ Vᵀ, N its null basis
  EqualityNullSpace::Input aeq;

  // SLSQP on a line z (one variable) and its phase 1 [z, t].
  std::unique_ptr<nlopt::opt> line, line_p1;
  // SLSQP on z with several variables: main, phase 1 [z, t] on the rows, phase 0 [z, t] on
  // the box rows; created for the size at hand (it changes with rank(J)).
  std::unique_ptr<nlopt::opt> gen, gen_p1, gen_p0;
  int gen_size = -1;
  // BOBYQA on (s, u), and on s alone (points and spheres).
  std::unique_ptr<nlopt::opt> exact2, exact1;

  // Warm start: the previous Optimal answer x of a program of the same formulation and size.
  Formulation last_formulation = Formulation::Eq14;
  bool have_last = false;
  Eigen::VectorXd last_x;

  // Scratch.
  std::vector<double> z0, zs, zf, zp, y, xs_confirmed;

  void prepare(int n, int max_rows, int point_count);
  /// Prepares (again) when the problem does not fit what was prepared.
  void ensure(const Problem& pb);

  void solve_lp(const Problem& pb, Solution& out);
  // The steps of solve_lp (lp.cpp).
  bool build_program(const Problem& pb, Solution& out);
  bool eliminate_equality(Solution& out);
  void reduce_rows();
  bool add_box_rows(Solution& out);
  bool box_interval(double& lo, double& hi);
  /// One variable z ∈ [lo, hi], δ increasing in z: SLSQP, then the exact polish.
  void solve_line(double lo, double hi, Solution& out);
  // The steps of solve_line (lp.cpp).
  bool line_feasible_point(double lo, double hi, double& zf, double& level, Solution& out);
  bool line_infeasible(double m, double lo, double hi) const;
  double line_polish(double lo, double hi, double zf, double ds, double level) const;
  /// Several variables (eq11 with a redundant or singular J); `warm`: from the previous answer.
  void solve_general(Solution& out, bool warm);
  // The steps of solve_general (lp.cpp).
  void make_general_optimisers(int nz);
  bool acceptable(const std::vector<double>& z) const;
  double delta_of(const std::vector<double>& z) const;
  double reach_of_box() const;
  bool run_phase(nlopt::opt& opt, bool box_phase, double& t, bool& settled);
  nlopt_backend::PhaseBound certify_phase(bool cut_rows, double t) const;
  void stack_cut_rows(double margin, Eigen::MatrixXd& A, Eigen::VectorXd& b) const;
  void least_distance_start();
  bool find_feasible_point(Solution& out);
  bool solve_cut_program(Solution& out, bool& hard_error);
  double dual_bound(const std::vector<double>& z) const;
  bool cutting_planes(Solution& out, double& upper_bound);
  void pull_back(Solution& out, double upper_bound);
  double general_reach = 0.0;  ///< bound on ‖z‖ over the box (reach_of_box) for this solve
  void solve_exact(const Problem& pb, Solution& out);
  /// One link × obstacle pair of solve_exact (exact.cpp).
  const char* exact_pair(const Problem& pb, int link, const Obstacle& ob, double& delta, Solution& out);

  /// Adds the safety rows (with t when `rows_with_t`) and the box rows (with t when
  /// `box_with_t`) to an SLSQP object, and the bounds (t ≥ −kPhase1Floor when a t is present).
  void load(nlopt::opt& opt, bool rows, bool rows_with_t, bool box_with_t, double lo, double hi);
  /// Several variables: the cut rows (with t when `with_t`), the box rows, free bounds.
  void load_cuts(nlopt::opt& opt, bool with_t, bool box_with_t);
  /// Adds a cut at z to every cone row whose excess there is above `level`; returns how many.
  int add_cuts(const double* z, double level);
  /// The start z of the previous answer (its projection on x_p + N z).
  bool warm_start_z(std::vector<double>& z);
  /// The Optimal answer z: q̇ from the DenseProgram, the binding row, the warm start.
  void answer(const std::vector<double>& z, Solution& out);
};

}  // namespace pathsafe

namespace pathsafe::nlopt_backend {

/// Sets `out` to a stop with `status` and `reason` (δ = 0, q̇ = 0).
void stop(Solution& out, int n, Status status, const char* reason) noexcept;

/// One NLopt run: the point it left in x is worth checking when `usable`.
struct RunResult {
  bool usable = false;   ///< optimize() returned, or threw roundoff_limited (x is its best point)
  bool limit = false;    ///< stopped by the evaluation or time limit
  bool roundoff = false; ///< NLopt gave up on rounding: x is usable, but nothing is confirmed
  bool failed = false;   ///< NLOPT_FAILURE: x is NLopt's best point, usable as a start only
  double value = 0.0;    ///< objective at x as NLopt reports it
};
RunResult run(nlopt::opt& opt, std::vector<double>& x, NloptSolver::Stats& stats) noexcept;

/// SLSQP objectives: max c · z (data: the Eigen::VectorXd c), and min t (the last variable).
double maximise_delta(unsigned n, const double* x, double* grad, void* data);
double minimise_t(unsigned n, const double* x, double* grad, void* data);

}  // namespace pathsafe::nlopt_backend
