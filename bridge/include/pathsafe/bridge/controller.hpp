#pragma once
// A simulated robot controller that behaves like data/rapid/SafetyWatcher.mod: it connects to
// the bridge, receives `SPEED p seq` lines however the bytes arrive, applies the latest valid p
// as `SpeedRefresh p`, and stops the robot itself (p = 0) when no valid message has arrived for
// `watchdog_s` (the PC can fail silently) or before the first one. Its motion task is the
// programmed path: every cycle it advances the path time by eq. (13), τ ← τ + Δt · p / 100
// (Δt the time since the previous cycle), and sends its joint state q(τ), q̇_nom(τ) and τ to
// the bridge (JOINTS datagrams), as the controller of Fig. 5 would.
// A lost connection is retried every `reconnect_s`; the robot stays stopped meanwhile (watchdog).
// With `apply_delay_s` a message takes effect that long after its arrival (the IRC5's latency).

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "pathsafe/bridge/net.hpp"
#include "pathsafe/bridge/protocol.hpp"
#include "pathsafe/pc/path_preview.hpp"
#include "pathsafe/pc/speed_link.hpp"

namespace pathsafe::bridge {

struct ControllerOptions {
  std::string address = "127.0.0.1";  ///< the bridge
  int speed_port = 5515;              ///< its TCP port
  int joint_port = 5516;              ///< its JOINTS UDP port
  double cycle_s = 0.004;             ///< controller cycle [s]
  double watchdog_s = 0.3;            ///< no valid SPEED for this long → stop [s] (3 messages at 10 Hz)
  double reconnect_s = 0.1;           ///< retry period of a lost connection [s]
  /// A message takes effect this long after it arrives: the controller's own polling and
  /// SpeedRefresh latency (the paper's t_comm = 0.1 s includes it). 0: at once.
  double apply_delay_s = 0.0;
  double horizon_s = 600.0;           ///< give up after this long [s]
  double motion_start_s = 0.0;        ///< the motion task starts at this controller time [s]
};

struct ControllerSample {
  double t = 0.0;      ///< since run() started [s]
  double tau = 0.0;    ///< path time [s]
  int percent = 0;     ///< SpeedRefresh value in force (0 when the watchdog holds)
  bool watchdog = false;
  bool connected = false;
};

struct ControllerStats {
  long messages = 0;       ///< valid SPEED lines applied
  long malformed = 0;      ///< lines rejected by parse_speed
  long oversized = 0;      ///< over-long lines discarded
  long connections = 0;
  long disconnects = 0;
  long watchdog_trips = 0; ///< transitions into the watchdog stop
  long joint_messages = 0;
  bool finished = false;
  double completion_time_s = 0.0;
  int percent = 0;
  std::uint32_t last_seq = 0;
};

class SimulatedController {
 public:
  /// The path must outlive the controller.
  SimulatedController(const pc::PathPreview& path, ControllerOptions options);

  /// Runs on the wall clock until the path is finished, `stop` becomes true or the horizon
  /// passes. Records one sample per cycle into `history` when given (reserve it; the loop appends).
  void run(const std::atomic<bool>& stop, std::vector<ControllerSample>* history = nullptr);

  /// One cycle in its parts, for a caller that owns the clock (t [s] on the controller's clock):
  /// keep the connection up and read the SPEED lines that have arrived, …
  void receive(double t);
  /// … report q(τ), q̇_nom(τ) and τ (true when the datagram left), …
  bool send_state();
  /// … and advance τ by eq. (13) over dt with the SpeedRefresh in force at t; true once finished.
  bool advance(double t, double dt, std::vector<ControllerSample>* history = nullptr);

  double tau() const noexcept { return tau_; }
  bool connected() const noexcept { return connected_; }

  /// Closes the connection abortively (RST), as a controller losing power would.
  void set_abortive_close(bool abortive) noexcept { abortive_ = abortive; }

  ControllerStats stats() const;

 private:
  void poll_connection(double t);
  void read_lines(double t);
  void lose_connection(double t);

  const pc::PathPreview& path_;
  ControllerOptions options_;
  Socket tcp_, udp_;
  bool connecting_ = false, connected_ = false;
  double next_connect_ = -1e300;  ///< connect at once
  double last_message_ = -1e300;  ///< none yet
  LineFramer framer_;
  bool abortive_ = false;
  pc::SpeedDelay pending_;        ///< messages take effect apply_delay_s after arrival
  JointState state_;
  double tau_ = 0.0;
  bool watchdog_ = false;

  mutable std::mutex mutex_;
  ControllerStats stats_;
};

}  // namespace pathsafe::bridge
