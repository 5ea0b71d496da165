#include "pathsafe/solvers/ipopt.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>

#include "equality_presolve.hpp"
#include "lp_tnlp.hpp"
#include "pair_tnlp.hpp"
#include "pathsafe/constraints.hpp"
#include "pathsafe/dense_program.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/tolerances.hpp"

namespace pathsafe {

namespace {

using ipopt_detail::EqualityPresolve;
using ipopt_detail::LpTnlp;
using ipopt_detail::PairFunction;
using ipopt_detail::PairTnlp;

constexpr double kInf = std::numeric_limits<double>::infinity();

// --- stated and internal tolerances ---------------------------------------------------------

// What the cycle may see [m²] (see the header for the budget).
constexpr double kStatedTolerance = 1e-8;
// What this backend accepts from Ipopt [m²]: half the stated tolerance, so that the cycle's
// re-evaluation through point velocities (rounding ~1e-16) can never tip an answer over.
constexpr double kAcceptRowExcess = 5e-9;
// Ipopt's own stopping tolerances: overall (scaled) optimality and absolute constraint violation.
constexpr double kIpoptTol = 1e-10;
constexpr double kIpoptConstraintTol = 1e-10;
// Ipopt relaxes every bound by this factor · max(1, |b|) (default 1e-8). Not at all here: the
// active row then converges onto b_k itself from the feasible side, and δ's error is of the
// order of the final barrier parameter (~1e-11) instead of relax · |b| / slope, which is large
// for rows nearly flat in δ. The presolve (lp_tnlp.hpp) removes the rounding-noise rows that a
// relaxation would otherwise have to absorb.
constexpr double kBoundRelax = 0.0;
// A problem whose feasible set has no interior (contact under `sound` rows: δ = 0 is the only
// point) can make the unrelaxed solve fail in restoration, or report infeasibility; it is then
// solved once more with this relaxation, and its answer must still pass the true-row check.
constexpr double kFallbackBoundRelax = 1e-10;
constexpr int kLpMaxIterations = 300;
constexpr int kPairMaxIterations = 100;

// One-variable polish: rows within this slack of 0 at Ipopt's δ are taken as active [m²];
// a polished δ is kept only when every true row then holds to kPolishRowSlack [m²] (rounding
// of b / a). Its move in δ is not capped: a row a δ ≤ 0 with a = 1e-5 is met by the relaxed
// fallback at δ ≈ 1e-10 / a = 1e-5, and the polish must still bring δ to 0.
constexpr double kActiveSlack = 1e-6;
constexpr double kPolishRowSlack = 1e-13;
constexpr int kNewtonSteps = 30;

// Relative tolerance on the eq11 task equality: a tenth of kCycleEqualityTolerance, so that an
// answer passes the cycle's check.
constexpr double kEqualityTolerance = 1e-8;

// exact: starting grid, relevance and checks.
constexpr int kGridS = 16;   // values of s: 0, 1/15, …, 1
constexpr int kGridU = 8;    // values of u: 0, 1/7, …, 1 (capsules with an axis)
constexpr int kMaxStarts = 3;           // Ipopt starts per pair: the best local minima of the grid
constexpr double kRelevantPhi = 2.0;    // a grid minimum above this cannot plausibly bind δ ≤ 1
constexpr int kCheckSamples = kCycleExactSamples;  // as the cycle's re-check
constexpr double kExactMarginAccept = 1e-9;  // [m], inside kCycleExactMargin
constexpr int kCheckRounds = 3;
constexpr double kBoundSnap = 1e-6;     // Ipopt's s or u this close to a bound is also tried on it
constexpr double kNegligibleDelta = 1e-10;  // a pair's δ known to within this needs no converged solve
constexpr double kEdgeOfMotion = 4.0;  // D within this × its rounding: beside a point that does not move

const char* failure_reason(Ipopt::ApplicationReturnStatus status) noexcept {
  switch (status) {
    case Ipopt::Maximum_Iterations_Exceeded: return "ipopt: maximum number of iterations exceeded";
    case Ipopt::Maximum_CpuTime_Exceeded: return "ipopt: maximum CPU time exceeded";
    case Ipopt::Restoration_Failed: return "ipopt: restoration phase failed";
    case Ipopt::Error_In_Step_Computation: return "ipopt: error in step computation";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "ipopt: search direction became too small";
    case Ipopt::Diverging_Iterates: return "ipopt: diverging iterates";
    case Ipopt::Invalid_Number_Detected: return "ipopt: invalid number detected";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "ipopt: not enough degrees of freedom";
    case Ipopt::Invalid_Problem_Definition: return "ipopt: invalid problem definition";
    case Ipopt::Invalid_Option: return "ipopt: invalid option";
    case Ipopt::Insufficient_Memory: return "ipopt: insufficient memory";
    case Ipopt::User_Requested_Stop: return "ipopt: stopped by the user callback";
    case Ipopt::Feasible_Point_Found: return "ipopt: feasible point found (square problem)";
    default: return "ipopt: solver error";
  }
}

// Rounding [m] of a link–obstacle distance: kMotionRoundoff ε (1 m + ‖c‖ + ‖r‖), as the motion
// term D of solve_exact and of the NLopt backend (tolerances.hpp).
double contact_roundoff(const Vector3& r_a, const Vector3& r_b, const Obstacle& ob) noexcept {
  return kMotionRoundoff * std::numeric_limits<double>::epsilon() *
         (1.0 + ob.c0.norm() + (ob.c1 - ob.c0).norm() + r_a.norm() + (r_b - r_a).norm());
}

bool converged(Ipopt::ApplicationReturnStatus status) noexcept {
  return status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
}

}  // namespace

// One IpoptApplication per TNLP kind (the LP, the one- and two-variable pair problems), each
// initialised once. When a TNLP's structure (n, m, non-zeros) is that of the previous solve on
// its application, ReOptimizeTNLP reruns Ipopt's already-built algorithm objects (MUMPS
// instance included) instead of building them again; Ipopt re-initialises every one of them and
// asks the TNLP for its (fixed) starting point, so the answer is that of a fresh OptimizeTNLP.
// Options never change after creation (so nothing built from them goes stale), and no
// *_constant option is used (nothing is cached across solves).
struct IpoptSession {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<Ipopt::TNLP> tnlp;
  int n = -1, m = -1, nnz_jac = -1, nnz_h = -1;
  bool built = false;  // the last call built an algorithm that ReOptimizeTNLP may reuse

