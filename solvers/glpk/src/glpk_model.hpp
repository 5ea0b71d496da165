#pragma once
// The glp_prob shared by glpk-simplex and glpk-interior (private to the backend).
//
// GLPK layout (1-based, as GLPK numbers rows and columns):
//   columns  1                δ ∈ [0, 1]                    objective: max δ
//            2 .. 1+n         q̇ (eq11), bounds from the robot's speed limits, else free
//            then 3 per chain point: t_e ≥ 0 (ℓ1 auxiliaries; eq11/eq12 with cone rows only)
//   rows     the equalities −x' δ + J q̇ = K ε (eq11)
//            then 6 per chain point: P_e x − t_e ≤ −p_e and P_e x + t_e ≥ −p_e (ℓ1 only)
//            then the safety rows A_k x [+ w_k Σ t_e] ≤ b_k, last, so that a change in their
//            number only adds or deletes rows at the end and keeps the basis of the others.

#include <glpk.h>

#include <vector>

#include <Eigen/Core>

#include "pathsafe/dense_program.hpp"
#include "pathsafe/solver.hpp"
#include "pathsafe/solvers/glpk.hpp"

namespace pathsafe::glpk_detail {

/// Everything that fixes the glp_prob's structure except the number of safety rows.
struct Layout {
  Formulation formulation = Formulation::Eq14;
  int nx = 0;          ///< DenseProgram variables (1, or 1 + n for eq11)
  int eq = 0;          ///< equality rows
  int aux_points = 0;  ///< chain points with ℓ1 auxiliaries (0: no cone term in an LP row)
  bool operator==(const Layout& o) const noexcept {
    return formulation == o.formulation && nx == o.nx && eq == o.eq && aux_points == o.aux_points;
  }
  bool operator!=(const Layout& o) const noexcept { return !(*this == o); }
  int columns() const noexcept { return nx + 3 * aux_points; }
  int fixed_rows() const noexcept { return eq + 6 * aux_points; }
};

class Model {
 public:
  Model() = default;
  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  /// Creates the glp_prob and reserves every buffer for `max_rows` safety rows.
  void prepare(const Robot& robot, int max_rows);
  bool prepared() const noexcept { return lp_ != nullptr; }

  /// Builds the DenseProgram of `problem` and writes it into the glp_prob. Returns Optimal
  /// when the LP is loaded, else the status to report (reason set).
  Status load(const Problem& problem, const char*& reason) noexcept;

  glp_prob* lp() const noexcept { return lp_; }
  const DenseProgram& program() const noexcept { return program_; }
  const Layout& layout() const noexcept { return layout_; }
  /// The last load changed the layout (a fresh standard basis) …
  bool rebuilt() const noexcept { return rebuilt_; }
  /// … or changed the number of safety rows.
  bool resized() const noexcept { return resized_; }
  /// GLPK row index of safety row k.
  int safety_row(int k) const noexcept { return layout_.fixed_rows() + k + 1; }
  int total_rows() const noexcept { return layout_.fixed_rows() + safety_rows_; }

  /// Counts basic variables; GLPK needs exactly one per row.
  bool basis_count_valid() const noexcept;

  /// Fills out from the LP answer x (nx values, read by the caller from GLPK): clamps δ into
  /// [0, 1], q̇ = Q x + q0, the binding row by the largest dual among active safety rows, and
  /// re-checks every row (with its true norm, against `tolerance` [m²]) and the equalities
  /// (relative `equality_tolerance`). With `project` (interior point), q̇ is first moved onto
  /// J q̇ = δ x' + K ε by the least-norm correction. Returns Optimal, or Failed with a reason.
  template <class Primal, class RowDual>
  Status finish(Primal primal, RowDual row_dual, double tolerance, double equality_tolerance, bool project,
                Solution& out, const char*& reason) noexcept {
    const int nx = layout_.nx;
    for (int j = 0; j < nx; ++j) x_[j] = primal(j + 1);
    double best_dual = 0.0;
    int binding = -1;
    for (int k = 0; k < program_.rows(); ++k) {
      const double y = row_dual(safety_row(k));
      if (y > best_dual) {  // maximisation: an active ≤ row has a non-negative dual
        best_dual = y;
        binding = k;
      }
    }
    return finish_x(binding, tolerance, equality_tolerance, project, out, reason);
  }

