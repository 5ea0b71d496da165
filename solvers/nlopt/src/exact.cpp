// `exact` (eq. 2): per link × obstacle pair, with q̇ = δ q̇_nom,
//   δ*_pair = min(1, min over (s, u) ∈ [0, 1]² with D > 0 of N / D),
//   N(s, u) = ‖c(u) − r_s‖² − ρ²,  D(s, u) = t_b [(c(u) − r_s)ᵀ v_s + ρ ‖v_s‖],
// (exact_criterion.hpp), minimised by BOBYQA over the box from the best minima of a grid.
// The objective is F = min(1, N/D), written N / max(D, N) so that it is continuous where
// N > 0; δ* = min(1, min over pairs).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "impl.hpp"
#include "pathsafe/geometry.hpp"
#include "pathsafe/tolerances.hpp"

namespace pathsafe {

namespace nlopt_backend {
namespace {

struct Pair {
  Vector3 r_a, dr, v_a, dv, c0, e;  // link r_s = r_a + s dr, v_s = v_a + s dv; axis c(u) = c0 + u e
  double t_b = 0.0, rho = 0.0;
  bool g_mode = false;  // minimise G = N − D instead (finds where F < 1 when the grid saw none)

  void nd(double s, double u, double& N, double& D) const noexcept {
    const Vector3 c = c0 + u * e, r = r_a + s * dr;
    const Vector3 h = c - r;
    const Vector3 v = v_a + s * dv;
    N = h.squaredNorm() - rho * rho;
    D = t_b * (h.dot(v) + rho * v.norm());
    // h carries the rounding of c and r (≈ ε (‖c‖ + ‖r‖) m): a D within that of 0 is no
    // motion toward the obstacle. Kept, it turns a point touching a link that moves
    // tangentially (N ~ d², D ~ rounding) into a spurious δ ≈ 0.
    const double noise = kMotionRoundoff * std::numeric_limits<double>::epsilon() * t_b * v.norm() *
                         (1.0 + c.norm() + r.norm());
    if (std::abs(D) <= noise) D = 0.0;
  }
  double F(double s, double u) const noexcept {
    double N, D;
    nd(s, u, N, D);
    if (N > 0.0) return N / std::max(D, N);
    return D > 0.0 ? 0.0 : 1.0;  // touching: δ = 0 if this point moves toward the obstacle
  }
  double G(double s, double u) const noexcept {
    double N, D;
    nd(s, u, N, D);
    return N - D;
  }
};

double pair_objective(unsigned n, const double* x, double* grad, void* data) {
  (void)grad;  // BOBYQA is derivative-free
  const Pair& p = *static_cast<const Pair*>(data);
  const double s = std::clamp(x[0], 0.0, 1.0);
  const double u = n > 1 ? std::clamp(x[1], 0.0, 1.0) : 0.0;
  return p.g_mode ? p.G(s, u) : p.F(s, u);
}

struct Start {
  double value;
  int i, j;  // grid indices; −1: the point G's search found, −2: the closest point
};
using Starts = std::array<Start, kExactStarts + 1>;

/// Link i against `ob`; false when an input is not finite.
bool make_pair(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb, int i, const Obstacle& ob,
               Pair& p) noexcept {
  p.r_a = kin.point[i - 1];
  p.dr = kin.point[i] - kin.point[i - 1];
  p.v_a = v[i - 1];
  p.dv = v[i] - v[i - 1];
  p.c0 = ob.c0;
  p.e = ob.c1 - ob.c0;
  p.t_b = tb.link[i];
  p.rho = ob.radius;
  return p.r_a.allFinite() && p.dr.allFinite() && p.v_a.allFinite() && p.dv.allFinite() && p.c0.allFinite() &&
         p.e.allFinite() && std::isfinite(p.t_b) && std::isfinite(p.rho);
}

enum class Screen { Penetrates, CannotBind, Search };

/// Penetration: eq. (2) fails at δ = 0 already (as solve_exact: Infeasible). The distance
/// carries the rounding of c − r (as D does, see Pair::nd): a link touching the obstacle
/// (f = 0) computes as d − ρ ≈ −1e-17 m, and there δ = 0 satisfies eq. (2) (0 ≥ 0).
/// A pair cannot bind when N ≥ d² − ρ² exceeds D ≤ t_b max‖v‖ (max‖c − r‖ + ρ) everywhere
/// (‖v_s‖ and ‖c − r_s‖ are convex, so their maxima are at the ends).
Screen screen_pair(const Kinematics& kin, const PointVelocities& v, int i, const Obstacle& ob, const Pair& p,
                   const SegmentSegment& ss) noexcept {
  const double distance_roundoff = kMotionRoundoff * std::numeric_limits<double>::epsilon() *
                                   (1.0 + p.c0.norm() + p.e.norm() + p.r_a.norm() + p.dr.norm());
  if (ss.distance < p.rho - distance_roundoff) return Screen::Penetrates;
  const double v_max = std::max(v[i - 1].norm(), v[i].norm());
  double h_max = 0.0;
  for (const Vector3& r : {kin.point[i - 1], kin.point[i]})
    for (const Vector3& c : {ob.c0, ob.c1}) h_max = std::max(h_max, (c - r).norm());
  const double N_min = ss.distance * ss.distance - p.rho * p.rho;
  const double D_max = p.t_b * v_max * (h_max + p.rho);
  return N_min > D_max ? Screen::CannotBind : Screen::Search;
}

/// F (and the least G = N − D) on a kGridS × kGridU grid of (s, u) (kGridS × 1 for points).
struct Grid {
  bool segment = false;
  int nu = 1;
  double hs = 0.0, hu = 0.0;
  std::array<double, kGridS * kGridU> F{};
  double best = 1.0;
  double g_best = HUGE_VAL;
  int g_i = 0, g_j = 0;

