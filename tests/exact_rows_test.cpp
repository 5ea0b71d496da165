// The exact criterion inside eq. 11 and eq. 12 (exact_rows.hpp): the answer satisfies eq. (2)
// at every s against every obstacle point (a dense check), never allows less than the `sound`
// rows it starts from, its certificate brackets the optimum (two backends' brackets overlap),
// and a cycle allocates nothing.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "allocation/counter.hpp"
#include "pathsafe/config.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "pathsafe/solvers/native.hpp"
#include "support/randomizer.hpp"
#include "support/robots.hpp"
#include "support/states.hpp"

#if PATHSAFE_HAS_GLPK
#include "pathsafe/solvers/glpk.hpp"
#endif

namespace pathsafe {
namespace {

Robot iiwa() { return load_robot(std::string(PATHSAFE_SOURCE_DIR) + "/data/robots/kuka_iiwa14.json"); }

struct TaskCase {
  Robot robot;
  JointVector q;
  std::vector<Obstacle> obstacles;
  Task task;
  std::string describe;
};

// A seeded state with a task: IRB 140 position (eq11) or pose (eq12), or the iiwa pose (eq11);
// x' = J q̇ for a random q̇, no desired pose (K ε = 0), 1–4 obstacles near the chain.
TaskCase task_case(const char* stream, int k, bool iiwa_robot, TaskSpace space) {
  test::Randomizer rnd(stream, static_cast<std::uint64_t>(k));
  TaskCase c;
  c.robot = iiwa_robot ? iiwa() : test::irb140_table1();
  c.q = rnd.joint_vector(c.robot.dof(), -3.0, 3.0);
  if (!iiwa_robot) c.q[4] = std::copysign(std::max(std::abs(c.q[4]), 0.3), c.q[4]);  // away from the wrist singularity
  Kinematics kin;
  forward_kinematics(c.robot, c.q, kin);
  const int count = rnd.integer(1, 4);
  while (static_cast<int>(c.obstacles.size()) < count) {
    const Obstacle ob = rnd.obstacle_near(kin, 0.6, 0.02, 0.4);
    if (test::chain_clearance(kin, ob) > 1e-3) c.obstacles.push_back(ob);
  }
  c.task.space = space;
  TaskJacobian J;
  task_jacobian(kin, space == TaskSpace::Position, J);
  c.task.xdot = J * rnd.joint_vector(c.robot.dof(), -1.5, 1.5);
  c.task.K = TaskVector::Constant(c.task.size(), 5.0);
  c.describe = rnd.context() + (iiwa_robot ? " iiwa" : " irb140") + (space == TaskSpace::Pose ? " pose" : " position");
  return c;
}

CycleOutput run(const TaskCase& c, Formulation f, CapsuleRule rule, Criterion criterion, Solver& solver) {
  CycleOptions options;
  options.formulation = f;
  options.capsule_rule = rule;
  options.criterion = criterion;
  options.t_comm = 0.1;
  options.max_obstacles = 4;
  SafetyCycle cycle(c.robot, options, solver);
  CycleInput in;
  in.q = c.q;
  in.obstacles = c.obstacles.data();
  in.obstacle_count = static_cast<int>(c.obstacles.size());
  in.task = &c.task;
  CycleOutput out;
  cycle.update(in, out);
  return out;
}

// eq. (2) at the answer's q̇, 256 samples of s per link with golden-section refinement.
double margin(const TaskCase& c, const JointVector& qdot) {
  Kinematics kin;
  forward_kinematics(c.robot, c.q, kin);
  PointVelocities v;
  point_velocities(kin, qdot, v);
  const BrakingTimes tb = braking_times(c.robot, 0.0, 0.1);
  return exact_criterion_margin(kin, v, tb, c.obstacles.data(), static_cast<int>(c.obstacles.size()), 256).margin;
}

struct Setting {
  const char* name;
  bool iiwa;
  TaskSpace space;
  Formulation formulation;
};
const Setting kSettings[] = {{"irb140 position eq11", false, TaskSpace::Position, Formulation::Eq11},
                             {"iiwa pose eq11", true, TaskSpace::Pose, Formulation::Eq11},
                             {"irb140 pose eq12", false, TaskSpace::Pose, Formulation::Eq12}};

TEST(ExactRows, AnswersSatisfyEq2AndAllowAtLeastTheSoundRows) {
  const int count = test::test_count(150);
  for (const Setting& set : kSettings) {
    std::unique_ptr<Solver> solver;
    if (set.formulation == Formulation::Eq12) solver = std::make_unique<ClosedFormSolver>();
    else solver = std::make_unique<NativeSolver>();
    int solved = 0, gained = 0, closed = 0;
    double gain = 0.0;
    for (int k = 0; k < count; ++k) {
      const TaskCase c = task_case("ExactRows.Answers", k, set.iiwa, set.space);
      const CycleOutput sound = run(c, set.formulation, CapsuleRule::Sound, Criterion::Rows, *solver);
      const CycleOutput exact = run(c, set.formulation, CapsuleRule::Sound, Criterion::Exact, *solver);
      if (exact.status != Status::Optimal) {
        EXPECT_NE(sound.status, Status::Optimal) << c.describe << ": the exact criterion stopped where the rows did not";
        continue;
      }
      ++solved;
      ASSERT_TRUE(exact.certificate.present) << c.describe;
      EXPECT_GE(margin(c, exact.qdot), -1e-9) << c.describe << " (eq. 2 at the answer)";
      EXPECT_LE(exact.delta, exact.certificate.upper + 1e-12) << c.describe;
      if (sound.status == Status::Optimal) {
        EXPECT_GE(exact.delta, sound.delta - 1e-9) << c.describe << " (the root pieces are the sound rows)";
        gain += exact.delta - sound.delta;
        gained += exact.delta > sound.delta + 1e-6;
      }
      closed += !exact.certificate.budget_spent;
    }
    std::printf("[ info ] %s: %d solved, %d above the sound rows (mean gain %.3f), %d with the gap closed\n", set.name,
                solved, gained, solved ? gain / solved : 0.0, closed);
    EXPECT_GT(solved, count / 2) << set.name;
    EXPECT_GT(gained, count / 10) << set.name;
  }
}

TEST(ExactRows, OneVariableEq12ClosesTheGap) {
  // eq12 in closed form solves norm rows exactly, so its relaxation keeps ρ: the gap closes.
  ClosedFormSolver solver;
  int closed = 0, solved = 0;
  double worst_gap = 0.0;
  for (int k = 0; k < 100; ++k) {
    const TaskCase c = task_case("ExactRows.Eq12", k, false, TaskSpace::Pose);
    const CycleOutput exact = run(c, Formulation::Eq12, CapsuleRule::Sound, Criterion::Exact, solver);
    if (exact.status != Status::Optimal) continue;
    ++solved;
    if (!exact.certificate.budget_spent) {
      ++closed;
      EXPECT_LE(exact.certificate.gap, 1e-3 + 1e-9) << c.describe;
    } else {
      worst_gap = std::max(worst_gap, exact.certificate.gap);
    }
  }
  std::printf("[ info ] eq12 exact: %d solved, %d closed; worst gap otherwise %.3g\n", solved, closed, worst_gap);
  EXPECT_GT(closed, solved * 9 / 10);
}

#if PATHSAFE_HAS_GLPK
TEST(ExactRows, NativeAndGlpkBracketTheSameOptimum) {
  NativeSolver native;
  GlpkSimplexSolver glpk;
  int both = 0;
  for (int k = 0; k < 60; ++k) {
    const TaskCase c = task_case("ExactRows.Brackets", k, false, TaskSpace::Position);
    const CycleOutput a = run(c, Formulation::Eq11, CapsuleRule::Sound, Criterion::Exact, native);
    const CycleOutput b = run(c, Formulation::Eq11, CapsuleRule::Sound, Criterion::Exact, glpk);
    if (a.status != Status::Optimal || b.status != Status::Optimal) continue;
    ++both;
    // Each δ is below the optimum under eq. (2), each upper bound above it.
    EXPECT_LE(a.delta, b.certificate.upper + 1e-7) << c.describe;
    EXPECT_LE(b.delta, a.certificate.upper + 1e-7) << c.describe;
    EXPECT_GE(margin(c, b.qdot), -1e-9) << c.describe;
  }
  EXPECT_GT(both, 30);
}
#endif

TEST(ExactRows, PenetrationIsAStop) {
  NativeSolver solver;
  TaskCase c = task_case("ExactRows.Penetration", 0, false, TaskSpace::Position);
  Kinematics kin;
  forward_kinematics(c.robot, c.q, kin);
  const Vector3 mid = 0.5 * (kin.point[2] + kin.point[3]);
  c.obstacles = {Obstacle::capsule(mid - Vector3(0, 0, 0.1), mid + Vector3(0, 0, 0.1), 0.05)};
  const CycleOutput out = run(c, Formulation::Eq11, CapsuleRule::Sound, Criterion::Exact, solver);
  EXPECT_EQ(out.status, Status::Infeasible);
  EXPECT_EQ(out.delta, 0.0);
}

TEST(ExactRows, ExactCriterionIsRejectedForEq14) {
  ClosedFormSolver solver;
  CycleOptions options;
  options.formulation = Formulation::Eq14;
  options.criterion = Criterion::Exact;
  EXPECT_THROW(SafetyCycle(test::irb140_table1(), options, solver), std::invalid_argument);
}

TEST(ExactRows, CycleAllocatesNothing) {
  for (const Setting& set : kSettings) {
    std::unique_ptr<Solver> solver;
    if (set.formulation == Formulation::Eq12) solver = std::make_unique<ClosedFormSolver>();
    else solver = std::make_unique<NativeSolver>();
    const TaskCase first = task_case("ExactRows.Allocation", 0, set.iiwa, set.space);
    CycleOptions options;
    options.formulation = set.formulation;
    options.capsule_rule = CapsuleRule::Sound;
    options.criterion = Criterion::Exact;
    options.max_obstacles = 4;
    SafetyCycle cycle(first.robot, options, *solver);
    std::vector<TaskCase> cases;
    for (int k = 0; k < 40; ++k) cases.push_back(task_case("ExactRows.Allocation", k, set.iiwa, set.space));
    CycleInput in;
    CycleOutput out;
    in.q = first.q;
    in.obstacles = first.obstacles.data();
    in.obstacle_count = static_cast<int>(first.obstacles.size());
    in.task = &first.task;
    cycle.update(in, out);  // shapes every member once
    int refined = 0;
    const allocation::Counts counts = allocation::count([&] {
      for (const TaskCase& c : cases) {
        in.q = c.q;
        in.obstacles = c.obstacles.data();
        in.obstacle_count = static_cast<int>(c.obstacles.size());
        in.task = &c.task;
        cycle.update(in, out);
        refined += out.certificate.evaluations > 1;
      }
    });
    EXPECT_EQ(counts.total(), 0) << set.name;
    EXPECT_GT(refined, 5) << set.name;
  }
}

}  // namespace
}  // namespace pathsafe
