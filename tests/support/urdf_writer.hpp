#pragma once
// A DH robot written as a URDF and its sidecar (docs/conventions.md, "URDF robots"), for the
// tests that check the URDF form against the DH form: joint i's frame is DH frame i−1 (its
// axis z), and the fixed part Rz(θ_offset) Tz(d) Tx(a) Rx(α) of joint i becomes the origin of
// joint i+1 (of a fixed joint to link "tip" for the last). Chain points are then the o_k.

#include <string>

#include "pathsafe/robot.hpp"

namespace pathsafe::test {

/// The URDF text of `robot` (DH form), limits included, rpy at full precision.
std::string urdf_of(const Robot& robot);

/// Its sidecar JSON naming `urdf_file` (relative to the sidecar), base "base", tip "tip", the
/// robot's braking times and tool.
std::string sidecar_of(const Robot& robot, const std::string& urdf_file);

}  // namespace pathsafe::test
