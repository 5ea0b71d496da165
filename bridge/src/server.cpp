#include "pathsafe/bridge/server.hpp"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <ostream>
#include <stdexcept>

#include "pathsafe/pc/speed_link.hpp"

namespace pathsafe::bridge {

namespace {

// Datagrams read per socket before the loop looks at the clock again: a flood of inputs
// cannot delay a cycle by more than this many parses (≈ µs each).
constexpr int kMaxDatagramsPerWake = 64;

// A joint moved by more than this since the first joint state [rad]: the robot has started
// (the replay's t = 0). Above the round-off of a resting arm's reported position, below the
// first cycle of motion of the case-study path (≈ 1e-5 rad at 1 m/s² from rest).
constexpr double kMotionThreshold = 1e-6;

// The only seq a sender may go back to: its first datagram after a restart (counting from 0 or 1).
constexpr std::uint64_t kRestartSeq = 1;

// A datagram not newer than the one in force is late or duplicated, and is dropped — also once
// that one is stale, unless it is a restarted sender's first: the datagrams carry no time, so a
// frame delayed past the max age must not pass for a fresh one.
bool out_of_order(std::uint64_t seq, std::uint64_t last, bool have_last, bool last_stale) noexcept {
  return have_last && seq <= last && !(last_stale && seq <= kRestartSeq);
}

void require_positive(double value, const char* field) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string(field) + ": must be a positive number (got " + std::to_string(value) + ")");
  }
}

int latency_bin(double us) noexcept {
  int k = 0;
  double upper = 1.0;  // bin k holds [2^k − 1, 2^(k+1) − 1)
  while (k + 1 < ServerStats::kLatencyBins && us + 1.0 >= 2.0 * upper) {
    upper *= 2.0;
    ++k;
  }
  return k;
}

}  // namespace

const char* to_string(SafetyState s) noexcept {
  switch (s) {
    case SafetyState::Running: return "running";
    case SafetyState::NoInput: return "no_input";
    case SafetyState::StaleInput: return "stale_input";
    case SafetyState::SolverStop: return "solver_stop";
    case SafetyState::Holding: return "hysteresis_hold";
  }
  return "no_input";
}

long ServerStats::joint_rejected_total() const noexcept {
  long n = 0;
  for (long c : joint_rejected) n += c;
  return n;
}
long ServerStats::skeleton_rejected_total() const noexcept {
  long n = 0;
  for (long c : skeleton_rejected) n += c;
  return n;
}

namespace {

CycleOptions with_room_for_persons(CycleOptions o) {
  o.max_obstacles = std::max(o.max_obstacles, kMaxPersons * pc::default_body().size());
  return o;
}

pc::PcStepOptions step_options(const ServerOptions& o, const CycleOptions& cycle) {
  pc::PcStepOptions p;
  p.message_rate_hz = o.message_rate_hz;
  p.t_comm = cycle.t_comm;
  p.resume_distance = o.resume_distance;
  p.lookahead = o.lookahead_s;
  p.lookahead_step = o.lookahead_step_s;
  p.stream_joints = false;  // Fig. 5: the bridge sends δ only
  return p;
}

}  // namespace

