// libFuzzer target: the robot file reader (pathsafe::parse_robot, load_robot's parser). Bad input must come out as
// one InputError naming the file and a field on one line; a robot it accepts must pass
// validate(). Anything else — another exception, a crash, a sanitizer report — is a finding.

#include <cstddef>
#include <cstdint>
#include <string>

#include "pathsafe/cycle.hpp"
#include "pathsafe/io.hpp"
#include "support/fuzz_input.hpp"
#include "support/input_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = PATHSAFE_SOURCE_DIR "/data/robots/fuzz.json";
  try {
    pathsafe::validate(pathsafe::parse_robot(std::string(reinterpret_cast<const char*>(data), size), path));
  } catch (const pathsafe::InputError& e) {
    // A sidecar's URDF (docs/conventions.md, "URDF robots") is another file: its own errors name it.
    const std::string& field = e.field();
    const bool in_urdf = field == "URDF" || field.rfind("joint \"", 0) == 0 || field.rfind("link \"", 0) == 0;
    pathsafe::fuzz::check_input_error(e, in_urdf ? std::string() : path);
  }
  return 0;
}
