#include "pathsafe/pc/skeleton_velocity.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pathsafe::pc {

void validate(const SkeletonVelocityOptions& options) {
  if (options.frames < 2 || options.frames > SkeletonVelocity::kMaxFrames) {
    throw std::invalid_argument("frames: must be 2 to " + std::to_string(SkeletonVelocity::kMaxFrames) + " (got " +
                                std::to_string(options.frames) + ")");
  }
  if (!(options.max_gap > 0.0) || !std::isfinite(options.max_gap)) {
    throw std::invalid_argument("max_gap: must be a positive number [s]");
  }
  if (!(options.max_joint_speed > 0.0) || !std::isfinite(options.max_joint_speed)) {
    throw std::invalid_argument("max_joint_speed: must be a positive number [m/s]");
  }
}

SkeletonVelocity::SkeletonVelocity(const SkeletonVelocityOptions& options) : options_(options) { validate(options_); }

void SkeletonVelocity::reset() noexcept {
  head_ = -1;
  count_ = 0;
}

// Written so that a NaN time or position fails every test and starts a new track.
bool SkeletonVelocity::continues_track(const SkeletonFrame& frame) const noexcept {
  if (count_ == 0) return false;
  const SkeletonFrame& previous = ring_[static_cast<std::size_t>(head_)];
  const double dt = frame.t - previous.t;
  if (!(dt > 0.0 && dt <= options_.max_gap)) return false;
  const double max_step = options_.max_joint_speed * dt;
  for (int j = 0; j < kSkeletonJoints; ++j) {
    if (!((frame.joint[j] - previous.joint[j]).norm() <= max_step)) return false;
  }
  return true;
}

void SkeletonVelocity::add(const SkeletonFrame& frame) noexcept {
  if (!continues_track(frame)) reset();
  head_ = (head_ + 1) % kMaxFrames;
  ring_[static_cast<std::size_t>(head_)] = frame;
  if (count_ < options_.frames) ++count_;
  if (measured()) fit();
}

// The slope of the least-squares line per joint over the newest N frames. Times and positions
// are taken relative to the newest frame: Σ (t_k − t̄) = 0 makes the shift exact, and the
// differences stay small where the absolute values are large.
void SkeletonVelocity::fit() noexcept {
  const int n = options_.frames;
  const SkeletonFrame& newest = ring_[static_cast<std::size_t>(head_)];
  std::array<double, kMaxFrames> tau{};
  double mean = 0.0;
  for (int k = 0; k < n; ++k) {
    const int slot = (head_ - k + kMaxFrames) % kMaxFrames;
    tau[static_cast<std::size_t>(k)] = ring_[static_cast<std::size_t>(slot)].t - newest.t;
    mean += tau[static_cast<std::size_t>(k)];
  }
  mean /= n;
  double spread = 0.0;  // Σ (t_k − t̄)² [s²], > 0: the times strictly increase
  for (int k = 0; k < n; ++k) {
    tau[static_cast<std::size_t>(k)] -= mean;
    spread += tau[static_cast<std::size_t>(k)] * tau[static_cast<std::size_t>(k)];
  }
  for (int j = 0; j < kSkeletonJoints; ++j) {
    Vector3 moment = Vector3::Zero();
    for (int k = 0; k < n; ++k) {
      const int slot = (head_ - k + kMaxFrames) % kMaxFrames;
      moment += tau[static_cast<std::size_t>(k)] * (ring_[static_cast<std::size_t>(slot)].joint[j] - newest.joint[j]);
    }
    velocity_[static_cast<std::size_t>(j)] = moment / spread;
  }
  lag_ = -mean;
}

}  // namespace pathsafe::pc