Server::Server(Robot robot, CycleOptions cycle_options, Solver& solver, ServerOptions options, std::ostream* log,
               const pc::SkeletonTrajectory* replay, const pc::PathPreview* path)
    : robot_(std::move(robot)),
      options_(std::move(options)),
      body_(pc::default_body()),
      log_(log),
      replay_(replay),
      range_(joint_range(robot_)),
      controller_framer_(kMaxSpeedLine),
      law_("serve", robot_, with_room_for_persons(cycle_options), solver),
      step_(law_, path, step_options(options_, cycle_options), robot_.dof()) {
  if (path != nullptr && path->dof() != robot_.dof()) throw std::invalid_argument("path: its joint count is not the robot's");
  require_positive(options_.cycle_s, "cycle");
  require_positive(options_.message_rate_hz, "rate");
  require_positive(options_.max_joint_age_s, "max joint age");
  require_positive(options_.max_skeleton_age_s, "max skeleton age");
  require_positive(options_.workspace_radius, "workspace radius");
  if (!(options_.resume_distance >= 0.0)) throw std::invalid_argument("resume distance: must be ≥ 0");
  if (!(options_.duration_s >= 0.0)) throw std::invalid_argument("duration: must be ≥ 0");
  for (pc::SkeletonVelocity& v : velocity_) v = pc::SkeletonVelocity(options_.skeleton_velocity);

  listener_ = listen_tcp(options_.address, options_.controller_port);
  controller_port_ = local_port(listener_);
  joints_socket_ = bind_udp(options_.address, options_.joint_port);
  joint_port_ = local_port(joints_socket_);
  if (replay_ == nullptr) {
    skeleton_socket_ = bind_udp(options_.address, options_.skeleton_port);
    skeleton_port_ = local_port(skeleton_socket_);
  }

  const int n = robot_.dof();
  outbound_.reserve(options_.max_outbound_bytes + kMaxSpeedLine);
  datagram_.resize(std::max(kMaxJointDatagram, kMaxSkeletonDatagram) + 1);
  joints_.q = joints_.qdot_nom = JointVector::Zero(n);
  joints_scratch_ = joints_;
  obstacles_.resize(static_cast<std::size_t>(kMaxPersons * body_.size()));
  task_.space = TaskSpace::Pose;
  task_.xdot = TaskVector::Zero(6);
  task_.K = TaskVector::Ones(6);  // unused: no desired pose, ε = 0
  output_.qdot = JointVector::Zero(n);
  start_ = Clock::now();
}

void Server::start(Clock::time_point origin) { start_ = origin; }

void Server::receive(Clock::time_point now) {
  accept_controller(now);
  receive_joints(now);
  if (skeleton_socket_) receive_skeleton(now);
  if (controller_) read_controller(now);
  if (controller_) flush(now);
}

ServerStats Server::stats() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  return stats_;
}

void Server::run(const std::atomic<bool>& stop) {
  start(Clock::now());
  const auto cycle = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.cycle_s));
  const auto end = start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.duration_s));
  Clock::time_point next_cycle = start_;
  if (log_) {
    *log_ << "0.000 listening: controller tcp " << endpoint(options_.address, controller_port_) << ", joints udp "
          << endpoint(options_.address, joint_port_) << ", skeleton "
          << (replay_ ? std::string("replay") : "udp " + endpoint(options_.address, skeleton_port_)) << '\n';
  }

  while (!stop.load(std::memory_order_relaxed)) {
    Clock::time_point now = Clock::now();
    if (options_.duration_s > 0.0 && now >= end) break;
    if (now >= next_cycle) {
      this->cycle(now, next_cycle);
      next_cycle += cycle;
      if (next_cycle + cycle < now) next_cycle = now + cycle;  // fell behind: skip, do not burst
      continue;
    }
    pollfd fds[4];
    int count = 0;
    const auto add = [&](const Socket& s, short events) {
      if (s) fds[count++] = pollfd{s.fd(), events, 0};
    };
    add(listener_, POLLIN);
    add(joints_socket_, POLLIN);
    add(skeleton_socket_, POLLIN);
    add(controller_, static_cast<short>(POLLIN | (outbound_.empty() ? 0 : POLLOUT)));
    const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(next_cycle - now);
    timespec timeout{static_cast<time_t>(wait.count() / 1000000000), static_cast<long>(wait.count() % 1000000000)};
    const int ready = ::ppoll(fds, static_cast<nfds_t>(count), &timeout, nullptr);
    if (ready <= 0) continue;
    now = Clock::now();
    for (int i = 0; i < count; ++i) {
      if (fds[i].revents == 0) continue;
      if (fds[i].fd == listener_.fd()) {
        accept_controller(now);
      } else if (fds[i].fd == joints_socket_.fd()) {
        receive_joints(now);
      } else if (skeleton_socket_ && fds[i].fd == skeleton_socket_.fd()) {
        receive_skeleton(now);
      } else if (controller_ && fds[i].fd == controller_.fd()) {
        if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) read_controller(now);
        if (controller_ && (fds[i].revents & POLLOUT)) flush(now);
      }
    }
  }
  if (controller_) drop_controller(Clock::now(), "server stopped");
}

