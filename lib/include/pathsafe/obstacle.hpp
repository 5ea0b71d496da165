#pragma once
// Obstacles (parts of the person): points and capsules (segment c0–c1 swept by radius ρ),
// with the measured velocity of each axis end when the sensor gives one (human_motion.hpp).

#include "pathsafe/types.hpp"

namespace pathsafe {

struct Obstacle {
  enum class Kind { Point, Capsule };
  Kind kind = Kind::Point;
  Vector3 c0 = Vector3::Zero();  ///< the point, or the capsule's first axis end [m]
  Vector3 c1 = Vector3::Zero();  ///< the capsule's second axis end [m] (= c0 for a point)
  double radius = 0.0;           ///< ρ [m] (0 for a point)
  Vector3 v0 = Vector3::Zero();  ///< velocity of c0 [m/s] (0: not measured)
  Vector3 v1 = Vector3::Zero();  ///< velocity of c1 [m/s] (= v0 for a point)
  bool has_velocity = false;     ///< v0, v1 were measured (else the measured model uses v_h)

  static Obstacle point(const Vector3& p) noexcept { return {Kind::Point, p, p, 0.0}; }
  static Obstacle point(const Vector3& p, const Vector3& v) noexcept { return {Kind::Point, p, p, 0.0, v, v, true}; }
  static Obstacle capsule(const Vector3& a, const Vector3& b, double rho) noexcept {
    return {Kind::Capsule, a, b, rho};
  }
  static Obstacle capsule(const Vector3& a, const Vector3& b, double rho, const Vector3& v_a,
                          const Vector3& v_b) noexcept {
    return {Kind::Capsule, a, b, rho, v_a, v_b, true};
  }
  bool is_point() const noexcept { return kind == Kind::Point; }
};

/// The obstacles each link sees: one list shared by every link (`link_stride` 0), or one list
/// per link stored link-major (`link_stride` = count), as human-motion growth makes them.
class ObstacleView {
 public:
  ObstacleView() = default;
  ObstacleView(const Obstacle* list, int count, int link_stride = 0) noexcept
      : list_(list), count_(count), stride_(link_stride) {}
  int count() const noexcept { return count_; }
  bool per_link() const noexcept { return stride_ != 0; }
  /// A non-empty view has storage.
  bool valid() const noexcept { return count_ >= 0 && (count_ == 0 || list_ != nullptr); }
  /// Obstacle `o` as link `link` (1-based) sees it.
  const Obstacle& operator()(int link, int o) const noexcept {
    return list_[static_cast<long>(link - 1) * stride_ + o];
  }

 private:
  const Obstacle* list_ = nullptr;
  int count_ = 0;
  int stride_ = 0;
};

}  // namespace pathsafe
