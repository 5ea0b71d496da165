// libFuzzer target: the controller link's framing and SPEED parser (bridge::LineFramer,
// parse_speed). The bytes are fed whole and again in pieces whose sizes the first bytes choose:
// both must give the same lines, none longer than the limit; a line parse_speed accepts has
// p ∈ [0, 100] and formats to a line that parses back to the same message.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pathsafe/bridge/protocol.hpp"
#include "support/fuzz_input.hpp"

namespace {

using namespace pathsafe;
using namespace pathsafe::bridge;

struct Framed {
  std::vector<std::string> lines;
  int oversized = 0;
};

void check_line(std::string_view line) {
  if (line.size() + 1 > kMaxSpeedLine) fuzz::fail("a line longer than the limit was framed");
  SpeedMessage m;
  if (parse_speed(line, m) != Rejection::None) return;
  if (m.percent < 0 || m.percent > 100) fuzz::fail("accepted p outside [0, 100]");
  char out[kMaxSpeedLine];
  const std::size_t n = format_speed(m, out);
  SpeedMessage back;
  if (n == 0 || n > kMaxSpeedLine || out[n - 1] != '\n' ||
      parse_speed(std::string_view(out, n - 1), back) != Rejection::None || back.percent != m.percent || back.seq != m.seq) {
    fuzz::fail("a formatted SPEED line does not parse back");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const std::size_t split_seed = data[0] | (static_cast<std::size_t>(data[1]) << 8);
  const char* bytes = reinterpret_cast<const char*>(data + 2);
  const std::size_t n = size - 2;

  Framed whole, pieces;
  LineFramer framer;
  framer.feed(bytes, n, [&](std::string_view line) { whole.lines.emplace_back(line); }, [&] { ++whole.oversized; });
  framer.reset();
  for (std::size_t at = 0, k = 0; at < n; ++k) {
    const std::size_t chunk = std::min(n - at, 1 + ((split_seed >> (k % 16)) + k * 7) % 23);
    framer.feed(bytes + at, chunk, [&](std::string_view line) { pieces.lines.emplace_back(line); }, [&] { ++pieces.oversized; });
    at += chunk;
  }
  if (whole.lines != pieces.lines || whole.oversized != pieces.oversized) fuzz::fail("framing depends on how the bytes arrive");
  for (const std::string& line : whole.lines) check_line(line);
  return 0;
}
