#include "dense_tnlp.hpp"

namespace pathsafe::ipopt_detail {

namespace {
int lower_triangle(int n) noexcept { return n * (n + 1) / 2; }
}  // namespace

bool DenseTnlp::get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) {
  const Size s = size();
  n = s.n;
  m = s.m;
  nnz_jac_g = m * n;  // dense: every row may touch every variable
  nnz_h_lag = s.hessian ? lower_triangle(n) : 0;
  index_style = C_STYLE;
  return true;
}

bool DenseTnlp::get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) {
  const Size s = size();
  if (n != s.n || m != s.m) return false;
  bounds(x_l, x_u, g_l, g_u);
  return true;
}

bool DenseTnlp::get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                                   bool init_lambda, Number*) {
  if (n != size().n || init_z || init_lambda) return false;  // cold start: primal point only
  if (init_x) start(x);
  return true;
}

bool DenseTnlp::eval_f(Index n, const Number* x, bool, Number& obj_value) {
  return n == size().n && objective(x, obj_value);
}

bool DenseTnlp::eval_grad_f(Index n, const Number* x, bool, Number* grad_f) {
  return n == size().n && gradient(x, grad_f);
}

bool DenseTnlp::eval_g(Index n, const Number* x, bool, Index m, Number* g) {
  const Size s = size();
  return n == s.n && m == s.m && rows(x, g);
}

bool DenseTnlp::eval_jac_g(Index n, const Number* x, bool, Index m, Index nele_jac, Index* iRow, Index* jCol,
                           Number* values) {
  const Size s = size();
  if (n != s.n || m != s.m || nele_jac != m * n) return false;
  if (values != nullptr) return jacobian(x, values);
  Index idx = 0;  // structure: dense, row-major
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < n; ++j) {
      iRow[idx] = k;
      jCol[idx] = j;
      ++idx;
    }
  return true;
}

bool DenseTnlp::eval_h(Index n, const Number* x, bool, Number obj_factor, Index m, const Number* lambda, bool,
                       Index nele_hess, Index* iRow, Index* jCol, Number* values) {
  const Size s = size();
  const int expected = s.hessian ? lower_triangle(s.n) : 0;
  if (n != s.n || m != s.m || nele_hess != expected) return false;
  if (expected == 0) return true;  // no Hessian entries
  if (values != nullptr) return hessian(x, obj_factor, lambda, values);
  Index idx = 0;  // structure: dense lower triangle, row by row
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) {
      iRow[idx] = i;
      jCol[idx] = j;
      ++idx;
    }
  return true;
}

void DenseTnlp::finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*,
                                  Index, const Number*, const Number*, Number, const Ipopt::IpoptData*,
                                  Ipopt::IpoptCalculatedQuantities*) {
  if (n != size().n || x == nullptr) return;
  take(x);
  finalized_ = true;
}

}  // namespace pathsafe::ipopt_detail
