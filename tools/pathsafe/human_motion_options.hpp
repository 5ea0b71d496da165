#pragma once
// The human-motion options every command that runs a law shares (eval, compare, case-study,
// serve): the model and the ISO/TS 15066 terms v_h, a_h, C, Z_d, Z_r (docs/human-motion.md).

#include <string>

#include <CLI/CLI.hpp>

#include "pathsafe/human_motion.hpp"

namespace pathsafe::cli {

struct HumanMotionArgs {
  std::string model = "none";
  HumanMotionOptions values;  ///< the numbers as given (defaults: HumanMotionOptions)
};

/// Adds --human-motion, --human-speed, --human-acceleration, --intrusion, --sensing-uncertainty,
/// --robot-uncertainty to `cmd`.
void add_human_motion_options(CLI::App* cmd, HumanMotionArgs& args);

/// The options as the library takes them; a bad value is a UsageError naming the option.
HumanMotionOptions human_motion_options(const HumanMotionArgs& args);

}  // namespace pathsafe::cli
