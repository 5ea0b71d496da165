#include "pathsafe/bridge/controller.hpp"

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <thread>

namespace pathsafe::bridge {

SimulatedController::SimulatedController(const pc::PathPreview& path, ControllerOptions options)
    : path_(path),
      options_(std::move(options)),
      udp_(udp_sender()),
      framer_(kMaxSpeedLine),
      pending_(options_.apply_delay_s, 0) {
  state_.q = state_.qdot_nom = JointVector::Zero(path_.dof());
  path_.evaluate(0.0, state_.q, state_.qdot_nom);
}

ControllerStats SimulatedController::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void SimulatedController::lose_connection(double t) {
  if (abortive_) bridge::set_abortive_close(tcp_);
  tcp_.close();
  framer_.reset();
  if (connected_) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.disconnects;
  }
  connected_ = connecting_ = false;
  next_connect_ = t + options_.reconnect_s;
}

void SimulatedController::poll_connection(double t) {
  if (!connecting_ && !connected_ && t >= next_connect_) {
    tcp_ = start_connect(options_.address, options_.speed_port);
    connecting_ = static_cast<bool>(tcp_);
    if (!connecting_) next_connect_ = t + options_.reconnect_s;
  }
  if (connecting_) {
    const int state = connect_finished(tcp_);
    if (state > 0) {
      connecting_ = false;
      connected_ = true;
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.connections;
    } else if (state < 0) {
      lose_connection(t);
    }
  }
}

void SimulatedController::receive(double t) {
  poll_connection(t);
  if (connected_) read_lines(t);
}

void SimulatedController::read_lines(double t) {
  char buffer[256];
  const auto on_line = [&](std::string_view line) {
    SpeedMessage m;
    std::lock_guard<std::mutex> lock(mutex_);
    if (parse_speed(line, m) != Rejection::None) {
      ++stats_.malformed;
      return;
    }
    pending_.push(t, m.percent);
    stats_.last_seq = m.seq;
    ++stats_.messages;
    last_message_ = t;
  };
  const auto on_oversized = [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.oversized;
  };
  for (;;) {
    const ssize_t n = ::recv(tcp_.fd(), buffer, sizeof buffer, MSG_DONTWAIT);
    if (n > 0) {
      framer_.feed(buffer, static_cast<std::size_t>(n), on_line, on_oversized);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    if (n < 0 && errno == EINTR) continue;
    return lose_connection(t);  // closed by the bridge, or an error
  }
}

bool SimulatedController::send_state() {
  ++state_.seq;
  state_.tau = tau_;
  if (!send_datagram(udp_, options_.address, options_.joint_port, format_joint_state(state_))) return false;
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.joint_messages;
  return true;
}

bool SimulatedController::advance(double t, double dt, std::vector<ControllerSample>* history) {
  // The watchdog of SafetyWatcher.mod: no valid message within watchdog_s → SpeedRefresh 0.
  int percent;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.percent = pending_.applied_percent(t);  // SpeedRefresh p
    const bool expired = t - last_message_ > options_.watchdog_s;
    if (expired && !watchdog_) ++stats_.watchdog_trips;
    watchdog_ = expired;
    percent = watchdog_ ? 0 : stats_.percent;
  }
  if (history) history->push_back(ControllerSample{t, tau_, percent, watchdog_, connected_});
  // The motion task: eq. (13) with the override in force.
  if (t >= options_.motion_start_s) tau_ += dt * (percent / 100.0);
  path_.evaluate(std::min(tau_, path_.duration()), state_.q, state_.qdot_nom);
  if (!path_.finished(tau_)) return false;
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.finished = true;
  stats_.completion_time_s = t + dt;
  return true;
}

void SimulatedController::run(const std::atomic<bool>& stop, std::vector<ControllerSample>* history) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  const auto cycle = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.cycle_s));
  double t_previous = 0.0;
  Clock::time_point next = start;
  while (!stop.load(std::memory_order_relaxed)) {
    const double t = std::chrono::duration<double>(Clock::now() - start).count();
    if (t > options_.horizon_s) break;
    receive(t);
    const bool done = advance(t_previous, t - t_previous, history);
    t_previous = t;
    send_state();
    if (done) break;
    next += cycle;
    const Clock::time_point now = Clock::now();
    if (next < now) next = now;  // late: no catch-up burst
    std::this_thread::sleep_until(next);
  }
  if (tcp_) lose_connection(0.0);
}

}  // namespace pathsafe::bridge
