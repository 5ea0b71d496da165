#include "support/scenario_cycle.hpp"

#include <algorithm>

#include "pathsafe/io.hpp"

namespace pathsafe::test {

Scenario regression_scenario(const std::string& name) {
  return load_scenario(std::string(PATHSAFE_SOURCE_DIR) + "/tests/data/regression/" + name);
}

ExactDelta solve_exact_at(const Scenario& scenario) {
  Kinematics kin;
  forward_kinematics(scenario.robot, scenario.q, kin);
  PointVelocities v{};
  point_velocities(kin, scenario.qdot, v);
  const BrakingTimes tb = braking_times(scenario.robot, scenario.t_react, scenario.t_comm);
  return solve_exact(kin, v, tb, scenario.obstacles.data(), static_cast<int>(scenario.obstacles.size()));
}

CycleOptions ScenarioCycle::options(const Scenario& scenario, Formulation f, CapsuleRule rule) {
  CycleOptions o;
  o.formulation = f;
  o.capsule_rule = rule;
  o.t_react = scenario.t_react;
  o.t_comm = scenario.t_comm;
  o.max_obstacles = std::max<int>(1, static_cast<int>(scenario.obstacles.size()));
  return o;
}

ScenarioCycle::ScenarioCycle(const Scenario& scenario, Formulation f, CapsuleRule rule, Solver& solver)
    : cycle_(scenario.robot, options(scenario, f, rule), solver) {
  in_.q = scenario.q;
  in_.qdot_nom = scenario.qdot;
  in_.obstacles = scenario.obstacles.data();
  in_.obstacle_count = static_cast<int>(scenario.obstacles.size());
  in_.task = scenario.task ? &*scenario.task : nullptr;
}

CycleOutput ScenarioCycle::update() {
  CycleOutput out;
  cycle_.update(in_, out);
  return out;
}

}  // namespace pathsafe::test
