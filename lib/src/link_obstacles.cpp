#include "pathsafe/link_obstacles.hpp"

#include <limits>

namespace pathsafe {

Obstacle inflated(const Obstacle& obstacle, double link_radius) noexcept {
  if (link_radius == 0.0) return obstacle;
  Obstacle out = obstacle;
  out.kind = Obstacle::Kind::Capsule;  // a point's c1 = c0 and v1 = v0 already: a sphere
  out.radius = obstacle.radius + link_radius;
  return out;
}

ObstacleView link_obstacles(const Robot& robot, const Obstacle* obstacles, int count, Obstacle* seen) noexcept {
  if (robot.link_radius.empty()) return ObstacleView(obstacles, count);
  for (int i = 1; i <= robot.link_count(); ++i) {
    Obstacle* link_list = seen + static_cast<long>(i - 1) * count;
    for (int o = 0; o < count; ++o) link_list[o] = inflated(obstacles[o], robot.radius_of_link(i));
  }
  return ObstacleView(seen, count, count);
}

Clearance min_clearance(const Robot& robot, const Kinematics& kin, const Obstacle* obstacles, int count) noexcept {
  if (robot.link_radius.empty()) return min_clearance(kin, ObstacleView(obstacles, count));
  Clearance out{std::numeric_limits<double>::infinity(), 0, -1};
  for (int i = 1; i <= kin.link_count(); ++i)
    for (int o = 0; o < count; ++o) {
      const Obstacle seen = inflated(obstacles[o], robot.radius_of_link(i));
      const double d = link_obstacle_geometry(kin.point[i - 1], kin.point[i], seen).clearance;
      if (d < out.min_clearance) out = Clearance{d, i, o};
    }
  return out;
}

}  // namespace pathsafe
