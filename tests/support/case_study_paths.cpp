#include "pathsafe/config.hpp"

#if PATHSAFE_HAS_CERES

#include "support/case_study_paths.hpp"

#include <cmath>
#include <vector>

#include "pathsafe/sim/case_study_path.hpp"
#include "pathsafe/sim/operator.hpp"
#include "support/process.hpp"

namespace pathsafe::test {

std::string case_study_path_file() { return source_dir() + "/data/case_study/path.json"; }

const sim::JointPath& full_case_study_path() {
  static const sim::JointPath path = sim::make_joint_path(sim::load_case_study_path(case_study_path_file()));
  return path;
}

const sim::JointPath& short_case_study_path() {
  static const sim::JointPath path = [] {
    sim::CaseStudyPath cs = sim::load_case_study_path(case_study_path_file());
    cs.iterations = 1;
    return sim::make_joint_path(cs);
  }();
  return path;
}

pc::SkeletonTrajectory static_operator(const Eigen::Vector2d& pelvis, double reach, const Vector3& target,
                                        double t_end) {
  const sim::CellLayout cell;
  const Eigen::Vector2d to(target.x() - pelvis.x(), target.y() - pelvis.y());
  const double heading = std::atan2(to.y(), to.x());
  const std::vector<sim::OperatorKey> keys = {{-1.0, pelvis, heading, reach, target},
                                              {t_end, pelvis, heading, reach, target}};
  return sim::animate(sim::OperatorParameters{}, cell, keys);
}

}  // namespace pathsafe::test

#endif
