#pragma once
// bridge::Server on a virtual clock, driven from the test's own thread: the test sends inputs
// over loopback, waits (bounded, in real time) until the server has taken them, and runs one
// cycle at the next virtual time. What a test asserts is then exact — the cycle at which δ
// drops, the message that carries it — and nothing depends on how busy the machine is.

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "pathsafe/bridge/controller.hpp"
#include "pathsafe/bridge/net.hpp"
#include "pathsafe/bridge/protocol.hpp"
#include "pathsafe/bridge/server.hpp"
#include "pathsafe/solver.hpp"

namespace pathsafe::test {

/// A SPEED line as the controller side read it, stamped with the bridge's virtual time.
struct SpeedReceived {
  bridge::SpeedMessage message;
  double t = 0.0;  ///< when the client read it, on the bridge's clock [s]
};

class SteppedBridge {
 public:
  /// Ephemeral ports; cycle k runs at t = k · cycle_s [s], from `first_cycle` on (negative: a
  /// pre-roll). The replay and the path must outlive the rig.
  SteppedBridge(const Robot& robot, const CycleOptions& cycle, std::unique_ptr<Solver> solver,
                bridge::ServerOptions options = {}, const pc::SkeletonTrajectory* replay = nullptr,
                const pc::PathPreview* path = nullptr, long first_cycle = 0);

  double t() const noexcept { return static_cast<double>(k_) * options_.cycle_s; }  ///< next cycle's time [s]
  double cycle_s() const noexcept { return options_.cycle_s; }
  bridge::Server& server() noexcept { return *server_; }
  bridge::ServerStats stats() const { return server_->stats(); }
  std::string log() const { return log_.str(); }

  void send_joints(bridge::JointState state);       ///< seq is set by the rig
  void send_skeleton(bridge::SkeletonMessage frame);  ///< seq is set by the rig
  /// With the sender's own seq: a late, duplicated or restarted sender (the rig's count stays).
  void send_joints(bridge::JointState state, std::uint64_t seq);
  void send_skeleton(bridge::SkeletonMessage frame, std::uint64_t seq);
  std::uint64_t last_skeleton_seq() const noexcept { return skeleton_seq_; }
  void send_joint_bytes(const std::string& bytes);    ///< counted as one joint datagram
  void send_skeleton_bytes(const std::string& bytes); ///< counted as one skeleton datagram

  /// Waits until the server has accepted or rejected every datagram sent (and read
  /// `tcp_bytes` from the controller link); fails the test after 2 s of real time.
  void take_inputs(long tcp_bytes = 0);
  /// Takes the inputs, runs one cycle at t(), reads what it sent, and advances t by a cycle.
  void cycle();
  /// cycle(), but started `lateness` s after its slot t() (a loop that fell behind, e.g. after
  /// a slow solve): the inputs are taken and the cycle runs at t() + lateness.
  void cycle_late(double lateness);
  /// Moves the next slot to the first k · cycle_s ≥ t (the loop skipping the slots it missed).
  void skip_to(double t);
  /// `before_each` (may be empty) then cycle(), until t() ≥ t_end.
  void run_until(double t_end, const std::function<void()>& before_each = {});

  /// A controller-side client: connects (the server accepts at once, in the current cycle).
  void connect_client();
  /// Closes it (abortively: RST, as a controller losing power).
  void kill_client();
  bridge::Socket& client_socket() noexcept { return client_; }
  /// Every SPEED line read by the client since it connected, oldest first.
  std::deque<SpeedReceived>& received() noexcept { return received_; }

  /// The server's time point for virtual time t [s].
  bridge::Server::Clock::time_point at(double t) const;

 private:
  void wait(const std::function<bool()>& done, const char* what);
  double now() const noexcept { return t() + lateness_; }  ///< the server's clock [s]
  void read_client();

  bridge::ServerOptions options_;
  std::unique_ptr<Solver> solver_;
  std::ostringstream log_;
  std::unique_ptr<bridge::Server> server_;
  bridge::Server::Clock::time_point origin_;
  long k_;
  double lateness_ = 0.0;  ///< of the cycle being run [s]
  bridge::Socket udp_, client_;
  bridge::LineFramer framer_{bridge::kMaxSpeedLine};
  std::uint64_t joint_seq_ = 0, skeleton_seq_ = 0;
  long joints_sent_ = 0, skeletons_sent_ = 0, client_base_ = 0, client_read_ = 0;
  std::deque<SpeedReceived> received_;
};

}  // namespace pathsafe::test
