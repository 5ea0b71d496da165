#include "support/print.hpp"

#include <cstdio>
#include <sstream>

namespace pathsafe::test {

namespace {

std::string num(double x) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

std::string joint_array(const JointVector& v, double scale) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + num(v[i] * scale);
  return out + "]";
}

constexpr double kRadToDeg = 57.295779513082320876798;

}  // namespace

std::string to_json(const Vector3& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

std::string to_json(const Obstacle& obstacle) {
  if (obstacle.is_point()) {
    return "{\"point\": " + to_json(obstacle.c0) +
           (obstacle.has_velocity ? ", \"velocity\": " + to_json(obstacle.v0) : std::string()) + "}";
  }
  const std::string velocities = obstacle.has_velocity ? ", \"velocity_a\": " + to_json(obstacle.v0) +
                                                             ", \"velocity_b\": " + to_json(obstacle.v1)
                                                       : std::string();
  return "{\"capsule\": {\"a\": " + to_json(obstacle.c0) + ", \"b\": " + to_json(obstacle.c1) +
         ", \"radius\": " + num(obstacle.radius) + velocities + "}}";
}

std::string scenario_json(const Robot& robot, const JointVector& q, const JointVector& qdot,
                          const Obstacle* obstacles, int obstacle_count, double t_react, double t_comm) {
  std::ostringstream out;
  out << "{\n  \"robot\": {\n    \"name\": \"" << (robot.name.empty() ? "test robot" : robot.name)
      << "\",\n    \"joints\": [\n";
  for (int i = 0; i < robot.dof(); ++i) {
    const DhJoint& j = robot.joints[static_cast<size_t>(i)];
    out << "      {\"a\": " << num(j.a) << ", \"d\": " << num(j.d) << ", \"alpha_deg\": " << num(j.alpha * kRadToDeg)
        << ", \"theta_offset_deg\": " << num(j.theta_offset * kRadToDeg) << ", \"braking_time\": "
        << num(j.braking_time) << "}" << (i + 1 < robot.dof() ? "," : "") << "\n";
  }
  out << "    ]";
  if (robot.tool) out << ",\n    \"tool\": {\"translation\": " << to_json(*robot.tool) << "}";
  out << "\n  },\n";
  out << "  \"q_deg\": " << joint_array(q, kRadToDeg) << ",\n";
  out << "  \"qdot_deg_s\": " << joint_array(qdot, kRadToDeg) << ",\n";
  out << "  \"obstacles\": [";
  for (int o = 0; o < obstacle_count; ++o) out << (o ? ",\n    " : "\n    ") << to_json(obstacles[o]);
  out << "\n  ],\n  \"t_react\": " << num(t_react) << ", \"t_comm\": " << num(t_comm) << "\n}\n";
  return out.str();
}

}  // namespace pathsafe::test
