// libFuzzer target: the case-study path reader (pathsafe::sim::parse_case_study_path,
// load_case_study_path's parser), as a file in data/case_study/: its robot "../robots/…"
// resolves to data/robots/. Bad input must be one InputError naming a file and a field on one line; a path it
// accepts has finite points, a unit orientation and direction, and a seed of the robot's size.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "pathsafe/sim/case_study_path.hpp"
#include "support/fuzz_input.hpp"
#include "support/input_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = PATHSAFE_SOURCE_DIR "/data/case_study/fuzz.json";
  try {
    const pathsafe::sim::CaseStudyPath cs =
        pathsafe::sim::parse_case_study_path(std::string(reinterpret_cast<const char*>(data), size), path);
    if (!cs.p0.allFinite() || !cs.p1.allFinite() || !(std::abs(cs.orientation.norm() - 1.0) < 1e-9) ||
        !(std::abs(cs.direction.norm() - 1.0) < 1e-9) || cs.q_seed.size() != cs.robot.dof() ||
        !std::isfinite(cs.speed) || !std::isfinite(cs.step)) {
      pathsafe::fuzz::fail("accepted a path with a non-finite or unnormalised value");
    }
  } catch (const pathsafe::InputError& e) {
    pathsafe::fuzz::check_input_error(e);
  }
  return 0;
}
