// libFuzzer target: the skeleton trajectory CSV reader (pathsafe::pc::parse_skeleton_csv,
// load_skeleton_csv's parser). Bad
// input must be one InputError naming the file and a line on one line; a trajectory it
// accepts has finite coordinates and strictly increasing times.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "pathsafe/pc/skeleton.hpp"
#include "support/fuzz_input.hpp"
#include "support/input_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = PATHSAFE_SOURCE_DIR "/tests/data/skeleton/fuzz.csv";
  try {
    const pathsafe::pc::SkeletonTrajectory trajectory =
        pathsafe::pc::parse_skeleton_csv(std::string(reinterpret_cast<const char*>(data), size), path);
    double previous = -INFINITY;
    for (const pathsafe::pc::SkeletonFrame& frame : trajectory.frames()) {
      if (!std::isfinite(frame.t) || !(frame.t > previous)) pathsafe::fuzz::fail("accepted a non-increasing time");
      for (const pathsafe::Vector3& p : frame.joint) {
        if (!p.allFinite()) pathsafe::fuzz::fail("accepted a non-finite coordinate");
      }
      previous = frame.t;
    }
  } catch (const pathsafe::InputError& e) {
    pathsafe::fuzz::check_input_error(e, path);
  }
  return 0;
}
