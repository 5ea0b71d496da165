#include "pathsafe/human_motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pathsafe {

Obstacle grown(const Obstacle& obstacle, double time, const HumanMotionOptions& options, double velocity_lag) noexcept {
  if (!options.grows()) return obstacle;
  const double margin = options.margin();
  const double worst_extra = options.human_speed * time + margin;
  // Measured: at t ∈ [0, T] the axis end k is at c_k + v_k t (± the acceleration allowance), within
  // max_k ‖v_k‖ T / 2 of the axis at T / 2 (the distance is convex in t and the axis affine in u);
  // a velocity L old has drifted by at most a_h (L + t) by then, a_h (t² / 2 + L t) in position.
  const double speed = std::max(obstacle.v0.norm(), obstacle.v1.norm());
  const double swept_extra =
      speed * time / 2.0 + options.human_acceleration * time * (time / 2.0 + velocity_lag) + margin;
  const bool swept = options.model == HumanMotion::Measured && obstacle.has_velocity && swept_extra < worst_extra;
  const double extra = swept ? swept_extra : worst_extra;
  if (extra == 0.0) return obstacle;  // nothing to add (then speed = 0 too): the paper's obstacle, kind kept
  Obstacle out = obstacle;
  out.kind = Obstacle::Kind::Capsule;
  out.radius = obstacle.radius + extra;
  if (swept) {
    out.c0 = obstacle.c0 + obstacle.v0 * (time / 2.0);
    out.c1 = obstacle.c1 + obstacle.v1 * (time / 2.0);
  }
  return out;
}

void validate(const HumanMotionOptions& options) {
  auto require = [](bool ok, const char* field, const char* what) {
    if (!ok) throw std::invalid_argument(std::string(field) + ": " + what);
  };
  auto non_negative = [](double x) { return std::isfinite(x) && x >= 0.0; };
  require(non_negative(options.human_speed), "human_speed", "must be finite and ≥ 0 [m/s]");
  require(non_negative(options.human_acceleration), "human_acceleration", "must be finite and ≥ 0 [m/s²]");
  require(non_negative(options.intrusion), "intrusion", "must be finite and ≥ 0 [m]");
  require(non_negative(options.sensing_uncertainty), "sensing_uncertainty", "must be finite and ≥ 0 [m]");
  require(non_negative(options.robot_uncertainty), "robot_uncertainty", "must be finite and ≥ 0 [m]");
}

}  // namespace pathsafe
