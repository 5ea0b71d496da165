#include "pathsafe/bridge/protocol.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

namespace pathsafe::bridge {

namespace {

// Tokens of one message: separators are ' ' and '\t'; one final "\n" or "\r\n" is allowed;
// any other byte below 0x20 (or 0x7f and above) makes the message malformed.
class Tokens {
 public:
  explicit Tokens(std::string_view text) noexcept {
    if (!text.empty() && text.back() == '\n') text.remove_suffix(1);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    for (char c : text) {
      const auto u = static_cast<unsigned char>(c);
      if ((u < 0x20 && c != ' ' && c != '\t') || u >= 0x7f) valid_ = false;
    }
    rest_ = text;
  }
  bool valid() const noexcept { return valid_; }

  /// The next token, or an empty view at the end.
  std::string_view next() noexcept {
    std::size_t i = 0;
    while (i < rest_.size() && (rest_[i] == ' ' || rest_[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < rest_.size() && rest_[j] != ' ' && rest_[j] != '\t') ++j;
    const std::string_view token = rest_.substr(i, j - i);
    rest_.remove_prefix(j);
    return token;
  }
  bool at_end() noexcept {
    std::size_t i = 0;
    while (i < rest_.size() && (rest_[i] == ' ' || rest_[i] == '\t')) ++i;
    return i == rest_.size();
  }

 private:
  std::string_view rest_;
  bool valid_ = true;
};

template <class Int>
bool parse_integer(std::string_view token, Int& out) noexcept {
  if (token.empty()) return false;
  const auto r = std::from_chars(token.data(), token.data() + token.size(), out);
  return r.ec == std::errc() && r.ptr == token.data() + token.size();
}

enum class Number { Ok, Malformed, NotFinite };

Number parse_number(std::string_view token, double& out) noexcept {
  if (token.empty()) return Number::Malformed;
  const auto r = std::from_chars(token.data(), token.data() + token.size(), out, std::chars_format::general);
  if (r.ec == std::errc::result_out_of_range) return Number::NotFinite;  // 1e999
  if (r.ec != std::errc() || r.ptr != token.data() + token.size()) return Number::Malformed;
  return std::isfinite(out) ? Number::Ok : Number::NotFinite;           // "inf", "nan"
}

// Reads `count` numbers; Malformed before OutOfRange so that a garbled token is reported as such.
Rejection read_numbers(Tokens& tokens, double* out, int count) noexcept {
  Rejection worst = Rejection::None;
  for (int k = 0; k < count; ++k) {
    const std::string_view token = tokens.next();
    const Number n = parse_number(token, out[k]);
    if (n == Number::Malformed) return Rejection::Malformed;
    if (n == Number::NotFinite) worst = Rejection::OutOfRange;
  }
  return worst;
}

void append_number(std::string& out, double x) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, x);  // shortest round-trip form
  out.append(buffer, r.ptr);
}

}  // namespace

const char* to_string(Rejection r) noexcept {
  switch (r) {
    case Rejection::None: return "accepted";
    case Rejection::Malformed: return "malformed";
    case Rejection::Oversized: return "oversized";
    case Rejection::OutOfRange: return "out_of_range";
    case Rejection::WrongSize: return "wrong_size";
    case Rejection::Reordered: return "reordered";
  }
  return "malformed";
}

// --- SPEED ----------------------------------------------------------------------------

std::size_t format_speed(const SpeedMessage& m, char* out) noexcept {
  const int n = std::snprintf(out, kMaxSpeedLine, "SPEED %d %u\n", m.percent, static_cast<unsigned>(m.seq));
  return n > 0 ? static_cast<std::size_t>(n) : 0;
}

Rejection parse_speed(std::string_view line, SpeedMessage& out) noexcept {
  if (line.size() + 1 > kMaxSpeedLine) return Rejection::Oversized;
  Tokens tokens(line);
  if (!tokens.valid() || tokens.next() != "SPEED") return Rejection::Malformed;
  int percent = 0;
  std::uint32_t seq = 0;
  if (!parse_integer(tokens.next(), percent) || !parse_integer(tokens.next(), seq) || !tokens.at_end()) {
    return Rejection::Malformed;
  }
  if (percent < 0 || percent > 100) return Rejection::OutOfRange;
  out.percent = percent;
  out.seq = seq;
  return Rejection::None;
}

LineFramer::LineFramer(std::size_t max_line) : buffer_(max_line, '\0'), max_line_(max_line) {}

// --- JOINTS ---------------------------------------------------------------------------

JointRange joint_range(const Robot& robot) {
  const int n = robot.dof();
  JointRange r;
  r.q_min.resize(n);
  r.q_max.resize(n);
  r.qdot_max.resize(n);
  for (int i = 0; i < n; ++i) {
    const DhJoint& j = robot.joints[static_cast<std::size_t>(i)];
    r.q_min[i] = j.q_min ? *j.q_min - kLimitMargin : -kDefaultJointAngleBound;
    r.q_max[i] = j.q_max ? *j.q_max + kLimitMargin : kDefaultJointAngleBound;
    r.qdot_max[i] = j.qdot_max ? *j.qdot_max + kLimitMargin : kDefaultJointSpeedBound;
  }
  return r;
}

Rejection parse_joint_state(std::string_view text, std::size_t size, const JointRange& range, JointState& out) noexcept {
  if (size > kMaxJointDatagram || text.size() > kMaxJointDatagram) return Rejection::Oversized;
  Tokens tokens(text);
  if (!tokens.valid() || tokens.next() != "JOINTS") return Rejection::Malformed;
  std::uint64_t seq = 0;
  int n = 0;
  if (!parse_integer(tokens.next(), seq) || !parse_integer(tokens.next(), n)) return Rejection::Malformed;
  if (n != range.q_min.size()) return Rejection::WrongSize;
  std::array<double, 2 * kMaxJoints> values{};
  Rejection numbers = read_numbers(tokens, values.data(), 2 * n);
  if (numbers == Rejection::Malformed) return Rejection::Malformed;
  double tau = std::numeric_limits<double>::quiet_NaN();
  if (!tokens.at_end()) {  // the optional path time: "T <τ>"
    if (tokens.next() != "T") return Rejection::Malformed;
    const Rejection t = read_numbers(tokens, &tau, 1);
    if (t == Rejection::Malformed || !tokens.at_end()) return Rejection::Malformed;
    if (t != Rejection::None || tau < 0.0) numbers = Rejection::OutOfRange;
  }
  if (numbers != Rejection::None) return numbers;
  for (int i = 0; i < n; ++i) {
    const double q = values[static_cast<std::size_t>(i)], qdot = values[static_cast<std::size_t>(n + i)];
    if (q < range.q_min[i] || q > range.q_max[i] || std::abs(qdot) > range.qdot_max[i]) return Rejection::OutOfRange;
  }
  out.seq = seq;
  out.tau = tau;
  out.q.resize(n);
  out.qdot_nom.resize(n);
  for (int i = 0; i < n; ++i) {
    out.q[i] = values[static_cast<std::size_t>(i)];
    out.qdot_nom[i] = values[static_cast<std::size_t>(n + i)];
  }
  return Rejection::None;
}

std::string format_joint_state(const JointState& state) {
  std::string out = "JOINTS " + std::to_string(state.seq) + " " + std::to_string(state.q.size());
  for (Eigen::Index i = 0; i < state.q.size(); ++i) {
    out += ' ';
    append_number(out, state.q[i]);
  }
  for (Eigen::Index i = 0; i < state.qdot_nom.size(); ++i) {
    out += ' ';
    append_number(out, state.qdot_nom[i]);
  }
  if (std::isfinite(state.tau)) {
    out += " T ";
    append_number(out, state.tau);
  }
  out += '\n';
  return out;
}

// --- SKELETON -------------------------------------------------------------------------

Rejection parse_skeleton(std::string_view text, std::size_t size, double workspace_radius,
                         SkeletonMessage& out) noexcept {
  if (size > kMaxSkeletonDatagram || text.size() > kMaxSkeletonDatagram) return Rejection::Oversized;
  Tokens tokens(text);
  if (!tokens.valid() || tokens.next() != "SKELETON") return Rejection::Malformed;
  std::uint64_t seq = 0;
  int persons = 0;
  if (!parse_integer(tokens.next(), seq) || !parse_integer(tokens.next(), persons)) return Rejection::Malformed;
  if (persons < 0 || persons > kMaxPersons) return Rejection::WrongSize;
  constexpr int kPerPerson = 3 * pc::kSkeletonJoints;
  std::array<double, kPerPerson * kMaxPersons> values{};
  const Rejection numbers = read_numbers(tokens, values.data(), kPerPerson * persons);
  if (numbers == Rejection::Malformed || !tokens.at_end()) return Rejection::Malformed;
  if (numbers != Rejection::None) return numbers;
  for (int k = 0; k < kPerPerson * persons; ++k) {
    if (std::abs(values[static_cast<std::size_t>(k)]) > workspace_radius) return Rejection::OutOfRange;
  }
  out.seq = seq;
  out.persons = persons;
  for (int p = 0; p < persons; ++p) {
    for (int j = 0; j < pc::kSkeletonJoints; ++j) {
      const std::size_t k = static_cast<std::size_t>(p * kPerPerson + 3 * j);
      out.person[static_cast<std::size_t>(p)].joint[static_cast<std::size_t>(j)] =
          Vector3(values[k], values[k + 1], values[k + 2]);
    }
  }
  return Rejection::None;
}

std::string format_skeleton(const SkeletonMessage& message) {
  std::string out = "SKELETON " + std::to_string(message.seq) + " " + std::to_string(message.persons);
  for (int p = 0; p < message.persons; ++p) {
    for (const Vector3& joint : message.person[static_cast<std::size_t>(p)].joint) {
      for (int c = 0; c < 3; ++c) {
        out += ' ';
        append_number(out, joint[c]);
      }
    }
  }
  out += '\n';
  return out;
}

}  // namespace pathsafe::bridge