  bool create(Ipopt::TNLP* problem, int max_iter, double bound_relax) {
    // No console journal at all (create_console_out = false): nothing can reach the terminal.
    app = new Ipopt::IpoptApplication(false, false);
    tnlp = problem;
    Ipopt::OptionsList& o = *app->Options();
    o.SetIntegerValue("print_level", 0);
    o.SetStringValue("sb", "yes");  // suppresses the banner in 3.11
    o.SetStringValue("print_user_options", "no");
    o.SetNumericValue("tol", kIpoptTol);
    o.SetNumericValue("constr_viol_tol", kIpoptConstraintTol);
    o.SetNumericValue("acceptable_tol", 1e-8);
    o.SetNumericValue("acceptable_constr_viol_tol", 1e-9);
    o.SetNumericValue("bound_relax_factor", bound_relax);
    o.SetStringValue("honor_original_bounds", "yes");
    o.SetStringValue("mu_strategy", "adaptive");
    o.SetIntegerValue("max_iter", max_iter);
    if (app->Initialize("") != Ipopt::Solve_Succeeded) {  // "": no options file is read
      app = nullptr;
      return false;
    }
    return true;
  }
};

struct IpoptSolver::Impl {
  explicit Impl(bool reuse) : reuse_algorithm(reuse) {}
  bool reuse_algorithm;
  IpoptSession lp_session, lp_relaxed_session, pair_session[2];  // pair_session[k]: k + 1 variables
  Ipopt::SmartPtr<LpTnlp> lp;
  Ipopt::SmartPtr<PairTnlp> pair[2];
  bool ready = false;
  DenseProgram program;
  EqualityPresolve equality;
  int capacity_rows = -1, capacity_dof = -1, capacity_points = -1;
  Eigen::VectorXd x_start, x;
  PointVelocities v_check{};
  Stats stats;

