// No heap allocation on the per-cycle path (SafetyCycle::update, every backend's solve, with link
// radii too; PcStep in pc_step_test.cpp).
//
// Counted with the project's one allocation counter, support/allocation/counter.hpp (linked
// into this program as the OBJECT library pathsafe_allocation_counter): every global operator
// new / delete and, on glibc without a sanitizer, malloc / calloc / realloc too, because Eigen
// allocates through std::malloc, not operator new. The first tests check the counter itself,
// so that a counter that always said 0 could not make the cycle tests pass.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <new>
#include <random>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "allocation/counter.hpp"
#include "pathsafe/constraints.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/human_motion.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "pathsafe/solvers/native.hpp"
#include "pathsafe/task.hpp"
#include "support/print.hpp"
#include "support/process.hpp"
#include "support/randomizer.hpp"
#include "support/robots.hpp"
#include "support/urdf_writer.hpp"

namespace pathsafe {
namespace {

// --- the counter itself -----------------------------------------------------------------

TEST(Allocation, CounterSeesAllocations) {
  const allocation::Counts one = allocation::count([] {
    // volatile: otherwise the compiler may elide a new / delete pair ([expr.new]), and does
    // since the replacement lives in another translation unit.
    int* volatile p = new int(7);
    delete p;
  });
  EXPECT_EQ(one.news, 1) << "operator new was not counted: the allocation tests would pass vacuously";
  EXPECT_EQ(one.deletes, 1);
  EXPECT_EQ(one.mallocs, 0) << "one new counted twice (operator new and its malloc)";

  const allocation::Counts vector = allocation::count([] {
    std::vector<int> v(100, 1);
    v.push_back(2);  // grows: a second allocation, the first one freed
  });
  EXPECT_GE(vector.news, 2);
  EXPECT_GE(vector.deletes, 2);

  const allocation::Counts aligned = allocation::count([] {
    struct alignas(64) Wide {
      double x[8];
    };
    Wide* volatile w = new Wide[3];
    delete[] w;
    int* volatile n = new (std::nothrow) int(3);
    delete n;
  });
  EXPECT_EQ(aligned.news, 2);
  EXPECT_EQ(aligned.deletes, 2);

  if (allocation::counts_malloc()) {
    const allocation::Counts eigen = allocation::count([] {
      Eigen::MatrixXd big = Eigen::MatrixXd::Random(20, 20);
      EXPECT_GT(big.norm(), 0.0);
    });
    EXPECT_GE(eigen.mallocs, 1) << "Eigen's std::malloc was not counted";
  } else {
    std::printf("[ info ] malloc hook off (sanitizer or PATHSAFE_ALLOCATION_NO_MALLOC_HOOK): Eigen's std::malloc not counted\n");
  }

  const allocation::Counts none = allocation::count([] {
    JointVector q = JointVector::Zero(6);  // fixed maximum size: no heap
    q[2] = 1.0;
    EXPECT_EQ(q.sum(), 1.0);
  });
  EXPECT_EQ(none.total(), 0);
}

TEST(Allocation, CounterNestsAndCountsOnlyItsThread) {
  const allocation::ScopedCounter outer;
  const allocation::Counts inner = allocation::count([] {
    int* volatile p = new int(1);
    delete p;
  });
  allocation::Counts other;
  std::thread worker([&other] {
    other = allocation::count([] {
      for (int k = 0; k < 10; ++k) {
        int* volatile p = new int(k);
        delete p;
      }
    });
  });
  worker.join();
  const allocation::Counts mine = outer.counts();
  EXPECT_EQ(inner.news, 1);
  EXPECT_EQ(other.news, 10);
  EXPECT_GE(mine.news, inner.news);  // the inner region is part of the outer one
  EXPECT_LT(mine.news, 10) << "another thread's allocations were counted here";
}

TEST(Allocation, ConstructingTheCycleAllocates) {
  // Also a control: the workspace is sized in the constructor, and the counter sees it.
  ClosedFormSolver solver;
  CycleOptions options;
  const allocation::Counts c = allocation::count([&] {
    SafetyCycle cycle(test::irb140_table1(), options, solver);
    EXPECT_GT(cycle.rows().capacity(), 0);
  });
  EXPECT_GT(c.allocations(), 0);
}

// --- the cycle ----------------------------------------------------------------------------

// The case-study scene: 15 skeleton capsules and 3 points around the arm, all moving every
// cycle. Fixed (independent of PATHSAFE_TEST_SEED), so that every run sweeps the same
// branches: the whole scene moves along one direction from inside the arm (contact, δ = 0)
// to 1.9 m away (δ = 1) and back, once every 100 cycles.
struct Scene {
  std::vector<Obstacle> obstacles;
  std::vector<Vector3> base;
};

Scene make_scene() {
  std::mt19937_64 engine(2013);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), radius(0.03, 0.12), s(0.0, 1.0);
  const auto vec = [&](double scale) {  // one draw per statement: a fixed order on every compiler
    const double x = unit(engine);
    const double y = unit(engine);
    const double z = unit(engine);
    return Vector3(scale * x, scale * y, scale * z);
  };
  Kinematics kin;
  forward_kinematics(test::irb140_table1(), test::joints_deg({20, -20, 40, 10, 30, 0}), kin);
  const auto on_arm = [&] {
    const int link = 1 + static_cast<int>(s(engine) * 5.999);
    const double t = s(engine);
    const Vector3 p = kin.point[link - 1] + t * (kin.point[link] - kin.point[link - 1]);
    return p;
  };
  Scene scene;
  for (int k = 0; k < 15; ++k) {
    const Vector3 a = on_arm() + vec(0.1);
    scene.obstacles.push_back(Obstacle::capsule(a, a + vec(0.25), radius(engine)));
  }
  for (int k = 0; k < 3; ++k) scene.obstacles.push_back(Obstacle::point(on_arm() + vec(0.1)));
  for (const Obstacle& o : scene.obstacles) scene.base.push_back(o.c0);
  return scene;
}

void move(Scene& scene, int step) {
  const double phase = 0.9 + 1.0 * std::sin(2.0 * test::kPi * step / 100.0);  // [−0.1, 1.9] m
  const Vector3 away = Vector3(0.6, 0.6, 0.5).normalized();
  for (size_t k = 0; k < scene.obstacles.size(); ++k) {
    Obstacle& o = scene.obstacles[k];
    const Vector3 axis = o.c1 - o.c0;
    o.c0 = scene.base[k] + phase * away;
    o.c1 = o.is_point() ? o.c0 : Vector3(o.c0 + axis);
    // A tenth of the scene's own speed (≤ 1.6 m/s), so that the measured model both sweeps and
    // falls back to the worst-case sphere.
    o.v0 = o.v1 = (0.1 * 2.0 * test::kPi / 100.0 * std::cos(2.0 * test::kPi * step / 100.0) / 0.004) * away;
    o.has_velocity = true;
  }
}

struct CycleCase {
  const char* solver;
  Formulation formulation;
  CapsuleRule rule;
  TaskSpace space = TaskSpace::Pose;  ///< position: eq. 11 keeps n − m = 3 free directions
  HumanMotion motion = HumanMotion::None;  ///< with growth: one grown list per link, every cycle
  double link_radius = 0.0;                ///< > 0: every link a capsule, one grown list per link
  bool urdf = false;  ///< the same robot in the URDF form (JointChain kinematics)
};

std::string case_name(const CycleCase& c) {
  return std::string(c.solver) + " " + std::string(to_string(c.formulation)) +
         (c.rule == CapsuleRule::Sound ? " sound" : " nearest") +
         (c.space == TaskSpace::Position ? " position" : "") +
         (c.motion != HumanMotion::None ? " " + std::string(to_string(c.motion)) : "") +
         (c.link_radius > 0.0 ? " link radius" : "") + (c.urdf ? " urdf" : "");
}

// Table I with a 0.1 m tool, as a DH robot or written as a URDF and read back.
Robot cycle_robot(bool urdf) {
  Robot robot = test::irb140_table1_with_tool(Vector3(0, 0, 0.1));
  if (!urdf) return robot;
  const std::filesystem::path dir = test::scratch_dir("allocation_test");
  std::ofstream(dir / "irb140.urdf") << test::urdf_of(robot);
  std::ofstream(dir / "irb140.json") << test::sidecar_of(robot, "irb140.urdf");
  return load_robot((dir / "irb140.json").string());
}

// `steps` updates (1000 by default) with changing q, q̇_nom (or task) and obstacles after a
// warm-up: no operator new, no delete, no malloc. The scene also has to exercise the
// cycle's branches: full speed, scaled, and stops (contact, and no obstacles every 100th).
void expect_no_allocation_in_cycle(Solver& solver, const CycleCase& cc, int steps = 1000) {
  Scene scene = make_scene();
  CycleOptions options;
  options.formulation = cc.formulation;
  options.capsule_rule = cc.rule;
  options.t_comm = 0.1;
  options.human_motion.model = cc.motion;
  // Wrist bent (q5 = 30°): J is regular, so eq12 is solvable.
  Robot robot = cycle_robot(cc.urdf);
  if (cc.link_radius > 0.0) robot.link_radius.assign(static_cast<size_t>(robot.link_count()), cc.link_radius);
  SafetyCycle cycle(robot, options, solver);
  const JointVector q0 = test::joints_deg({20, -20, 40, 10, 30, 0}), qdot0 = test::fig3_qdot();
  CycleInput in;
  in.q = q0;
  in.qdot_nom = qdot0;
  in.obstacles = scene.obstacles.data();
  in.obstacle_count = static_cast<int>(scene.obstacles.size());
  Kinematics kin;
  TaskJacobian J;
  Task task;
  task.space = cc.space;
  task.K = TaskVector::Constant(task.size(), 5.0);
  DesiredPose x_des;
  task.x_des = x_des;  // engaged once, here; updated in place below
  in.task = &task;
  const auto set_task = [&] {  // x' = J q̇_nom at the current q, desired pose 1 cm off
    forward_kinematics(cycle.robot(), in.q, kin);
    task_jacobian(kin, false, J);
    task.xdot = (J * in.qdot_nom).head(task.size());
    task.x_des->position = kin.tcp() + Vector3(0.01, 0, 0);
    task.x_des->orientation = Eigen::Quaterniond(kin.tcp_rotation);
  };
  CycleOutput out;
  for (int k = 0; k < 5; ++k) {  // warm-up
    set_task();
    cycle.update(in, out);
  }
  int stops = 0, scaled = 0, full = 0;
  long rows_read = 0;
  const allocation::Counts c = allocation::count([&] {
    for (int step = 0; step < steps; ++step) {
      for (int j = 0; j < 6; ++j) {
        in.q[j] = q0[j] + 0.2 * std::sin(0.003 * step + j);
        in.qdot_nom[j] = qdot0[j] * std::cos(0.002 * step * (j + 1)) + 0.05;
      }
      set_task();
      move(scene, step);
      in.obstacle_age = 0.001 * (step % 33);
      in.obstacle_count = step % 100 == 50 ? 0 : static_cast<int>(scene.obstacles.size());
      cycle.update(in, out);
      if (step % 7 == 0) rows_read += cycle.rows().size();  // rows on request (eq14) allocate nothing either
      if (out.status != Status::Optimal || out.delta == 0.0) {
        ++stops;
      } else if (out.delta < 1.0) {
        ++scaled;
      } else {
        ++full;
      }
    }
  });
  EXPECT_EQ(c.news, 0) << case_name(cc);
  EXPECT_EQ(c.deletes, 0) << case_name(cc);
  EXPECT_EQ(c.mallocs, 0) << case_name(cc);
  EXPECT_GT(stops, 0) << case_name(cc);
  EXPECT_GT(scaled, 0) << case_name(cc);
  EXPECT_GT(full, 0) << case_name(cc);
  if (cc.formulation != Formulation::Exact) {
    EXPECT_GT(rows_read, 0) << case_name(cc);
  }
}

TEST(Allocation, ClosedFormCycleUpdateAllocatesNothing) {
  for (Formulation f : {Formulation::Eq14, Formulation::Eq12}) {
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      ClosedFormSolver solver;
      expect_no_allocation_in_cycle(solver, {"closed-form", f, rule});
    }
  }
}

