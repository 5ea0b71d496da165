#pragma once
// The Ipopt::TNLP interface once for the backend's TNLPs (private to the backend). Both are
// small and dense: every constraint row may touch every variable (the Jacobian is m × n, row
// by row) and the Hessian of the Lagrangian is the full lower triangle or nothing. The
// overrides check the sizes Ipopt passes against size(), give the sparsity structure, and hand
// a subclass only the arrays it fills.

#include <IpTNLP.hpp>

namespace pathsafe::ipopt_detail {

class DenseTnlp : public Ipopt::TNLP {
 public:
  using Number = Ipopt::Number;
  using Index = Ipopt::Index;

  /// True once finalize_solution has received a solution of the problem last set.
  bool finalized() const noexcept { return finalized_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) final;
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) final;
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) final;
  bool eval_f(Index n, const Number* x, bool new_x, Number& obj_value) final;
  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* grad_f) final;
  bool eval_g(Index n, const Number* x, bool new_x, Index m, Number* g) final;
  bool eval_jac_g(Index n, const Number* x, bool new_x, Index m, Index nele_jac, Index* iRow, Index* jCol,
                  Number* values) final;
  bool eval_h(Index n, const Number* x, bool new_x, Number obj_factor, Index m, const Number* lambda,
              bool new_lambda, Index nele_hess, Index* iRow, Index* jCol, Number* values) final;
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number* g, const Number* lambda, Number obj_value,
                         const Ipopt::IpoptData* ip_data, Ipopt::IpoptCalculatedQuantities* ip_cq) final;

 protected:
  struct Size {
    int n = 0;             ///< variables
    int m = 0;             ///< constraint rows
    bool hessian = false;  ///< the Lagrangian's Hessian has entries
  };
  virtual Size size() const noexcept = 0;
  /// Variable bounds (n each) and row bounds (m each).
  virtual void bounds(Number* x_l, Number* x_u, Number* g_l, Number* g_u) const noexcept = 0;
  /// The primal starting point (n values).
  virtual void start(Number* x) const noexcept = 0;
  /// f, ∇f and the rows g at x; false where they cannot be evaluated.
  virtual bool objective(const Number* x, Number& f) const noexcept = 0;
  virtual bool gradient(const Number* x, Number* grad) const noexcept = 0;
  virtual bool rows(const Number*, Number*) const noexcept { return true; }
  /// The m × n Jacobian of g at x, row by row.
  virtual bool jacobian(const Number*, Number*) const noexcept { return true; }
  /// The lower triangle (row by row) of obj_factor ∇²f + Σ λ_i ∇²g_i at x; called only when
  /// size().hessian.
  virtual bool hessian(const Number* x, Number obj_factor, const Number* lambda, Number* values) noexcept = 0;
  /// Takes the solution Ipopt finalises (n values).
  virtual void take(const Number* x) noexcept = 0;

  bool finalized_ = false;
};

}  // namespace pathsafe::ipopt_detail
