#include "states.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "pathsafe/constraints.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/sim/case_study_path.hpp"
#include "pathsafe/sim/joint_path.hpp"
#include "pathsafe/sim/operator.hpp"
#include "pathsafe/pc/skeleton.hpp"

namespace pathsafe::bench {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
/// K of the eq. 11/12 task [1/s] (the case study's feedback gain).
constexpr double kTaskGain = 5.0;
/// Amplitude of the generated joint motions [rad] (15°).
constexpr double kJointAmplitude = 15.0 * kDeg;

Task make_task(TaskSpace space, const TaskVector& twist, const Vector3& position, const Eigen::Quaterniond& orientation) {
  Task task;
  task.space = space;
  const int rows = space == TaskSpace::Pose ? 6 : 3;
  task.xdot = twist.head(rows);
  task.K = TaskVector::Constant(rows, kTaskGain);
  task.x_des = DesiredPose{position, orientation};
  return task;
}

// q_i(t) = q0_i + A sin(ω_i t + φ_i): smooth, bounded, every joint moving at a different rate.
double joint_frequency(int i) { return 2.0 * kPi * (0.2 + 0.06 * (i % 5)); }  // [rad/s]
double joint_phase(int i) { return 0.7 * i; }

JointVector rest_pose(const Robot& robot) {
  const int n = robot.dof();
  JointVector q0(n);
  if (n == 7) {  // the iiwa, elbow and wrist bent: far from its q = 0 singularity
    const double deg[7] = {0.0, 40.0, 0.0, -70.0, 0.0, 50.0, 0.0};
    for (int i = 0; i < 7; ++i) q0[i] = deg[i] * kDeg;
  } else {       // a synthetic chain: a generic (non-singular) bend at every joint
    for (int i = 0; i < n; ++i) q0[i] = 0.35 * std::sin(1.7 * i + 0.3) + (i % 2 == 1 ? 0.5 : -0.3);
  }
  return q0;
}

}  // namespace

double min_clearance(const Robot& robot, const State& state) {
  Kinematics kin;
  forward_kinematics(robot, state.q, kin);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 1; i <= kin.link_count(); ++i) {
    for (const Obstacle& o : state.obstacles) {
      best = std::min(best, link_obstacle_geometry(kin.point[i - 1], kin.point[i], o).clearance);
    }
  }
  return best;
}

StateSequence case_study_sequence(const SequenceOptions& options) {
  if (options.count < 1) throw std::invalid_argument("--states: must be ≥ 1");
  const sim::CaseStudyPath cs = sim::load_case_study_path(options.data_dir + "/case_study/path.json");
  const sim::JointPath path = sim::make_joint_path(cs);
  const sim::CellLayout cell;
  const sim::OperatorParameters person;
  const pc::SkeletonTrajectory operator_motion = sim::animate(person, cell, sim::scripted_operator_keys(cell));
  const pc::BodyModel body = pc::default_body();
  const Robot& robot = path.robot();
  const int n = robot.dof();

  StateSequence seq;
  seq.robot_label = "irb140";
  seq.robot = robot;

  JointVector q(n), qdot(n);
  pc::SkeletonFrame frame;
  const auto make_state = [&](double t) {
    State s;
    s.t = t;
    const double tau = std::clamp(t, 0.0, path.duration());
    path.evaluate(tau, q, qdot);
    s.q = q;
    s.qdot_nom = qdot;
    s.obstacles.resize(static_cast<size_t>(body.size()));
    operator_motion.interpolate(t, frame);
    body_obstacles(body, frame, s.obstacles.data());
    const sim::PathSample p = path.cartesian().sample(tau);
    const TaskVector twist = path.cartesian().twist(tau);
    s.pose_task = make_task(TaskSpace::Pose, twist, p.position, path.cartesian().orientation());
    s.position_task = make_task(TaskSpace::Position, twist, p.position, path.cartesian().orientation());
    return s;
  };

  // The operator's visit, on the 4 ms grid, while the path runs.
  const long first = static_cast<long>(std::ceil(operator_motion.start_time() / kCycle));
  const long last = static_cast<long>(std::floor(std::min(operator_motion.end_time(), path.duration()) / kCycle));
  long start = first;
  if (options.centre_on_closest_approach && last - first + 1 > options.count) {
    long closest = first;
    double best = std::numeric_limits<double>::infinity();
    for (long k = first; k <= last; k += 5) {  // every 20 ms is fine enough to find the approach
      const double d = min_clearance(robot, make_state(k * kCycle));
      if (d < best) {
        best = d;
        closest = k;
      }
    }
    start = std::clamp(closest - options.count / 2, first, last - options.count + 1);
  }
  seq.states.reserve(static_cast<size_t>(options.count));
  for (long k = start; k < start + options.count; ++k) seq.states.push_back(make_state(k * kCycle));
  return seq;
}

