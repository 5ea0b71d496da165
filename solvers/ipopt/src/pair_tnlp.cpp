#include "pair_tnlp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pathsafe/tolerances.hpp"

namespace pathsafe::ipopt_detail {

void PairFunction::set(const Vector3& ra, const Vector3& rb, const Vector3& va, const Vector3& vb, double t_b,
                       const Obstacle& obstacle) noexcept {
  r_a = ra;
  e_r = rb - ra;
  v_a = va;
  e_v = vb - va;
  c0 = obstacle.c0;
  e_c = obstacle.is_point() ? Vector3::Zero() : Vector3(obstacle.c1 - obstacle.c0);
  braking_time = t_b;
  radius = obstacle.is_point() ? 0.0 : obstacle.radius;
  has_axis = e_c.squaredNorm() > 0.0;
}

double PairFunction::numerator(double s, double u) const noexcept {
  const Vector3 h = c0 + u * e_c - r_a - s * e_r;
  return h.squaredNorm() - radius * radius;
}

double PairFunction::denominator(double s, double u) const noexcept {
  const Vector3 h = c0 + u * e_c - r_a - s * e_r;
  const Vector3 v = v_a + s * e_v;
  return braking_time * (h.dot(v) + radius * v.norm());
}

double PairFunction::motion_roundoff(double s, double u) const noexcept {
  if (!has_axis) u = 0.0;
  const Vector3 h = c0 + u * e_c - r_a - s * e_r;
  const Vector3 v = v_a + s * e_v;
  // φ = N / D only where D is more than rounding (kMotionRoundoff ε, as lib's exact_delta_at):
  //   - D carries that of h (≈ ε (‖c‖ + ‖r‖) m) times t_b ‖v‖, and that of v, which the
  //     kinematics compute to ≈ ε times the link's speeds (‖v_a‖ + ‖v_b‖);
  //   - N carries that of the distance, e_d (2ρ + e_d), as lib's penetration test: where D is
  //     below 1 / kPhiResolution times it, φ is not known to kPhiResolution.
  // Below that the point does not move toward the obstacle. Kept, a link touching the obstacle
  // beside a point that does not move gives φ = N / D with both rounding-sized (crossval case
  // 723: N = −1e-17 m², D = 1e-19 m², φ = −144, read as δ = 0), and Ipopt runs to it. Ignored,
  // eq. (2) there is off by at most δ D ≤ this (~1e-9 m² for a link within 1 m of the base).
  const double eps = std::numeric_limits<double>::epsilon();
  const double size = 1.0 + c0.norm() + e_c.norm() + (r_a + s * e_r).norm();
  const double e_d = kMotionRoundoff * eps * size;
  const double n_roundoff = e_d * (2.0 * radius + e_d) + kMotionRoundoff * eps * (h.squaredNorm() + radius * radius);
  return std::max(kMotionRoundoff * eps * braking_time * (v.norm() + v_a.norm() + (v_a + e_v).norm()) * size,
                  n_roundoff / kPhiResolution);
}

bool PairFunction::eval(double s, double u, double& phi, double* grad, double* hess) const noexcept {
  if (!has_axis) u = 0.0;
  const Vector3 h = c0 + u * e_c - r_a - s * e_r;
  const Vector3 v = v_a + s * e_v;
  const double speed = v.norm();
  const double N = h.squaredNorm() - radius * radius;
  const double D = braking_time * (h.dot(v) + radius * speed);
  const double noise = motion_roundoff(s, u);
  if (!(D > noise) || !std::isfinite(N)) return false;
  phi = N / D;
  if (grad == nullptr && hess == nullptr) return true;

  // ∂h/∂s = −e_r, ∂h/∂u = e_c, ∂v/∂s = e_v.
  const double Ns = -2.0 * h.dot(e_r), Nu = 2.0 * h.dot(e_c);
  const double Nss = 2.0 * e_r.squaredNorm(), Nsu = -2.0 * e_r.dot(e_c), Nuu = 2.0 * e_c.squaredNorm();
  // ‖v‖' = vᵀe_v / ‖v‖,  ‖v‖'' = (‖e_v‖² − (vᵀe_v)² / ‖v‖²) / ‖v‖ (0 where v = 0: a kink).
  double speed_s = 0.0, speed_ss = 0.0;
  if (speed > 0.0) {
    const double ve = v.dot(e_v);
    speed_s = ve / speed;
    speed_ss = (e_v.squaredNorm() - ve * ve / (speed * speed)) / speed;
  }
  const double t = braking_time;
  const double Ds = t * (-e_r.dot(v) + h.dot(e_v) + radius * speed_s);
  const double Du = t * e_c.dot(v);
  const double Dss = t * (-2.0 * e_r.dot(e_v) + radius * speed_ss);
  const double Dsu = t * e_c.dot(e_v);
  // φ D = N  ⇒  ∇φ = (∇N − φ ∇D) / D,  ∇²φ = (∇²N − φ ∇²D − ∇φ ∇Dᵀ − ∇D ∇φᵀ) / D.
  const double ps = (Ns - phi * Ds) / D, pu = (Nu - phi * Du) / D;
  if (grad != nullptr) {
    grad[0] = ps;
    grad[1] = has_axis ? pu : 0.0;
  }
  if (hess != nullptr) {
    hess[0] = (Nss - phi * Dss - 2.0 * ps * Ds) / D;
    hess[1] = has_axis ? (Nsu - phi * Dsu - ps * Du - Ds * pu) / D : 0.0;
    hess[2] = has_axis ? (Nuu - 2.0 * pu * Du) / D : 0.0;  // D is affine in u: ∂²D/∂u² = 0
  }
  return true;
}

void PairTnlp::set(const PairFunction& function, double s0, double u0) noexcept {
  function_ = function;
  s0_ = s0;
  u0_ = function.has_axis ? u0 : 0.0;
  s_ = s0_;
  u_ = u0_;
  finalized_ = false;
}

void PairTnlp::bounds(Number* x_l, Number* x_u, Number*, Number*) const noexcept {
  for (int j = 0; j < function_.variables(); ++j) {
    x_l[j] = 0.0;
    x_u[j] = 1.0;
  }
}

void PairTnlp::start(Number* x) const noexcept {
  x[0] = s0_;
  if (function_.has_axis) x[1] = u0_;
}

bool PairTnlp::objective(const Number* x, Number& f) const noexcept { return function_.eval(x[0], u_of(x), f); }

bool PairTnlp::gradient(const Number* x, Number* grad_f) const noexcept {
  double phi = 0.0, grad[2] = {0.0, 0.0};
  if (!function_.eval(x[0], u_of(x), phi, grad)) return false;
  for (int j = 0; j < function_.variables(); ++j) grad_f[j] = grad[j];
  return true;
}

bool PairTnlp::hessian(const Number* x, Number obj_factor, const Number*, Number* values) noexcept {
  double phi = 0.0, hess[3] = {0.0, 0.0, 0.0};  // (s s, s u, u u): the lower triangle's order
  if (!function_.eval(x[0], u_of(x), phi, nullptr, hess)) return false;
  values[0] = obj_factor * hess[0];
  if (function_.has_axis) {
    values[1] = obj_factor * hess[1];
    values[2] = obj_factor * hess[2];
  }
  return true;
}

void PairTnlp::take(const Number* x) noexcept {
  s_ = x[0];
  u_ = function_.has_axis ? x[1] : 0.0;
}

}  // namespace pathsafe::ipopt_detail
