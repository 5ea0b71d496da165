// `exact` (SPEC §2): per link × obstacle pair, with q̇ = δ q̇_nom,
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
  int i, j;
};

}  // namespace
}  // namespace nlopt_backend

using namespace nlopt_backend;

void NloptSolver::Impl::solve_exact(const Problem& pb, Solution& out) {
  const Kinematics& kin = *pb.kin;
  const PointVelocities& v = *pb.v_nom;
  const BrakingTimes& tb = *pb.braking_times;
  const int n = kin.dof;
  double delta = 1.0;
  bool finite = pb.qdot_nom->allFinite();
  for (int k = 0; k < kin.point_count(); ++k) finite = finite && v[k].allFinite() && kin.point[k].allFinite();
  if (!finite) {
    stop(out, n, Status::Failed, "non-finite input to the exact criterion");
    return;
  }

  for (int i = 1; i <= kin.link_count(); ++i) {
    for (int o = 0; o < pb.obstacle_count; ++o) {
      const Obstacle& ob = pb.obstacles[o];
      Pair p;
      p.r_a = kin.point[i - 1];
      p.dr = kin.point[i] - kin.point[i - 1];
      p.v_a = v[i - 1];
      p.dv = v[i] - v[i - 1];
      p.c0 = ob.c0;
      p.e = ob.c1 - ob.c0;
      p.t_b = tb.link[i];
      p.rho = ob.radius;
      if (!(p.r_a.allFinite() && p.dr.allFinite() && p.v_a.allFinite() && p.dv.allFinite() && p.c0.allFinite() &&
            p.e.allFinite() && std::isfinite(p.t_b) && std::isfinite(p.rho))) {
        stop(out, n, Status::Failed, "non-finite input to the exact criterion");
        return;
      }

      // Penetration: eq. (2) fails at δ = 0 already (as solve_exact: Infeasible). The distance
      // carries the rounding of c − r (as D does, see Pair::nd): a link touching the obstacle
      // (f = 0) computes as d − ρ ≈ −1e-17 m, and there δ = 0 satisfies eq. (2) (0 ≥ 0).
      const SegmentSegment ss = closest_points_segments(kin.point[i - 1], kin.point[i], ob.c0, ob.c1);
      const double distance_roundoff = kMotionRoundoff * std::numeric_limits<double>::epsilon() *
                                       (1.0 + p.c0.norm() + p.e.norm() + p.r_a.norm() + p.dr.norm());
      if (ss.distance < p.rho - distance_roundoff) {
        stop(out, n, Status::Infeasible, "an obstacle penetrates a link: eq. (2) fails at delta = 0");
        return;
      }
      // A pair that cannot bind: N ≥ d² − ρ² and D ≤ t_b max‖v‖ (max‖c − r‖ + ρ) everywhere
      // (‖v_s‖ and ‖c − r_s‖ are convex, so their maxima are at the ends).
      const double v_max = std::max(v[i - 1].norm(), v[i].norm());
      double h_max = 0.0;
      for (const Vector3& r : {kin.point[i - 1], kin.point[i]})
        for (const Vector3& c : {ob.c0, ob.c1}) h_max = std::max(h_max, (c - r).norm());
      const double N_min = ss.distance * ss.distance - p.rho * p.rho;
      const double D_max = p.t_b * v_max * (h_max + p.rho);
      if (N_min > D_max) continue;

      // Grid.
      const bool segment = p.e.squaredNorm() > kDegenerateLengthSq;
      const int nu = segment ? kGridU : 1;
      const double hs = 1.0 / (kGridS - 1), hu = segment ? 1.0 / (kGridU - 1) : 0.0;
      std::array<double, kGridS * kGridU> grid{};
      double grid_best = 1.0;
      double g_best = HUGE_VAL;
      int g_i = 0, g_j = 0;
      for (int a = 0; a < kGridS; ++a) {
        for (int b = 0; b < nu; ++b) {
          const double F = p.F(a * hs, b * hu);
          grid[a * nu + b] = F;
          grid_best = std::min(grid_best, F);
          const double G = p.G(a * hs, b * hu);
          if (G < g_best) {
            g_best = G;
            g_i = a;
            g_j = b;
          }
        }
      }
      // The closest point, and points 1e-9 to either side of it along the link: at a point
      // obstacle touching the link, F → 0 from one side only (N ~ d², D ~ d), a kink that a
      // quadratic model approaches slowly; these evaluations see it directly.
      const double s_c = ss.s, u_c = segment ? ss.t : 0.0;
      for (double s_probe : {s_c, s_c - kContactProbe, s_c + kContactProbe})
        if (s_probe >= 0.0 && s_probe <= 1.0) grid_best = std::min(grid_best, p.F(s_probe, u_c));
      double pair_best = grid_best;
      if (grid_best <= 0.0) {  // F ≥ 0: a touching point that moves toward the obstacle
        delta = 0.0;
        continue;
      }

      // Starts: the grid's local minima with F < 1, best first.
      std::array<Start, kExactStarts + 1> starts{};
      int count = 0;
      for (int a = 0; a < kGridS; ++a) {
        for (int b = 0; b < nu; ++b) {
          const double F = grid[a * nu + b];
          if (!(F < 1.0)) continue;
          bool minimum = true;
          for (int da = -1; da <= 1 && minimum; ++da)
            for (int db = -1; db <= 1 && minimum; ++db) {
              const int aa = a + da, bb = b + db;
              if ((da || db) && aa >= 0 && aa < kGridS && bb >= 0 && bb < nu && grid[aa * nu + bb] < F) minimum = false;
            }
          if (!minimum) continue;
          // Keep the kExactStarts best, sorted (insertion into a tiny array).
          int at;
          if (count < kExactStarts) {
            at = count++;
          } else if (F < starts[kExactStarts - 1].value) {
            at = kExactStarts - 1;
          } else {
            continue;
          }
          starts[at] = Start{F, a, b};
          for (; at > 0 && starts[at].value < starts[at - 1].value; --at) std::swap(starts[at], starts[at - 1]);
        }
      }

      // … and the closest point itself, where the pair's minimum usually is.
      if (p.F(s_c, u_c) < 1.0) {
        const int a = static_cast<int>(std::lround(s_c / hs)), b = segment ? static_cast<int>(std::lround(u_c / hu)) : 0;
        bool known = false;
        for (int k = 0; k < count; ++k) known = known || (starts[k].i == a && starts[k].j == b);
        if (!known && count < kExactStarts + 1) starts[count++] = Start{p.F(s_c, u_c), -2, -2};
      }

      nlopt::opt& opt = segment ? *exact2 : *exact1;
      std::vector<double>& x = zp;
      const auto start_at = [&](double s, double u) {
        x.assign(1, s);
        if (segment) x.push_back(u);
        std::vector<double> step(x.size(), 0.5 * hs);
        if (segment) step[1] = 0.5 * hu;
        opt.set_initial_step(step);
      };
      const auto minimise = [&]() -> bool {
        opt.set_min_objective(pair_objective, &p);
        const RunResult r = run(opt, x, stats);
        if (!r.usable || r.limit || r.failed) return false;
        return true;
      };

      // No grid point with F < 1: look for one by minimising G = N − D (G < 0 ⇔ F < 1 there).
      if (count == 0) {
        p.g_mode = true;
        start_at(g_i * hs, g_j * hu);
        if (!minimise()) {
          stop(out, n, Status::Failed, "NLopt BOBYQA failed on the exact criterion");
          return;
        }
        p.g_mode = false;
        const double s = std::clamp(x[0], 0.0, 1.0), u = segment ? std::clamp(x[1], 0.0, 1.0) : 0.0;
        const double F = p.F(s, u);
        if (!(F < 1.0)) continue;  // N ≥ D everywhere: this pair does not limit δ
        starts[count++] = Start{F, -1, -1};
        x[0] = s;
        if (segment) x[1] = u;
      }
      for (int k = 0; k < count; ++k) {
        if (starts[k].i >= 0) {
          start_at(starts[k].i * hs, starts[k].j * hu);
        } else if (starts[k].i == -2) {
          start_at(s_c, u_c);
        } else {
          std::vector<double> step(x.size(), 0.5 * hs);
          if (segment) step[1] = 0.5 * hu;
          opt.set_initial_step(step);
        }
        if (!minimise()) {
          stop(out, n, Status::Failed, "NLopt BOBYQA failed or reached its evaluation limit on the exact criterion");
          return;
        }
        // The value at NLopt's point, re-evaluated: every evaluated F bounds the minimum from above.
        const double s = std::clamp(x[0], 0.0, 1.0), u = segment ? std::clamp(x[1], 0.0, 1.0) : 0.0;
        pair_best = std::min(pair_best, p.F(s, u));
      }
      delta = std::min(delta, std::max(0.0, pair_best));
    }
  }

  out.status = Status::Optimal;
  out.delta = delta;
  out.qdot = delta * *pb.qdot_nom;
  out.binding_row = -1;
  out.reason = "";
}

}  // namespace pathsafe