  bool create_applications();
  void reserve(int rows, int dof, int points);
  Ipopt::ApplicationReturnStatus run(IpoptSession& session);

  void solve_lp(const Problem& problem, Solution& out);
  void solve_determined(double tolerance, Solution& out);
  void accept(Solution& out);  // checks x (rows, task equality) and writes the answer
  void solve_exact(const Problem& problem, Solution& out);
  bool exact_pair(const PairFunction& f, double& delta, Solution& out);
  bool check_exact(const Problem& problem, PairFunction& f, double& delta, Solution& out);
  bool polish_one_variable(double& delta) const noexcept;
  double max_row_excess(const Eigen::VectorXd& xv, int* argmax) const noexcept;
  // Smallest φ found for one pair from the given start; +inf when nothing was found.
  double minimise_pair(const PairFunction& f, double s0, double u0, bool& ok);
};

bool IpoptSolver::Impl::create_applications() {
  lp = new LpTnlp();
  pair[0] = new PairTnlp();
  pair[1] = new PairTnlp();
  ready = lp_session.create(Ipopt::GetRawPtr(lp), kLpMaxIterations, kBoundRelax) &&
          lp_relaxed_session.create(Ipopt::GetRawPtr(lp), kLpMaxIterations, kFallbackBoundRelax) &&
          pair_session[0].create(Ipopt::GetRawPtr(pair[0]), kPairMaxIterations, kBoundRelax) &&
          pair_session[1].create(Ipopt::GetRawPtr(pair[1]), kPairMaxIterations, kBoundRelax);
  return ready;
}

void IpoptSolver::Impl::reserve(int rows, int dof, int points) {
  rows = std::max(rows, 0);
  program.reserve(rows, dof, points);
  equality.reserve(6, 1 + dof);
  lp->reserve(rows, 1 + dof);
  x_start.setZero(1 + dof);
  x.setZero(1 + dof);
  capacity_rows = rows;
  capacity_dof = dof;
  capacity_points = points;
}

Ipopt::ApplicationReturnStatus IpoptSolver::Impl::run(IpoptSession& session) {
  int n = 0, m = 0, nnz_jac = 0, nnz_h = 0;
  Ipopt::TNLP::IndexStyleEnum style = Ipopt::TNLP::C_STYLE;
  session.tnlp->get_nlp_info(n, m, nnz_jac, nnz_h, style);
  const bool same = session.built && n == session.n && m == session.m && nnz_jac == session.nnz_jac &&
                    nnz_h == session.nnz_h;
  const bool reuse = reuse_algorithm && same;
  const Ipopt::ApplicationReturnStatus status =
      reuse ? session.app->ReOptimizeTNLP(session.tnlp) : session.app->OptimizeTNLP(session.tnlp);
  if (reuse) ++stats.reused;
  session.n = n;
  session.m = m;
  session.nnz_jac = nnz_jac;
  session.nnz_h = nnz_h;
  // Reuse only what ran to a regular end; anything else is rebuilt next time.
  session.built = converged(status) || status == Ipopt::Infeasible_Problem_Detected ||
                  status == Ipopt::Search_Direction_Becomes_Too_Small || status == Ipopt::Maximum_Iterations_Exceeded;
  ++stats.ipopt_calls;
  stats.last_return = static_cast<int>(status);
  const Ipopt::SmartPtr<Ipopt::SolveStatistics> st = session.app->Statistics();
  if (Ipopt::IsValid(st)) stats.iterations += st->IterationCount();
  return status;
}

double IpoptSolver::Impl::max_row_excess(const Eigen::VectorXd& xv, int* argmax) const noexcept {
  double worst = -kInf;
  int at = -1;
  for (int k = 0; k < program.rows(); ++k) {
    const double e = program.row_excess(k, xv);
    if (!(e <= worst)) {  // NaN counts as the worst
      worst = std::isnan(e) ? kInf : e;
      at = k;
    }
  }
  if (argmax != nullptr) *argmax = at;
  return program.rows() == 0 ? 0.0 : worst;
}

// The true rows of a one-variable program are convex in δ, g_k(δ) = a δ + w ‖δ P + p‖ − b:
// Ipopt's δ is moved onto the nearest active row (Newton on that row) or onto 1, and the move
// is kept only when every row then holds; otherwise a violated row pushes δ back (Newton
// again) until every row holds. Returns false when neither gives a point with all rows held.
bool IpoptSolver::Impl::polish_one_variable(double& delta) const noexcept {
  const int m = program.rows();
  const auto A = program.A();
  const auto b = program.b();
  const auto g = [&](int k, double d, double* slope) {
    double value = A(k, 0) * d - b[k];
    double ds = A(k, 0);
    const double w = program.cone_weight(k);
    if (w > 0.0) {
      const int e = program.cone_point(k);
      const Vector3 P = program.P(e).col(0);
      const Vector3 y = d * P + program.p(e);
      const double ny = y.norm();
      value += w * ny;
      if (ny > 0.0) ds += w * P.dot(y) / ny;
      else ds += w * P.norm();  // right derivative at a kink (δ increasing)
    }
    if (slope != nullptr) *slope = ds;
    return value;
  };
  const auto worst_at = [&](double d, int& at) {
    double worst = -kInf;
    at = -1;
    for (int k = 0; k < m; ++k) {
      const double e = g(k, d, nullptr);
      if (!(e <= worst)) {
        worst = std::isnan(e) ? kInf : e;
        at = k;
      }
    }
    return worst;
  };
  const auto root_from = [&](int k, double d) {
    for (int it = 0; it < kNewtonSteps; ++it) {
      double slope = 0.0;
      const double value = g(k, d, &slope);
      if (!(std::abs(slope) > kZeroRowCoefficient)) break;
      const double next = d - value / slope;
      if (next == d || !std::isfinite(next)) break;
      d = next;
    }
    return d;
  };

  const double d0 = std::clamp(delta, 0.0, 1.0);
  // 1. Tighten onto the active set.
  double upper = 1.0;
  for (int k = 0; k < m; ++k) {
    double slope = 0.0;
    const double value = g(k, d0, &slope);
    if (slope > kZeroRowCoefficient && value >= -kActiveSlack) upper = std::min(upper, root_from(k, d0));
  }
  int at = -1;
  if (upper >= 0.0 && worst_at(upper, at) <= kPolishRowSlack) {
    delta = upper;
    return true;
  }
  // 2. Back off from a violated row.
  double d = d0;
  for (int round = 0; round < 2 * kNewtonSteps; ++round) {
    const double worst = worst_at(d, at);
    if (worst <= kPolishRowSlack) {
      delta = d;
      return true;
    }
    if (at < 0) break;
    double slope = 0.0;
    const double value = g(at, d, &slope);
    if (!(std::abs(slope) > kZeroRowCoefficient)) break;
    const double next = std::clamp(d - value / slope * (1.0 + 1e-12), 0.0, 1.0);
    if (next == d) break;
    d = next;
  }
  delta = d0;
  return false;
}

void IpoptSolver::Impl::solve_lp(const Problem& problem, Solution& out) {
  const Status built = program.build(problem);
  if (built == Status::Singular) {
    out.status = Status::Singular;
    out.reason = "J is not square or is singular (smallest singular value below 1e-6)";
    return;
  }
  if (built != Status::Optimal) {
    out.status = Status::Failed;
    out.reason = "ipopt: the dense program could not be built";
    return;
  }
  const int nx = program.variables();
  // Fixed initial point (cold start): δ = 1/2, q̇ = 0 inside its bounds.
  x_start.head(nx).setZero();
  x_start[0] = 0.5;
  // eq11: the task equality reduced to independent rows first (equality_presolve.hpp), since
  // Ipopt takes no more independent equalities than variables.
  int equalities = 0;
  if (program.equalities() > 0) {
    // The residual the final check accepts for any δ ∈ [0, 1]: τ (1 + ‖x'‖ + ‖K ε‖).
    const double tolerance =
        kEqualityTolerance * (1.0 + program.A_eq().col(0).norm() + program.b_eq().norm());
    switch (equality.run(program, tolerance)) {
      case EqualityPresolve::Outcome::Inconsistent:
        out.status = Status::Infeasible;
        out.reason = "the task equality J qdot = delta x' + K eps has no solution with qdot within its limits "
                     "(residual bound from the SVD of [-x' J] above the equality tolerance)";
        return;
      case EqualityPresolve::Outcome::Undecided:
        out.status = Status::Failed;
        out.reason = "ipopt: the task equality looks inconsistent, but without speed limits nothing bounds "
                     "qdot to prove it";
        return;
      case EqualityPresolve::Outcome::Determined:
        solve_determined(tolerance, out);
        return;
      case EqualityPresolve::Outcome::Reduced:
        equalities = equality.rows;
        break;
    }
  }
  lp->set_program(program, x_start, equality.A, equality.b, equalities);
  if (lp->trivially_infeasible()) {
    out.status = Status::Infeasible;
    out.reason = "a row with no coefficient has a negative right-hand side (infeasible)";
    return;
  }
  Ipopt::ApplicationReturnStatus status = run(lp_session);
  if (!converged(status)) status = run(lp_relaxed_session);
  if (status == Ipopt::Infeasible_Problem_Detected) {
    out.status = Status::Infeasible;
    out.reason = "ipopt: no delta in [0, 1] satisfies the rows (infeasible problem detected)";
    return;
  }
  if (!converged(status)) {
    out.status = Status::Failed;
    out.reason = failure_reason(status);
    return;
  }
  if (!lp->finalized() || !lp->x().head(nx).allFinite()) {
    out.status = Status::Failed;
    out.reason = "ipopt: the solution is not finite";
    return;
  }
  x.head(nx) = lp->x().head(nx);
  if (nx == 1) {
    double delta = x[0];
    polish_one_variable(delta);  // when it cannot, Ipopt's own δ goes to the check below
    x[0] = delta;
  } else {
    x[0] = std::clamp(x[0], 0.0, 1.0);
  }
  accept(out);
}

// The task equality fixes x = x* (no degree of freedom left): x* is the only candidate, and
// every x whose equality residual is within `tolerance` lies within
//   Δ = (tolerance + ‖A_eq x* − b_eq‖) / σ_min
// of it. A bound missed by more than Δ, or a row whose excess stays above the accepted one
// over that ball (excess(x*) − L_k Δ, L_k = ‖A_k‖ + w_k ‖P_e‖ its Lipschitz constant), proves
// that no acceptable x exists; otherwise x* (moved into its bounds) is checked like any answer.
void IpoptSolver::Impl::solve_determined(double tolerance, Solution& out) {
  const int nx = program.variables();
  x.head(nx) = equality.x_unique.head(nx);
  const double residual = (program.A_eq() * x.head(nx) - program.b_eq()).norm();
  const double radius = (tolerance + residual) / equality.sigma_min;
  const auto lo = program.lower(), hi = program.upper();
  for (int j = 0; j < nx; ++j) {
    if (x[j] < lo[j] - radius || x[j] > hi[j] + radius) {
      out.status = Status::Infeasible;
      out.reason = j == 0 ? "the task equality fixes delta outside [0, 1] (J has no free direction left)"
                          : "the task equality fixes a joint speed beyond its limit (J has no free direction left)";
      return;
    }
  }
  const auto A = program.A();
  for (int k = 0; k < program.rows(); ++k) {
    const double w = program.cone_weight(k);
    const double lipschitz = A.row(k).norm() + (w > 0.0 ? w * program.P(program.cone_point(k)).norm() : 0.0);
    if (program.row_excess(k, x.head(nx)) - lipschitz * radius > kAcceptRowExcess) {
      out.status = Status::Infeasible;
      out.reason = "the task equality fixes qdot, and that qdot violates a safety row at every delta it allows";
      return;
    }
  }
  for (int j = 0; j < nx; ++j) x[j] = std::clamp(x[j], lo[j], hi[j]);
  accept(out);
}

void IpoptSolver::Impl::accept(Solution& out) {
  const int nx = program.variables();
  const Eigen::VectorXd xv = x.head(nx);
  int binding = -1;
  const double excess = max_row_excess(xv, &binding);
  stats.max_row_excess = excess;
  if (!(excess <= kAcceptRowExcess)) {
    out.status = Status::Failed;
    out.reason = "ipopt: the answer violates the safety rows beyond the backend's tolerance";
    return;
  }
  if (program.equalities() > 0) {
    const auto A_eq = program.A_eq();
    const auto b_eq = program.b_eq();
    const double residual = (A_eq * xv - b_eq).norm();
    const double scale = 1.0 + (b_eq - A_eq.col(0) * xv[0]).norm();  // 1 + ‖δ x' + K ε‖
    if (!(residual <= kEqualityTolerance * scale)) {
      out.status = Status::Failed;
      out.reason = "ipopt: the answer violates the task equality";
      return;
    }
  }
  out.status = Status::Optimal;
  out.delta = x[0];
  program.joint_velocity(xv, out.qdot);
  out.binding_row = (x[0] < 1.0 && binding >= 0 && program.row_excess(binding, xv) >= -kActiveSlack) ? binding : -1;
}

double IpoptSolver::Impl::minimise_pair(const PairFunction& f, double s0, double u0, bool& ok) {
  const int k = f.has_axis ? 1 : 0;
  pair[k]->set(f, s0, u0);
  const Ipopt::ApplicationReturnStatus status = run(pair_session[k]);
  // A step that shrinks to nothing is how Ipopt ends at a minimum on D → 0 (contact); the
  // point it returns is still a real point of the pair, and the answer is checked anyway.
  ok = converged(status) || status == Ipopt::Search_Direction_Becomes_Too_Small;
  double best = kInf;
  if (!pair[k]->finalized()) {
    if (!ok) stats.last_return = static_cast<int>(status);
    return best;
  }
  const double s = std::clamp(pair[k]->s(), 0.0, 1.0), u = std::clamp(pair[k]->u(), 0.0, 1.0);
  const auto consider = [&](double ss, double uu) {
    double phi = 0.0;
    if (f.eval(ss, uu, phi)) best = std::min(best, phi);
  };
  consider(s, u);
  // Interior iterates stop just inside a bound; the bound itself is the minimum's location.
  const double s_snap = s < kBoundSnap ? 0.0 : (s > 1.0 - kBoundSnap ? 1.0 : s);
  const double u_snap = u < kBoundSnap ? 0.0 : (u > 1.0 - kBoundSnap ? 1.0 : u);
  if (s_snap != s || u_snap != u) consider(s_snap, u_snap);
  // At contact the minimum φ = 0 sits on the edge D → 0 of the domain, where φ has a kink:
  // Ipopt can run to its iteration limit right beside it. φ ≥ 0 (no penetration), so a
  // point with φ ≤ kNegligibleDelta bounds this pair's δ to [0, φ]: good enough an answer.
  if (!ok && best <= kNegligibleDelta) ok = true;
  // Beside a point that does not move, φ tends to its limit N'/D' where D falls to its
  // rounding, and there φ is not evaluated (PairFunction::motion_roundoff): Ipopt then runs to
  // its limit at the edge of that gap. Its point there is within rounding of the minimum: at
  // the gap's points eq. (2) is off by at most δ D ≤ δ kEdgeOfMotion × the rounding of D.
  if (!ok && best < kInf && f.denominator(s, u) <= kEdgeOfMotion * f.motion_roundoff(s, u)) ok = true;
  if (!ok) stats.last_return = static_cast<int>(status);
  return best;
}

namespace {

// Penetration (N < 0 somewhere): eq. (2) fails at δ = 0 already. The clearance carries the
// rounding of c − r: a link touching the obstacle (f = 0) computes as ≈ −1e-17 m, and there
// δ = 0 satisfies eq. (2) (0 ≥ 0), so only a clearance below that rounding is penetration.
bool penetrates(const Problem& problem) noexcept {
  const Kinematics& kin = *problem.kin;
  for (int i = 1; i <= kin.link_count(); ++i)
    for (int o = 0; o < problem.obstacles.count(); ++o)
      if (link_obstacle_geometry(kin.point[i - 1], kin.point[i], problem.obstacles(i, o)).clearance <
          -contact_roundoff(kin.point[i - 1], kin.point[i], problem.obstacles(i, o))) {
        return true;
      }
  return false;
}

}  // namespace

// One pair (f set): δ lowered to the grid's values of φ and to Ipopt's minima from the best
// local minima along s. false (a stop in `out`) when Ipopt fails.
bool IpoptSolver::Impl::exact_pair(const PairFunction& f, double& delta, Solution& out) {
  // Grid: m_j = min over u of φ(s_j, u), with its u.
  std::array<double, kGridS> m_j;
  std::array<double, kGridS> u_j;
  const int nu = f.has_axis ? kGridU : 1;
  for (int j = 0; j < kGridS; ++j) {
    m_j[j] = kInf;
    u_j[j] = 0.0;
    const double s = static_cast<double>(j) / (kGridS - 1);
    for (int iu = 0; iu < nu; ++iu) {
      const double u = nu == 1 ? 0.0 : static_cast<double>(iu) / (kGridU - 1);
      double phi = 0.0;
      if (f.eval(s, u, phi) && phi < m_j[j]) {
        m_j[j] = phi;
        u_j[j] = u;
      }
    }
    delta = std::min(delta, std::max(0.0, m_j[j]));
  }
  // Starts: the grid's local minima along s, best first.
  std::array<int, kGridS> starts;
  int count = 0;
  for (int j = 0; j < kGridS; ++j) {
    const double left = j > 0 ? m_j[j - 1] : kInf, right = j + 1 < kGridS ? m_j[j + 1] : kInf;
    if (m_j[j] < kRelevantPhi && m_j[j] <= right && m_j[j] < left) starts[count++] = j;
  }
  std::sort(starts.begin(), starts.begin() + count, [&](int a, int b) { return m_j[a] < m_j[b]; });
  for (int k = 0; k < std::min(count, kMaxStarts); ++k) {
    const int j = starts[k];
    bool ok = true;
    const double phi = minimise_pair(f, static_cast<double>(j) / (kGridS - 1), u_j[j], ok);
    if (!ok) {
      out.status = Status::Failed;
      out.reason = failure_reason(static_cast<Ipopt::ApplicationReturnStatus>(stats.last_return));
      return false;
    }
    delta = std::min(delta, std::max(0.0, phi));
  }
  return true;
}

// The answer checked with the ball form (as the cycle does); a violation restarts Ipopt where it
// is, lowering δ. false (a stop in `out`) when the check still fails after kCheckRounds.
bool IpoptSolver::Impl::check_exact(const Problem& problem, PairFunction& f, double& delta, Solution& out) {
  const Kinematics& kin = *problem.kin;
  const PointVelocities& v = *problem.v_nom;
  const BrakingTimes& tb = *problem.braking_times;
  for (int round = 0;; ++round) {
    for (int k = 0; k < kin.point_count(); ++k) v_check[k] = delta * v[k];
    const ExactMargin margin =
        exact_criterion_margin(kin, v_check, tb, problem.obstacles, kCheckSamples);
    if (margin.margin >= -kExactMarginAccept) break;
    if (round == kCheckRounds || margin.link < 1 || margin.obstacle < 0) {
      out.status = Status::Failed;
      out.reason = "ipopt: the exact answer fails the exact-criterion check";
      return false;
    }
    const int i = margin.link;
    f.set(kin.point[i - 1], kin.point[i], v[i - 1], v[i], tb.link[i], problem.obstacles(i, margin.obstacle));
    double u0 = 0.0, best = kInf;
    for (int iu = 0; iu < (f.has_axis ? kGridU : 1); ++iu) {
      const double u = f.has_axis ? static_cast<double>(iu) / (kGridU - 1) : 0.0;
      double phi = 0.0;
      if (f.eval(margin.s, u, phi) && phi < best) {
        best = phi;
        u0 = u;
      }
    }
    delta = std::min(delta, std::max(0.0, best));
    bool ok = true;
    const double phi = minimise_pair(f, margin.s, u0, ok);
    if (ok) delta = std::min(delta, std::max(0.0, phi));
  }
  return true;
}

void IpoptSolver::Impl::solve_exact(const Problem& problem, Solution& out) {
  const Kinematics& kin = *problem.kin;
  const PointVelocities& v = *problem.v_nom;
  const BrakingTimes& tb = *problem.braking_times;
  if (penetrates(problem)) {
    out.status = Status::Infeasible;
    out.reason = "an obstacle penetrates a link: eq. (2) fails at delta = 0";
    return;
  }
  double delta = 1.0;
  PairFunction f;
  for (int i = 1; i <= kin.link_count(); ++i) {
    for (int o = 0; o < problem.obstacles.count(); ++o) {
      f.set(kin.point[i - 1], kin.point[i], v[i - 1], v[i], tb.link[i], problem.obstacles(i, o));
      if (!exact_pair(f, delta, out)) return;
    }
  }
  if (!check_exact(problem, f, delta, out)) return;
  out.status = Status::Optimal;
  out.delta = delta;
  out.qdot = delta * *problem.qdot_nom;
  out.binding_row = -1;  // `exact` has no rows
}

// --- IpoptSolver ------------------------------------------------------------------------------

IpoptSolver::IpoptSolver() : IpoptSolver(Options{}) {}
IpoptSolver::IpoptSolver(Options options) : impl_(std::make_unique<Impl>(options.reuse_algorithm)) {}
IpoptSolver::~IpoptSolver() = default;

bool IpoptSolver::supports(Formulation f, CapsuleRule) const noexcept {
  return f == Formulation::Eq14 || f == Formulation::Eq12 || f == Formulation::Eq11 || f == Formulation::Exact;
}

double IpoptSolver::tolerance() const noexcept { return kStatedTolerance; }

const IpoptSolver::Stats& IpoptSolver::last_stats() const noexcept { return impl_->stats; }

void IpoptSolver::prepare(const Robot& robot, int max_rows) {
  Impl& im = *impl_;
  if (!im.ready) im.create_applications();
  if (im.ready) im.reserve(max_rows, robot.dof(), robot.point_count());
}

void IpoptSolver::solve(const Problem& problem, Solution& out) noexcept {
  Impl& im = *impl_;
  im.stats = Stats{};
  const int n = problem.kin != nullptr ? problem.kin->dof : (problem.robot ? problem.robot->dof() : 0);
  out.status = Status::Failed;
  out.delta = 0.0;
  out.binding_row = -1;
  out.reason = "";
  try {
    out.qdot.setZero(n);
    if (problem.robot == nullptr || problem.kin == nullptr || problem.braking_times == nullptr) {
      out.reason = "ipopt: incomplete problem";
      return;
    }
    // prepare() was skipped or the problem outgrew it: set up now (this backend may allocate).
    if (!im.ready && !im.create_applications()) {
      out.reason = "ipopt: the application could not be initialised";
      return;
    }
    const int rows = problem.rows != nullptr ? problem.rows->size() : 0;
    if (rows > im.capacity_rows || n != im.capacity_dof || problem.kin->point_count() != im.capacity_points)
      im.reserve(std::max(rows, im.capacity_rows), n, problem.kin->point_count());

    if (problem.formulation == Formulation::Exact) {
      if (problem.v_nom == nullptr || problem.qdot_nom == nullptr ||
          !problem.obstacles.valid()) {
        out.reason = "ipopt: exact needs q̇_nom, its point velocities and the obstacles";
        return;
      }
      im.solve_exact(problem, out);
    } else {
      if (problem.rows == nullptr) {
        out.reason = "ipopt: no constraint rows";
        return;
      }
      im.solve_lp(problem, out);
    }
  } catch (...) {
    out.status = Status::Failed;
    out.reason = "ipopt: exception during the solve";
  }
  if (out.status != Status::Optimal) {
    out.delta = 0.0;
    out.qdot.setZero(n);
    out.binding_row = -1;
    if (*out.reason == '\0') out.reason = "ipopt: no solution";
  } else if (!std::isfinite(out.delta) || !out.qdot.allFinite()) {
    out.status = Status::Failed;
    out.delta = 0.0;
    out.qdot.setZero(n);
    out.binding_row = -1;
    out.reason = "ipopt: the solution is not finite";
  }
}

}  // namespace pathsafe
