#include "support/answers.hpp"

#include <gtest/gtest.h>

#include "pathsafe/kinematics.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "support/robots.hpp"

namespace pathsafe::test {

void randomize_irb140(Scene& s, Randomizer& r, int obstacles, double min_gap, double max_gap, double feedback) {
  s.q = r.joint_vector(6, -kPi, kPi);
  for (int i = 0; i < 6; ++i) s.qdot_nom[i] = r.uniform(-0.9, 0.9) * deg(kIrb140SpeedLimitsDeg[i]);
  forward_kinematics(s.robot, s.q, s.kin);
  s.obstacles.clear();
  const int count = obstacles < 0 ? r.integer(1, 4) : obstacles;
  for (int o = 0; o < count; ++o) s.obstacles.push_back(r.obstacle_near(s.kin, 0.7, min_gap, max_gap));
  for (int i = 0; i < 6; ++i) s.feedback6[i] = feedback * r.uniform(-1.0, 1.0);
}

Solution closed_form(const Scene& scene, Formulation f) {
  ClosedFormSolver cf;
  cf.prepare(scene.robot, scene.capacity());
  return solve_with(cf, scene, f);
}

void expect_well_formed(const Solution& s, const Scene& scene, Formulation f, const AnswerChecks& checks,
                        const std::string& where) {
  ASSERT_EQ(s.qdot.size(), scene.robot.dof()) << where;
  if (s.status != Status::Optimal) {
    EXPECT_EQ(s.delta, 0.0) << where;
    EXPECT_TRUE(s.qdot.isZero(0.0)) << where;
    EXPECT_NE(std::string(s.reason), "") << where;
    return;
  }
  EXPECT_GE(s.delta, 0.0) << where;
  EXPECT_LE(s.delta, 1.0) << where;
  if (f != Formulation::Exact || checks.rows_in_exact) {
    EXPECT_LE(scene.violation(s.qdot), checks.row_tolerance) << where;
  }
  if (f == Formulation::Eq11 && checks.eq11_l1_and_limits) {
    EXPECT_LE(scene.violation(s.qdot, true), checks.row_tolerance) << where;
    EXPECT_LE(scene.speed_violation(s.qdot), 1e-9) << where;
  }
  if (f == Formulation::Eq14 || f == Formulation::Exact) {
    EXPECT_LE((s.qdot - s.delta * scene.qdot_nom).norm(), 1e-12 * (1 + scene.qdot_nom.norm())) << where;
  } else {
    const TaskVector target = s.delta * scene.xdot + scene.feedback;
    EXPECT_LE((scene.J * s.qdot - target).norm(), checks.task_tolerance * (1 + target.norm())) << where;
  }
  if (s.binding_row >= 0) {
    EXPECT_LT(s.binding_row, scene.rows.size()) << where;
  }
}

}  // namespace pathsafe::test
