#pragma once
// data/case_study/path.json: the robot, p0, p1, the tool orientation and the RAPID
// parameters of the section IV-A motion task (why these values: data/case_study/README.md).
//
//   { "robot": "../robots/abb_irb140.json",       // relative to this file
//     "p0": [x, y, z], "p1": [x, y, z],            // [m], base frame
//     "quaternion_wxyz": [w, x, y, z],             // constant tool orientation, normalised on load
//     "speed": 0.3, "acceleration": 1.0,           // [m/s], [m/s²]
//     "iterations": 16, "step": 0.010,             // FOR j FROM 0 TO 15, Offs step [m]
//     "direction": [-1, 0, 0],                     // Offs(p, −10·off, 0, 0): along −x
//     "repetitions": 1,                            // optional: passes of the WHILE loop
//     "q_seed_deg": [...],                         // IK start at p0: picks the arm configuration
//     "grid_step": 0.004,                          // optional [s]
//     "sigma_min_threshold": 0.02 }                // optional
//
// Errors are pathsafe::InputError naming the file and the field; documentary keys
// (`source`, `notes`, `assumptions`, `description`, `_…`) are ignored, any other unknown
// key is an error.

#include <string>

#include <Eigen/Geometry>

#include "pathsafe/robot.hpp"
#include "pathsafe/sim/cartesian_path.hpp"
#include "pathsafe/sim/joint_path.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe::sim {

struct CaseStudyPath {
  std::string file;        ///< the path.json it was read from
  std::string robot_file;  ///< the robot file, resolved against `file`
  Robot robot;
  Vector3 p0 = Vector3::Zero();  ///< [m]
  Vector3 p1 = Vector3::Zero();  ///< [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< unit
  double speed = kRapidSpeed;                 ///< [m/s]
  double acceleration = kDefaultAcceleration; ///< [m/s²]
  int iterations = kRapidIterations;
  double step = kRapidStep;                   ///< [m]
  Vector3 direction = -Vector3::UnitX();      ///< unit
  int repetitions = 1;
  JointVector q_seed;                         ///< [rad]
  JointPathOptions joint_path;                ///< grid_step and sigma_min_threshold from the file
};

/// Reads and validates a case-study path file; a non-empty `robot_file` replaces the file's
/// robot (its Cartesian targets are then solved for that robot). Throws pathsafe::InputError.
CaseStudyPath load_case_study_path(const std::string& file, const std::string& robot_file = "");
/// The same for JSON text; `file` names it in messages and anchors the robot path.
CaseStudyPath parse_case_study_path(const std::string& text, const std::string& file,
                                    const std::string& robot_file = "");

/// rapid_zigzag_path() with the file's values.
CartesianPath make_cartesian_path(const CaseStudyPath& cs);

/// The IK-solved joint path of the file's Cartesian path (throws std::runtime_error when a
/// sample fails a check, see JointPath).
JointPath make_joint_path(const CaseStudyPath& cs);

}  // namespace pathsafe::sim
