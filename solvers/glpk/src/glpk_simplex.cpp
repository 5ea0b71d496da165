// glpk-simplex: the reference. See pathsafe/solvers/glpk.hpp.

#include "glpk_model.hpp"

namespace pathsafe {

GlpkSimplexSolver::GlpkSimplexSolver(GlpkOptions options) : GlpkSolver(options) {}

void GlpkSimplexSolver::solve(const Problem& problem, Solution& out) noexcept {
  const int n = problem.robot != nullptr ? problem.robot->dof() : 0;
  try {
    if (!impl_->begin(problem, n, "glpk-simplex: prepare() was not called", out)) return;
    glpk_detail::Model& model = impl_->model;
    GlpkStats& stats = impl_->stats;
    stats.warm_start = !model.rebuilt();
    if (!model.rebuilt() && model.resized() && !model.basis_count_valid()) {
      glp_adv_basis(model.lp(), 0);  // rows deleted while non-basic: the kept statuses are no basis
      stats.warm_start = false;
      ++stats.restarts;
    }
    glpk_detail::run_simplex(model, impl_->simplex, tolerance(), n, out, stats);
  } catch (...) {  // nothing in here throws; solve() is noexcept all the same
    glpk_detail::stop(out, n, Status::Failed, "glpk-simplex: unexpected exception");
  }
}

}  // namespace pathsafe
