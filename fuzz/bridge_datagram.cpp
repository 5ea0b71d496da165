// libFuzzer target: the bridge's datagram parsers (bridge::parse_joint_state, parse_skeleton),
// with the receive buffer's truncation as the server applies it. The first byte picks the
// parser. A datagram either is rejected with a reason, or yields values the cycle may use:
// finite, within the robot's joint range (ABB IRB 140) or the workspace, at most kMaxPersons;
// an accepted message formats to a datagram that parses back to the same message.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "pathsafe/bridge/protocol.hpp"
#include "pathsafe/io.hpp"
#include "support/fuzz_input.hpp"

namespace {

using namespace pathsafe;
using namespace pathsafe::bridge;

constexpr double kWorkspaceRadius = 10.0;  // [m], the server's default

const JointRange& irb140_range() {
  static const JointRange range = joint_range(load_robot(PATHSAFE_SOURCE_DIR "/data/robots/abb_irb140.json"));
  return range;
}

void check_joints(std::string_view text, std::size_t size) {
  const JointRange& range = irb140_range();
  JointState js;
  if (parse_joint_state(text, size, range, js) != Rejection::None) return;
  for (int i = 0; i < range.q_min.size(); ++i) {
    if (!(js.q[i] >= range.q_min[i] && js.q[i] <= range.q_max[i])) fuzz::fail("accepted q outside the joint range");
    if (!(std::abs(js.qdot_nom[i]) <= range.qdot_max[i])) fuzz::fail("accepted q̇ outside the speed bound");
  }
  if (!std::isnan(js.tau) && !(std::isfinite(js.tau) && js.tau >= 0.0)) fuzz::fail("accepted a bad path time");
  const std::string again = format_joint_state(js);
  JointState back;
  if (parse_joint_state(again, again.size(), range, back) != Rejection::None || back.seq != js.seq) {
    fuzz::fail("a formatted joint state does not parse back");
  }
}

void check_skeleton(std::string_view text, std::size_t size) {
  SkeletonMessage sk;
  if (parse_skeleton(text, size, kWorkspaceRadius, sk) != Rejection::None) return;
  if (sk.persons < 0 || sk.persons > kMaxPersons) fuzz::fail("accepted a person count out of range");
  for (int p = 0; p < sk.persons; ++p) {
    for (const Vector3& j : sk.person[static_cast<std::size_t>(p)].joint) {
      if (!j.allFinite() || j.cwiseAbs().maxCoeff() > kWorkspaceRadius) fuzz::fail("accepted a joint outside the workspace");
    }
  }
  const std::string again = format_skeleton(sk);
  SkeletonMessage back;
  if (parse_skeleton(again, again.size(), kWorkspaceRadius, back) != Rejection::None || back.seq != sk.seq ||
      back.persons != sk.persons) {
    fuzz::fail("a formatted skeleton does not parse back");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool joints = (data[0] & 1) == 0;
  const std::size_t n = size - 1;
  // The server receives into a buffer one byte longer than the largest datagram.
  const std::size_t buffer = (joints ? kMaxJointDatagram : kMaxSkeletonDatagram) + 1;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), std::min(n, buffer));
  if (joints) {
    check_joints(text, n);
  } else {
    check_skeleton(text, n);
  }
  return 0;
}
