#include "support/urdf_writer.hpp"

#include <cstdio>

namespace pathsafe::test {

namespace {

std::string triple(const Vector3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", v.x(), v.y(), v.z());
  return buf;
}

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

/// origin element of Rz(θ) Tz(d) Tx(a) Rx(α); URDF's rpy is R = Rz(y) Ry(p) Rx(r).
std::string dh_origin(const DhJoint& j) {
  const Matrix3 R = (Eigen::AngleAxisd(j.theta_offset, Vector3::UnitZ()) * Eigen::AngleAxisd(j.alpha, Vector3::UnitX()))
                        .toRotationMatrix();
  const Vector3 ypr = R.eulerAngles(2, 1, 0);
  const Vector3 xyz(j.a * std::cos(j.theta_offset), j.a * std::sin(j.theta_offset), j.d);
  return "<origin xyz=\"" + triple(xyz) + "\" rpy=\"" + triple(Vector3(ypr[2], ypr[1], ypr[0])) + "\"/>";
}

std::string limit(const DhJoint& j) {
  const std::string velocity = number(j.qdot_max.value_or(0.0));
  if (j.q_min && j.q_max) {
    return "<limit lower=\"" + number(*j.q_min) + "\" upper=\"" + number(*j.q_max) + "\" effort=\"0\" velocity=\"" +
           velocity + "\"/>";
  }
  return "<limit effort=\"0\" velocity=\"" + velocity + "\"/>";
}

}  // namespace

std::string urdf_of(const Robot& robot) {
  std::string links = "<link name=\"base\"/>", joints;
  std::string parent = "base", origin = "<origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>";
  for (int i = 0; i < robot.dof(); ++i) {
    const DhJoint& j = robot.joints[static_cast<size_t>(i)];
    const std::string child = "link_" + std::to_string(i + 1);
    links += "<link name=\"" + child + "\"/>";
    joints += "<joint name=\"joint_" + std::to_string(i + 1) + "\" type=\"" +
              (j.q_min && j.q_max ? "revolute" : "continuous") + "\"><parent link=\"" + parent + "\"/><child link=\"" +
              child + "\"/>" + origin + "<axis xyz=\"0 0 1\"/>" + limit(j) + "</joint>";
    parent = child;
    origin = dh_origin(j);
  }
  links += "<link name=\"tip\"/>";
  joints += "<joint name=\"flange\" type=\"fixed\"><parent link=\"" + parent + "\"/><child link=\"tip\"/>" + origin +
            "</joint>";
  return "<?xml version=\"1.0\"?>\n<robot name=\"" + robot.name + "\">" + links + joints + "</robot>\n";
}

std::string sidecar_of(const Robot& robot, const std::string& urdf_file) {
  std::string t_b;
  for (const DhJoint& j : robot.joints) t_b += (t_b.empty() ? "" : ", ") + number(j.braking_time);
  std::string tool;
  if (robot.tool) tool = ", \"tool\": {\"translation\": [" + number(robot.tool->x()) + ", " + number(robot.tool->y()) + ", " + number(robot.tool->z()) + "]}";
  return "{\"name\": \"" + robot.name + " (URDF)\", \"urdf\": \"" + urdf_file +
         "\", \"base\": \"base\", \"tip\": \"tip\", \"braking_time\": [" + t_b + "]" + tool + "}\n";
}

}  // namespace pathsafe::test
