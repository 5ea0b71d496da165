#include "human_motion_options.hpp"

#include <cmath>

#include "common.hpp"

namespace pathsafe::cli {

void add_human_motion_options(CLI::App* cmd, HumanMotionArgs& a) {
  cmd->add_option("--human-motion", a.model,
                  "none (the paper) | worst-case (v_h in every direction) | measured (the obstacles' velocities)")
      ->capture_default_str();
  cmd->add_option("--human-speed", a.values.human_speed, "v_h [m/s], ISO 13855 walking speed")->capture_default_str();
  cmd->add_option("--human-acceleration", a.values.human_acceleration,
                  "a_h [m/s^2]: change of the measured velocity within the stopping time")
      ->capture_default_str();
  cmd->add_option("--intrusion", a.values.intrusion, "C [m], ISO/TS 15066 intrusion distance")->capture_default_str();
  cmd->add_option("--sensing-uncertainty", a.values.sensing_uncertainty, "Z_d [m], position error of the person sensing")
      ->capture_default_str();
  cmd->add_option("--robot-uncertainty", a.values.robot_uncertainty, "Z_r [m], position error of the robot")
      ->capture_default_str();
}

HumanMotionOptions human_motion_options(const HumanMotionArgs& a) {
  HumanMotionOptions out = a.values;
  const auto model = parse_human_motion(a.model);
  if (!model) {
    throw UsageError("--human-motion: unknown model '" + a.model + "'; valid: " +
                     join({to_string(HumanMotion::None), to_string(HumanMotion::WorstCase),
                           to_string(HumanMotion::Measured)}));
  }
  out.model = *model;
  const auto check = [](double x, const char* option, const char* unit) {
    if (!(std::isfinite(x) && x >= 0.0)) {
      throw UsageError(std::string(option) + ": must be finite and >= 0 " + unit + ", got " + std::to_string(x));
    }
  };
  check(out.human_speed, "--human-speed", "[m/s]");
  check(out.human_acceleration, "--human-acceleration", "[m/s^2]");
  check(out.intrusion, "--intrusion", "[m]");
  check(out.sensing_uncertainty, "--sensing-uncertainty", "[m]");
  check(out.robot_uncertainty, "--robot-uncertainty", "[m]");
  return out;
}

}  // namespace pathsafe::cli
