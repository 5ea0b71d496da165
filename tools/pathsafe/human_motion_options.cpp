#include "human_motion_options.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <sstream>

#include "common.hpp"

namespace pathsafe::cli {

void add_human_motion_options(CLI::App* command, HumanMotionArgs& args) {
  HumanMotionOptions& v = args.values;
  command
      ->add_option("--human-motion", args.model,
                   "the person's motion while the robot stops: none (the paper) | worst-case (v_h in every "
                   "direction, ISO/TS 15066) | measured (the skeleton's own velocities; docs/human-motion.md)")
      ->capture_default_str();
  command->add_option("--human-speed", v.human_speed, "v_h [m/s]")->capture_default_str();
  command->add_option("--human-acceleration", v.human_acceleration, "a_h, measured model [m/s^2]")
      ->capture_default_str();
  command->add_option("--intrusion", v.intrusion, "C [m]")->capture_default_str();
  command->add_option("--sensing-uncertainty", v.sensing_uncertainty, "Z_d [m]")->capture_default_str();
  command->add_option("--robot-uncertainty", v.robot_uncertainty, "Z_r [m]")->capture_default_str();
}

namespace {

void require_non_negative(double value, const char* option, const char* unit) {
  if (std::isfinite(value) && value >= 0.0) return;
  std::ostringstream message;
  message << option << ": must be a finite number >= 0 " << unit << " (got " << value << ")";
  throw UsageError(message.str());
}

}  // namespace

HumanMotionOptions human_motion_options(const HumanMotionArgs& args) {
  HumanMotionOptions o = args.values;
  const std::optional<HumanMotion> model = parse_human_motion(args.model);
  if (!model) throw UsageError("--human-motion: unknown model '" + args.model + "' (none, worst-case, measured)");
  o.model = *model;
  require_non_negative(o.human_speed, "--human-speed", "[m/s]");
  require_non_negative(o.human_acceleration, "--human-acceleration", "[m/s^2]");
  require_non_negative(o.intrusion, "--intrusion", "[m]");
  require_non_negative(o.sensing_uncertainty, "--sensing-uncertainty", "[m]");
  require_non_negative(o.robot_uncertainty, "--robot-uncertainty", "[m]");
  validate(o);  // anything the library adds to these checks
  return o;
}

}  // namespace pathsafe::cli
