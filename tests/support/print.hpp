#pragma once
// Printing a failing case as a scenario file (data/README.md, with the robot inline) that `pathsafe eval`
// can load and that can be pasted into a regression test. Written here rather than with
// lib/src/io.cpp, so that the tests of the mathematics do not depend on the file formats.

#include <string>

#include "pathsafe/obstacle.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe::test {

/// One robot state as scenario JSON, every number to 17 significant digits.
std::string scenario_json(const Robot& robot, const JointVector& q, const JointVector& qdot,
                          const Obstacle* obstacles, int obstacle_count, double t_react = 0.0,
                          double t_comm = 0.0);

/// "[x, y, z]" to 17 significant digits.
std::string to_json(const Vector3& v);
/// An obstacle as its scenario JSON object.
std::string to_json(const Obstacle& obstacle);

}  // namespace pathsafe::test
