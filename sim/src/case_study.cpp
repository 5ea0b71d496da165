#include "pathsafe/sim/case_study.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/geometry.hpp"
#include "pathsafe/hysteresis.hpp"
#include "pathsafe/link_obstacles.hpp"
#include "pathsafe/pc/pc_step.hpp"
#include "pathsafe/pc/speed_link.hpp"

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

// The safety checks at the actual state: eq. (2) against the true obstacles at t, the ISO
// distance against the person's true trajectory from t on; each link sees them grown by its radius
// (`seen`: room for robot.link_count() × count).
TruthCheck check_truth(const Robot& robot, const Kinematics& kin, const PointVelocities& v, const BrakingTimes& tb,
                       const Obstacle* obstacles, int count, Obstacle* seen, const pc::SkeletonTrajectory* person,
                       const pc::BodyModel& body, double t, const CaseStudyOptions& options) {
  TruthCheck out;
  for (int k = 0; k < kin.point_count(); ++k) out.moving = out.moving || v[k].norm() > kMovingSpeed;
  if (count == 0) return out;
  for (int i = 1; i <= kin.link_count(); ++i) {
    for (int o = 0; o < count; ++o) {
      const Obstacle ob = inflated(obstacles[o], robot.radius_of_link(i));
      const double d = closest_points_segments(kin.point[i - 1], kin.point[i], ob.c0, ob.c1).distance - ob.radius;
      out.min_clearance = std::min(out.min_clearance, d);
    }
  }
  if (out.moving) {
    const ObstacleView per_link = link_obstacles(robot, obstacles, count, seen);
    out.criterion_margin = exact_criterion_margin(kin, v, tb, per_link, options.check_samples).margin;
    if (person) {
      out.iso_margin =
          iso_protective_margin(robot, kin, v, tb, *person, body, t, options.human_motion, options.check_samples).margin;
    }
  }
  return out;
}

// The closed loop of one run: the PC (PcStep), the link or the streamed q, the robot, the truth.
class Run {
 public:
  Run(const JointPath& path, const pc::SkeletonTrajectory* person, const pc::BodyModel& body, pc::ScalingLaw& law,
      const CaseStudyOptions& options, std::vector<CaseStudySample>* history);
  CaseStudySummary run();

 private:
  void pc_cycle(double t);
  const pc::SkeletonFrame* tracker_frame(double t);
  double robot_cycle(double t);
  void check(double t, double applied);
  bool advance(double t, double applied);

  const JointPath& path_;
  const pc::SkeletonTrajectory* person_;
  const pc::BodyModel& body_;
  const CaseStudyOptions& options_;
  std::vector<CaseStudySample>* history_;
  const Robot& robot_;
  const int n_;
  const double T_, dt_;
  const bool fig4_, safety_;
  const BrakingTimes in_force_;  // from the PC's decision to standstill (section III end)
  pc::PcStep pc_;
  pc::SpeedDelay wire_;          // Fig. 5: SpeedRefresh messages take effect t_comm after sending
  // Fig. 4: the PC streams its own q; the robot follows it delay_cycles later (at rest at q(0) before).
  const long delay_cycles_;
  std::vector<JointVector> q_sent_, qdot_sent_;
  long streamed_ = 0;

  std::vector<Obstacle> seen_, truth_;
  std::vector<Obstacle> truth_per_link_;  // truth_ as each link sees it (link radii)
  pc::SkeletonVelocity velocity_;  // of the frames the PC has seen
  double last_seen_t_ = -std::numeric_limits<double>::infinity();
  pc::SkeletonFrame held_;         // the tracker's frames after the recording's last one
  pc::SkeletonFrame frame_;
  Kinematics kin_;
  PointVelocities v_{};
  JointVector q_, qdot_nom_, qdot_, q_cmd_;
  Task task_;
  pc::PcStepInput in_;
  pc::PcStepOutput out_;
  const JointVector* q_robot_ = nullptr;
  const JointVector* qdot_robot_ = nullptr;
  double tau_ = 0.0, previous_applied_ = 1.0;
  std::vector<double> compute_us_;
  CaseStudySummary sum_;
};

pc::PcStepOptions pc_options(const CaseStudyOptions& o, bool fig4) {
  pc::PcStepOptions p;
  p.stream_joints = fig4;
  p.message_rate_hz = o.message_rate_hz;
  p.t_comm = o.t_comm;
  p.resume_distance = o.resume_distance;
  p.lookahead = o.lookahead;
  p.lookahead_step = o.lookahead_step;
  return p;
}

