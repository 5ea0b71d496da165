#pragma once
// The external PC of Figs. 5–6 as a server over real sockets (`pathsafe serve`, docs/bridge.md).
//
// Every cycle (4 ms) it takes the latest accepted joint state (q, q̇_nom, τ) and skeleton
// frame and runs pc::PcStep — the paper's law through SafetyCycle (any formulation × solver),
// its look-ahead over the programmed path when one is given and the joint state carries τ,
// the hysteresis of section IV-A and the SpeedRefresh sender — the same step the simulation
// runs. Every 1/rate s it sends `SPEED ⌊100 δ_min⌋ seq`, δ_min the smallest δ since the
// previous message.
//
// Fail-safe: δ = 0 (status stale_input) when no valid joint state or skeleton has arrived
// since start, or the latest is older than its max age (ages from arrival, on this PC's
// clock); δ = 0 when the law's status is not Optimal; the hysteresis then holds 0 until fresh
// data shows a clearance ≥ d_resume. An input that does not parse, is oversized or out of
// range is dropped and counted: the previous input stays in force and ages, so a bad input
// can only lead to a stop. A controller disconnect does not stop the loop; a new connection
// replaces the old one and is sent the current value at once.
//
// For eq. 11 and eq. 12 the task is the controller's own motion (Fig. 5): x' = J(q) q̇_nom and
// no desired pose (ε = 0); the bridge outputs δ only.
//
// The person's motion (CycleOptions::human_motion): each accepted frame, stamped with its
// arrival time, updates the estimate of its joints' velocities (pc::SkeletonVelocity, one per
// person slot; a change of the person count starts every track anew), and the law gets the
// capsules with those velocities and the frame's age since arrival.

#include <atomic>
#include <array>
#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <mutex>
#include <string>
#include <vector>

#include "pathsafe/bridge/net.hpp"
#include "pathsafe/bridge/protocol.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/pc/path_preview.hpp"
#include "pathsafe/pc/pc_step.hpp"
#include "pathsafe/pc/scaling_law.hpp"
#include "pathsafe/pc/skeleton.hpp"
#include "pathsafe/pc/skeleton_velocity.hpp"
#include "pathsafe/task.hpp"

namespace pathsafe::bridge {

struct ServerOptions {
  std::string address = "127.0.0.1";  ///< every socket binds here (loopback by default)
  int controller_port = 5515;         ///< TCP, the controller connects here (0: ephemeral)
  int joint_port = 5516;              ///< UDP, JOINTS datagrams (0: ephemeral)
  int skeleton_port = 5517;           ///< UDP, SKELETON datagrams (0: ephemeral; unused with a replay)
  double cycle_s = 0.004;             ///< PC cycle [s] (paper: 4 ms)
  double message_rate_hz = 10.0;      ///< SPEED messages per second (paper: 10 Hz)
  double max_joint_age_s = 0.1;       ///< older joint state → stop [s]
  double max_skeleton_age_s = 0.2;    ///< older skeleton → stop [s] (tracker: 30 Hz)
  double resume_distance = 0.25;      ///< d_resume of the hysteresis [m]
  double workspace_radius = 10.0;     ///< |coordinate| bound of a skeleton joint [m]
  double duration_s = 0.0;            ///< run() returns after this long (0: until stopped)
  std::size_t max_outbound_bytes = 4096;  ///< unsent bytes to a controller that does not read → disconnect
  double lookahead_s = -1.0;          ///< look-ahead H [s] (with a path); negative: t_comm + 2/rate; 0: none
  double lookahead_step_s = 0.1;      ///< grid step of the look-ahead [s]
  pc::SkeletonVelocityOptions skeleton_velocity;  ///< the estimate of the joints' velocities
};

/// Why the last cycle's δ is what it is.
enum class SafetyState : int { Running = 0, NoInput, StaleInput, SolverStop, Holding };
const char* to_string(SafetyState s) noexcept;

/// Counters of one run (a consistent snapshot from Server::stats()).
struct ServerStats {
  static constexpr int kReasons = 6;      ///< Rejection values
  static constexpr int kLatencyBins = 16; ///< bin k: cycle start lateness in [2^k − 1, 2^(k+1) − 1) µs
  long cycles = 0;
  long late_cycles = 0;                   ///< started more than one cycle after their time
  double max_lateness_us = 0.0;
  std::array<long, kLatencyBins> lateness_histogram{};
  double max_cycle_us = 0.0;              ///< slowest PC step, look-ahead included [µs]
  long lookahead_cycles = 0;              ///< cycles whose δ includes the look-ahead
  long messages_sent = 0;
  long messages_unsent = 0;               ///< due while no controller was connected
  long connections = 0;
  long disconnects = 0;
  long controller_bytes_ignored = 0;      ///< the controller sends nothing the bridge reads
  long joint_accepted = 0;
  long skeleton_accepted = 0;
  std::array<long, kReasons> joint_rejected{};     ///< by Rejection
  std::array<long, kReasons> skeleton_rejected{};
  long stop_cycles_no_input = 0, stop_cycles_stale = 0, stop_cycles_solver = 0;
  SafetyState state = SafetyState::NoInput;
  double last_delta = 0.0;                ///< after the hysteresis
  int last_percent = 0;                   ///< last SPEED value due
  std::uint32_t last_seq = 0;

