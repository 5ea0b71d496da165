#pragma once
// The bridge's wire formats (docs/bridge.md): what the external PC of Figs. 5–6 sends to the
// robot controller and what it accepts from the joint-state and skeleton feeds.
//
//   PC → controller, TCP stream, one ASCII line per message:
//     SPEED <p> <seq>\n           p = ⌊100 δ⌋ ∈ [0, 100] (RAPID `SpeedRefresh p`), seq ∈ [0, 2³²)
//   joint state → PC, one UDP datagram per message (ASCII, an optional final "\n" or "\r\n"):
//     JOINTS <seq> <n> q_1 … q_n q̇_1 … q̇_n [T τ]  [rad], programmed q̇_nom at δ = 1 [rad/s],
//                                                 optionally the path time τ ≥ 0 [s] (look-ahead)
//   skeleton → PC, one UDP datagram per tracker frame:
//     SKELETON <seq> <m> x y z ×15 ×m            m persons (0: the tracker sees nobody),
//                                                 OpenNI joint order (skeleton.hpp) [m], base frame
// Tokens are separated by spaces or tabs; numbers are C locale decimals (no '+', no hex).
// Every message is length-checked before it is parsed; anything else — a wrong keyword or
// count, a non-finite or out-of-range value, a control byte, an over-long line or datagram —
// is rejected with a reason and never reaches the cycle.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include "pathsafe/robot.hpp"
#include "pathsafe/pc/skeleton.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe::bridge {

/// Longest SPEED line accepted, '\n' included (a real one is at most 22 bytes; RAPID strings
/// hold 80 characters).
inline constexpr std::size_t kMaxSpeedLine = 64;
/// Largest joint-state datagram [bytes]: 48 joints × 2 values × 25 characters fit.
inline constexpr std::size_t kMaxJointDatagram = 2600;
/// Largest skeleton datagram [bytes]: kMaxPersons × 45 coordinates × 25 characters fit.
inline constexpr std::size_t kMaxSkeletonDatagram = 4600;
/// Persons per skeleton frame (4 × 15 capsules of the default body within 64 obstacles).
inline constexpr int kMaxPersons = 4;

/// Why an input was dropped. Stable names (to_string) appear in the log.
enum class Rejection : int {
  None = 0,
  Malformed,   ///< wrong keyword, token count, number syntax, control byte
  Oversized,   ///< longer than the format's maximum
  OutOfRange,  ///< non-finite, outside the robot's joint limits or the workspace
  WrongSize,   ///< joint count ≠ the robot's, person count > kMaxPersons
  Reordered,   ///< sequence number not after the last accepted one (late or duplicate datagram)
};
const char* to_string(Rejection r) noexcept;

// --- PC → controller ------------------------------------------------------------------

struct SpeedMessage {
  int percent = 0;          ///< SpeedRefresh p ∈ [0, 100]
  std::uint32_t seq = 0;
};

/// Writes "SPEED <p> <seq>\n" into `out` (room for kMaxSpeedLine); returns its length.
std::size_t format_speed(const SpeedMessage& m, char* out) noexcept;
/// Parses one line (without its '\n'; a final '\r' is allowed). Malformed or p ∉ [0, 100]
/// gives a rejection and leaves `out` unchanged.
Rejection parse_speed(std::string_view line, SpeedMessage& out) noexcept;

/// Splits a TCP byte stream into lines however the bytes arrive (partial reads, several
/// lines per read). A line longer than `max_line` is discarded up to its '\n' and reported
/// once as oversized. Sized once; `feed` does not allocate.
class LineFramer {
 public:
  explicit LineFramer(std::size_t max_line = kMaxSpeedLine);

  /// Calls on_line(std::string_view) for each complete line (without '\n') and
  /// on_oversized() for each discarded one.
  template <class OnLine, class OnOversized>
  void feed(const char* data, std::size_t n, OnLine&& on_line, OnOversized&& on_oversized) {
    for (std::size_t i = 0; i < n; ++i) {
      const char c = data[i];
      if (c == '\n') {
        if (discarding_) {
          on_oversized();
        } else {
          on_line(std::string_view(buffer_.data(), size_));
        }
        size_ = 0;
        discarding_ = false;
      } else if (!discarding_) {
        if (size_ + 1 >= max_line_) {  // the '\n' would not fit either
          discarding_ = true;
          size_ = 0;
        } else {
          buffer_[size_++] = c;
        }
      }
    }
  }
  /// Drops a partial line (a new connection starts clean).
  void reset() noexcept { size_ = 0; discarding_ = false; }

 private:
  std::string buffer_;
  std::size_t max_line_;
  std::size_t size_ = 0;
  bool discarding_ = false;
};

// --- joint state → PC -----------------------------------------------------------------

/// What a joint-state message may contain: the robot's declared limits (plus kLimitMargin),
/// else generic bounds that only a garbled message exceeds.
struct JointRange {
  JointVector q_min, q_max;   ///< [rad]
  JointVector qdot_max;       ///< |q̇_nom| bound [rad/s]
};
/// Added to declared limits: degrees written with a few decimals round past a limit by less.
inline constexpr double kLimitMargin = 1e-3;           // [rad], [rad/s]
/// Without a declared limit: two turns, and a speed no arm joint reaches.
inline constexpr double kDefaultJointAngleBound = 4.0 * 3.14159265358979323846;  // [rad]
inline constexpr double kDefaultJointSpeedBound = 50.0;                          // [rad/s]
JointRange joint_range(const Robot& robot);

struct JointState {
  std::uint64_t seq = 0;
  JointVector q;           ///< [rad]
  JointVector qdot_nom;    ///< [rad/s]
  double tau = std::numeric_limits<double>::quiet_NaN();  ///< path time [s]; NaN: not sent
};

/// Parses one datagram; on success fills `out` (no allocation). `size` is the datagram's
/// true length (it may exceed text.size() when the receive buffer truncated it).
Rejection parse_joint_state(std::string_view text, std::size_t size, const JointRange& range, JointState& out) noexcept;
/// The datagram for `state` (for clients: the simulated controller, tests).
std::string format_joint_state(const JointState& state);

// --- skeleton → PC --------------------------------------------------------------------

struct SkeletonMessage {
  std::uint64_t seq = 0;
  int persons = 0;
  std::array<pc::SkeletonFrame, kMaxPersons> person{};
};

/// Parses one datagram; every coordinate must be finite with |x|, |y|, |z| ≤ workspace_radius.
Rejection parse_skeleton(std::string_view text, std::size_t size, double workspace_radius,
                         SkeletonMessage& out) noexcept;
std::string format_skeleton(const SkeletonMessage& message);

}  // namespace pathsafe::bridge