Run::Run(const JointPath& path, const pc::SkeletonTrajectory* person, const pc::BodyModel& body, pc::ScalingLaw& law,
         const CaseStudyOptions& options, std::vector<CaseStudySample>* history)
    : path_(path),
      person_(person != nullptr && !person->empty() ? person : nullptr),
      body_(body),
      options_(options),
      history_(history),
      robot_(path.robot()),
      n_(robot_.dof()),
      T_(path.duration()),
      dt_(options.dt),
      fig4_(law.drives_joints()),
      safety_(law.is_safety_law()),
      in_force_(braking_times(robot_, options.t_react, options.t_comm)),
      pc_(law, &path, pc_options(options, law.drives_joints()), robot_.dof()),
      wire_(options.t_comm, 0),
      delay_cycles_(fig4_ ? std::lround(std::max(options.t_comm, 0.0) / options.dt) : 0),
      seen_(static_cast<size_t>(body.size())),
      truth_(static_cast<size_t>(body.size())),
      truth_per_link_(static_cast<size_t>(robot_.link_count() * body.size())),
      velocity_(options.skeleton_velocity),
      q_(n_), qdot_nom_(n_), qdot_(n_), q_cmd_(n_) {
  path.evaluate(0.0, q_, qdot_nom_);
  q_sent_.assign(static_cast<size_t>(delay_cycles_ + 1), q_);
  qdot_sent_.assign(static_cast<size_t>(delay_cycles_ + 1), JointVector::Zero(n_));
  task_.space = TaskSpace::Pose;
  task_.K = TaskVector::Constant(6, options.feedback_gain);
  task_.x_des = DesiredPose{};
  task_.x_des->orientation = path.cartesian().orientation();
  out_.qdot = JointVector::Zero(n_);
  compute_us_.reserve(static_cast<size_t>(std::min(options.horizon, 4.0 * T_ + 120.0) / dt_) + 16);
  sum_.law = law.name();
  sum_.min_clearance_m = std::numeric_limits<double>::infinity();
  if (history_) history_->clear();
}

// What the PC sees (the latest tracker frame, its joints' velocities) and what it decides.
// The latest frame the tracker has sent by t. After the recording's last frame the tracker goes on
// seeing the person where they stay (the truth holds them there too) at the recording's rate:
// fresh frames of a person standing still, not one frame growing ever older.
const pc::SkeletonFrame* Run::tracker_frame(double t) {
  const pc::SkeletonFrame* f = person_ ? person_->latest(t) : nullptr;
  if (f == nullptr || person_->size() < 2 || t < person_->end_time()) return f;
  const double period = (person_->end_time() - person_->start_time()) / (person_->size() - 1);
  held_ = *f;
  held_.t = person_->end_time() + std::floor((t - person_->end_time()) / period) * period;
  return &held_;
}

void Run::pc_cycle(double t) {
  int seen_count = 0;
  double age = 0.0;
  if (const pc::SkeletonFrame* f = tracker_frame(t)) {
    if (f->t != last_seen_t_) velocity_.add(*f);
    last_seen_t_ = f->t;
    seen_count = pc::body_obstacles(body_, *f, velocity_.velocities(), seen_.data());
    age = t - f->t;
  }
  const double tau = std::min(tau_, T_);
  task_.xdot = path_.cartesian().twist(tau);
  task_.x_des->position = path_.cartesian().sample(tau).position;
  in_.state.t = t;
  in_.state.q = &q_;
  in_.state.qdot_nom = &qdot_nom_;
  in_.tau = tau;
  in_.state.obstacles = seen_.data();
  in_.state.obstacle_count = seen_count;
  in_.state.obstacle_age = age;
  in_.state.velocity_lag = velocity_.lag();
  in_.state.task = &task_;
  pc_.update(in_, out_);
  if (out_.status != Status::Optimal && t >= 0.0) ++sum_.law_stops;
  if (t >= 0.0) compute_us_.push_back(out_.compute_us);
}

// What the robot does with it; returns the δ it runs at and points q_robot_ at its state.
double Run::robot_cycle(double t) {
  if (!fig4_ && out_.message >= 0) wire_.push(t, out_.message);
  double applied = !safety_ ? 1.0 : fig4_ ? out_.held : wire_.applied_percent(t) / 100.0;
  if (t < 0.0) applied = 0.0;  // the motion task has not started
  if (fig4_) {
    qdot_ = t >= 0.0 ? out_.qdot : JointVector::Zero(n_);
  } else {
    qdot_ = applied * qdot_nom_;
  }
  q_robot_ = &q_;
  qdot_robot_ = &qdot_;
  if (fig4_ && t >= 0.0) {
    const long slots = delay_cycles_ + 1;
    q_sent_[static_cast<size_t>(streamed_ % slots)] = q_;
    qdot_sent_[static_cast<size_t>(streamed_ % slots)] = qdot_;
    const size_t oldest = static_cast<size_t>((streamed_ + 1) % slots);  // sent delay_cycles ago
    q_robot_ = &q_sent_[oldest];
    qdot_robot_ = &qdot_sent_[oldest];
    ++streamed_;
  }
  return applied;
}