StateSequence moving_robot_sequence(const StateSequence& timing, const Robot& robot, const std::string& label) {
  StateSequence seq;
  seq.robot_label = label;
  seq.robot = robot;
  const int n = robot.dof();
  const JointVector q0 = rest_pose(robot);
  Kinematics kin;
  TaskJacobian J;
  seq.states.reserve(timing.states.size());
  for (const State& src : timing.states) {
    State s;
    s.t = src.t;
    s.q.resize(n);
    s.qdot_nom.resize(n);
    for (int i = 0; i < n; ++i) {
      const double w = joint_frequency(i), arg = w * src.t + joint_phase(i);
      s.q[i] = q0[i] + kJointAmplitude * std::sin(arg);
      s.qdot_nom[i] = kJointAmplitude * w * std::cos(arg);
    }
    s.obstacles = src.obstacles;
    forward_kinematics(robot, s.q, kin);
    task_jacobian(kin, false, J);
    const TaskVector twist = J * s.qdot_nom;
    const Eigen::Quaterniond R(kin.tcp_rotation);
    s.pose_task = make_task(TaskSpace::Pose, twist, kin.tcp(), R);
    s.position_task = make_task(TaskSpace::Position, twist, kin.tcp(), R);
    seq.states.push_back(std::move(s));
  }
  return seq;
}

Robot synthetic_chain(int joints) {
  if (joints < 1 || joints > kMaxJoints) throw std::invalid_argument("synthetic chain: 1 to kMaxJoints joints");
  Robot robot;
  robot.name = "synthetic chain of " + std::to_string(joints) + " joints";
  constexpr double kReach = 1.2;       // total length [m], like an IRB 140 at full stretch
  constexpr double kBraking = 0.2;     // [s]
  constexpr double kSpeedLimit = 3.0;  // [rad/s]
  for (int i = 0; i < joints; ++i) {
    DhJoint j;
    j.a = kReach / joints;
    j.alpha = (i % 2 == 0 ? 90.0 : -90.0) * kDeg;
    j.braking_time = kBraking;
    j.qdot_max = kSpeedLimit;
    robot.joints.push_back(j);
  }
  return robot;
}

StateSequence crowd_sequence(const StateSequence& base, int capsules, int states) {
  StateSequence seq;
  seq.robot_label = base.robot_label;
  seq.robot = base.robot;
  const int count = std::min<int>(states, static_cast<int>(base.states.size()));
  seq.states.reserve(static_cast<size_t>(count));
  for (int k = 0; k < count; ++k) {
    State s = base.states[static_cast<size_t>(k)];
    const std::vector<Obstacle> person = s.obstacles;
    const int m = static_cast<int>(person.size());
    s.obstacles.resize(static_cast<size_t>(capsules));
    for (int c = 0; c < capsules; ++c) {
      const Obstacle& o = person[static_cast<size_t>(c % m)];
      const Matrix3 R = Eigen::AngleAxisd((c / m) * kCrowdAngle, Vector3::UnitZ()).toRotationMatrix();
      s.obstacles[static_cast<size_t>(c)] = o.is_point() ? Obstacle::point(R * o.c0) : Obstacle::capsule(R * o.c0, R * o.c1, o.radius);
    }
    seq.states.push_back(std::move(s));
  }
  return seq;
}

}  // namespace pathsafe::bench
