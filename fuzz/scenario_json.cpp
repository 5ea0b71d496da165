// libFuzzer target: the scenario reader (pathsafe::parse_scenario), inline robots and robot
// paths relative to data/scenarios/ alike. Bad input must be one InputError naming a file and
// a field on one line; a scenario it accepts must print (scenario_to_json) to text that reads
// back to the same state, to the rounding of the degree conversion.

#include <cstddef>
#include <cstdint>
#include <string>

#include "pathsafe/io.hpp"
#include "support/fuzz_input.hpp"
#include "support/input_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string source = PATHSAFE_SOURCE_DIR "/data/scenarios/fuzz.json";
  const std::string text(reinterpret_cast<const char*>(data), size);
  pathsafe::Scenario scenario;
  try {
    scenario = pathsafe::parse_scenario(text, source);
  } catch (const pathsafe::InputError& e) {
    pathsafe::fuzz::check_input_error(e);
    return 0;
  }
  try {
    const pathsafe::Scenario again = pathsafe::parse_scenario(pathsafe::scenario_to_json(scenario), source);
    // Degrees in the file: radians → degrees → radians rounds in the last bits.
    const auto same = [](const pathsafe::JointVector& a, const pathsafe::JointVector& b) {
      return a.size() == b.size() && ((a - b).cwiseAbs().array() <= 1e-12 * a.cwiseAbs().array().max(1.0)).all();
    };
    if (!same(again.q, scenario.q) || !same(again.qdot, scenario.qdot) ||
        again.obstacles.size() != scenario.obstacles.size() || again.robot.dof() != scenario.robot.dof()) {
      pathsafe::fuzz::fail("scenario_to_json does not read back to the same state");
    }
  } catch (const pathsafe::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    pathsafe::fuzz::fail("an accepted scenario, printed, is rejected");
  }
  return 0;
}
