#include "pathsafe/sim/operator.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace pathsafe::sim {

namespace {

// Winter (2009), Fig. 4.1, as fractions of stature H.
constexpr double kHipHeight = 0.530, kShoulderHeight = 0.818, kNeckHeight = 0.870, kHeadHeight = 0.936;
constexpr double kTorsoHeight = 0.720;  // mid-spine, OpenNI "torso"
constexpr double kHipHalfWidth = 0.0955, kShoulderHalfWidth = 0.1295;
constexpr double kUpperArm = 0.186, kForearm = 0.146, kThigh = 0.245, kShank = 0.246;
constexpr double kHandOffset = 0.05;     // wrist to the tracked hand joint [m]
constexpr double kGaitAmplitude = 0.35;  // hip flexion amplitude while walking [rad]
constexpr double kStrideLength = 1.4;    // metres walked per gait cycle
constexpr double kMaxLean = 0.45;        // forward lean of the upper body at full reach [rad]

Vector3 rotate_about(const Vector3& p, const Vector3& origin, const Vector3& axis, double angle) {
  return origin + Eigen::AngleAxisd(angle, axis) * (p - origin);
}

// Two-link arm: elbow from shoulder S, hand H, link lengths, and a pole direction.
Vector3 elbow_position(const Vector3& S, const Vector3& H, double l1, double l2, const Vector3& pole) {
  const Vector3 d = H - S;
  const double dist = std::max(d.norm(), 1e-9);
  const Vector3 e = d / dist;
  const double a = (l1 * l1 - l2 * l2 + dist * dist) / (2.0 * dist);
  const double h = std::sqrt(std::max(0.0, l1 * l1 - a * a));
  Vector3 n = pole - pole.dot(e) * e;
  if (n.norm() < 1e-9) n = e.unitOrthogonal();
  return S + a * e + h * n.normalized();
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace

pc::SkeletonFrame pose_skeleton(const OperatorParameters& person, const CellLayout& cell, const Eigen::Vector2d& pelvis,
                            double heading, double gait_phase, double reach, const Vector3& hand_target) {
  using J = pc::SkeletonJoint;
  const double H = person.stature;
  const Vector3 up = Vector3::UnitZ();
  const Vector3 fwd(std::cos(heading), std::sin(heading), 0.0);
  const Vector3 left(-std::sin(heading), std::cos(heading), 0.0);
  const Vector3 P(pelvis.x(), pelvis.y(), cell.floor_z + kHipHeight * H);
  pc::SkeletonFrame f;

  // Legs: hip flexion swings with the gait phase (0 amplitude when standing still).
  const double swing = gait_phase == 0.0 ? 0.0 : kGaitAmplitude * std::sin(gait_phase);
  f[J::LeftHip] = P + kHipHalfWidth * H * left;
  f[J::RightHip] = P - kHipHalfWidth * H * left;
  const auto leg = [&](J hip, J knee, J foot, double angle) {
    const Vector3 dir = std::sin(angle) * fwd - std::cos(angle) * up;
    f[knee] = f[hip] + kThigh * H * dir;
    f[foot] = f[knee] + kShank * H * dir;
  };
  leg(J::LeftHip, J::LeftKnee, J::LeftFoot, swing);
  leg(J::RightHip, J::RightKnee, J::RightFoot, -swing);

  // Upper body, leaning forward about the pelvis as the right hand reaches out.
  reach = std::clamp(reach, 0.0, 1.0);
  const double lean_needed = std::clamp((P.z() + (kShoulderHeight - kHipHeight) * H - hand_target.z()) /
                                            ((kUpperArm + kForearm) * H + kHandOffset) - 0.6,
                                        0.0, 1.0);
  const double lean = reach * kMaxLean * lean_needed;
  const auto upper = [&](const Vector3& p) { return rotate_about(p, P, left, lean); };
  f[J::Torso] = upper(P + (kTorsoHeight - kHipHeight) * H * up);
  f[J::Neck] = upper(P + (kNeckHeight - kHipHeight) * H * up);
  f[J::Head] = upper(P + (kHeadHeight - kHipHeight) * H * up);
  const Vector3 shoulder_centre = P + (kShoulderHeight - kHipHeight) * H * up;
  f[J::LeftShoulder] = upper(shoulder_centre + kShoulderHalfWidth * H * left);
  f[J::RightShoulder] = upper(shoulder_centre - kShoulderHalfWidth * H * left);

  const double l1 = kUpperArm * H, l2 = kForearm * H + kHandOffset;
  // Left arm hangs, swinging against the right leg.
  const Vector3 left_hand = f[J::LeftShoulder] + (l1 + l2 - 0.02) * (std::sin(-swing * 0.6) * fwd - std::cos(swing * 0.6) * up);
  f[J::LeftHand] = left_hand;
  f[J::LeftElbow] = elbow_position(f[J::LeftShoulder], left_hand, l1, l2, -up + 0.2 * fwd);
  // Right hand: from hanging to the target, never beyond arm's length.
  const Vector3 rest = f[J::RightShoulder] + (l1 + l2 - 0.02) * (std::sin(swing * 0.6) * fwd - std::cos(swing * 0.6) * up);
  Vector3 goal = hand_target;
  const Vector3 to_goal = goal - f[J::RightShoulder];
  if (to_goal.norm() > l1 + l2 - 1e-3) goal = f[J::RightShoulder] + (l1 + l2 - 1e-3) * to_goal.normalized();
  const double blend = smoothstep(reach);
  Vector3 hand = rest + blend * (goal - rest);
  const Vector3 sh = hand - f[J::RightShoulder];
  if (sh.norm() > l1 + l2 - 1e-3) hand = f[J::RightShoulder] + (l1 + l2 - 1e-3) * sh.normalized();
  f[J::RightHand] = hand;
  f[J::RightElbow] = elbow_position(f[J::RightShoulder], hand, l1, l2, -up - 0.4 * left);
  return f;
}

pc::SkeletonTrajectory animate(const OperatorParameters& person, const CellLayout& cell,
                           const std::vector<OperatorKey>& keys) {
  std::vector<pc::SkeletonFrame> frames;
  if (keys.empty()) return pc::SkeletonTrajectory(std::move(frames));
  const double dt = 1.0 / person.rate_hz;
  const double t0 = keys.front().t, t1 = keys.back().t;
  double phase = 0.0;
  Eigen::Vector2d previous = keys.front().pelvis;
  size_t k = 0;
  for (int i = 0;; ++i) {
    const double t = t0 + i * dt;
    if (t > t1 + 1e-12) break;
    while (k + 1 < keys.size() - 1 && keys[k + 1].t <= t) ++k;
    const OperatorKey& a = keys[k];
    const OperatorKey& b = keys[std::min(k + 1, keys.size() - 1)];
    const double span = b.t - a.t;
    const double x = span > 0.0 ? std::clamp((t - a.t) / span, 0.0, 1.0) : 1.0;
    const Eigen::Vector2d pelvis = a.pelvis + x * (b.pelvis - a.pelvis);
    double dh = std::remainder(b.heading - a.heading, 2.0 * M_PI);
    const double heading = a.heading + smoothstep(x) * dh;
    const double reach = a.reach + x * (b.reach - a.reach);
    const Vector3 target = a.hand_target + x * (b.hand_target - a.hand_target);
    const double walked = (pelvis - previous).norm();
    previous = pelvis;
    phase = walked > 1e-6 ? phase + 2.0 * M_PI * walked / kStrideLength : 0.0;
    pc::SkeletonFrame f = pose_skeleton(person, cell, pelvis, heading, phase, reach, target);
    f.t = t;
    frames.push_back(f);
  }
  return pc::SkeletonTrajectory(std::move(frames));
}

namespace {

std::vector<OperatorKey> script(const CellLayout& cell, double t_enter, double speed, double inspect_time,
                                double hold_time, double wait_time, bool touches, const Vector3& target,
                                double inspect_distance, double reach_distance) {
  const Eigen::Vector2d touch(target.x(), target.y());
  const Eigen::Vector2d away = (cell.door - touch).normalized();
  const Eigen::Vector2d inspect = touch + inspect_distance * away;
  const Eigen::Vector2d reach_spot = touch + reach_distance * away;
  const double face = std::atan2(-away.y(), -away.x());
  const auto walk = [&](const Eigen::Vector2d& from, const Eigen::Vector2d& to) { return (to - from).norm() / speed; };
  std::vector<OperatorKey> k;
  double t = 0.0;
  k.push_back({t, cell.door, face, 0.0, target});
  t = t_enter;
  k.push_back({t, cell.door, face, 0.0, target});
  t += walk(cell.door, inspect);
  k.push_back({t, inspect, face, 0.0, target});
  t += inspect_time;
  k.push_back({t, inspect, face, 0.0, target});
  if (touches) {
    t += walk(inspect, reach_spot) * 2.0;  // steps in slowly
    k.push_back({t, reach_spot, face, 0.3, target});
    t += 1.2;  // the arm reaches out
    k.push_back({t, reach_spot, face, 1.0, target});
    t += hold_time;
    k.push_back({t, reach_spot, face, 1.0, target});
    t += 0.8;
    k.push_back({t, reach_spot, face, 0.0, target});
    t += walk(reach_spot, inspect) * 1.5;  // steps back
    k.push_back({t, inspect, face, 0.0, target});
  }
  t += wait_time;
  k.push_back({t, inspect, face, 0.0, target});
  t += walk(inspect, cell.door);
  k.push_back({t, cell.door, face + M_PI, 0.0, target});
  t += 2.0;
  k.push_back({t, cell.door, face + M_PI, 0.0, target});
  return k;
}

}  // namespace

std::vector<OperatorKey> scripted_operator_keys(const CellLayout& cell, double t_enter, double walk_speed) {
  return script(cell, t_enter, walk_speed, 4.0, 2.0, 3.0, true, cell.touch_point, cell.inspect_distance,
                cell.reach_distance);
}

RandomOperator random_operator(const CellLayout& cell, std::uint64_t seed, double horizon) {
  std::mt19937_64 rng(seed);
  const auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  RandomOperator op;
  op.person.stature = uniform(1.55, 1.95);
  op.person.walk_speed = uniform(0.8, 1.6);
  CellLayout c = cell;
  // Door anywhere on an arc around the cell's default door.
  const Eigen::Vector2d centre(cell.touch_point.x(), cell.touch_point.y());
  const Eigen::Vector2d d0 = cell.door - centre;
  const double angle = std::atan2(d0.y(), d0.x()) + uniform(-0.8, 0.8);
  c.door = centre + d0.norm() * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  const Vector3 target = cell.touch_point + Vector3(uniform(-0.15, 0.15), uniform(-0.15, 0.15), uniform(-0.05, 0.1));
  const bool touches = uniform(0.0, 1.0) < 0.7;
  op.keys = script(c, uniform(0.0, 0.4 * horizon), op.person.walk_speed, uniform(1.0, 6.0), uniform(0.5, 3.0),
                   uniform(0.5, 4.0), touches, target, uniform(0.7, 1.5), uniform(0.35, 0.55));
  return op;
}

}  // namespace pathsafe::sim