TEST(Allocation, NativeCycleUpdateAllocatesNothing) {
  // Native is built for the control cycle: no heap allocation per cycle.
  for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact}) {
    for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
      NativeSolver solver;
      if (!solver.supports(f, rule)) continue;
      const auto start = std::chrono::steady_clock::now();
      // The other formulations cost more per cycle (exact: a 1-D search per link and
      // obstacle); fewer cycles still sweep the scene through every branch.
      const int steps = f == Formulation::Eq14 ? 1000 : f == Formulation::Exact ? 100 : 400;
      expect_no_allocation_in_cycle(solver, {"native", f, rule}, steps);
      if (f == Formulation::Eq11) {  // the redundant case: a 4-variable LP after the reduction
        NativeSolver redundant;
        expect_no_allocation_in_cycle(redundant, {"native", f, rule, TaskSpace::Position}, steps);
      }
      std::printf("[ info ] native %s %s: %.0f ms\n", std::string(to_string(f)).c_str(),
                  rule == CapsuleRule::Sound ? "sound" : "nearest",
                  std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    }
  }
}

TEST(Allocation, HumanMotionCycleUpdateAllocatesNothing) {
  for (HumanMotion motion : {HumanMotion::WorstCase, HumanMotion::Measured}) {
    ClosedFormSolver closed_form;
    expect_no_allocation_in_cycle(closed_form, {"closed-form", Formulation::Eq14, CapsuleRule::Sound,
                                                TaskSpace::Pose, motion});
    for (Formulation f : {Formulation::Eq11, Formulation::Exact}) {
      NativeSolver native;
      expect_no_allocation_in_cycle(native, {"native", f, CapsuleRule::Sound, TaskSpace::Position, motion}, 200);
    }
  }
}

