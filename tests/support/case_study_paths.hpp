#pragma once
// The case study's joint paths and a static operator, shared by the tests of the simulation
// and of the bridge. Each path is solved (inverse kinematics) once per test process.

#include <string>

#include <Eigen/Core>

#include "pathsafe/pc/skeleton.hpp"
#include "pathsafe/sim/joint_path.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe::test {

/// data/case_study/path.json.
std::string case_study_path_file();
/// The whole listing (47.8 s).
const sim::JointPath& full_case_study_path();
/// Its first iteration only (2.8 s).
const sim::JointPath& short_case_study_path();
/// An operator of the case-study cell holding one pose from t = −1 s (before the PC's pre-roll)
/// to t_end: pelvis on the floor [m], reaching `reach` (0–1) toward `target`.
pc::SkeletonTrajectory static_operator(const Eigen::Vector2d& pelvis, double reach, const Vector3& target,
                                        double t_end);

}  // namespace pathsafe::test
