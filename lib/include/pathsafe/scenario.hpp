#pragma once
// One robot state with its obstacles and task: the unit that `pathsafe eval` reads
// (conventions.md, Files) and that every test can print and reload.

#include <optional>
#include <string>
#include <vector>

#include "pathsafe/obstacle.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/task.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe {

struct Scenario {
  Robot robot;
  JointVector q;         ///< [rad]
  JointVector qdot;      ///< nominal joint velocity q̇_nom at δ = 1 [rad/s]
  std::vector<Obstacle> obstacles;
  double t_react = 0.0;  ///< [s]
  double t_comm = 0.0;   ///< [s]
  std::optional<Task> task;
};

}  // namespace pathsafe
