#pragma once
// The person's own motion during the stopping time (ISO/TS 15066, 5.5.4, speed and separation
// monitoring). Before the rows or the exact criterion are formed, every obstacle grows, per link
// i, by what the person can cover while link i comes to a stop, plus the intrusion distance and
// the position uncertainties (m = C + Z_d + Z_r):
//   worst-case  radius + v_h T_i + m                          (any direction; v_h = 1.6 m/s)
//   measured    the axis swept along its ends' measured velocities v_k over T_i, i.e. shifted
//               by v_k T_i / 2, radius + max_k ‖v_k‖ T_i / 2 + a_h (T_i² / 2 + L T_i) + m, L the
//               age of the velocity estimate at the obstacle's own time; the worst-case
//               sphere instead when that is no larger, or when the obstacle has no velocity
// with T_i = t_b,i (t_react and t_comm included) + the age of the obstacle data. The growth keeps
// every row linear in δ. Why the grown obstacle is sufficient for S_p: docs/human-motion.md.

#include <optional>
#include <string_view>

#include "pathsafe/obstacle.hpp"

namespace pathsafe {

enum class HumanMotion {
  None,       ///< the paper: the person stands still while the robot stops
  WorstCase,  ///< v_h in every direction (ISO/TS 15066 when the speed is not monitored)
  Measured,   ///< the obstacles' own velocities, with an acceleration allowance a_h
};

constexpr std::string_view to_string(HumanMotion m) noexcept {
  switch (m) {
    case HumanMotion::None: return "none";
    case HumanMotion::WorstCase: return "worst-case";
    case HumanMotion::Measured: return "measured";
  }
  return "none";
}

inline std::optional<HumanMotion> parse_human_motion(std::string_view s) noexcept {
  for (HumanMotion m : {HumanMotion::None, HumanMotion::WorstCase, HumanMotion::Measured})
    if (to_string(m) == s) return m;
  return std::nullopt;
}

/// Defaults and their sources: docs/human-motion.md.
struct HumanMotionOptions {
  HumanMotion model = HumanMotion::None;
  double human_speed = 1.6;            ///< v_h [m/s], ISO 13855 walking speed
  double human_acceleration = 2.0;     ///< a_h [m/s²], measured model: change of velocity within T_i
  double intrusion = 0.0;              ///< C [m]: the capsules hold the body, nothing reaches past them
  double sensing_uncertainty = 0.05;   ///< Z_d [m]: skeleton tracker position error
  double robot_uncertainty = 0.0;      ///< Z_r [m]: joint encoders, repeatability below 0.1 mm
  double margin() const noexcept { return intrusion + sensing_uncertainty + robot_uncertainty; }
  bool grows() const noexcept { return model != HumanMotion::None; }
};

/// The obstacle as a link with stopping time `time` [s] must treat it (unchanged for `None`);
/// `velocity_lag` [s]: L above (a filtered velocity describes the motion L before the position).
/// A grown point becomes a capsule (a sphere for worst-case).
Obstacle grown(const Obstacle& obstacle, double time, const HumanMotionOptions& options,
               double velocity_lag = 0.0) noexcept;

/// Validation at the edge: throws std::invalid_argument naming the field (`human_speed`, …).
void validate(const HumanMotionOptions& options);

}  // namespace pathsafe
