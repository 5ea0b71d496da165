#include "pathsafe/pc/scaling_law.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "pathsafe/constraints.hpp"
#include "pathsafe/geometry.hpp"
#include "pathsafe/link_obstacles.hpp"

namespace pathsafe::pc {

namespace {

using Clock = std::chrono::steady_clock;
double micros_since(Clock::time_point start) {
  return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
}

}  // namespace

void NominalLaw::compute(const LawInput& in, LawOutput& out) noexcept {
  const auto start = Clock::now();
  forward_kinematics(robot_, *in.q, kin_);
  out.status = Status::Optimal;
  out.delta = 1.0;
  out.min_clearance = pathsafe::min_clearance(robot_, kin_, in.obstacles, in.obstacle_count).min_clearance;
  out.compute_us = micros_since(start);
}

void ZoneLaw::compute(const LawInput& in, LawOutput& out) noexcept {
  const auto start = Clock::now();
  forward_kinematics(robot_, *in.q, kin_);
  const double d = pathsafe::min_clearance(robot_, kin_, in.obstacles, in.obstacle_count).min_clearance;
  out.status = Status::Optimal;
  out.min_clearance = d;
  out.delta = d < p_.protective_m ? 0.0 : d < p_.warning_m ? p_.reduced_delta : 1.0;
  out.compute_us = micros_since(start);
}

double protective_separation(const SsmParameters& p, double v_r) noexcept {
  v_r = std::max(v_r, 0.0);
  return p.human_speed * p.reaction_time + p.human_speed * v_r / p.deceleration + v_r * p.reaction_time +
         v_r * v_r / (2.0 * p.deceleration) + p.intrusion;
}

double ssm_max_speed(const SsmParameters& p, double d) noexcept {
  const double a = p.deceleration, T = p.reaction_time, vh = p.human_speed;
  const double radicand = vh * vh + a * a * T * T + 2.0 * a * (d - p.intrusion);
  if (radicand <= 0.0) return 0.0;
  return std::max(0.0, std::sqrt(radicand) - a * T - vh);
}

void SsmLaw::compute(const LawInput& in, LawOutput& out) noexcept {
  const auto start = Clock::now();
  forward_kinematics(robot_, *in.q, kin_);
  point_velocities(kin_, *in.qdot_nom, v_);
  double delta = 1.0;
  double dmin = std::numeric_limits<double>::infinity();
  for (int i = 1; i <= kin_.link_count(); ++i) {
    const Vector3 &r_a = kin_.point[i - 1], &r_b = kin_.point[i];
    const Vector3 &v_a = v_[i - 1], &v_b = v_[i];
    for (int o = 0; o < in.obstacle_count; ++o) {
      const Obstacle ob = inflated(in.obstacles[o], robot_.radius_of_link(i));  // link_obstacles.hpp
      const SegmentSegment ss = closest_points_segments(r_a, r_b, ob.c0, ob.c1);
      const double d = ss.distance - ob.radius;
      dmin = std::min(dmin, d);
      if (ss.distance <= 0.0) {
        delta = 0.0;
        continue;
      }
      const Vector3 n = (ss.c2 - ss.c1) / ss.distance;  // from the link toward the person
      const Vector3 v_s = v_a + ss.s * (v_b - v_a);
      const double v_toward = std::max({n.dot(v_a), n.dot(v_b), n.dot(v_s), 0.0});
      if (v_toward <= 1e-12) continue;
      delta = std::min(delta, ssm_max_speed(p_, d) / v_toward);
    }
  }
  out.status = Status::Optimal;
  out.delta = std::clamp(delta, 0.0, 1.0);
  out.min_clearance = dmin;
  out.compute_us = micros_since(start);
}

PaperLaw::PaperLaw(std::string label, const Robot& robot, const CycleOptions& options, Solver& solver)
    : label_(std::move(label)), cycle_(robot, options, solver) {
  input_.q = JointVector::Zero(robot.dof());
  input_.qdot_nom = JointVector::Zero(robot.dof());
}

void PaperLaw::compute(const LawInput& in, LawOutput& out) noexcept {
  input_.q = *in.q;
  if (in.qdot_nom) input_.qdot_nom = *in.qdot_nom;
  input_.obstacles = in.obstacles;
  input_.obstacle_count = in.obstacle_count;
  input_.obstacle_age = in.obstacle_age;
  input_.velocity_lag = in.velocity_lag;
  input_.task = in.task;
  cycle_.update(input_, output_);
  out.status = output_.status;
  out.delta = output_.delta;
  out.qdot = output_.qdot;
  out.min_clearance = output_.row_clearance;
  out.compute_us = output_.cycle_time_us;
  out.reason = output_.reason;
}

}  // namespace pathsafe::pc
