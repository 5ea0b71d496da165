// glpk-interior: GLPK's interior point method. See pathsafe/solvers/glpk.hpp.

#include <vector>

#include "glpk_model.hpp"

namespace pathsafe {

namespace {

// Relative residual allowed in J q̇ = δ x' + K ε after the projection of q̇ (finish_x).
constexpr double kInteriorEqualityTolerance = 1e-9;

// The dual of the loaded primal LP, for glp_interior. GLPK's interior point method factors
// the normal matrix A Θ Aᵀ, m × m for m rows; the primal has hundreds of safety rows and only
// 1 + n (+ 3 per point) columns, with δ in every row, so that matrix is dense and each
// iteration costs O(m³). The dual has one row per primal column (nx × nx normal matrix):
//   primal  max cᵀx  s.t.  row sides a_iᵀx ≤ u_i / ≥ l_i / = b_i,  column bounds on x
//   dual    min Σ u_i y_i − Σ l_i y'_i + Σ b_i z_i + Σ u_j v_j − Σ l_j v'_j
//           s.t. Σ a_i y_i − Σ a_i y'_i + Σ a_i z_i + v − v' = c,   y, y', v, v' ≥ 0, z free.
// The dual's row duals are x (reduced cost of y_i: u_i − a_iᵀx ≥ 0), and y_i is the dual
// value of primal row i.
class DualProgram {
 public:
  ~DualProgram() {
    if (lp_ != nullptr) glp_delete_prob(lp_);
  }
  glp_prob* lp() const noexcept { return lp_; }
  /// Dual column of primal row i's ≤ side (0 when it has none).
  int upper_column(int i) const noexcept { return upper_col_[static_cast<size_t>(i)]; }

  void build(glp_prob* primal, const glpk_detail::Model& model) {
    if (lp_ == nullptr) lp_ = glp_create_prob();
    glp_erase_prob(lp_);
    glp_set_obj_dir(lp_, GLP_MIN);
    const int m = glp_get_num_rows(primal), n = glp_get_num_cols(primal);
    glp_add_rows(lp_, n);
    for (int j = 1; j <= n; ++j) {
      const double c = glp_get_obj_coef(primal, j);
      glp_set_row_bnds(lp_, j, GLP_FX, c, c);
    }
    // Columns: per primal row its sides, then per primal column its bounds.
    upper_col_.assign(static_cast<size_t>(m) + 1, 0);
    first_col_.assign(static_cast<size_t>(m) + 2, 0);
    sign_.clear();
    int columns = 0;
    auto add_column = [&](double cost, double sign, int type) {
      ++columns;
      glp_add_cols(lp_, 1);
      glp_set_obj_coef(lp_, columns, cost);
      glp_set_col_bnds(lp_, columns, type, 0.0, 0.0);
      sign_.push_back(sign);
    };
    sign_.push_back(0.0);  // 1-based
    for (int i = 1; i <= m; ++i) {
      first_col_[static_cast<size_t>(i)] = columns + 1;
      const int type = glp_get_row_type(primal, i);
      const double lb = glp_get_row_lb(primal, i), ub = glp_get_row_ub(primal, i);
      if (type == GLP_FX) {
        add_column(lb, 1.0, GLP_FR);
      } else {
        if (type == GLP_UP || type == GLP_DB) {
          add_column(ub, 1.0, GLP_LO);
          upper_col_[static_cast<size_t>(i)] = columns;
        }
        if (type == GLP_LO || type == GLP_DB) add_column(-lb, -1.0, GLP_LO);
      }
    }
    first_col_[static_cast<size_t>(m) + 1] = columns + 1;
    ia_.assign(1, 0);
    ja_.assign(1, 0);
    ar_.assign(1, 0.0);
    // Row-side columns: primal entry a_ij goes to dual row j, every column of row i.
    for (int k = 1; k <= model.nonzeros(); ++k) {
      const int i = model.row_index()[k], j = model.col_index()[k];
      for (int col = first_col_[static_cast<size_t>(i)]; col < first_col_[static_cast<size_t>(i) + 1]; ++col) {
        ia_.push_back(j);
        ja_.push_back(col);
        ar_.push_back(sign_[static_cast<size_t>(col)] * model.values()[k]);
      }
    }
    // Bound columns.
    for (int j = 1; j <= n; ++j) {
      const int type = glp_get_col_type(primal, j);
      const double lb = glp_get_col_lb(primal, j), ub = glp_get_col_ub(primal, j);
      if (type == GLP_FX) {
        add_column(lb, 1.0, GLP_FR);
        push(j, columns, 1.0);
        continue;
      }
      if (type == GLP_UP || type == GLP_DB) {
        add_column(ub, 1.0, GLP_LO);
        push(j, columns, 1.0);
      }
      if (type == GLP_LO || type == GLP_DB) {
        add_column(-lb, -1.0, GLP_LO);
        push(j, columns, -1.0);
      }
    }
    glp_load_matrix(lp_, static_cast<int>(ia_.size()) - 1, ia_.data(), ja_.data(), ar_.data());
  }

