#include "support/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "support/print.hpp"
#include "support/robots.hpp"

namespace pathsafe::test {

namespace {

std::string vec(const TaskVector& v) {
  std::string s;
  char buf[32];
  for (int i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%.17g", i ? ", " : "", v[i]);
    s += buf;
  }
  return s;
}

}  // namespace

Robot irb140(bool speed_limits) {
  Robot robot = irb140_table1();
  if (speed_limits)
    for (int i = 0; i < 6; ++i) robot.joints[static_cast<size_t>(i)].qdot_max = deg(kIrb140SpeedLimitsDeg[i]);
  return robot;
}

Scene::Scene(Robot r, int max_obstacles)
    : robot(std::move(r)), max_obstacles(max_obstacles), tb(braking_times(robot, 0.0, 0.0)) {
  rows.reserve(capacity());
  q = JointVector::Zero(robot.dof());
  qdot_nom = JointVector::Zero(robot.dof());
  feedback6 = TaskVector::Zero(6);
}

int Scene::capacity() const { return rows_needed(robot.link_count(), max_obstacles, CapsuleRule::Sound); }

void Scene::update(CapsuleRule r, bool position_only, bool keep_xdot) {
  rule = r;
  forward_kinematics(robot, q, kin);
  assemble_rows(kin, tb, obstacles.data(), static_cast<int>(obstacles.size()), rule, rows);
  point_velocities(kin, qdot_nom, v_nom);
  task_jacobian(kin, position_only, J);
  if (!keep_xdot) xdot = J * qdot_nom;
  feedback = feedback6.head(J.rows());
}

void Scene::move_along_feedback(double direction) {
  forward_kinematics(robot, q, kin);
  TaskJacobian pose_J;
  task_jacobian(kin, false, pose_J);
  qdot_nom = Eigen::MatrixXd(pose_J).fullPivLu().solve(Eigen::VectorXd(direction * feedback6));
  feedback6.setZero();
}

Task Scene::pose_task(double K) {
  Task task;
  task.space = TaskSpace::Pose;
  forward_kinematics(robot, q, kin);
  TaskJacobian pose_J;
  task_jacobian(kin, false, pose_J);
  task.xdot = pose_J * qdot_nom;
  task.K = TaskVector::Constant(6, K);
  return task;
}

CycleInput Scene::cycle_input(const Task* task) const {
  CycleInput in;
  in.q = q;
  in.qdot_nom = qdot_nom;
  in.obstacles = obstacles.data();
  in.obstacle_count = static_cast<int>(obstacles.size());
  in.task = task;
  return in;
}

Scene regular_pose_scene(bool speed_limits) {
  Scene scene(irb140(speed_limits));
  scene.q = joints_deg({20, -20, 40, 10, 30, 0});
  scene.qdot_nom = fig3_qdot();
  return scene;
}

Scene far_obstacles_scene(bool speed_limits) {
  Scene scene = regular_pose_scene(speed_limits);
  scene.obstacles = {Obstacle::capsule(Vector3(8, 8, -1), Vector3(8, 8, 1), 0.2), Obstacle::point(Vector3(-9, 0, 0)),
                     Obstacle::capsule(Vector3(0, -10, 0), Vector3(0, -10, 0), 0.3)};
  return scene;
}

double Scene::violation(const JointVector& qdot, bool l1) const {
  PointVelocities v{};
  point_velocities(kin, qdot, v);
  double worst = rows.empty() ? 0.0 : -std::numeric_limits<double>::infinity();
  for (const ConstraintRow& row : rows) {
    double lhs = row.lhs(v);
    if (l1 && row.has_cone())
      lhs = row.linear(v[row.link - 1], v[row.link]) +
            row.cone_weight * row.cone_velocity(v[row.link - 1], v[row.link]).lpNorm<1>();
    worst = std::max(worst, lhs - row.f);
  }
  return worst;
}

double Scene::speed_violation(const JointVector& qdot) const {
  double worst = 0.0;
  for (int j = 0; j < robot.dof(); ++j) {
    const auto& limit = robot.joints[static_cast<size_t>(j)].qdot_max;
    if (limit) worst = std::max(worst, std::abs(qdot[j]) - *limit);
  }
  return worst;
}

double Scene::sigma_min() const {
  const Eigen::MatrixXd Jd = J;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jd);
  return J.rows() <= J.cols() ? svd.singularValues()[J.rows() - 1] : 0.0;
}

std::string Scene::print() const {
  return scenario_json(robot, q, qdot_nom, obstacles.data(), static_cast<int>(obstacles.size())) + "\n  x' = [" +
         vec(xdot) + "], K eps = [" + vec(feedback) + "]";
}

}  // namespace pathsafe::test
