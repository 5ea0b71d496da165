#pragma once
// The command-line options of the person's motion during the stopping time
// (pathsafe/human_motion.hpp), shared by every subcommand that runs the cycle:
//   --human-motion none|worst-case|measured  --human-speed  --human-acceleration
//   --intrusion  --sensing-uncertainty  --robot-uncertainty
// A bad value (negative, NaN, infinite) is a UsageError naming the option: exit 2.

#include <string>

#include "pathsafe/human_motion.hpp"

namespace CLI {
class App;
}

namespace pathsafe::cli {

struct HumanMotionArgs {
  std::string model = "none";
  HumanMotionOptions values;  ///< the parameters; `values.model` is set from `model`
};

void add_human_motion_options(CLI::App* command, HumanMotionArgs& args);

/// The options the cycle takes; throws UsageError naming the first bad option.
HumanMotionOptions human_motion_options(const HumanMotionArgs& args);

}  // namespace pathsafe::cli
