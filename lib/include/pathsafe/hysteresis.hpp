#pragma once
// Hysteresis of section IV-A (conventions.md): once δ reaches 0 it is held at 0 until the minimum
// distance max(min clearance, 0) is at least d_resume (the paper's √(min f); a `sound` corner
// row's f is d² + 2ρd, not a squared distance), so the robot does not chatter between stop and
// motion while the person is close.

#include <algorithm>

namespace pathsafe {

class Hysteresis {
 public:
  explicit Hysteresis(double resume_distance = 0.0) noexcept : resume_distance_(resume_distance) {}

  /// δ after the hysteresis, given this cycle's δ and minimum clearance [m].
  double apply(double delta, double min_clearance) noexcept {
    const double distance = std::max(min_clearance, 0.0);
    if (holding_ && distance >= resume_distance_) holding_ = false;
    if (!holding_ && delta <= 0.0) holding_ = true;
    return holding_ ? 0.0 : delta;
  }

  bool holding() const noexcept { return holding_; }
  double resume_distance() const noexcept { return resume_distance_; }
  void reset() noexcept { holding_ = false; }

 private:
  double resume_distance_;  ///< d_resume [m]
  bool holding_ = false;
};

}  // namespace pathsafe
