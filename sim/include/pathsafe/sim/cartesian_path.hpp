#pragma once
// The motion task of section IV-A as a Cartesian path: the RAPID zig-zag (data/case_study/
// README.md) as MoveL segments, each a straight line at constant tool orientation with a
// trapezoidal speed profile (triangular when too short) ending at a fine point. τ is the
// nominal time of eq. (13); sample(τ).velocity = dp/dτ is the programmed TCP velocity and the
// task twist is x'(τ) = [v(τ); 0]. Modelling choices: docs/case-study.md.

#include <vector>

#include <Eigen/Geometry>

#include "pathsafe/types.hpp"

namespace pathsafe::sim {

/// v300: the programmed TCP speed of the listing [m/s].
inline constexpr double kRapidSpeed = 0.300;
/// Default path acceleration [m/s²]; why this value: data/case_study/README.md. In short:
/// a ramp of 0.3 s / 45 mm at v300, well inside what an IRB 140 can do, so the nominal
/// joint speeds and accelerations stay moderate, and every 10 mm step (peak 0.1 m/s) and
/// every ramp spans many 4 ms cycles.
inline constexpr double kDefaultAcceleration = 1.0;
/// τ within this of duration() counts as the end of the path [s]: eq. (13) sums τ += Δt δ
/// in floating point, so 11950 steps of 4 ms land ~1e-11 s short of 47.8 s.
inline constexpr double kEndOfPathTolerance = 1e-9;
/// The listing: FOR j FROM 0 TO 15, offset step 10 mm along −x.
inline constexpr int kRapidIterations = 16;
inline constexpr double kRapidStep = 0.010;  ///< [m]

/// The targets of one pass of the listing, in order: for j = 0 … iterations−1,
///   p0 + o·u, p1 + o·u, (o += step), p1 + o·u, p0 + o·u, (o += step),
/// with u = direction / ‖direction‖ (the listing: −x). 4·iterations targets.
/// Throws std::invalid_argument for iterations < 1, step ≤ 0 or non-finite, a zero direction.
std::vector<Vector3> rapid_zigzag_targets(const Vector3& p0, const Vector3& p1,
                                          int iterations = kRapidIterations,
                                          double step = kRapidStep,
                                          const Vector3& direction = -Vector3::UnitX());

/// One MoveL: start → end with a trapezoidal (or triangular) speed profile.
struct MoveLSegment {
  Vector3 start = Vector3::Zero();      ///< [m]
  Vector3 end = Vector3::Zero();        ///< the target [m]
  Vector3 direction = Vector3::Zero();  ///< unit vector start → end; zero for a zero-length move
  double length = 0.0;                  ///< [m]
  double peak_speed = 0.0;              ///< cruise speed, or the apex of a triangle [m/s]
  double ramp_time = 0.0;               ///< each of the accelerating and braking phases [s]
  double cruise_time = 0.0;             ///< constant-speed phase [s]
  double duration = 0.0;                ///< 2·ramp_time + cruise_time [s]
  double t_start = 0.0;                 ///< nominal time at which it starts [s]
};

/// Segment time of a fine-point MoveL of `length` [m]: length/v + v/a when length ≥ v²/a,
/// else 2·√(length/a).
double movel_duration(double length, double speed, double acceleration) noexcept;

struct PathSample {
  Vector3 position = Vector3::Zero();      ///< p(τ) [m]
  Vector3 velocity = Vector3::Zero();      ///< dp/dτ [m/s]
  Vector3 acceleration = Vector3::Zero();  ///< d²p/dτ² [m/s²]
  int segment = 0;                         ///< index into segments()
};

class CartesianPath {
 public:
  /// MoveL segments between consecutive waypoints (waypoints[0] is where the robot starts;
  /// zero-length moves take no time). Throws std::invalid_argument for fewer than two
  /// waypoints, non-finite values, speed or acceleration ≤ 0, a zero quaternion.
  CartesianPath(std::vector<Vector3> waypoints, const Eigen::Quaterniond& orientation,
                double speed = kRapidSpeed, double acceleration = kDefaultAcceleration);

  /// Nominal time of the whole path: the sum of the analytic segment times [s].
  double duration() const noexcept { return duration_; }

  /// τ ≥ duration() − kEndOfPathTolerance: the loop's test for "the task is done".
  bool finished(double tau) const noexcept { return tau >= duration_ - kEndOfPathTolerance; }

  /// Position, velocity, acceleration and segment at nominal time τ, clamped to
  /// [0, duration()]. No allocation.
  PathSample sample(double tau) const noexcept;
  void sample(double tau, PathSample& out) const noexcept;

  /// x'(τ) = [v(τ); 0]: the nominal task twist [m/s, rad/s] (6 rows).
  TaskVector twist(double tau) const noexcept;

  /// Index of the segment running at τ (clamped; zero-length segments are never returned
  /// except when every segment has zero length).
  int segment_at(double tau) const noexcept;

  /// The constant tool orientation (unit quaternion) and its rotation matrix.
  const Eigen::Quaterniond& orientation() const noexcept { return orientation_; }
  const Matrix3& rotation() const noexcept { return rotation_; }

  double speed() const noexcept { return speed_; }
  double acceleration() const noexcept { return acceleration_; }
  const std::vector<Vector3>& waypoints() const noexcept { return waypoints_; }
  const std::vector<MoveLSegment>& segments() const noexcept { return segments_; }

 private:
  std::vector<Vector3> waypoints_;
  std::vector<MoveLSegment> segments_;
  std::vector<double> t_start_;  // segments_[k].t_start, for the binary search
  Eigen::Quaterniond orientation_;
  Matrix3 rotation_;
  double speed_;
  double acceleration_;
  double duration_ = 0.0;
};

/// The case-study path: the robot starts at p0 (so the first MoveL, to Offs(p0,0,0,0),
/// has zero length), then `repetitions` passes of rapid_zigzag_targets(). From the second
/// pass on, each pass begins with the move back from the last target to p0, as the
/// listing's WHILE TRUE loop does.
CartesianPath rapid_zigzag_path(const Vector3& p0, const Vector3& p1, const Eigen::Quaterniond& orientation,
                                double speed = kRapidSpeed, double acceleration = kDefaultAcceleration,
                                int iterations = kRapidIterations, double step = kRapidStep,
                                const Vector3& direction = -Vector3::UnitX(), int repetitions = 1);

}  // namespace pathsafe::sim
