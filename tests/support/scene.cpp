#include "support/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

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