// Truth: the person where they really are now, the robot as it really moves now.
void Run::check(double t, double applied) {
  int truth_count = 0;
  if (person_ && person_->interpolate(t, frame_)) truth_count = pc::body_obstacles(body_, frame_, truth_.data());
  forward_kinematics(robot_, *q_robot_, kin_);
  point_velocities(kin_, *qdot_robot_, v_);
  if (t < 0.0) return;
  const TruthCheck tc =
      check_truth(robot_, kin_, v_, in_force_, truth_.data(), truth_count, truth_per_link_.data(), person_, body_, t,
                  options_);
  sum_.min_clearance_m = std::min(sum_.min_clearance_m, tc.min_clearance);
  if (tc.moving && tc.criterion_margin < 0.0) {
    ++sum_.criterion_violations;
    sum_.criterion_worst_margin_m = std::min(sum_.criterion_worst_margin_m, tc.criterion_margin);
  }
  if (tc.iso_margin < 0.0) {
    ++sum_.iso_violations;
    sum_.iso_worst_margin_m = std::min(sum_.iso_worst_margin_m, tc.iso_margin);
  }
  if (applied <= 0.0) {
    sum_.time_stopped_s += dt_;
    if (previous_applied_ > 0.0) ++sum_.stops;
  }
  previous_applied_ = applied;
  ++sum_.cycles;
  if (history_ && options_.record_history) {
    CaseStudySample s;
    s.t = t;
    s.tau = tau_;
    s.delta_computed = out_.held;
    s.delta_applied = applied;
    s.min_clearance = tc.min_clearance;
    s.criterion_margin = tc.moving ? tc.criterion_margin : std::numeric_limits<double>::infinity();
    s.iso_margin = tc.moving ? tc.iso_margin : std::numeric_limits<double>::infinity();
    s.tcp = kin_.tcp();
    s.q = *q_robot_;
    history_->push_back(s);
  }
}

// Eq. (13) for τ; the controller follows q(τ), or the PC integrates its own q̇. True when done.
bool Run::advance(double t, double applied) {
  if (t < 0.0) return false;
  tau_ += dt_ * applied;
  if (fig4_) {
    q_ += dt_ * qdot_;
    path_.evaluate(std::min(tau_, T_), q_cmd_, qdot_nom_);
  } else {
    path_.evaluate(std::min(tau_, T_), q_, qdot_nom_);
  }
  if (!path_.finished(tau_)) return false;
  sum_.finished = true;
  // Fig. 4: the robot reaches the end one link delay after the PC's own q does.
  sum_.completion_time_s = t + dt_ + (fig4_ ? static_cast<double>(delay_cycles_) * dt_ : 0.0);
  return true;
}

CaseStudySummary Run::run() {
  // Pre-roll: the PC and the link run before the robot starts, so the first message has arrived
  // by t = 0 (as on a real cell, where the watcher runs before the motion task).
  const double pre_roll = 1.0 / options_.message_rate_hz + options_.t_comm + dt_;
  for (long k = -static_cast<long>(std::ceil(pre_roll / dt_));; ++k) {
    const double t = static_cast<double>(k) * dt_;
    pc_cycle(t);
    const double applied = robot_cycle(t);
    check(t, applied);
    if (advance(t, applied)) break;
    if (t + dt_ > options_.horizon) {
      sum_.completion_time_s = options_.horizon;
      break;
    }
  }
  sum_.compute_us_median = percentile(compute_us_, 0.5);
  sum_.compute_us_p99 = percentile(compute_us_, 0.99);
  sum_.compute_us_max = compute_us_.empty() ? 0.0 : *std::max_element(compute_us_.begin(), compute_us_.end());
  return sum_;
}

}  // namespace

CaseStudySummary simulate(const JointPath& path, const pc::SkeletonTrajectory* person, const pc::BodyModel& body,
                          pc::ScalingLaw& law, const CaseStudyOptions& options, std::vector<CaseStudySample>* history) {
  return Run(path, person, body, law, options, history).run();
}

}  // namespace pathsafe::sim