TEST(Allocation, UrdfRobotCycleUpdateAllocatesNothing) {
  ClosedFormSolver closed_form;
  expect_no_allocation_in_cycle(closed_form, {"closed-form", Formulation::Eq14, CapsuleRule::Sound, TaskSpace::Pose,
                                              HumanMotion::None, 0.0, true});
  for (Formulation f : {Formulation::Eq11, Formulation::Exact}) {
    NativeSolver native;
    expect_no_allocation_in_cycle(native, {"native", f, CapsuleRule::Nearest, TaskSpace::Pose, HumanMotion::None, 0.0, true},
                                  200);
  }
}

TEST(Allocation, LinkRadiusCycleUpdateAllocatesNothing) {
  const double r = 0.04;  // [m]
  for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
    ClosedFormSolver closed_form;
    expect_no_allocation_in_cycle(closed_form, {"closed-form", Formulation::Eq14, rule, TaskSpace::Pose,
                                                HumanMotion::None, r});
  }
  for (Formulation f : {Formulation::Eq11, Formulation::Exact}) {
    NativeSolver native;
    expect_no_allocation_in_cycle(native, {"native", f, CapsuleRule::Sound, TaskSpace::Position, HumanMotion::None, r},
                                  200);
  }
  ClosedFormSolver closed_form;
  expect_no_allocation_in_cycle(closed_form, {"closed-form", Formulation::Eq14, CapsuleRule::Sound, TaskSpace::Pose,
                                              HumanMotion::Measured, r});
}

TEST(Allocation, AssembleRowsAndExactCriterionAllocateNothing) {
  Scene scene = make_scene();
  const Robot robot = test::irb140_table1();
  const BrakingTimes tb = braking_times(robot, 0.0, 0.1);
  const int m = static_cast<int>(scene.obstacles.size());
  ConstraintSet rows(rows_needed(robot.link_count(), m, CapsuleRule::Sound));
  Kinematics kin;
  PointVelocities v;
  JointVector q = test::fig3_q();
  const JointVector qdot = test::fig3_qdot();
  double sink = 0.0;
  const allocation::Counts c = allocation::count([&] {
    for (int step = 0; step < 200; ++step) {
      q[0] = 0.3 + 0.001 * step;
      move(scene, step);
      forward_kinematics(robot, q, kin);
      point_velocities(kin, qdot, v);
      for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
        assemble_rows(kin, tb, scene.obstacles.data(), m, rule, rows);
        sink += rows.size();
      }
      sink += exact_criterion_margin(kin, v, tb, scene.obstacles.data(), m).margin;
    }
  });
  EXPECT_EQ(c.total(), 0);
  EXPECT_FALSE(rows.overflowed());
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace pathsafe
