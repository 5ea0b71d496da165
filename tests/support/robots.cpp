#include "support/robots.hpp"

namespace pathsafe::test {

Robot irb140_table1() {
  const double a[6] = {0.07, 0.36, 0.0, 0.0, 0.0, 0.0};
  const double d[6] = {0.0, 0.0, 0.0, 0.38, 0.0, 0.065};
  const double alpha_deg[6] = {90.0, 0.0, 90.0, -90.0, 90.0, 0.0};
  const double tb_ms[6] = {377.0, 351.0, 296.0, 232.0, 267.0, 245.0};
  Robot robot;
  robot.name = "ABB IRB 140 (Table I, built in the tests)";
  for (int i = 0; i < 6; ++i) {
    DhJoint joint;
    joint.a = a[i];
    joint.d = d[i];
    joint.alpha = deg(alpha_deg[i]);
    joint.theta_offset = 0.0;
    joint.braking_time = tb_ms[i] / 1000.0;
    robot.joints.push_back(joint);
  }
  return robot;
}

Robot irb140_table1_with_tool(const Vector3& tool) {
  Robot robot = irb140_table1();
  robot.tool = tool;
  return robot;
}

Robot iiwa_dh(const char* name, const double (&braking_times)[7], bool speed_limits) {
  Robot robot;
  robot.name = name;
  const double d[7] = {0.36, 0.0, 0.42, 0.0, 0.40, 0.0, 0.126};
  const double alpha_deg[7] = {-90, 90, 90, -90, -90, 90, 0};
  const double limits_deg[7] = {85, 85, 100, 75, 130, 135, 135};
  for (int i = 0; i < 7; ++i) {
    DhJoint j;
    j.d = d[i];
    j.alpha = deg(alpha_deg[i]);
    j.braking_time = braking_times[i];
    if (speed_limits) j.qdot_max = deg(limits_deg[i]);
    robot.joints.push_back(j);
  }
  return robot;
}

JointVector joints_deg(std::initializer_list<double> values_deg) {
  JointVector q(static_cast<Eigen::Index>(values_deg.size()));
  Eigen::Index i = 0;
  for (double v : values_deg) q[i++] = deg(v);
  return q;
}

JointVector fig3_q() { return joints_deg({20, -20, 40, 0, 0, 0}); }
JointVector fig3_qdot() { return joints_deg({100, 20, 50, 0, 10, 10}); }

}  // namespace pathsafe::test
