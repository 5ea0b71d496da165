#include "pathsafe/sim/case_study.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/geometry.hpp"
#include "pathsafe/hysteresis.hpp"
#include "pathsafe/sim/speed_link.hpp"

namespace pathsafe::sim {

namespace {

constexpr double kMovingSpeed = 1e-6;  // [m/s]: slower link points count as standing still

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(std::ceil(p * static_cast<double>(v.size())) - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

struct TruthCheck {
  double min_clearance = std::numeric_limits<double>::infinity();
  double criterion_margin = std::numeric_limits<double>::infinity();
  double iso_margin = std::numeric_limits<double>::infinity();
  bool moving = false;
};

// The safety checks at the actual state against the true obstacles.
TruthCheck check_truth(const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb, const Obstacle* obstacles,
                       int count, const CaseStudyOptions& options) {
  TruthCheck out;
  for (int k = 0; k < kin.point_count(); ++k) out.moving = out.moving || v[k].norm() > kMovingSpeed;
  if (count == 0) return out;
  for (int i = 1; i <= kin.link_count(); ++i) {
    const Vector3 &r_a = kin.point[i - 1], &r_b = kin.point[i];
    for (int o = 0; o < count; ++o) {
      const Obstacle& ob = obstacles[o];
      const SegmentSegment ss = closest_points_segments(r_a, r_b, ob.c0, ob.c1);
      const double d = ss.distance - ob.radius;
      out.min_clearance = std::min(out.min_clearance, d);
      if (!out.moving) continue;
      // Speed toward the person, as the ISO check defines it (largest over ends and closest point).
      double v_toward = 0.0;
      if (ss.distance > 0.0) {
        const Vector3 n = (ss.c2 - ss.c1) / ss.distance;
        const Vector3 v_s = v[i - 1] + ss.s * (v[i] - v[i - 1]);
        v_toward = std::max({n.dot(v[i - 1]), n.dot(v[i]), n.dot(v_s), 0.0});
      }
      if (v_toward > kMovingSpeed) out.iso_margin = std::min(out.iso_margin, d - protective_separation(options.iso, v_toward));
    }
  }
  if (out.moving) {
    out.criterion_margin = exact_criterion_margin(kin, v, tb, obstacles, count, options.check_samples).margin;
  }
  return out;
}

// The look-ahead times in (τ, τ + H]: a coarse grid, τ + H itself, and every end of an
// acceleration phase and start of a braking phase in between. The TCP speed is piecewise
// linear in τ with breakpoints there, so its maximum over [τ, τ + H] is among these and τ.
int lookahead_times(const CartesianPath& path, double tau, double horizon, double step, double* out, int capacity) {
  int n = 0;
  const double end = std::min(tau + horizon, path.duration());
  for (double t = tau + step; t < end - 1e-12 && n < capacity - 1; t += step) out[n++] = t;
  if (end > tau && n < capacity) out[n++] = end;
  const std::vector<MoveLSegment>& segs = path.segments();
  for (size_t k = static_cast<size_t>(path.segment_at(tau)); k < segs.size() && segs[k].t_start < end; ++k) {
    for (double t : {segs[k].t_start + segs[k].ramp_time, segs[k].t_start + segs[k].ramp_time + segs[k].cruise_time})
      if (t > tau && t < end && n < capacity) out[n++] = t;
  }
  return n;
}

}  // namespace

CaseStudySummary simulate(const JointPath& path, const SkeletonTrajectory* person, const BodyModel& body,
                          ScalingLaw& law, const CaseStudyOptions& options, std::vector<CaseStudySample>* history) {
  const Robot& robot = path.robot();
  const int n = robot.dof();
  const double T = path.duration();
  const double dt = options.dt;
  const bool fig4 = law.drives_joints();
  const bool safety = law.is_safety_law();
  // The braking time in force: from the PC's decision to standstill (SPEC §2, section III end).
  const BrakingTimes in_force = braking_times(robot, options.t_react, options.t_comm);
  // Fig. 5 laws: the δ computed now is in force until the message after next has arrived.
  const double lookahead = fig4 || !safety ? 0.0 : options.lookahead >= 0.0 ? options.lookahead
                                                 : options.t_comm + 2.0 / options.message_rate_hz;
  constexpr int kMaxLookahead = 64;
  std::array<double, kMaxLookahead> ahead_tau{};
  const double ahead_step = std::max(options.lookahead_step, lookahead / (kMaxLookahead / 2));
  if (person != nullptr && person->empty()) person = nullptr;

  CaseStudySummary sum;
  sum.law = law.name();
  sum.min_clearance_m = std::numeric_limits<double>::infinity();

  std::vector<Obstacle> seen(static_cast<size_t>(body.size())), truth(static_cast<size_t>(body.size()));
  SkeletonFrame frame;
  Kinematics kin;
  PointVelocities v{};
  JointVector q(n), qdot_nom(n), qdot(n), q_cmd(n), q_ahead(n), qdot_ahead(n);
  path.evaluate(0.0, q, qdot_nom);
  Task task;
  task.space = TaskSpace::Pose;
  task.K = TaskVector::Constant(6, options.feedback_gain);
  task.x_des = DesiredPose{};
  task.x_des->orientation = path.cartesian().orientation();

  SpeedRefreshLink link(options.message_rate_hz, options.t_comm, 0);
  Hysteresis hysteresis(options.resume_distance);
  LawInput in;
  LawOutput out, out_ahead;
  out.qdot = JointVector::Zero(n);
  out_ahead.qdot = JointVector::Zero(n);
  // Fig. 4: the PC streams its own q to the controller, which follows it t_comm later; the
  // robot's true state is the PC's state delay_cycles ago (at rest at q(0) before that).
  const long delay_cycles = fig4 ? std::lround(std::max(options.t_comm, 0.0) / dt) : 0;
  std::vector<JointVector> q_sent(static_cast<size_t>(delay_cycles + 1), q);
  std::vector<JointVector> qdot_sent(static_cast<size_t>(delay_cycles + 1), JointVector::Zero(n));
  long cycle = 0;
  std::vector<double> compute_us;
  compute_us.reserve(static_cast<size_t>(std::min(options.horizon, 4.0 * T + 120.0) / dt) + 16);
  if (history) history->clear();

  // Pre-roll: the PC and the link run before the robot starts, so the first message has arrived
  // by t = 0 (as on a real cell, where the watcher runs before the motion task).
  const double pre_roll = 1.0 / options.message_rate_hz + options.t_comm + dt;
  const long first = -static_cast<long>(std::ceil(pre_roll / dt));
  double tau = 0.0;
  double previous_applied = 1.0;
  for (long k = first;; ++k) {
    const double t = k * dt;
    // What the PC sees: the latest tracker frame.
    int seen_count = 0;
    if (person) {
      if (const SkeletonFrame* f = person->latest(t)) seen_count = body_obstacles(body, *f, seen.data());
    }
    const PathSample ps = path.cartesian().sample(std::min(tau, T));
    task.xdot = path.cartesian().twist(std::min(tau, T));
    task.x_des->position = ps.position;
    in.t = t;
    in.q = &q;
    in.qdot_nom = &qdot_nom;
    in.obstacles = seen.data();
    in.obstacle_count = seen_count;
    in.task = &task;
    law.compute(in, out);
    double cycle_us = out.compute_us;
    if (out.status != Status::Optimal && t >= 0.0) ++sum.law_stops;
    double computed = out.status == Status::Optimal ? out.delta : 0.0;
    // Look-ahead (Fig. 5 laws): the same law at the path's states (q, q̇_nom)(τ + j·h) that the
    // robot may reach while this δ is on its way or in force, the person as seen now; δ is the
    // smallest (a stop if any evaluation fails).
    const int ahead = lookahead > 0.0 ? lookahead_times(path.cartesian(), std::min(tau, T), lookahead, ahead_step,
                                                        ahead_tau.data(), kMaxLookahead)
                                      : 0;
    for (int j = 0; j < ahead && computed > 0.0; ++j) {
      path.evaluate(ahead_tau[static_cast<size_t>(j)], q_ahead, qdot_ahead);
      in.q = &q_ahead;
      in.qdot_nom = &qdot_ahead;
      law.compute(in, out_ahead);
      cycle_us += out_ahead.compute_us;
      computed = std::min(computed, out_ahead.status == Status::Optimal ? out_ahead.delta : 0.0);
    }
    if (t >= 0.0) compute_us.push_back(cycle_us);
    // Fig. 5: the hysteresis acts on what the controller would get (SpeedRefresh 0 is a stop).
    const double offered = fig4 ? computed : speed_percent(computed) / 100.0;
    const double held = safety ? hysteresis.apply(offered, out.min_clearance) : computed;

    // What the robot does.
    double applied;
    if (!safety) {
      applied = 1.0;
    } else if (fig4) {
      applied = held;
    } else {
      link.offer(t, held);
      applied = link.applied(t);
    }
    if (t < 0.0) applied = 0.0;  // the motion task has not started
    if (fig4) {
      qdot = held > 0.0 && t >= 0.0 ? out.qdot : JointVector::Zero(n);
    } else {
      qdot = applied * qdot_nom;
    }

    // Truth: the person where they really are now, the robot as it really moves now.
    int truth_count = 0;
    if (person && person->interpolate(t, frame)) truth_count = body_obstacles(body, frame, truth.data());
    const JointVector* q_robot = &q;
    const JointVector* qdot_robot = &qdot;
    if (fig4 && t >= 0.0) {
      const long slots = delay_cycles + 1;
      q_sent[static_cast<size_t>(cycle % slots)] = q;
      qdot_sent[static_cast<size_t>(cycle % slots)] = qdot;
      const size_t oldest = static_cast<size_t>((cycle + 1) % slots);  // sent delay_cycles ago
      q_robot = &q_sent[oldest];
      qdot_robot = &qdot_sent[oldest];
      ++cycle;
    }
    forward_kinematics(robot, *q_robot, kin);
    point_velocities(kin, *qdot_robot, v);
    if (t >= 0.0) {
      const TruthCheck tc = check_truth(kin, v, in_force, truth.data(), truth_count, options);
      sum.min_clearance_m = std::min(sum.min_clearance_m, tc.min_clearance);
      if (tc.moving && tc.criterion_margin < 0.0) {
        ++sum.criterion_violations;
        sum.criterion_worst_margin_m = std::min(sum.criterion_worst_margin_m, tc.criterion_margin);
      }
      if (tc.iso_margin < 0.0) {
        ++sum.iso_violations;
        sum.iso_worst_margin_m = std::min(sum.iso_worst_margin_m, tc.iso_margin);
      }
      if (applied <= 0.0) {
        sum.time_stopped_s += dt;
        if (previous_applied > 0.0) ++sum.stops;
      }
      previous_applied = applied;
      ++sum.cycles;
      if (history && options.record_history) {
        CaseStudySample s;
        s.t = t;
        s.tau = tau;
        s.delta_computed = held;
        s.delta_applied = applied;
        s.min_clearance = tc.min_clearance;
        s.criterion_margin = tc.moving ? tc.criterion_margin : std::numeric_limits<double>::infinity();
        s.tcp = kin.tcp();
        s.q = *q_robot;
        history->push_back(s);
      }
    }

    // Advance: eq. (13) for τ; the controller follows q(τ), or the PC integrates its own q̇.
    if (t >= 0.0) {
      tau += dt * applied;
      if (fig4) {
        q += dt * qdot;
        path.evaluate(std::min(tau, T), q_cmd, qdot_nom);
      } else {
        path.evaluate(std::min(tau, T), q, qdot_nom);
      }
    }
    if (t >= 0.0 && path.finished(tau)) {
      sum.finished = true;
      // Fig. 4: the robot reaches the end one link delay after the PC's own q does.
      sum.completion_time_s = t + dt + (fig4 ? static_cast<double>(delay_cycles) * dt : 0.0);
      break;
    }
    if (t + dt > options.horizon) {
      sum.completion_time_s = options.horizon;
      break;
    }
  }
  sum.compute_us_median = percentile(compute_us, 0.5);
  sum.compute_us_p99 = percentile(compute_us, 0.99);
  sum.compute_us_max = compute_us.empty() ? 0.0 : *std::max_element(compute_us.begin(), compute_us.end());
  if (!std::isfinite(sum.min_clearance_m)) sum.min_clearance_m = std::numeric_limits<double>::infinity();
  return sum;
}

}  // namespace pathsafe::sim
