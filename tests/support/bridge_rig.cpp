#include "pathsafe/config.hpp"

#if PATHSAFE_HAS_BRIDGE

#include "support/bridge_rig.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>

#include <algorithm>
#include <cmath>
#include <thread>

namespace pathsafe::test {

namespace {

constexpr double kRealTimeout = 2.0;  // [s] of real time for loopback delivery: only a bound

bridge::ServerOptions ephemeral(bridge::ServerOptions o) {
  o.controller_port = o.joint_port = o.skeleton_port = 0;
  return o;
}

}  // namespace

SteppedBridge::SteppedBridge(const Robot& robot, const CycleOptions& cycle, std::unique_ptr<Solver> solver,
                             bridge::ServerOptions options, const pc::SkeletonTrajectory* replay,
                             const pc::PathPreview* path, long first_cycle)
    : options_(ephemeral(std::move(options))),
      solver_(std::move(solver)),
      server_(std::make_unique<bridge::Server>(robot, cycle, *solver_, options_, &log_, replay, path)),
      // Far from the clock's epoch, so that negative virtual times are valid time points.
      origin_(bridge::Server::Clock::time_point{} + std::chrono::hours(24)),
      k_(first_cycle),
      udp_(bridge::udp_sender()) {
  server_->start(origin_);
}

bridge::Server::Clock::time_point SteppedBridge::at(double t) const {
  // Rounded, not truncated: k · 4 ms must be the server's k · 4 ms to the nanosecond.
  return origin_ + std::chrono::round<bridge::Server::Clock::duration>(std::chrono::duration<double>(t));
}

void SteppedBridge::wait(const std::function<bool()>& done, const char* what) {
  const auto start = std::chrono::steady_clock::now();
  while (!done()) {
    if (std::chrono::steady_clock::now() - start > std::chrono::duration<double>(kRealTimeout)) {
      ADD_FAILURE() << "the bridge never got " << what << " (loopback delivery)";
      return;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(50));
    server_->receive(at(now()));
    read_client();
  }
}

void SteppedBridge::send_joints(bridge::JointState state) {
  state.seq = ++joint_seq_;
  send_joint_bytes(bridge::format_joint_state(state));
}

void SteppedBridge::send_skeleton(bridge::SkeletonMessage frame) {
  frame.seq = ++skeleton_seq_;
  send_skeleton_bytes(bridge::format_skeleton(frame));
}

void SteppedBridge::send_joints(bridge::JointState state, std::uint64_t seq) {
  state.seq = seq;
  send_joint_bytes(bridge::format_joint_state(state));
}

void SteppedBridge::send_skeleton(bridge::SkeletonMessage frame, std::uint64_t seq) {
  frame.seq = seq;
  send_skeleton_bytes(bridge::format_skeleton(frame));
}

void SteppedBridge::send_joint_bytes(const std::string& bytes) {
  ASSERT_TRUE(bridge::send_datagram(udp_, "127.0.0.1", server_->joint_port(), bytes));
  ++joints_sent_;
}

void SteppedBridge::send_skeleton_bytes(const std::string& bytes) {
  ASSERT_TRUE(bridge::send_datagram(udp_, "127.0.0.1", server_->skeleton_port(), bytes));
  ++skeletons_sent_;
}

void SteppedBridge::take_inputs(long tcp_bytes) {
  server_->receive(at(now()));
  wait([&] {
    const bridge::ServerStats s = server_->stats();
    return s.joint_accepted + s.joint_rejected_total() >= joints_sent_ &&
           s.skeleton_accepted + s.skeleton_rejected_total() >= skeletons_sent_ && s.controller_bytes_ignored >= tcp_bytes;
  }, "every datagram sent");
}

void SteppedBridge::read_client() {
  if (!client_) return;
  char buffer[512];
  for (;;) {
    const ssize_t n = ::recv(client_.fd(), buffer, sizeof buffer, MSG_DONTWAIT);
    if (n <= 0) return;
    framer_.feed(
        buffer, static_cast<std::size_t>(n),
        [&](std::string_view line) {
          bridge::SpeedMessage m;
          const bridge::Rejection r = bridge::parse_speed(line, m);
          EXPECT_EQ(r, bridge::Rejection::None) << "the bridge sent '" << line << "'";
          received_.push_back(SpeedReceived{m, now()});
          ++client_read_;
        },
        [] { ADD_FAILURE() << "the bridge sent an over-long line"; });
  }
}

void SteppedBridge::cycle() { cycle_late(0.0); }

void SteppedBridge::cycle_late(double lateness) {
  lateness_ = lateness;
  take_inputs();
  const auto start = at(now());
  server_->cycle(start, at(t()));
  server_->receive(start);  // flushes what the cycle queued
  if (client_) {
    wait([&] { return client_read_ >= server_->stats().messages_sent - client_base_; }, "its SPEED line across");
  }
  lateness_ = 0.0;
  ++k_;
}

void SteppedBridge::skip_to(double t_next) {
  k_ = std::max(k_, static_cast<long>(std::ceil(t_next / options_.cycle_s - 1e-9)));
}

void SteppedBridge::run_until(double t_end, const std::function<void()>& before_each) {
  while (t() < t_end - 1e-12) {
    if (before_each) before_each();
    cycle();
  }
}

void SteppedBridge::connect_client() {
  client_ = bridge::start_connect("127.0.0.1", server_->controller_port());
  ASSERT_TRUE(client_);
  framer_.reset();
  received_.clear();
  client_read_ = 0;
  const long connections = server_->stats().connections;
  client_base_ = server_->stats().messages_sent;
  wait([&] { return server_->stats().connections > connections && bridge::connect_finished(client_) == 1; },
       "the controller's connection");
  // The value on connect, sent at once.
  wait([&] { return client_read_ >= server_->stats().messages_sent - client_base_; }, "the SPEED line on connect");
}

void SteppedBridge::kill_client() {
  bridge::set_abortive_close(client_);
  client_.close();
  const long disconnects = server_->stats().disconnects;
  wait([&] { return server_->stats().disconnects > disconnects; }, "the controller's reset");
}

}  // namespace pathsafe::test

#endif  // PATHSAFE_HAS_BRIDGE
