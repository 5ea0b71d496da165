#pragma once
// The obstacles as each link of the robot sees them (Robot::link_radius). Link i with capsule
// radius r_i against an obstacle of radius ρ (a point: ρ = 0) is the bare segment P_{i−1}–P_i
// against the same obstacle with radius ρ + r_i, their Minkowski sum: every clearance is the
// segment–axis distance − ρ − r_i, and the rows, the exact criterion and every backend read the
// grown obstacle through an ObstacleView, so that the radius enters in this one place. As the
// paper does for the segment, each point of the link's surface is taken to move with the axis
// point it surrounds.

#include "pathsafe/constraints.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/obstacle.hpp"
#include "pathsafe/robot.hpp"

namespace pathsafe {

/// The obstacle as a link of capsule radius `link_radius` [m] sees it: radius ρ + r, a point
/// becoming a sphere (a capsule with c0 = c1); unchanged, kind kept, when r = 0.
Obstacle inflated(const Obstacle& obstacle, double link_radius) noexcept;

/// Obstacle o as link i sees it, in `seen` (robot.link_count() × count entries, link-major), and
/// that per-link view; the shared list itself, `seen` untouched (it may then be null), when the
/// robot declares no radii. No allocation.
ObstacleView link_obstacles(const Robot& robot, const Obstacle* obstacles, int count, Obstacle* seen) noexcept;

/// The smallest clearance between the robot's link capsules and the obstacles, and where it is
/// (+inf with no obstacles): min_clearance over link_obstacles(), without its storage.
Clearance min_clearance(const Robot& robot, const Kinematics& kin, const Obstacle* obstacles, int count) noexcept;

}  // namespace pathsafe
