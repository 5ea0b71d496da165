#pragma once
// Robots built in code, so that the tests do not depend on data/ or on the file loader.

#include <cmath>
#include <initializer_list>

#include "pathsafe/robot.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe::test {

constexpr double kPi = 3.14159265358979323846;
constexpr double deg(double degrees) noexcept { return degrees * kPi / 180.0; }

/// The ABB IRB 140 exactly as the paper's Table I prints it:
///   a = [0.07, 0.36, 0, 0, 0, 0] m, d = [0, 0, 0, 0.38, 0, 0.065] m,
///   α = [90, 0, 90, −90, 90, 0] deg, θ_i = q_i, t_b = [377, 351, 296, 232, 267, 245] ms.
/// `tool` adds a TCP offset in the flange frame.
Robot irb140_table1();
Robot irb140_table1_with_tool(const Vector3& tool);

/// A KUKA LBR iiwa 7-joint arm in standard DH (a = 0; d, α and the data-sheet speed limits of
/// data/robots/kuka_iiwa14.json) with the given name and braking times [s] (the data sheet
/// gives none); the speed limits are declared when `speed_limits`.
Robot iiwa_dh(const char* name, const double (&braking_times)[7], bool speed_limits);

/// Joint vector from degrees.
JointVector joints_deg(std::initializer_list<double> values_deg);

/// The paper's Fig. 3 state: q = [20 −20 40 0 0 0] deg, q̇ = [100 20 50 0 10 10] deg/s.
JointVector fig3_q();
JointVector fig3_qdot();

}  // namespace pathsafe::test