  void sample(const Pair& p) noexcept {
    segment = p.e.squaredNorm() > kDegenerateLengthSq;
    nu = segment ? kGridU : 1;
    hs = 1.0 / (kGridS - 1);
    hu = segment ? 1.0 / (kGridU - 1) : 0.0;
    for (int a = 0; a < kGridS; ++a) {
      for (int b = 0; b < nu; ++b) {
        const double f = p.F(a * hs, b * hu);
        F[a * nu + b] = f;
        best = std::min(best, f);
        const double G = p.G(a * hs, b * hu);
        if (G < g_best) {
          g_best = G;
          g_i = a;
          g_j = b;
        }
      }
    }
  }

  /// The grid's local minima with F < 1, the kExactStarts best, best first; returns how many.
  int local_minima(Starts& starts) const noexcept {
    int count = 0;
    for (int a = 0; a < kGridS; ++a) {
      for (int b = 0; b < nu; ++b) {
        const double f = F[a * nu + b];
        if (!(f < 1.0)) continue;
        bool minimum = true;
        for (int da = -1; da <= 1 && minimum; ++da)
          for (int db = -1; db <= 1 && minimum; ++db) {
            const int aa = a + da, bb = b + db;
            if ((da || db) && aa >= 0 && aa < kGridS && bb >= 0 && bb < nu && F[aa * nu + bb] < f) minimum = false;
          }
        if (!minimum) continue;
        // Keep the kExactStarts best, sorted (insertion into a tiny array).
        int at;
        if (count < kExactStarts) {
          at = count++;
        } else if (f < starts[kExactStarts - 1].value) {
          at = kExactStarts - 1;
        } else {
          continue;
        }
        starts[at] = Start{f, a, b};
        for (; at > 0 && starts[at].value < starts[at - 1].value; --at) std::swap(starts[at], starts[at - 1]);
      }
    }
    return count;
  }
};

/// BOBYQA over one pair (`opt` of the pair's dimension, `x` its point).
class PairSearch {
 public:
  PairSearch(Pair& p, const Grid& g, nlopt::opt& opt, std::vector<double>& x, NloptSolver::Stats& stats)
      : p_(p), g_(g), opt_(opt), x_(x), stats_(stats) {}

  /// No grid point with F < 1: looks for one by minimising G = N − D (G < 0 ⇔ F < 1 there).
  /// false on a BOBYQA failure; `found` tells whether such a point exists (then it is added
  /// to `starts` and x is left on it).
  bool search_g(Starts& starts, int& count, bool& found) {
    p_.g_mode = true;
    start_at(g_.g_i * g_.hs, g_.g_j * g_.hu);
    if (!minimise()) return false;
    p_.g_mode = false;
    const double s = std::clamp(x_[0], 0.0, 1.0), u = g_.segment ? std::clamp(x_[1], 0.0, 1.0) : 0.0;
    const double F = p_.F(s, u);
    found = F < 1.0;
    if (!found) return true;  // N ≥ D everywhere: this pair does not limit δ
    starts[count++] = Start{F, -1, -1};
    x_[0] = s;
    if (g_.segment) x_[1] = u;
    return true;
  }

  /// BOBYQA from every start; `best` is lowered to every value found there. false on a failure.
  bool from_starts(const Starts& starts, int count, double s_c, double u_c, double& best) {
    for (int k = 0; k < count; ++k) {
      if (starts[k].i >= 0) {
        start_at(starts[k].i * g_.hs, starts[k].j * g_.hu);
      } else if (starts[k].i == -2) {
        start_at(s_c, u_c);
      } else {
        set_step();
      }
      if (!minimise()) return false;
      // The value at NLopt's point, re-evaluated: every evaluated F bounds the minimum from above.
      const double s = std::clamp(x_[0], 0.0, 1.0), u = g_.segment ? std::clamp(x_[1], 0.0, 1.0) : 0.0;
      best = std::min(best, p_.F(s, u));
    }
    return true;
  }