// --- the controller link --------------------------------------------------------------

void Server::accept_controller(Clock::time_point now) {
  Socket s(::accept4(listener_.fd(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
  if (!s) return;
  const int one = 1;
  ::setsockopt(s.fd(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  if (controller_) drop_controller(now, "replaced by a new connection");
  controller_ = std::move(s);
  outbound_.clear();
  controller_framer_.reset();
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.connections;
  }
  if (log_) *log_ << std::fixed << seconds(now) << " controller connected\n";
  // Resend at once: the current value, without waiting for the next period.
  send_speed(now, step_.current_percent(), "on connect");
}

void Server::read_controller(Clock::time_point now) {
  char buffer[512];
  for (;;) {
    const ssize_t n = ::recv(controller_.fd(), buffer, sizeof buffer, MSG_DONTWAIT);
    if (n > 0) {
      std::lock_guard<std::mutex> lock(stats_mutex_);
      stats_.controller_bytes_ignored += n;
      continue;
    }
    if (n == 0) return drop_controller(now, "closed by the controller");
    if (errno == EAGAIN || errno == EWOULDBLOCK) return;
    if (errno == EINTR) continue;
    return drop_controller(now, "connection error");
  }
}

void Server::drop_controller(Clock::time_point now, const char* why) {
  controller_.close();
  outbound_.clear();
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.disconnects;
  }
  if (log_) *log_ << std::fixed << seconds(now) << " controller disconnected: " << why << " (still computing)\n";
}

void Server::flush(Clock::time_point now) {
  while (controller_ && !outbound_.empty()) {
    const ssize_t n = ::send(controller_.fd(), outbound_.data(), outbound_.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      outbound_.erase(0, static_cast<std::size_t>(n));
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      break;
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      drop_controller(now, "send failed");
    }
  }
  if (controller_ && outbound_.size() > options_.max_outbound_bytes) drop_controller(now, "controller not reading");
}

void Server::send_speed(Clock::time_point now, int percent, const char* why) {
  const SpeedMessage m{percent, seq_++};
  char line[kMaxSpeedLine];
  const std::size_t length = format_speed(m, line);
  const bool connected = static_cast<bool>(controller_);
  if (connected) {
    outbound_.append(line, length);
    flush(now);
  }
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++(connected ? stats_.messages_sent : stats_.messages_unsent);
    stats_.last_percent = percent;
    stats_.last_seq = m.seq;
  }
  if (log_) {
    *log_ << std::fixed << seconds(now) << (connected ? " sent SPEED " : " unsent (no controller) SPEED ") << percent
          << ' ' << m.seq << " (" << why << ", " << to_string(stats_.state) << ")\n";
  }
}

// --- the inputs -----------------------------------------------------------------------

void Server::note_rejection(Clock::time_point now, const char* feed, Rejection r, std::size_t bytes) {
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    auto& counts = feed[0] == 'j' ? stats_.joint_rejected : stats_.skeleton_rejected;
    ++counts[static_cast<std::size_t>(r)];
  }
  if (log_) *log_ << std::fixed << seconds(now) << " rejected " << feed << " datagram (" << bytes << " bytes): " << to_string(r) << '\n';
}

void Server::receive_joints(Clock::time_point now) {
  for (int k = 0; k < kMaxDatagramsPerWake; ++k) {
    // MSG_TRUNC: the return value is the datagram's true length, so an oversized one is seen.
    const ssize_t n = ::recv(joints_socket_.fd(), datagram_.data(), datagram_.size(), MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0) return;
    const std::size_t size = static_cast<std::size_t>(n);
    const std::string_view text(datagram_.data(), std::min(size, datagram_.size()));
    Rejection r = parse_joint_state(text, size, range_, joints_scratch_);
    if (r == Rejection::None && out_of_order(joints_scratch_.seq, joints_.seq, have_joints_,
                                             seconds(now) - seconds(joints_time_) > options_.max_joint_age_s)) {
      r = Rejection::Reordered;
    }
    if (r != Rejection::None) {
      note_rejection(now, "joint", r, size);
      continue;
    }
    std::swap(joints_, joints_scratch_);
    if (!have_joints_) first_q_ = joints_.q;
    if (!replay_started_ && (joints_.q - first_q_).cwiseAbs().maxCoeff() > kMotionThreshold) {
      replay_started_ = true;
      replay_origin_ = now;
    }
    have_joints_ = true;
    joints_time_ = now;
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.joint_accepted;
  }
}

void Server::receive_skeleton(Clock::time_point now) {
  for (int k = 0; k < kMaxDatagramsPerWake; ++k) {
    const ssize_t n = ::recv(skeleton_socket_.fd(), datagram_.data(), datagram_.size(), MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0) return;
    const std::size_t size = static_cast<std::size_t>(n);
    const std::string_view text(datagram_.data(), std::min(size, datagram_.size()));
    Rejection r = parse_skeleton(text, size, options_.workspace_radius, skeleton_scratch_);
    if (r == Rejection::None && out_of_order(skeleton_scratch_.seq, skeleton_.seq, have_skeleton_,
                                             seconds(now) - seconds(skeleton_time_) > options_.max_skeleton_age_s)) {
      r = Rejection::Reordered;
    }
    if (r != Rejection::None) {
      note_rejection(now, "skeleton", r, size);
      continue;
    }
    std::swap(skeleton_, skeleton_scratch_);
    have_skeleton_ = true;
    skeleton_time_ = now;
    track_persons(seconds(now));
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.skeleton_accepted;
  }
}

// The datagram carries no tracker time: the frame is stamped with its arrival, so network
// jitter enters the velocity (a burst of frames is a time that does not advance: a new track).
// Slot p is taken to be the same person while the count stays the same.
void Server::track_persons(double arrival) {
  if (skeleton_.persons != tracked_persons_) {
    for (pc::SkeletonVelocity& v : velocity_) v.reset();
    tracked_persons_ = skeleton_.persons;
  }
  for (int p = 0; p < skeleton_.persons; ++p) {
    pc::SkeletonFrame& frame = skeleton_.person[static_cast<std::size_t>(p)];
    frame.t = arrival;
    velocity_[static_cast<std::size_t>(p)].add(frame);
  }
}

// --- the cycle ------------------------------------------------------------------------

// The inputs of this cycle: whether they can be trusted, and the person as obstacles.
// The inputs of this cycle: whether they can be trusted, and the person as obstacles with
// their velocities and `age`, the time since the frame [s].
SafetyState Server::observe(double t, int& count, double& age) {
  count = 0;
  age = 0.0;
  if (!have_joints_) return SafetyState::NoInput;
  if (t - seconds(joints_time_) > options_.max_joint_age_s) return SafetyState::StaleInput;
  if (replay_ != nullptr) {
    // The recording is the sensor; before its first frame the cell is empty, as in `pathsafe case-study`.
    const double t_replay = t - seconds(replay_origin_);
    const pc::SkeletonFrame* f = replay_started_ ? replay_->latest(t_replay) : nullptr;
    if (f != nullptr) {
      if (f != replay_seen_) velocity_[0].add(*f);
      replay_seen_ = f;
      count = pc::body_obstacles(body_, *f, velocity_[0].velocities(), obstacles_.data());
      age = t_replay - f->t;
    }
    return SafetyState::Running;
  }
  if (!have_skeleton_) return SafetyState::NoInput;
  age = t - seconds(skeleton_time_);
  if (age > options_.max_skeleton_age_s) return SafetyState::StaleInput;
  for (int p = 0; p < skeleton_.persons; ++p) {
    const auto slot = static_cast<std::size_t>(p);
    count += pc::body_obstacles(body_, skeleton_.person[slot], velocity_[slot].velocities(), obstacles_.data() + count);
  }
  return SafetyState::Running;
}

void Server::cycle(Clock::time_point now, Clock::time_point scheduled) {
  const double t = seconds(now);
  int count = 0;
  double age = 0.0;
  SafetyState state = observe(t, count, age);
  input_.state.t = t;
  input_.input_status = state == SafetyState::Running ? Status::Optimal : Status::StaleInput;
  input_.state.q = &joints_.q;
  input_.state.qdot_nom = &joints_.qdot_nom;
  input_.tau = joints_.tau;
  input_.state.obstacles = obstacles_.data();
  input_.state.obstacle_count = count;
  input_.state.obstacle_age = age;
  input_.state.velocity_lag = 0.0;
  for (const pc::SkeletonVelocity& v : velocity_) input_.state.velocity_lag = std::max(input_.state.velocity_lag, v.lag());
  input_.state.task = nullptr;
  if (state == SafetyState::Running && law_.drives_joints()) {
    forward_kinematics(robot_, joints_.q, kin_);
    task_jacobian(kin_, false, J_);
    task_.xdot.noalias() = J_ * joints_.qdot_nom;
    input_.state.task = &task_;
  }
  step_.update(input_, output_);
  if (state == SafetyState::Running && output_.status != Status::Optimal) state = SafetyState::SolverStop;
  if (state == SafetyState::Running && output_.holding) state = SafetyState::Holding;
  if (log_ && state == SafetyState::Running && step_.lookahead() > 0.0 && !std::isfinite(joints_.tau) && !warned_no_tau_) {
    *log_ << std::fixed << t << " joint states carry no path time (T tau): no look-ahead\n";
    warned_no_tau_ = true;
  }
  record(t, state, std::chrono::duration<double, std::micro>(now - scheduled).count());
  if (output_.message >= 0) send_speed(now, output_.message, "period");
}

void Server::record(double t, SafetyState state, double lateness_us) {
  SafetyState previous;
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    previous = stats_.state;
    ++stats_.cycles;
    if (lateness_us > options_.cycle_s * 1e6) ++stats_.late_cycles;
    stats_.max_lateness_us = std::max(stats_.max_lateness_us, lateness_us);
    ++stats_.lateness_histogram[static_cast<std::size_t>(latency_bin(std::max(lateness_us, 0.0)))];
    if (state == SafetyState::Running || state == SafetyState::Holding || state == SafetyState::SolverStop) {
      stats_.max_cycle_us = std::max(stats_.max_cycle_us, output_.compute_us);
    }
    if (output_.lookahead_states > 0) ++stats_.lookahead_cycles;
    if (state == SafetyState::NoInput) ++stats_.stop_cycles_no_input;
    if (state == SafetyState::StaleInput) ++stats_.stop_cycles_stale;
    if (state == SafetyState::SolverStop) ++stats_.stop_cycles_solver;
    stats_.state = state;
    stats_.last_delta = output_.held;
  }
  if (!log_ || state == previous) return;
  *log_ << std::fixed << t << " state " << to_string(state);
  if (state == SafetyState::SolverStop) {
    *log_ << " (" << to_string(output_.status) << ": " << output_.reason << ')';
  }
  if (state == SafetyState::StaleInput) {
    *log_ << " (joint age " << t - seconds(joints_time_) << " s"
          << (replay_ ? std::string() : ", skeleton age " + std::to_string(t - seconds(skeleton_time_)) + " s") << ')';
  }
  *log_ << '\n';
}

}  // namespace pathsafe::bridge
