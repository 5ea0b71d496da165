#pragma once
// The `exact` formulation for one link × obstacle pair (exact_criterion.hpp): with
// the link point r(s) = r_a + s (r_b − r_a) moving with v(s) = v_a + s (v_b − v_a) and the
// obstacle's axis point c(u) = c0 + u (c1 − c0), h = c(u) − r(s),
//   N(s, u) = ‖h‖² − ρ²,   D(s, u) = t_b [hᵀ v(s) + ρ ‖v(s)‖],   φ = N / D  (where D > 0),
// and δ* of the pair is min φ over [0, 1]² (s alone for a point or a sphere). φ is evaluated
// with its exact gradient and Hessian; points with D ≤ 0, or with D within rounding of 0 (no
// motion toward the obstacle, as lib's exact_delta_at; see eval), are reported to Ipopt as
// evaluation errors (they impose nothing, and Ipopt then shortens its step).

#include "dense_tnlp.hpp"
#include "pathsafe/obstacle.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe::ipopt_detail {

/// φ is evaluated only where the rounding of N over D is at most this [1] (see eval).
inline constexpr double kPhiResolution = 1e-6;

struct PairFunction {
  Vector3 r_a = Vector3::Zero(), e_r = Vector3::Zero();  ///< r(s) = r_a + s e_r [m]
  Vector3 v_a = Vector3::Zero(), e_v = Vector3::Zero();  ///< v(s) = v_a + s e_v [m/s]
  Vector3 c0 = Vector3::Zero(), e_c = Vector3::Zero();   ///< c(u) = c0 + u e_c [m]
  double braking_time = 0.0;                              ///< t_b [s]
  double radius = 0.0;                                    ///< ρ [m]
  bool has_axis = false;                                  ///< u is a variable (capsule, c0 ≠ c1)

  void set(const Vector3& r_a, const Vector3& r_b, const Vector3& v_a, const Vector3& v_b, double t_b,
           const Obstacle& obstacle) noexcept;
  int variables() const noexcept { return has_axis ? 2 : 1; }
  double numerator(double s, double u) const noexcept;
  double denominator(double s, double u) const noexcept;
  /// The rounding of D at (s, u) [m²]: below it the point does not move toward the obstacle.
  double motion_roundoff(double s, double u) const noexcept;
  /// φ at (s, u); false (φ untouched) where D ≤ motion_roundoff(s, u). `grad` (size 2) and `hess` (s s, s u,
  /// u u) are filled when not null; u-entries are 0 without an axis.
  bool eval(double s, double u, double& phi, double* grad = nullptr, double* hess = nullptr) const noexcept;
};

class PairTnlp final : public DenseTnlp {
 public:
  void set(const PairFunction& function, double s0, double u0) noexcept;
  double s() const noexcept { return s_; }
  double u() const noexcept { return u_; }
 private:
  Size size() const noexcept override { return {function_.variables(), 0, true}; }
  void bounds(Number* x_l, Number* x_u, Number* g_l, Number* g_u) const noexcept override;
  void start(Number* x) const noexcept override;
  bool objective(const Number* x, Number& f) const noexcept override;
  bool gradient(const Number* x, Number* grad) const noexcept override;
  bool hessian(const Number* x, Number obj_factor, const Number* lambda, Number* values) noexcept override;
  void take(const Number* x) noexcept override;

  double u_of(const Number* x) const noexcept { return function_.has_axis ? x[1] : 0.0; }

  PairFunction function_;
  double s0_ = 0.0, u0_ = 0.0, s_ = 0.0, u_ = 0.0;
};

}  // namespace pathsafe::ipopt_detail
