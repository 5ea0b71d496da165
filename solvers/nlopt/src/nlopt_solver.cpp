// NloptSolver: set-up, dispatch and the statuses; the LPs are in lp.cpp, `exact` in exact.cpp.

#include <algorithm>

#include "impl.hpp"

namespace pathsafe {

namespace nlopt_backend {

void stop(Solution& out, int n, Status status, const char* reason) noexcept {
  out.stop(n, status, reason);
  out.binding_row = -1;
}

}  // namespace nlopt_backend

using namespace nlopt_backend;

namespace {

std::unique_ptr<nlopt::opt> make_slsqp(int n, bool phase1, int max_evaluations) {
  auto opt = std::make_unique<nlopt::opt>(nlopt::LD_SLSQP, static_cast<unsigned>(n));
  opt->set_xtol_rel(kXtolRel);
  opt->set_maxeval(max_evaluations);
  // Phase 1 has a floor on t: reaching it is as good as it gets.
  if (phase1) opt->set_stopval(-0.5 * kPhase1Floor);
  return opt;
}

std::unique_ptr<nlopt::opt> make_bobyqa(int n, int max_evaluations) {
  auto opt = std::make_unique<nlopt::opt>(nlopt::LN_BOBYQA, static_cast<unsigned>(n));
  opt->set_lower_bounds(0.0);
  opt->set_upper_bounds(1.0);
  opt->set_xtol_abs(kExactXtolAbs);
  opt->set_ftol_abs(kExactFtolAbs);
  opt->set_maxeval(max_evaluations);
  return opt;
}

}  // namespace

void NloptSolver::Impl::prepare(int n, int max_rows, int point_count) {
  dof = n;
  capacity = std::max(max_rows, 0);
  points = point_count;
  const int nx = 1 + n;
  dp.reserve(capacity, n, points);
  model.A.setZero(capacity + 2 * nx, nx);
  model.b.setZero(capacity + 2 * nx);
  model.w.setZero(capacity);
  model.pt.setZero(capacity);
  model.P.setZero(3 * (points + capacity), nx);  // chain points, and a link point per norm row
  model.p.setZero(3 * (points + capacity));
  row_tol.reserve(static_cast<size_t>(capacity));
  box_tol.reserve(static_cast<size_t>(2 * nx));
  for (auto* v : {&z0, &zs, &zf, &zp, &y, &lower, &upper}) v->reserve(static_cast<size_t>(nx + 1));
  x_p.setZero(nx);
  c.setZero(nx);
  N.setZero(nx, nx);

  const int evals = std::max(options.max_evaluations, 1);
  line = make_slsqp(1, false, evals);
  line_p1 = make_slsqp(2, true, evals);
  line->set_max_objective(maximise_delta, &c);
  line_p1->set_min_objective(minimise_t, nullptr);
  gen.reset();
  gen_p1.reset();
  gen_p0.reset();
  gen_size = -1;
  exact2 = make_bobyqa(2, evals);
  exact1 = make_bobyqa(1, evals);
  have_last = false;
}

void NloptSolver::Impl::ensure(const Problem& pb) {
  const int rows = pb.rows->size();
  if (dof != pb.kin->dof || rows > capacity || pb.kin->point_count() > points || !line) {
    prepare(pb.kin->dof, std::max(rows, capacity), pb.kin->point_count());
  }
}

NloptSolver::NloptSolver(NloptOptions options) : impl_(std::make_unique<Impl>(options)) {}
NloptSolver::~NloptSolver() = default;
NloptSolver::NloptSolver(NloptSolver&&) noexcept = default;
NloptSolver& NloptSolver::operator=(NloptSolver&&) noexcept = default;

bool NloptSolver::supports(Formulation f, CapsuleRule) const noexcept {
  switch (f) {
    case Formulation::Eq14:
    case Formulation::Eq12:
    case Formulation::Eq11:
    case Formulation::Exact: return true;
  }
  return false;
}

void NloptSolver::prepare(const Robot& robot, int max_rows) {
  impl_->prepare(robot.dof(), max_rows, robot.point_count());
}

const NloptSolver::Stats& NloptSolver::last_stats() const noexcept { return impl_->stats; }

void NloptSolver::reset_warm_start() noexcept { impl_->have_last = false; }

void NloptSolver::solve(const Problem& pb, Solution& out) noexcept {
  const int n = pb.kin ? pb.kin->dof : (pb.robot ? pb.robot->dof() : 0);
  Impl& im = *impl_;
  im.stats = Stats{};
  out.binding_row = -1;
  out.reason = "";
  const bool lp = pb.formulation != Formulation::Exact;
  const bool complete = pb.robot && pb.kin && pb.rows && pb.braking_times &&
                        (lp ? (pb.formulation == Formulation::Eq14 ? pb.qdot_nom && pb.v_nom
                                                                   : pb.J && pb.xdot && pb.feedback)
                            : pb.qdot_nom && pb.v_nom && pb.obstacles.valid());
  if (!complete) {
    stop(out, n, Status::Failed, "the problem lacks an input its formulation needs");
    return;
  }
  try {
    im.ensure(pb);
    if (lp) {
      im.solve_lp(pb, out);
    } else {
      im.solve_exact(pb, out);
    }
  } catch (...) {  // NLopt's exceptions (and bad_alloc) outside a run: a stop
    stop(out, n, Status::Failed, "NLopt raised an error");
  }
}

}  // namespace pathsafe
