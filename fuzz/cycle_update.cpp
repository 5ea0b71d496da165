// libFuzzer target: SafetyCycle::update on fuzzed states — every formulation, both capsule
// rules, closed-form and native, the IRB 140 (6 joints) and the iiwa (7), human motion on or
// off — with values in a plausible range or raw bit patterns (NaN, Inf, huge). The cycle must
// never crash, throw or trip a sanitizer, and its answer must be fail-safe: 0 ≤ δ ≤ 1, δ = 0
// and q̇ = 0 on every status but Optimal, and δ = 0 whenever a value the formulation reads is
// not finite (docs/reliability.md).

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "pathsafe/cycle.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "pathsafe/solvers/native.hpp"
#include "support/fuzz_input.hpp"

namespace {

using namespace pathsafe;

constexpr int kMaxFuzzObstacles = 8;
constexpr std::array<Formulation, 4> kFormulations = {Formulation::Eq11, Formulation::Eq12, Formulation::Eq14,
                                                      Formulation::Exact};

/// One cycle per (robot, formulation, rule, solver, human motion), built once: building is
/// not what is fuzzed, and the per-cycle path must stay allocation- and state-safe across inputs.
struct Cycles {
  ClosedFormSolver closed_form;
  NativeSolver native;
  std::array<Robot, 2> robots;
  std::array<std::unique_ptr<SafetyCycle>, 2 * 4 * 2 * 2 * 2> cycle;

  Cycles() {
    robots[0] = load_robot(PATHSAFE_SOURCE_DIR "/data/robots/abb_irb140.json");
    robots[1] = load_robot(PATHSAFE_SOURCE_DIR "/data/robots/kuka_iiwa14.json");
    for (std::size_t i = 0; i < cycle.size(); ++i) {
      const std::size_t r = i % 2, f = (i / 2) % 4, rule = (i / 8) % 2, s = (i / 16) % 2, h = (i / 32) % 2;
      CycleOptions options;
      options.formulation = kFormulations[f];
      options.capsule_rule = rule == 0 ? CapsuleRule::Nearest : CapsuleRule::Sound;
      options.t_react = 0.05;
      options.max_obstacles = kMaxFuzzObstacles;
      if (h == 1) options.human_motion.model = HumanMotion::Measured;
      Solver* solver = &native;
      if (s == 0 && closed_form.supports(options.formulation, options.capsule_rule)) solver = &closed_form;
      cycle[i] = std::make_unique<SafetyCycle>(robots[r], options, *solver);
    }
  }
};

bool finite(const Vector3& v) { return v.allFinite(); }

Vector3 vector3(fuzz::FuzzInput& in, double lo, double hi) {
  const double x = in.number(lo, hi), y = in.number(lo, hi), z = in.number(lo, hi);
  return Vector3(x, y, z);
}

/// Fills the input from the bytes; returns whether every value the formulation reads is finite
/// (and every radius, age and lag non-negative).
bool decode(fuzz::FuzzInput& in, int dof, bool task_based, CycleInput& input, std::array<Obstacle, kMaxFuzzObstacles>& obstacles,
            Task& task) {
  bool clean = true;
  input.q.resize(dof);
  input.qdot_nom.resize(dof);
  for (int i = 0; i < dof; ++i) input.q[i] = in.number(-3.2, 3.2);
  for (int i = 0; i < dof; ++i) input.qdot_nom[i] = in.number(-3.0, 3.0);
  clean = clean && input.q.allFinite() && (task_based || input.qdot_nom.allFinite());
  input.obstacle_count = in.integer(0, kMaxFuzzObstacles);
  for (int o = 0; o < input.obstacle_count; ++o) {
    Obstacle& ob = obstacles[static_cast<std::size_t>(o)];
    const bool capsule = (in.byte() & 1) != 0;
    const Vector3 a = vector3(in, -1.5, 1.5), v = vector3(in, -2.0, 2.0);
    const bool moving = (in.byte() & 1) != 0;
    if (capsule) {
      const Vector3 b = vector3(in, -1.5, 1.5), vb = vector3(in, -2.0, 2.0);
      const double radius = in.number(0.0, 0.3);
      ob = moving ? Obstacle::capsule(a, b, radius, v, vb) : Obstacle::capsule(a, b, radius);
      clean = clean && finite(b) && std::isfinite(radius) && radius >= 0.0 && (!moving || finite(vb));
    } else {
      ob = moving ? Obstacle::point(a, v) : Obstacle::point(a);
    }
    clean = clean && finite(a) && (!moving || finite(v));
  }
  input.obstacles = obstacles.data();
  input.obstacle_age = in.number(0.0, 0.3);
  input.velocity_lag = in.number(0.0, 0.1);
  clean = clean && std::isfinite(input.obstacle_age) && input.obstacle_age >= 0.0 && std::isfinite(input.velocity_lag) &&
          input.velocity_lag >= 0.0;

  task.space = (in.byte() & 1) != 0 ? TaskSpace::Position : TaskSpace::Pose;
  task.xdot.resize(task.size());
  task.K.resize(task.size());
  for (int i = 0; i < task.size(); ++i) task.xdot[i] = in.number(-1.0, 1.0);
  for (int i = 0; i < task.size(); ++i) task.K[i] = in.number(0.0, 10.0);
  task.x_des.reset();
  if ((in.byte() & 1) != 0) task.x_des = DesiredPose{vector3(in, -1.0, 1.0), Eigen::Quaterniond::Identity()};
  input.task = &task;
  if (task_based) clean = clean && task.xdot.allFinite() && task.K.allFinite() && (!task.x_des || finite(task.x_des->position));
  return clean;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Cycles cycles;
  fuzz::FuzzInput in(data, size);
  SafetyCycle& cycle = *cycles.cycle[static_cast<std::size_t>(in.integer(0, static_cast<int>(cycles.cycle.size()) - 1))];
  const bool task_based = needs_task(cycle.options().formulation);

  CycleInput input;
  std::array<Obstacle, kMaxFuzzObstacles> obstacles;
  Task task;
  const bool clean = decode(in, cycle.robot().dof(), task_based, input, obstacles, task);

  CycleOutput out;
  cycle.update(input, out);
  if (!std::isfinite(out.delta) || out.delta < 0.0 || out.delta > 1.0) fuzz::fail("δ outside [0, 1]");
  if (out.status != Status::Optimal && (out.delta != 0.0 || !out.qdot.isZero(0.0))) fuzz::fail("a stop with δ > 0 or q̇ ≠ 0");
  if (!clean && out.delta > 0.0) fuzz::fail("δ > 0 on a non-finite input");
  if (!out.qdot.allFinite()) fuzz::fail("a non-finite q̇");
  return 0;
}