 private:
  void set_step() {
    std::vector<double> step(x_.size(), 0.5 * g_.hs);
    if (g_.segment) step[1] = 0.5 * g_.hu;
    opt_.set_initial_step(step);
  }
  void start_at(double s, double u) {
    x_.assign(1, s);
    if (g_.segment) x_.push_back(u);
    set_step();
  }
  bool minimise() {
    opt_.set_min_objective(pair_objective, &p_);
    const RunResult r = run(opt_, x_, stats_);
    return r.usable && !r.limit && !r.failed;
  }

  Pair& p_;
  const Grid& g_;
  nlopt::opt& opt_;
  std::vector<double>& x_;
  NloptSolver::Stats& stats_;
};

}  // namespace
}  // namespace nlopt_backend

using namespace nlopt_backend;

void NloptSolver::Impl::solve_exact(const Problem& pb, Solution& out) {
  const Kinematics& kin = *pb.kin;
  const PointVelocities& v = *pb.v_nom;
  const int n = kin.dof;
  bool finite = pb.qdot_nom->allFinite();
  for (int k = 0; k < kin.point_count(); ++k) finite = finite && v[k].allFinite() && kin.point[k].allFinite();
  if (!finite) {
    stop(out, n, Status::Failed, "non-finite input to the exact criterion");
    return;
  }
  double delta = 1.0;
  for (int i = 1; i <= kin.link_count(); ++i) {
    for (int o = 0; o < pb.obstacles.count(); ++o) {
      const char* failure = exact_pair(pb, i, pb.obstacles(i, o), delta, out);
      if (failure == nullptr) continue;
      if (*failure) stop(out, n, out.status, failure);
      return;
    }
  }
  out.status = Status::Optimal;
  out.delta = delta;
  out.qdot = delta * *pb.qdot_nom;
  out.binding_row = -1;
  out.reason = "";
}

// One link × obstacle pair: lowers `delta` to the pair's δ*. nullptr when the pair is done;
// else the reason of a stop, whose status is left in out.status.
const char* NloptSolver::Impl::exact_pair(const Problem& pb, int i, const Obstacle& ob, double& delta, Solution& out) {
  const Kinematics& kin = *pb.kin;
  const PointVelocities& v = *pb.v_nom;
  Pair p;
  out.status = Status::Failed;
  if (!make_pair(kin, v, *pb.braking_times, i, ob, p)) return "non-finite input to the exact criterion";
  const SegmentSegment ss = closest_points_segments(kin.point[i - 1], kin.point[i], ob.c0, ob.c1);
  switch (screen_pair(kin, v, i, ob, p, ss)) {
    case Screen::Penetrates:
      out.status = Status::Infeasible;
      return "an obstacle penetrates a link: eq. (2) fails at delta = 0";
    case Screen::CannotBind: return nullptr;
    case Screen::Search: break;
  }
  Grid grid;
  grid.sample(p);
  // The closest point, and points kContactProbe to either side of it along the link: at a
  // point obstacle touching the link, F → 0 from one side only (N ~ d², D ~ d), a kink that a
  // quadratic model approaches slowly; these evaluations see it directly.
  const double s_c = ss.s, u_c = grid.segment ? ss.t : 0.0;
  for (double s_probe : {s_c, s_c - kContactProbe, s_c + kContactProbe})
    if (s_probe >= 0.0 && s_probe <= 1.0) grid.best = std::min(grid.best, p.F(s_probe, u_c));
  double pair_best = grid.best;
  if (grid.best <= 0.0) {  // F ≥ 0: a touching point that moves toward the obstacle
    delta = 0.0;
    return nullptr;
  }

  Starts starts{};
  int count = grid.local_minima(starts);
  // … and the closest point itself, where the pair's minimum usually is.
  if (p.F(s_c, u_c) < 1.0) {
    const int a = static_cast<int>(std::lround(s_c / grid.hs));
    const int b = grid.segment ? static_cast<int>(std::lround(u_c / grid.hu)) : 0;
    bool known = false;
    for (int k = 0; k < count; ++k) known = known || (starts[k].i == a && starts[k].j == b);
    if (!known && count < kExactStarts + 1) starts[count++] = Start{p.F(s_c, u_c), -2, -2};
  }

  PairSearch search(p, grid, grid.segment ? *exact2 : *exact1, zp, stats);
  if (count == 0) {
    bool found = false;
    if (!search.search_g(starts, count, found)) return "NLopt BOBYQA failed on the exact criterion";
    if (!found) return nullptr;
  }
  if (!search.from_starts(starts, count, s_c, u_c, pair_best))
    return "NLopt BOBYQA failed or reached its evaluation limit on the exact criterion";
  delta = std::min(delta, std::max(0.0, pair_best));
  return nullptr;
}

}  // namespace pathsafe
