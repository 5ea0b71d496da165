#pragma once
// The operator as the 15-joint OpenNI skeleton (NiTE layout) and the capsules between its
// joints (paper, section IV-A and Fig. 7: the human as a union of capsules).
//
// Skeleton trajectory CSV (30 Hz as the Kinect/OpenNI tracker; any monotonic rate is read):
//   t,head_x,head_y,head_z,neck_x,…,right_foot_z        (46 columns, header required)
// t in seconds, positions in metres in the robot base frame. '#' starts a comment line.
// A real OpenNI recording converts to it by transforming each joint with the camera-to-base
// calibration and writing one row per tracker frame.

#include <array>
#include <string>
#include <vector>

#include "pathsafe/obstacle.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe::pc {

/// OpenNI / NiTE joint order (XN_SKEL_* without the unused ones).
enum class SkeletonJoint : int {
  Head, Neck, Torso,
  LeftShoulder, LeftElbow, LeftHand,
  RightShoulder, RightElbow, RightHand,
  LeftHip, LeftKnee, LeftFoot,
  RightHip, RightKnee, RightFoot,
};
inline constexpr int kSkeletonJoints = 15;

/// CSV column stem of each joint, in order ("head", "neck", …, "right_foot").
const std::array<const char*, kSkeletonJoints>& skeleton_joint_names() noexcept;

struct SkeletonFrame {
  double t = 0.0;                               ///< [s]
  std::array<Vector3, kSkeletonJoints> joint{};  ///< [m], robot base frame
  const Vector3& operator[](SkeletonJoint j) const noexcept { return joint[static_cast<int>(j)]; }
  Vector3& operator[](SkeletonJoint j) noexcept { return joint[static_cast<int>(j)]; }
};

/// The velocity of every joint [m/s], in SkeletonJoint order (skeleton_velocity.hpp).
using SkeletonVelocities = std::array<Vector3, kSkeletonJoints>;

/// One capsule of the body model, between two joints (or a joint and itself: a sphere).
struct BodyCapsule {
  SkeletonJoint from;
  SkeletonJoint to;
  double radius;     ///< [m]
  const char* name;
};

/// The body as capsules. `default_body()` documents its anthropometric source.
struct BodyModel {
  std::vector<BodyCapsule> capsules;
  int size() const noexcept { return static_cast<int>(capsules.size()); }
};
BodyModel default_body();

/// Writes the body's capsules at one frame into `out` (room for body.size()); returns the count.
int body_obstacles(const BodyModel& body, const SkeletonFrame& frame, Obstacle* out) noexcept;
/// The same, each capsule with the velocities of its two joints as v0, v1 (`has_velocity`);
/// `velocity` null: not measured, as the form above.
int body_obstacles(const BodyModel& body, const SkeletonFrame& frame, const SkeletonVelocities* velocity,
                   Obstacle* out) noexcept;

/// A recorded or generated skeleton over time, read with a zero-order hold (the latest frame
/// at or before t), as the external PC sees the tracker.
class SkeletonTrajectory {
 public:
  SkeletonTrajectory() = default;
  explicit SkeletonTrajectory(std::vector<SkeletonFrame> frames);  // throws if t is not increasing

  bool empty() const noexcept { return frames_.empty(); }
  int size() const noexcept { return static_cast<int>(frames_.size()); }
  const std::vector<SkeletonFrame>& frames() const noexcept { return frames_; }
  double start_time() const noexcept { return frames_.empty() ? 0.0 : frames_.front().t; }
  double end_time() const noexcept { return frames_.empty() ? 0.0 : frames_.back().t; }

  /// The latest frame with t_frame ≤ t (held after the last frame: stale data never reads as
  /// "nobody there"), or nullptr before the first frame. Amortised O(1) for increasing t, O(log n)
  /// when t goes back.
  const SkeletonFrame* latest(double t) const noexcept;

  /// The person's true pose at t, linearly interpolated between frames (held after the last):
  /// what the simulation checks safety against. False before the first frame.
  bool interpolate(double t, SkeletonFrame& out) const noexcept;

 private:
  std::vector<SkeletonFrame> frames_;
  mutable int cursor_ = 0;
};

/// Reads a skeleton CSV; a bad file throws pathsafe::InputError naming the file, the line and
/// the field (missing joints, non-numeric or non-finite values, non-increasing time).
SkeletonTrajectory load_skeleton_csv(const std::string& path);
/// The same for CSV text; `source` names it in messages.
SkeletonTrajectory parse_skeleton_csv(const std::string& text, const std::string& source);
void write_skeleton_csv(const SkeletonTrajectory& trajectory, const std::string& path);

}  // namespace pathsafe::pc
