#pragma once
// The URDF form of a robot file (docs/conventions.md, "URDF robots"): the serial chain of a
// URDF between two links, read with urdfdom. Internal to io.cpp, which reads the JSON sidecar.

#include <optional>
#include <string>
#include <vector>

#include "pathsafe/robot.hpp"

namespace pathsafe {

/// What a URDF gives: the chain, its robot name and, per moving joint, the type and limits
/// (braking times are the sidecar's).
struct UrdfChain {
  std::string robot_name;
  JointChain chain;
  std::vector<DhJoint> joints;
  std::vector<std::string> joint_names;
};

/// Reads the chain from `base` (default: the root link) to `tip` (default: the one leaf below
/// base). Throws InputError naming `urdf_path` and the joint or link for a bad URDF (a
/// floating, planar or mimic joint on the chain, a zero axis, a branching tree without a tip),
/// and naming `sidecar` and its field `at`.base or `at`.tip for a link that is not there.
UrdfChain read_urdf_chain(const std::string& urdf_path, const std::string& sidecar, const std::string& at,
                          const std::optional<std::string>& base, const std::optional<std::string>& tip);

}  // namespace pathsafe