 private:
  void push(int row, int col, double value) {
    ia_.push_back(row);
    ja_.push_back(col);
    ar_.push_back(value);
  }
  glp_prob* lp_ = nullptr;
  std::vector<int> upper_col_, first_col_, ia_, ja_;
  std::vector<double> ar_, sign_;
};

}  // namespace

struct GlpkInteriorSolver::Interior {
  glp_iptcp parm{};
  DualProgram dual;
};

GlpkInteriorSolver::GlpkInteriorSolver(GlpkOptions options)
    : GlpkSolver(options), interior_(std::make_unique<Interior>()) {
  glp_init_iptcp(&interior_->parm);
  interior_->parm.msg_lev = GLP_MSG_OFF;
}

GlpkInteriorSolver::~GlpkInteriorSolver() = default;

void GlpkInteriorSolver::solve(const Problem& problem, Solution& out) noexcept {
  const int n = problem.robot != nullptr ? problem.robot->dof() : 0;
  try {
    if (!impl_->begin(problem, n, "glpk-interior: prepare() was not called", out)) return;
    glpk_detail::Model& model = impl_->model;
    glp_prob* lp = model.lp();
    DualProgram& dual = interior_->dual;
    dual.build(lp, model);
    glp_prob* dlp = dual.lp();
    const int ret = glp_interior(dlp, &interior_->parm);
    // The dual is always feasible (the column of δ ≤ 1 alone satisfies its rows), so "no
    // feasible solution" means the dual is unbounded: the primal is infeasible.
    if (ret == GLP_ENOFEAS)
      return glpk_detail::stop(out, n, Status::Infeasible,
                               "no delta in [0, 1] satisfies the rows (GLPK interior point: no feasible solution)");
    const char* failure = "";
    const char* reason = "";
    if (ret != 0) {
      failure = glpk_detail::failure_reason(ret, glpk_detail::Method::Interior);
    } else {
      const int status = glp_ipt_status(dlp);
      if (status == GLP_OPT) {
        const Status s = model.finish([dlp](int j) { return glp_ipt_row_dual(dlp, j); },
                                      [dlp, &dual](int i) {
                                        const int col = dual.upper_column(i);
                                        return col > 0 ? glp_ipt_col_prim(dlp, col) : 0.0;
                                      },
                                      tolerance(), kInteriorEqualityTolerance, true, out, reason);
        if (s == Status::Optimal) return;
        failure = reason;
      } else if (status == GLP_NOFEAS || status == GLP_UNBND) {
        return glpk_detail::stop(out, n, Status::Infeasible,
                                 "no delta in [0, 1] satisfies the rows (GLPK interior point: no feasible solution)");
      } else {
        failure = "GLPK interior point ended without an optimal solution";
      }
    }
    GlpkStats& stats = impl_->stats;
    stats.interior_failure = failure;
    if (!impl_->options.interior_simplex_fallback) return glpk_detail::stop(out, n, Status::Failed, failure);
    // Degenerate LPs (a contact pins δ = 0, so the feasible set has no interior) can defeat the
    // interior point method; the simplex on the same glp_prob gives the verdict instead.
    stats.fallback = true;
    glp_std_basis(lp);
    glpk_detail::run_simplex(model, impl_->simplex, tolerance(), n, out, stats);
  } catch (...) {
    glpk_detail::stop(out, n, Status::Failed, "glpk-interior: unexpected exception");
  }
}

}  // namespace pathsafe