  /// The constraint matrix as loaded (1-based triplets, entries 1..nonzeros()).
  int nonzeros() const noexcept { return ne_; }
  const int* row_index() const noexcept { return ia_.data(); }
  const int* col_index() const noexcept { return ja_.data(); }
  const double* values() const noexcept { return ar_.data(); }

  /// Largest safety-row excess of the last finished answer [m²].
  double last_violation() const noexcept { return last_violation_; }

 private:
  Status finish_x(int binding, double tolerance, double equality_tolerance, bool project, Solution& out,
                  const char*& reason) noexcept;
  bool finite_program() const noexcept;
  void load_matrix(const Layout& layout, bool l1) noexcept;
  void rebuild(const Layout& layout) noexcept;
  void resize_safety_rows(int rows) noexcept;
  void push(int row, int col, double value) noexcept {
    if (value == 0.0) return;
    ++ne_;
    ia_[static_cast<size_t>(ne_)] = row;
    ja_[static_cast<size_t>(ne_)] = col;
    ar_[static_cast<size_t>(ne_)] = value;
  }

  glp_prob* lp_ = nullptr;
  DenseProgram program_;
  Layout layout_;
  int safety_rows_ = 0;
  int max_rows_ = 0;
  int points_ = 0;
  bool rebuilt_ = false;
  bool resized_ = false;
  double last_violation_ = 0.0;
  // Triplets for glp_load_matrix (1-based; index 0 unused) and row numbers for glp_del_rows.
  std::vector<int> ia_, ja_, del_;
  std::vector<double> ar_;
  int ne_ = 0;
  Eigen::VectorXd x_;
};

/// The simplex parameters of glpk-simplex: silent, primal, presolve off (warm start, and
/// infeasibility reported by the status), kGlpkSimplexFeasibilityTolerance, the limits.
void init_simplex_parameters(const GlpkOptions& options, glp_smcp& parm) noexcept;

/// Runs glp_simplex on the loaded model (warm from the basis in the glp_prob, falling back
/// to glp_adv_basis, then glp_std_basis, on basis trouble) and fills out. `stats` gets the
/// iterations and restarts.
void run_simplex(Model& model, const glp_smcp& parm, double tolerance, int n, Solution& out,
                 GlpkStats& stats) noexcept;

/// A stop: δ = 0, q̇ = 0 (size n), the status and its static reason.
inline void stop(Solution& out, int n, Status status, const char* reason) noexcept {
  out.stop(n, status, reason);
  out.binding_row = -1;
}

/// Sets the bounds of a column or row from [lo, hi] (±inf allowed) with GLPK's type codes.
void set_col_bounds(glp_prob* lp, int j, double lo, double hi) noexcept;

/// The GLPK method whose return code failure_reason words.
enum class Method { Simplex, Interior };

/// The static reason for a non-zero return code `ret` of glp_simplex or glp_interior.
const char* failure_reason(int ret, Method method) noexcept;

}  // namespace pathsafe::glpk_detail

namespace pathsafe {

struct GlpkSolver::Impl {
  GlpkOptions options;
  glp_smcp simplex{};  ///< glpk-simplex's parameters; glpk-interior's for its fall-back
  glpk_detail::Model model;
  GlpkStats stats;

  /// Starts a solve: clears the counters, then loads `problem` into the glp_prob. false when
  /// `out` holds a stop instead (`unprepared` is its reason when prepare() was not called).
  bool begin(const Problem& problem, int n, const char* unprepared, Solution& out) noexcept;
};

}  // namespace pathsafe
