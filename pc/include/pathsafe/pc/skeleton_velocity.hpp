#pragma once
// The velocity of each skeleton joint from the tracker's frames as the PC receives them, for
// the measured human-motion model (pathsafe/human_motion.hpp). Per joint, the slope of the
// least-squares line through its positions p_k at the frame times t_k of the last N frames:
//   v = Σ_k (t_k − t̄)(p_k − p̄) / Σ_k (t_k − t̄)²
// Exact for a joint at constant velocity, from the N-th frame on; independent position noise σ
// [m] becomes σ / √Σ(t_k − t̄)² [m/s] (9.5 σ s⁻¹ for N = 5 at 30 Hz, against 42 σ s⁻¹ for the
// difference of two frames). For an accelerating joint it is the velocity at t̄, the lag
// (N − 1)/2 frame periods (67 ms) behind the newest frame. Why a line over five frames:
// docs/human-motion.md.
//
// A track is the frames since the last reset. A frame that is not later than the previous one,
// comes more than `max_gap` after it, or has a joint that moved faster than `max_joint_speed`
// since it (a tracker glitch, another person) starts a new track. Until a track holds N
// frames the velocity is not measured — the measured model then assumes v_h.

#include <array>

#include "pathsafe/pc/skeleton.hpp"

namespace pathsafe::pc {

struct SkeletonVelocityOptions {
  int frames = 5;                ///< N, frames of the line (2 … SkeletonVelocity::kMaxFrames); 133 ms at 30 Hz
  double max_gap = 0.1;          ///< [s]: a longer gap between frames starts a new track (two frames lost at 30 Hz)
  double max_joint_speed = 5.0;  ///< [m/s]: a faster jump between two frames starts a new track
};

/// Validation at the edge: throws std::invalid_argument naming the field (`frames`, …).
void validate(const SkeletonVelocityOptions& options);

class SkeletonVelocity {
 public:
  static constexpr int kMaxFrames = 16;

  /// Validates the options (std::invalid_argument).
  explicit SkeletonVelocity(const SkeletonVelocityOptions& options = {});

  /// The next frame of the tracker. Allocates nothing, throws nothing.
  void add(const SkeletonFrame& frame) noexcept;
  /// Forgets the track (the person left, or the frames are someone else's).
  void reset() noexcept;

  bool measured() const noexcept { return count_ >= options_.frames; }
  /// Each joint's velocity [m/s] (SkeletonJoint order), or nullptr while not measured.
  const SkeletonVelocities* velocities() const noexcept { return measured() ? &velocity_ : nullptr; }
  /// Frames in the current track (at most N).
  int frames() const noexcept { return count_; }
  /// How far the velocity's time t̄ lies behind the newest frame [s] (0 while not measured).
  double lag() const noexcept { return measured() ? lag_ : 0.0; }
  const SkeletonVelocityOptions& options() const noexcept { return options_; }

 private:
  bool continues_track(const SkeletonFrame& frame) const noexcept;
  void fit() noexcept;

  SkeletonVelocityOptions options_;
  std::array<SkeletonFrame, kMaxFrames> ring_{};  ///< the track's newest frames, newest at head_
  int head_ = -1;
  int count_ = 0;
  SkeletonVelocities velocity_{};
  double lag_ = 0.0;
};

}  // namespace pathsafe::pc
