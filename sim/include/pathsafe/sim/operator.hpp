#pragma once
// Operators for the case study: a posable skeleton (standing, walking, reaching), the
// scripted operator of the experiment (section IV-B: walks in, inspects, reaches and touches
// the tool, steps back, leaves) and a seeded generator of randomized operators for Monte Carlo.
//
// Body proportions follow Winter, "Biomechanics and Motor Control of Human Movement"
// (4th ed., 2009), Fig. 4.1: segment lengths as fractions of the stature H.

#include <cstdint>
#include <vector>

#include "pathsafe/pc/skeleton.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe::sim {

/// Where the cell is, in the robot base frame [m] (data/case_study/README.md, "The cell").
/// Table I's base frame is at the shoulder axis, 0.352 m above the robot's foot; the robot
/// stands on a 0.60 m pedestal, so the floor is at z = −0.95 and the path (z = −0.05, on a
/// workpiece in front of the robot) is at 0.90 m, a standing workbench height.
struct CellLayout {
  double floor_z = -0.95;                      ///< floor height
  Eigen::Vector2d door{2.6, -1.8};             ///< where the operator enters and leaves (x, y)
  /// What the operator reaches for: the tool on the path's first line (x = 0.60 − 0.05 m,
  /// y = 0), between the flange (z = −0.05) and the wrist centre (z = +0.015).
  Vector3 touch_point{0.55, 0.0, -0.02};
  double inspect_distance = 1.1;               ///< stand-off while inspecting, from touch_point (horizontal)
  double reach_distance = 0.45;                ///< stand-off while reaching: the body clear of the path's area
};

/// One timed key pose of an operator script.
struct OperatorKey {
  double t;                ///< [s]
  Eigen::Vector2d pelvis;  ///< pelvis (x, y) [m]
  double heading;          ///< facing direction, angle of the forward axis from base x [rad]
  double reach;            ///< 0: right arm hanging, 1: right hand on `hand_target`
  Vector3 hand_target;     ///< [m]
};

struct OperatorParameters {
  double stature = 1.75;     ///< H [m]
  double walk_speed = 1.2;   ///< [m/s] (gait phase follows the pelvis speed)
  double rate_hz = 30.0;     ///< skeleton tracker rate
};

/// Pose of a standing/walking person: pelvis (x, y) on the floor, heading, gait phase [rad]
/// (0 when standing), right-hand reach toward `hand_target` (0..1).
pc::SkeletonFrame pose_skeleton(const OperatorParameters& person, const CellLayout& cell, const Eigen::Vector2d& pelvis,
                            double heading, double gait_phase, double reach, const Vector3& hand_target);

/// Samples the key poses at the tracker rate (pelvis, heading and reach interpolated; gait
/// phase advanced by the distance walked).
pc::SkeletonTrajectory animate(const OperatorParameters& person, const CellLayout& cell,
                           const std::vector<OperatorKey>& keys);

/// The default scripted operator: outside until t_enter, walks from the door to the inspection
/// spot, inspects, steps in and touches `touch_point` with the right hand, holds, steps back,
/// waits, and leaves through the door.
std::vector<OperatorKey> scripted_operator_keys(const CellLayout& cell, double t_enter = 3.0,
                                                double walk_speed = 1.2);

/// A randomized operator (seeded, reproducible): stature, walking speed, door, dwell times,
/// stand-off distances, whether and where it reaches, all drawn from documented ranges.
struct RandomOperator {
  OperatorParameters person;
  std::vector<OperatorKey> keys;
};
RandomOperator random_operator(const CellLayout& cell, std::uint64_t seed, double horizon);

}  // namespace pathsafe::sim
