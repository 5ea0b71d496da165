#include "support/states.hpp"

#include "support/print.hpp"
#include "support/robots.hpp"

namespace pathsafe::test {

std::string RandomState::describe(const Randomizer& rnd) const {
  return rnd.context() + "\n" +
         scenario_json(robot, q, qdot, obstacles.data(), static_cast<int>(obstacles.size()), t_react, t_comm);
}

CycleInput RandomState::cycle_input() const {
  CycleInput in;
  in.q = q;
  in.qdot_nom = qdot;
  in.obstacles = obstacles.data();
  in.obstacle_count = static_cast<int>(obstacles.size());
  return in;
}

PointVelocities RandomState::point_velocities() const {
  PointVelocities v{};
  pathsafe::point_velocities(kin, qdot, v);
  return v;
}

ConstraintSet assembled_rows(const RandomState& st, const BrakingTimes& tb, CapsuleRule rule) {
  const int m = static_cast<int>(st.obstacles.size());
  ConstraintSet rows(rows_needed(st.kin.link_count(), m, rule));
  assemble_rows(st.kin, tb, st.obstacles.data(), m, rule, rows);
  return rows;
}

StateOptions alternating_robots(int c, bool random_delays) {
  StateOptions options;
  options.irb140 = c % 2 == 0;
  options.random_delays = random_delays;
  return options;
}

RandomState random_state(Randomizer& rnd, const StateOptions& options) {
  RandomState st;
  st.robot = options.irb140 ? irb140_table1() : rnd.robot(options.min_dof, options.max_dof, options.tool_probability);
  if (options.irb140 && rnd.chance(options.tool_probability)) st.robot.tool = rnd.vector(-0.15, 0.15);
  const int n = st.robot.dof();
  st.q = rnd.joint_vector(n, -kPi, kPi);
  st.qdot = rnd.joint_vector(n, -options.qdot_max, options.qdot_max);
  if (options.random_delays) {
    st.t_react = rnd.uniform(0.0, 0.1);
    st.t_comm = rnd.uniform(0.0, 0.1);
  }
  forward_kinematics(st.robot, st.q, st.kin);
  const int count = rnd.integer(options.min_obstacles, options.max_obstacles);
  for (int attempts = 0; static_cast<int>(st.obstacles.size()) < count && attempts < 100 * (count + 1); ++attempts) {
    const Obstacle o = rnd.obstacle_near(st.kin, options.capsule_probability, options.min_gap, options.max_gap);
    if (chain_clearance(st.kin, o) >= options.min_clearance) st.obstacles.push_back(o);
  }
  return st;
}

}  // namespace pathsafe::test
