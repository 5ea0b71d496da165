#pragma once
// The ISO/TS 15066 protective separation distance (5.5.4) as the case study checks it, with what
// the simulation knows to be true. At the detection instant t0 = t,
//   S_p(t0) = S_h + S_r + S_s + C + Z_d + Z_r
// per robot link i over its window T_i = t_b,i + t_react + t_comm (the braking time in force:
// the reaction T_r = t_react + t_comm, then the stop T_s = t_b,i):
//   S_r + S_s      the link's own stopping model, eq. (2)'s ball: a person point p is clear of
//                  link point r_s (velocity v_s at t) iff ‖p − (r_s + T_i v_s / 2)‖ ≥ T_i ‖v_s‖ / 2;
//   S_h            the person's true travel: the capsules at every t + τ, τ ∈ [0, T_i], from the
//                  skeleton trajectory (linear between frames);
//   C + Z_d + Z_r  added to every capsule's radius, and so is link i's own radius r_i
//                  (Robot::link_radius, link_obstacles.hpp).
// The margin [m]
//   μ_iso = min over i, capsules, τ ∈ [0, T_i] and s ∈ [0, 1] of
//           dist(r_s + T_i v_s / 2, axis(t + τ)) − ρ − (C + Z_d + Z_r) − T_i ‖v_s‖ / 2
// is negative where the person can reach link i before it stands still. τ is sampled at the frame
// times inside the window, at both ends and halfway between them; s as exact_criterion_margin.
//
// Why true travel instead of v_h: a check that uses the law's own formula and parameters passes
// that law by construction. Every pair is first bounded with its capsule at t grown by the largest
// travel of the capsule's ends over the window (no axis point travels farther), and τ is sampled
// only where that bound is negative: a negative margin is the sampled minimum, a non-negative one
// a lower bound.

#include <limits>

#include "pathsafe/human_motion.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/pc/skeleton.hpp"
#include "pathsafe/robot.hpp"

namespace pathsafe::sim {

struct IsoMargin {
  double margin = std::numeric_limits<double>::infinity();  ///< μ_iso [m]; +inf: nobody there
  int link = 0;      ///< the pair of the minimum (0: nobody there)
  int capsule = -1;  ///< index into the body model
  double tau = 0.0;  ///< where in the link's window [s after t] (0 for a pair only bounded)
};

/// μ_iso at time t for the robot (its link radii) at (kin, v), link windows `windows` (T_i), and the
/// person's true trajectory with the body's capsules (nobody before its first frame). `samples`: s per link.
IsoMargin iso_protective_margin(const Robot& robot, const Kinematics& kin, const PointVelocities& v, const BrakingTimes& windows,
                                const pc::SkeletonTrajectory& person, const pc::BodyModel& body, double t,
                                const HumanMotionOptions& terms, int samples);

}  // namespace pathsafe::sim
