#include "pathsafe/sim/iso_check.hpp"

#include <algorithm>
#include <array>
#include <vector>

#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/geometry.hpp"
#include "pathsafe/link_obstacles.hpp"

namespace pathsafe::sim {

namespace {

using Pose = std::array<Vector3, pc::kSkeletonJoints>;

// The true pose at `time` ≥ the first frame: linear between frames, held after the last.
Pose pose_at(const pc::SkeletonTrajectory& person, double time) {
  pc::SkeletonFrame f;
  person.interpolate(time, f);
  return f.joint;
}

// The window [t, t + max_i T_i] sampled where the pose can turn — t, every frame inside, each
// link's window end — and halfway between consecutive ones. travel[k][j] is joint j's largest
// distance from where it was at t over the samples up to k: on each linear piece the distance is
// convex, so its maximum over [0, τ_k] lies on a sample.
struct Window {
  std::vector<double> tau;  // [s] after t, increasing, tau[0] = 0
  std::vector<Pose> pose;
  std::vector<std::array<double, pc::kSkeletonJoints>> travel;  // [m]
  // The last sample of link i's window [0, T_i] (T_i is a sample).
  int last(double window) const {
    return static_cast<int>(std::upper_bound(tau.begin(), tau.end(), window) - tau.begin()) - 1;
  }
};

Window sample_window(const pc::SkeletonTrajectory& person, double t, const BrakingTimes& windows, int links) {
  const std::vector<pc::SkeletonFrame>& frames = person.frames();
  std::vector<double> knots{0.0};
  double longest = 0.0;
  for (int i = 1; i <= links; ++i) {
    knots.push_back(windows.link[i]);
    longest = std::max(longest, windows.link[i]);
  }
  auto f = std::upper_bound(frames.begin(), frames.end(), t, [](double x, const pc::SkeletonFrame& g) { return x < g.t; });
  for (; f != frames.end() && f->t < t + longest; ++f) knots.push_back(f->t - t);
  std::sort(knots.begin(), knots.end());
  knots.erase(std::unique(knots.begin(), knots.end()), knots.end());
  Window w;
  for (size_t k = 0; k < knots.size(); ++k) {
    if (k > 0) w.tau.push_back(0.5 * (knots[k - 1] + knots[k]));
    w.tau.push_back(knots[k]);
  }
  w.travel.resize(w.tau.size());
  for (size_t k = 0; k < w.tau.size(); ++k) {
    w.pose.push_back(pose_at(person, t + w.tau[k]));
    for (int j = 0; j < pc::kSkeletonJoints; ++j) {
      const double d = (w.pose[k][j] - w.pose[0][j]).norm();
      w.travel[k][j] = k == 0 ? d : std::max(w.travel[k - 1][j], d);
    }
  }
  return w;
}

// Link i of the chain as a chain of its own, so that exact_criterion_margin takes one pair at a time;
// it sees every capsule grown by its own radius.
struct OneLink {
  Kinematics kin;
  PointVelocities v{};
  BrakingTimes window;
  double reach = 0.0;  // T_i max ‖v‖ over the ends [m]: how far the stopping ball extends past the link
  double radius = 0.0;  // r_i [m]
  OneLink(const Robot& robot, const Kinematics& chain, const PointVelocities& pv, const BrakingTimes& windows, int i)
      : radius(robot.radius_of_link(i)) {
    kin.dof = 1;
    kin.point[0] = chain.point[i - 1];
    kin.point[1] = chain.point[i];
    v[0] = pv[i - 1];
    v[1] = pv[i];
    window.link[1] = windows.link[i];
    reach = windows.link[i] * std::max(v[0].norm(), v[1].norm());
  }
  // μ of eq. (2) against one capsule, and a bound below it without sampling s.
  double margin(const Obstacle& capsule, int samples) const {
    const Obstacle o = inflated(capsule, radius);
    return exact_criterion_margin(kin, v, window, &o, 1, samples).margin;
  }
  double lower_bound(const Obstacle& capsule) const {
    const Obstacle o = inflated(capsule, radius);
    return closest_points_segments(kin.point[0], kin.point[1], o.c0, o.c1).distance - o.radius - reach;
  }
};

// One link against one capsule; updates `worst` where the pair can lower it. A value that does not
// lower a negative minimum is only bounded, and so is one bounded ≥ 0 (see the header).
void check_pair(const OneLink& link, const Window& w, int last, const pc::BodyCapsule& capsule, double margin,
                int samples, double& worst, double& worst_tau) {
  const int a = static_cast<int>(capsule.from), b = static_cast<int>(capsule.to);
  const auto lowers = [&](double bound) { return bound < 0.0 && bound < worst; };
  const double grow = std::max(w.travel[static_cast<size_t>(last)][a], w.travel[static_cast<size_t>(last)][b]);
  const Obstacle swept = Obstacle::capsule(w.pose[0][a], w.pose[0][b], capsule.radius + margin + grow);
  double bound = link.lower_bound(swept);
  if (lowers(bound)) bound = link.margin(swept, samples);
  if (!lowers(bound)) {
    if (bound < worst) {
      worst = bound;
      worst_tau = 0.0;
    }
    return;
  }
  for (int k = 0; k <= last; ++k) {
    const Obstacle at = Obstacle::capsule(w.pose[static_cast<size_t>(k)][a], w.pose[static_cast<size_t>(k)][b],
                                          capsule.radius + margin);
    double mu = link.lower_bound(at);
    if (lowers(mu)) mu = link.margin(at, samples);
    if (mu < worst) {
      worst = mu;
      worst_tau = w.tau[static_cast<size_t>(k)];
    }
  }
}

}  // namespace

IsoMargin iso_protective_margin(const Robot& robot, const Kinematics& kin, const PointVelocities& v, const BrakingTimes& windows,
                                const pc::SkeletonTrajectory& person, const pc::BodyModel& body, double t,
                                const HumanMotionOptions& terms, int samples) {
  IsoMargin out;
  const std::vector<pc::SkeletonFrame>& frames = person.frames();
  if (frames.empty() || t < frames.front().t || body.size() == 0) return out;
  const Window w = sample_window(person, t, windows, kin.link_count());
  for (int i = 1; i <= kin.link_count(); ++i) {
    const OneLink link(robot, kin, v, windows, i);
    const int last = w.last(windows.link[i]);
    for (int c = 0; c < body.size(); ++c) {
      const double before = out.margin;
      double tau = 0.0;
      check_pair(link, w, last, body.capsules[static_cast<size_t>(c)], terms.margin(), samples, out.margin, tau);
      if (out.margin < before) {
        out.link = i;
        out.capsule = c;
        out.tau = tau;
      }
    }
  }
  return out;
}

}  // namespace pathsafe::sim
