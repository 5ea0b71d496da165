#pragma once
// The PC → controller link of Figs. 5–6, in two halves.
//   SpeedSender (the PC): offered δ every cycle; every 1/rate s a `SpeedRefresh p` message with
//     p = ⌊100 δ_min⌋, δ_min the smallest δ offered since the previous message, so a drop
//     between two messages is never lost and p / 100 ≤ δ (quantisation never rounds up).
//   SpeedDelay (the wire and the controller): a message takes effect `delay` after it is sent
//     or received; the controller applies the latest one in effect.

#include <algorithm>
#include <array>
#include <cmath>

namespace pathsafe::pc {

/// Integer percent for SpeedRefresh: ⌊100 δ⌋ in [0, 100], so p / 100 ≤ δ.
inline int speed_percent(double delta) noexcept {
  if (!(delta > 0.0)) return 0;  // NaN and negatives are a stop
  if (delta >= 1.0) return 100;
  int p = static_cast<int>(std::floor(100.0 * delta));
  while (p > 0 && p / 100.0 > delta) --p;  // guard against rounding in 100 δ
  return p;
}

/// Slack on time comparisons [s]: t = k·Δt computed two ways differs by far less.
inline constexpr double kLinkTimeSlack = 1e-12;

class SpeedSender {
 public:
  explicit SpeedSender(double rate_hz) noexcept : period_(1.0 / rate_hz) {}

  /// Called every PC cycle at time t [s] with the δ offered; returns the percent of the
  /// message due at t, or −1 when none is. Messages fall on multiples of the period (the
  /// first at the first call).
  int offer(double t, double delta) noexcept {
    window_min_ = std::min(window_min_, delta);
    if (t + kLinkTimeSlack < next_send_) return -1;
    const int percent = speed_percent(window_min_);
    window_min_ = 1.0;
    next_send_ = (std::floor((t + kLinkTimeSlack) / period_) + 1.0) * period_;
    ++sent_;
    return percent;
  }
  /// The percent a message sent now would carry (a controller that just connected).
  int current_percent(double delta) const noexcept { return speed_percent(std::min(window_min_, delta)); }
  long messages() const noexcept { return sent_; }

 private:
  double period_;
  double next_send_ = -1e300;
  double window_min_ = 1.0;
  long sent_ = 0;
};

class SpeedDelay {
 public:
  /// `initial_percent` is in force before the first message takes effect.
  explicit SpeedDelay(double delay, int initial_percent = 0) noexcept : delay_(delay), applied_(initial_percent) {}

  /// A message sent or received at time t [s].
  void push(double t, int percent) noexcept {
    if (count_ == kCapacity) {  // only for an absurd delay × rate; keep the most conservative
      applied_ = std::min(applied_, queue_[head_].percent);
      head_ = (head_ + 1) % kCapacity;
      --count_;
    }
    queue_[(head_ + count_) % kCapacity] = Message{t + delay_, percent};
    ++count_;
  }
  /// The percent in force at time t: the latest message whose time has come.
  int applied_percent(double t) noexcept {
    while (count_ > 0 && queue_[head_].effective <= t + kLinkTimeSlack) {
      applied_ = queue_[head_].percent;
      head_ = (head_ + 1) % kCapacity;
      --count_;
    }
    return applied_;
  }

 private:
  struct Message {
    double effective;
    int percent;
  };
  static constexpr int kCapacity = 256;  // 25 s of delay at 10 Hz
  double delay_;
  int applied_;
  std::array<Message, kCapacity> queue_{};
  int head_ = 0, count_ = 0;
};

}  // namespace pathsafe::pc
