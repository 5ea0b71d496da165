// Downstream use of the installed package: the generated config header, the backend table
// (which must list what config.hpp says was built) and one library call. A one-link planar
// arm (a = 0.5 m) at q = 90° has its flange origin at (0, 0.5, 0).

#include <cmath>
#include <cstdio>

#include <pathsafe/config.hpp>
#include <pathsafe/kinematics.hpp>
#include <pathsafe/robot.hpp>
#include <pathsafe/solvers/registry.hpp>

int main() {
  std::printf("pathsafe %s (glpk %d, ipopt %d, nlopt %d, ceres %d)\n", PATHSAFE_VERSION_STRING,
              PATHSAFE_HAS_GLPK, PATHSAFE_HAS_IPOPT, PATHSAFE_HAS_NLOPT, PATHSAFE_HAS_CERES);

  std::printf("backends:");
  for (const pathsafe::Backend& b : pathsafe::backends()) std::printf(" %.*s", static_cast<int>(b.name.size()), b.name.data());
  std::printf("\n");
  const bool table_matches_config = pathsafe::find_backend("native") != nullptr &&
                                    (pathsafe::find_backend("glpk-simplex") != nullptr) == (PATHSAFE_HAS_GLPK == 1) &&
                                    (pathsafe::find_backend("ipopt") != nullptr) == (PATHSAFE_HAS_IPOPT == 1) &&
                                    (pathsafe::find_backend("nlopt") != nullptr) == (PATHSAFE_HAS_NLOPT == 1);
  if (!table_matches_config) {
    std::printf("the backend table does not match config.hpp\n");
    return 1;
  }

  pathsafe::Robot robot;
  robot.name = "consumer";
  pathsafe::DhJoint joint;
  joint.a = 0.5;
  joint.braking_time = 0.1;
  robot.joints.push_back(joint);

  pathsafe::JointVector q(1);
  q << std::acos(0.0);
  pathsafe::Kinematics kin;
  pathsafe::forward_kinematics(robot, q, kin);

  const pathsafe::Vector3 expected(0.0, 0.5, 0.0);
  const double error = (kin.tcp() - expected).norm();
  std::printf("tcp = (%.6f, %.6f, %.6f), error %.3g m\n", kin.tcp().x(), kin.tcp().y(),
              kin.tcp().z(), error);
  return error < 1e-12 ? 0 : 1;
}