  long joint_rejected_total() const noexcept;
  long skeleton_rejected_total() const noexcept;
};

class Server {
 public:
  using Clock = std::chrono::steady_clock;

  /// Validates the options (std::invalid_argument naming the field) and binds every socket
  /// (std::system_error naming address:port). `replay` (may be null) replaces the skeleton
  /// feed: its time 0 is the first accepted joint state whose q differs from the first one
  /// (the robot starts its motion); before that, and before its first frame, the cell is
  /// empty. `path` (may be null) is the programmed path for the look-ahead. The solver, the
  /// log, the replay and the path must outlive the server. Construct, run and destroy the
  /// server in one thread: some backends (GLPK) keep thread-local state.
  Server(Robot robot, CycleOptions cycle_options, Solver& solver, ServerOptions options,
         std::ostream* log = nullptr, const pc::SkeletonTrajectory* replay = nullptr,
         const pc::PathPreview* path = nullptr);

  int controller_port() const noexcept { return controller_port_; }
  int joint_port() const noexcept { return joint_port_; }
  int skeleton_port() const noexcept { return skeleton_port_; }

  /// The loop on the wall clock; returns when `stop` becomes true or after options.duration_s.
  /// Never throws for anything the network does.
  void run(const std::atomic<bool>& stop);

  /// The loop's parts, for a caller that owns the clock (tests): `start` sets t = 0 at
  /// `origin`; `receive` takes every input that has arrived (a connection, datagrams);
  /// `cycle` runs one PC cycle at `now` and sends the SPEED message when one is due.
  void start(Clock::time_point origin);
  void receive(Clock::time_point now);
  void cycle(Clock::time_point now, Clock::time_point scheduled);

  /// Thread-safe snapshot of the counters.
  ServerStats stats() const;

  /// What the last cycle handed the law at the measured state (the obstacles stay valid until
  /// the next cycle); call from the thread that runs the cycles.
  const pc::LawInput& last_law_input() const noexcept { return input_.state; }

 private:
  double seconds(Clock::time_point t) const noexcept { return std::chrono::duration<double>(t - start_).count(); }

  void accept_controller(Clock::time_point now);
  void read_controller(Clock::time_point now);
  void drop_controller(Clock::time_point now, const char* why);
  void receive_joints(Clock::time_point now);
  void receive_skeleton(Clock::time_point now);
  void track_persons(double arrival);
  SafetyState observe(double t, int& count, double& age);
  void record(double t, SafetyState state, double lateness_us);
  void send_speed(Clock::time_point now, int percent, const char* why);
  void flush(Clock::time_point now);
  void note_rejection(Clock::time_point now, const char* feed, Rejection r, std::size_t bytes);

  Robot robot_;
  ServerOptions options_;
  pc::BodyModel body_;
  std::ostream* log_;
  const pc::SkeletonTrajectory* replay_;
  JointRange range_;

  Socket listener_, controller_, joints_socket_, skeleton_socket_;
  int controller_port_ = 0, joint_port_ = 0, skeleton_port_ = 0;
  LineFramer controller_framer_;
  std::string outbound_;
  std::vector<char> datagram_;

  // Latest accepted inputs and their arrival.
  bool have_joints_ = false, have_skeleton_ = false, replay_started_ = false;
  JointVector first_q_;
  JointState joints_, joints_scratch_;
  SkeletonMessage skeleton_, skeleton_scratch_;
  Clock::time_point joints_time_{}, skeleton_time_{}, replay_origin_{};
  std::array<pc::SkeletonVelocity, kMaxPersons> velocity_;  ///< per person slot of the frames
  int tracked_persons_ = 0;
  const pc::SkeletonFrame* replay_seen_ = nullptr;

  // The cycle's workspace.
  pc::PaperLaw law_;
  pc::PcStep step_;
  pc::PcStepInput input_;
  pc::PcStepOutput output_;
  std::vector<Obstacle> obstacles_;
  Task task_;
  Kinematics kin_;
  TaskJacobian J_;
  bool warned_no_tau_ = false;
  std::uint32_t seq_ = 0;
  Clock::time_point start_{};

  mutable std::mutex stats_mutex_;
  ServerStats stats_;
};

}  // namespace pathsafe::bridge
