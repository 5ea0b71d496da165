// The external-PC bridge (issue 7, docs/bridge.md) over loopback sockets, bounded in time:
// the wire formats and their rejections, the fail-safe rules (no input, stale input, solver
// failure), controller reconnects, the robot-side watchdog, a seeded fuzz of every input, a
// load test that prints the latency distribution, and the case study through real sockets
// against the in-process simulation. Ports are ephemeral; every wait has a timeout.

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "pathsafe/bridge/controller.hpp"
#include "pathsafe/bridge/net.hpp"
#include "pathsafe/bridge/protocol.hpp"
#include "pathsafe/bridge/server.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/sim/case_study.hpp"
#include "pathsafe/sim/case_study_path.hpp"
#include "pathsafe/sim/operator.hpp"
#include "pathsafe/pc/scaling_law.hpp"
#include "pathsafe/pc/speed_link.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "support/backends.hpp"
#include "support/randomizer.hpp"
#include "support/process.hpp"

namespace {

namespace fs = std::filesystem;
using namespace pathsafe;
using namespace pathsafe::bridge;
using pathsafe::test::cli_path;
using pathsafe::test::source_dir;
using CliRun = pathsafe::test::ProcessRun;
fs::path scratch_dir() { return pathsafe::test::scratch_dir("bridge_test"); }
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0, Clock::time_point t = Clock::now()) {
  return std::chrono::duration<double>(t - t0).count();
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

/// Waits until `done()` or the timeout; true when done.
bool wait_for(const std::function<bool()>& done, double timeout_s) {
  const Clock::time_point t0 = Clock::now();
  while (since(t0) < timeout_s) {
    if (done()) return true;
    sleep_s(0.0005);
  }
  return done();
}

struct Quantiles {
  double median = 0, p90 = 0, p99 = 0, max = 0;
};
Quantiles quantiles(std::vector<double> v) {
  Quantiles q;
  if (v.empty()) return q;
  std::sort(v.begin(), v.end());
  const auto at = [&](double p) { return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))]; };
  q.median = at(0.5);
  q.p90 = at(0.9);
  q.p99 = at(0.99);
  q.max = v.back();
  return q;
}

// ---------------------------------------------------------------- fixtures

const Robot& irb140() {
  static const Robot robot = load_robot(source_dir() + "/data/robots/abb_irb140.json");
  return robot;
}

CycleOptions cycle_options() {
  CycleOptions o;
  o.formulation = Formulation::Eq14;
  o.t_react = 0.1;
  o.t_comm = 0.1;
  return o;
}

/// A joint state well inside the IRB 140's limits, moving at about half its joint speed limits.
JointState test_joints() {
  JointState s;
  s.q.resize(6);
  s.qdot_nom.resize(6);
  s.q << 0.2, 0.3, 0.2, 0.1, 0.6, -0.2;
  s.qdot_nom << 1.5, 1.0, 1.0, 0.5, 1.0, 1.0;
  return s;
}

/// One person with all 15 joints at `c`: the body model becomes spheres centred at c.
SkeletonMessage person_at(const Vector3& c) {
  SkeletonMessage m;
  m.persons = 1;
  for (Vector3& j : m.person[0].joint) j = c;
  return m;
}

SkeletonMessage nobody() { return SkeletonMessage{}; }

/// The percent the bridge must send for this input, computed in-process (same robot, options,
/// body model and quantisation), and the clearance.
struct Reference {
  int percent = 0;
  double clearance = 0.0;
};
Reference reference(const JointState& joints, const SkeletonMessage& skeleton) {
  ClosedFormSolver solver;
  CycleOptions o = cycle_options();
  o.max_obstacles = 64;
  SafetyCycle cycle(irb140(), o, solver);
  const pc::BodyModel body = pc::default_body();
  std::vector<Obstacle> obstacles(static_cast<size_t>(kMaxPersons * body.size()));
  int count = 0;
  for (int p = 0; p < skeleton.persons; ++p) count += pc::body_obstacles(body, skeleton.person[p], obstacles.data() + count);
  CycleInput in;
  in.q = joints.q;
  in.qdot_nom = joints.qdot_nom;
  in.obstacles = obstacles.data();
  in.obstacle_count = count;
  CycleOutput out;
  cycle.update(in, out);
  return Reference{out.status == Status::Optimal ? pc::speed_percent(out.delta) : 0, out.min_clearance};
}

/// TCP position and direction of motion at the test joint state.
std::pair<Vector3, Vector3> tcp_motion(const JointState& s) {
  Kinematics kin;
  forward_kinematics(irb140(), s.q, kin);
  PointVelocities v{};
  point_velocities(kin, s.qdot_nom, v);
  return {kin.tcp(), v[kin.link_count()].normalized()};
}

/// A person ahead of the TCP whose δ is strictly between stops and full speed, and clear of
/// the hysteresis distance (so the bridge resumes): a δ the fuzz could visibly raise or lower.
SkeletonMessage mid_person(int* percent) {
  const auto [tcp, dir] = tcp_motion(test_joints());
  for (double d = 0.3; d < 3.0; d += 0.02) {
    const SkeletonMessage m = person_at(tcp + d * dir);
    const Reference r = reference(test_joints(), m);
    if (r.percent >= 20 && r.percent <= 80 && r.clearance >= 0.3) {
      *percent = r.percent;
      return m;
    }
  }
  ADD_FAILURE() << "no mid-δ placement found";
  return nobody();
}

/// A person overlapping the TCP just ahead of its motion: δ = 0.
SkeletonMessage near_person() {
  const auto [tcp, dir] = tcp_motion(test_joints());
  return person_at(tcp + 0.05 * dir);
}

/// The bridge in a thread, on ephemeral ports. The server and its solver are made, run and
/// destroyed in that thread: some backends (GLPK) keep thread-local state.
class ServerThread {
 public:
  using SolverFactory = std::function<std::unique_ptr<Solver>()>;
  explicit ServerThread(ServerOptions options = {}, SolverFactory make_solver = nullptr,
                        const pc::SkeletonTrajectory* replay = nullptr, CycleOptions cycle = cycle_options()) {
    options.controller_port = options.joint_port = options.skeleton_port = 0;
    std::promise<void> ready;
    std::future<void> started = ready.get_future();
    thread_ = std::thread([this, options, cycle, replay, make_solver, &ready] {
      std::unique_ptr<Solver> solver = make_solver ? make_solver() : std::make_unique<ClosedFormSolver>();
      try {
        server_ = std::make_unique<Server>(irb140(), cycle, *solver, options, &log_, replay);
      } catch (...) {
        ready.set_exception(std::current_exception());
        return;
      }
      controller_port_ = server_->controller_port();
      joint_port_ = server_->joint_port();
      skeleton_port_ = server_->skeleton_port();
      ready.set_value();
      server_->run(stop_);
      final_stats_ = server_->stats();
      server_.reset();
    });
    started.get();
  }
  ~ServerThread() { stop(); }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  int controller_port() const { return controller_port_; }
  int joint_port() const { return joint_port_; }
  int skeleton_port() const { return skeleton_port_; }
  /// Called from the test's thread only: while running, or after stop().
  ServerStats stats() const { return thread_.joinable() ? server_->stats() : final_stats_; }
  std::string log() {
    stop();
    return log_.str();
  }

 private:
  std::ostringstream log_;
  std::atomic<bool> stop_{false};
  std::unique_ptr<Server> server_;
  ServerStats final_stats_;
  int controller_port_ = 0, joint_port_ = 0, skeleton_port_ = 0;
  std::thread thread_;
};

/// A controller-side TCP client that reads SPEED lines with their arrival times.
class SpeedClient {
 public:
  struct Received {
    SpeedMessage message;
    Clock::time_point at;
  };
  bool connect(int port, double timeout_s = 1.0) {
    const Clock::time_point t0 = Clock::now();
    while (since(t0) < timeout_s) {
      socket_ = start_connect("127.0.0.1", port);
      pollfd p{socket_.fd(), POLLOUT, 0};
      if (socket_ && ::poll(&p, 1, 100) > 0 && connect_finished(socket_) == 1) {
        connected_at_ = Clock::now();
        return true;
      }
      sleep_s(0.01);
    }
    return false;
  }
  /// The next message, or nullopt after the timeout or when the bridge closed the connection.
  std::optional<Received> next(double timeout_s) {
    const Clock::time_point t0 = Clock::now();
    while (pending_.empty()) {
      const double left = timeout_s - since(t0);
      if (left <= 0 || !socket_) return std::nullopt;
      pollfd p{socket_.fd(), POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(std::ceil(left * 1000))) <= 0) continue;
      char buffer[512];
      const ssize_t n = ::recv(socket_.fd(), buffer, sizeof buffer, MSG_DONTWAIT);
      if (n == 0) {
        socket_.close();
        return std::nullopt;
      }
      if (n < 0) continue;
      const Clock::time_point at = Clock::now();
      framer_.feed(
          buffer, static_cast<size_t>(n),
          [&](std::string_view line) {
            SpeedMessage m;
            const Rejection r = parse_speed(line, m);
            EXPECT_EQ(r, Rejection::None) << "the bridge sent '" << line << "'";
            if (r == Rejection::None) pending_.push_back(Received{m, at});
          },
          [] { ADD_FAILURE() << "the bridge sent an over-long line"; });
    }
    Received r = pending_.front();
    pending_.pop_front();
    return r;
  }
  /// Reads until a message with `pred(percent)`; its arrival, or nullopt.
  std::optional<Received> until(const std::function<bool(int)>& pred, double timeout_s) {
    const Clock::time_point t0 = Clock::now();
    while (since(t0) < timeout_s) {
      const auto r = next(timeout_s - since(t0));
      if (!r) return std::nullopt;
      if (pred(r->message.percent)) return r;
    }
    return std::nullopt;
  }
  Socket& socket() { return socket_; }
  Clock::time_point connected_at() const { return connected_at_; }

 private:
  Socket socket_;
  LineFramer framer_{kMaxSpeedLine};
  std::deque<Received> pending_;
  Clock::time_point connected_at_{};
};

/// Feeds JOINTS at 250 Hz and SKELETON at 30 Hz (or as fast as it can, `flood`), with
/// switchable content; records when each feed last sent.
class Feeder {
 public:
  Feeder(int joint_port, int skeleton_port, SkeletonMessage skeleton, bool flood = false, bool skeleton_first = true)
      : joint_port_(joint_port), skeleton_port_(skeleton_port), skeleton_(std::move(skeleton)), flood_(flood) {
    skeleton_on = skeleton_first;
    thread_ = std::thread([this] { loop(); });
  }
  ~Feeder() {
    stop_ = true;
    thread_.join();
  }
  std::atomic<bool> joints_on{true}, skeleton_on{true};
  void set_skeleton(const SkeletonMessage& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    skeleton_ = m;
    switched_ = false;
  }
  /// When the first datagram of the current skeleton content was sent.
  std::optional<Clock::time_point> switched_at() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!switched_) return std::nullopt;
    return switched_at_;
  }
  Clock::time_point last_joint() {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_joint_;
  }
  Clock::time_point last_skeleton() {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_skeleton_;
  }
  long sent_joints() const { return sent_joints_; }
  long sent_skeletons() const { return sent_skeletons_; }

 private:
  void loop() {
    Socket udp = udp_sender();
    JointState joints = test_joints();
    SkeletonMessage skeleton;
    Clock::time_point next_joint = Clock::now(), next_skeleton = Clock::now();
    while (!stop_) {
      const Clock::time_point now = Clock::now();
      if (joints_on && (flood_ || now >= next_joint)) {
        ++joints.seq;
        if (send_datagram(udp, "127.0.0.1", joint_port_, format_joint_state(joints))) ++sent_joints_;
        std::lock_guard<std::mutex> lock(mutex_);
        last_joint_ = Clock::now();
        next_joint += std::chrono::milliseconds(4);
      }
      if (skeleton_on && (flood_ || now >= next_skeleton)) {
        std::string text;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          skeleton = skeleton_;
        }
        skeleton.seq = ++skeleton_seq_;
        text = format_skeleton(skeleton);
        if (send_datagram(udp, "127.0.0.1", skeleton_port_, text)) ++sent_skeletons_;
        std::lock_guard<std::mutex> lock(mutex_);
        last_skeleton_ = Clock::now();
        if (!switched_) {
          switched_ = true;
          switched_at_ = last_skeleton_;
        }
        next_skeleton += std::chrono::microseconds(33333);
      }
      if (!flood_) std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
  int joint_port_, skeleton_port_;
  SkeletonMessage skeleton_;
  bool flood_;
  std::uint64_t skeleton_seq_ = 0;
  std::mutex mutex_;
  bool switched_ = false;
  Clock::time_point switched_at_{}, last_joint_{}, last_skeleton_{};
  std::atomic<long> sent_joints_{0}, sent_skeletons_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// A backend that always fails: the fail-safe path.
class FailingSolver final : public Solver {
 public:
  std::string_view name() const noexcept override { return "failing"; }
  bool supports(Formulation, CapsuleRule) const noexcept override { return true; }
  void solve(const Problem&, Solution& out) noexcept override {
    out.status = Status::Failed;
    out.delta = 0.7;  // a guess the cycle must not pass on
    out.reason = "test backend always fails";
  }
};

// ---------------------------------------------------------------- wire formats

TEST(BridgeProtocol, SpeedLinesRoundTripAndOutOfRangeIsRejected) {
  test::Randomizer rng("BridgeProtocol.Speed", 0);
  for (int p = 0; p <= 100; ++p) {
    const SpeedMessage m{p, static_cast<std::uint32_t>(rng.engine()())};
    char line[kMaxSpeedLine];
    const size_t n = format_speed(m, line);
    ASSERT_GT(n, 0u);
    ASSERT_EQ(line[n - 1], '\n');
    SpeedMessage back;
    ASSERT_EQ(parse_speed(std::string_view(line, n - 1), back), Rejection::None) << line;
    EXPECT_EQ(back.percent, p);
    EXPECT_EQ(back.seq, m.seq);
  }
  SpeedMessage m;
  EXPECT_EQ(parse_speed("SPEED 101 1", m), Rejection::OutOfRange);
  EXPECT_EQ(parse_speed("SPEED -1 1", m), Rejection::OutOfRange);
  EXPECT_EQ(parse_speed("SPEED 50", m), Rejection::Malformed);
  EXPECT_EQ(parse_speed("SPEED 50 1 2", m), Rejection::Malformed);
  EXPECT_EQ(parse_speed("SPEED 5O 1", m), Rejection::Malformed);
  EXPECT_EQ(parse_speed("speed 50 1", m), Rejection::Malformed);
  EXPECT_EQ(parse_speed("SPEED 50 4294967296", m), Rejection::Malformed);  // seq beyond 32 bits
  EXPECT_EQ(parse_speed(std::string("SPEED 5\0 1", 10), m), Rejection::Malformed);
  EXPECT_EQ(parse_speed("SPEED 50 1\r", m), Rejection::None);
}

TEST(BridgeProtocol, FramerGivesTheSameLinesHoweverTheStreamIsSplit) {
  const int count = test::test_count(200);
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("BridgeProtocol.Framer", static_cast<std::uint64_t>(k));
    std::string stream;
    std::vector<std::string> expected;
    int oversized = 0;
    for (int i = 0; i < 20; ++i) {
      if (rng.chance(0.1)) {  // an over-long line: discarded, counted once
        stream += std::string(static_cast<size_t>(rng.integer(64, 300)), 'x') + "\n";
        ++oversized;
        continue;
      }
      char line[kMaxSpeedLine];
      const size_t n = format_speed(SpeedMessage{rng.integer(0, 100), static_cast<std::uint32_t>(i)}, line);
      stream.append(line, n);
      expected.emplace_back(line, n - 1);
    }
    LineFramer framer;
    std::vector<std::string> got;
    int got_oversized = 0;
    size_t at = 0;
    while (at < stream.size()) {
      const size_t piece = std::min(stream.size() - at, static_cast<size_t>(rng.integer(1, 40)));
      framer.feed(stream.data() + at, piece, [&](std::string_view l) { got.emplace_back(l); }, [&] { ++got_oversized; });
      at += piece;
    }
    ASSERT_EQ(got, expected) << rng.context();
    ASSERT_EQ(got_oversized, oversized) << rng.context();
  }
}

TEST(BridgeProtocol, JointAndSkeletonDatagramsRoundTrip) {
  const JointRange range = joint_range(irb140());
  const int count = test::test_count(200);
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("BridgeProtocol.RoundTrip", static_cast<std::uint64_t>(k));
    JointState s;
    s.seq = rng.engine()();
    s.q.resize(6);
    s.qdot_nom.resize(6);
    for (int i = 0; i < 6; ++i) {
      s.q[i] = rng.uniform(range.q_min[i] + kLimitMargin, range.q_max[i] - kLimitMargin);
      s.qdot_nom[i] = rng.uniform(-1, 1) * (range.qdot_max[i] - kLimitMargin);
    }
    const std::string text = format_joint_state(s);
    JointState back;
    ASSERT_EQ(parse_joint_state(text, text.size(), range, back), Rejection::None) << text << rng.context();
    EXPECT_EQ(back.seq, s.seq);
    EXPECT_EQ(back.q, s.q) << "shortest round-trip formatting must be exact";
    EXPECT_EQ(back.qdot_nom, s.qdot_nom);

    SkeletonMessage m;
    m.seq = static_cast<std::uint64_t>(k);
    m.persons = rng.integer(0, kMaxPersons);
    for (int p = 0; p < m.persons; ++p)
      for (Vector3& j : m.person[p].joint) j = rng.vector(-5, 5);
    const std::string sk = format_skeleton(m);
    ASSERT_LE(sk.size(), kMaxSkeletonDatagram);
    SkeletonMessage sback;
    ASSERT_EQ(parse_skeleton(sk, sk.size(), 10.0, sback), Rejection::None) << rng.context();
    ASSERT_EQ(sback.persons, m.persons);
    for (int p = 0; p < m.persons; ++p)
      for (int j = 0; j < pc::kSkeletonJoints; ++j) EXPECT_EQ(sback.person[p].joint[j], m.person[p].joint[j]);
  }
}

TEST(BridgeProtocol, EveryKindOfBadDatagramIsRejectedWithItsReason) {
  const JointRange range = joint_range(irb140());
  const auto joints = [&](const std::string& s) {
    JointState out;
    return parse_joint_state(s, s.size(), range, out);
  };
  EXPECT_EQ(joints("JOINTS 1 6 0 0 0 0 0 0 0 0 0 0 0 0\n"), Rejection::None);
  EXPECT_EQ(joints("JOINTS 1 6 0 0 0 0 0 0 0 0 0 0 0"), Rejection::Malformed);        // one value short
  EXPECT_EQ(joints("JOINTS 1 6 0 0 0 0 0 0 0 0 0 0 0 0 0"), Rejection::Malformed);    // one too many
  EXPECT_EQ(joints("JOINTS 1 5 0 0 0 0 0 0 0 0 0 0"), Rejection::WrongSize);
  EXPECT_EQ(joints("JOINTS 1 -6 0"), Rejection::WrongSize);
  EXPECT_EQ(joints("JOINTS 1 6 nan 0 0 0 0 0 0 0 0 0 0 0"), Rejection::OutOfRange);
  EXPECT_EQ(joints("JOINTS 1 6 0 0 0 0 0 0 inf 0 0 0 0 0"), Rejection::OutOfRange);
  EXPECT_EQ(joints("JOINTS 1 6 0 0 0 0 0 0 1e999 0 0 0 0 0"), Rejection::OutOfRange);
  EXPECT_EQ(joints("JOINTS 1 6 0 0 0 0 0 0 0x1p3 0 0 0 0 0"), Rejection::Malformed);
  EXPECT_EQ(joints("JOINTS 1 6 3.2 0 0 0 0 0 0 0 0 0 0 0"), Rejection::OutOfRange);   // q1 > 180°
  EXPECT_EQ(joints("JOINTS 1 6 0 0 0 0 0 0 3.6 0 0 0 0 0"), Rejection::OutOfRange);   // q̇1 > 200°/s
  EXPECT_EQ(joints("JOINTS 1 6 0 0 0 0 0 0 0 0 0 0 0 +1"), Rejection::Malformed);
  EXPECT_EQ(joints(std::string("JOINTS 1 6 0 0 0 0 0 0 0 0 0 0 0 0\0", 36)), Rejection::Malformed);
  EXPECT_EQ(joints("SKELETON 1 0"), Rejection::Malformed);
  EXPECT_EQ(joints(""), Rejection::Malformed);
  const std::string padded = "JOINTS 1 6 0 0 0 0 0 0 0 0 0 0 0 0" + std::string(kMaxJointDatagram, ' ');
  EXPECT_EQ(joints(padded), Rejection::Oversized);
  JointState out;
  EXPECT_EQ(parse_joint_state("JOINTS 1 6 0 0 0 0 0 0 0 0 0 0 0 0", kMaxJointDatagram + 1, range, out),
            Rejection::Oversized)
      << "a datagram truncated by the receive buffer is oversized";

  const auto skeleton = [&](const std::string& s) {
    SkeletonMessage m;
    return parse_skeleton(s, s.size(), 10.0, m);
  };
  std::string one = "SKELETON 1 1";
  for (int k = 0; k < 45; ++k) one += " 0.5";
  EXPECT_EQ(skeleton(one), Rejection::None);
  EXPECT_EQ(skeleton("SKELETON 1 0"), Rejection::None);
  EXPECT_EQ(skeleton("SKELETON 1 5"), Rejection::WrongSize);
  EXPECT_EQ(skeleton(one + " 0.5"), Rejection::Malformed);
  EXPECT_EQ(skeleton("SKELETON 1 1 0.5"), Rejection::Malformed);
  std::string far = one;
  far.replace(far.rfind("0.5"), 3, "11");
  EXPECT_EQ(skeleton(far), Rejection::OutOfRange);
}

// Whatever bytes arrive, a parser accepts only values inside the documented ranges.
TEST(BridgeProtocol, FuzzedBytesNeverYieldAnOutOfRangeValue) {
  const JointRange range = joint_range(irb140());
  const int count = test::test_count(3000);
  const std::string valid_joints = format_joint_state(test_joints());
  const std::string valid_skeleton = format_skeleton(person_at(Vector3(1, 0, 0)));
  const std::string alphabet = "0123456789.-+eE naifJOINTSKELP\t\n\r\x01\xff";
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("BridgeProtocol.Fuzz", static_cast<std::uint64_t>(k));
    const int kind = rng.integer(0, 2);
    std::string bytes = kind == 0 ? std::string() : kind == 1 ? valid_joints : valid_skeleton;
    if (kind == 0) {
      bytes.resize(static_cast<size_t>(rng.integer(0, 300)));
      for (char& c : bytes) c = static_cast<char>(rng.integer(0, 255));
    } else {
      for (int m = rng.integer(1, 4); m > 0; --m) {
        const size_t at = static_cast<size_t>(rng.integer(0, static_cast<int>(bytes.size())));
        bytes.insert(at, 1, alphabet[static_cast<size_t>(rng.integer(0, static_cast<int>(alphabet.size()) - 1))]);
        if (rng.chance(0.5) && !bytes.empty()) bytes.erase(static_cast<size_t>(rng.integer(0, static_cast<int>(bytes.size()) - 1)), 1);
      }
    }
    JointState js;
    if (parse_joint_state(bytes, bytes.size(), range, js) == Rejection::None) {
      for (int i = 0; i < 6; ++i) {
        ASSERT_TRUE(js.q[i] >= range.q_min[i] && js.q[i] <= range.q_max[i]) << rng.context();
        ASSERT_TRUE(std::abs(js.qdot_nom[i]) <= range.qdot_max[i]) << rng.context();
      }
    }
    SkeletonMessage sk;
    if (parse_skeleton(bytes, bytes.size(), 10.0, sk) == Rejection::None) {
      ASSERT_LE(sk.persons, kMaxPersons);
      for (int p = 0; p < sk.persons; ++p)
        for (const Vector3& j : sk.person[p].joint) ASSERT_TRUE(j.allFinite() && j.cwiseAbs().maxCoeff() <= 10.0) << rng.context();
    }
    SpeedMessage sp;
    LineFramer framer;
    framer.feed(bytes.data(), bytes.size(), [&](std::string_view line) {
      if (parse_speed(line, sp) == Rejection::None) {
        ASSERT_TRUE(sp.percent >= 0 && sp.percent <= 100) << rng.context();
      }
    }, [] {});
  }
}

// ---------------------------------------------------------------- fail-safe

TEST(BridgeServer, NoValidInputSinceStartSendsZero) {
  ServerThread bridge;
  SpeedClient client;
  ASSERT_TRUE(client.connect(bridge.controller_port()));
  for (int k = 0; k < 3; ++k) {
    const auto r = client.next(0.5);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->message.percent, 0) << "no input yet";
  }
  // Joints alone are not enough: nobody has said the cell is empty.
  Feeder feed(bridge.joint_port(), bridge.skeleton_port(), nobody(), false, /*skeleton_first=*/false);
  sleep_s(0.15);
  for (int k = 0; k < 2; ++k) {
    const auto r = client.next(0.5);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->message.percent, 0) << "no skeleton yet";
  }
  feed.skeleton_on = true;  // "nobody there", said explicitly
  const auto full = client.until([](int p) { return p > 0; }, 1.0);
  ASSERT_TRUE(full);
  EXPECT_EQ(full->message.percent, reference(test_joints(), nobody()).percent);
  EXPECT_GT(bridge.stats().stop_cycles_no_input, 0);
}

TEST(BridgeServer, SensorFeedCutStopsWithinTheConfiguredAge) {
  ServerOptions options;
  options.max_joint_age_s = 0.06;
  options.max_skeleton_age_s = 0.15;
  ServerThread bridge(options);
  SpeedClient client;
  ASSERT_TRUE(client.connect(bridge.controller_port()));
  Feeder feed(bridge.joint_port(), bridge.skeleton_port(), nobody());
  const int full = reference(test_joints(), nobody()).percent;
  ASSERT_GT(full, 0);

  struct Cut {
    const char* feed;
    double age;
  };
  for (const Cut cut : {Cut{"skeleton", options.max_skeleton_age_s}, Cut{"joints", options.max_joint_age_s}}) {
    ASSERT_TRUE(client.until([&](int p) { return p == full; }, 1.5)) << cut.feed;
    std::atomic<bool>& on = cut.feed[0] == 's' ? feed.skeleton_on : feed.joints_on;
    on = false;
    sleep_s(0.002);
    const Clock::time_point last = cut.feed[0] == 's' ? feed.last_skeleton() : feed.last_joint();
    ASSERT_TRUE(wait_for([&] { return bridge.stats().last_delta == 0.0; }, 2.0)) << cut.feed;
    const double to_delta = since(last);
    const auto zero = client.until([](int p) { return p == 0; }, 1.0);
    ASSERT_TRUE(zero) << cut.feed;
    const double to_message = since(last, zero->at);
    std::printf("[ bridge   ] %s feed cut: delta 0 after %.1f ms, SPEED 0 after %.1f ms (age %.0f ms, %.0f ms period)\n",
                cut.feed, 1e3 * to_delta, 1e3 * to_message, 1e3 * cut.age, 1e3 / options.message_rate_hz);
    EXPECT_GE(to_delta, cut.age - 0.001) << cut.feed << ": stopped before the input was stale";
    // Scheduling slack on a shared machine: a few cycles.
    EXPECT_LE(to_delta, cut.age + options.cycle_s + 0.05) << cut.feed;
    EXPECT_LE(to_message, cut.age + 1.0 / options.message_rate_hz + options.cycle_s + 0.05) << cut.feed;
    on = true;
  }
  EXPECT_GT(bridge.stats().stop_cycles_stale, 0);
  ASSERT_TRUE(client.until([&](int p) { return p == full; }, 1.5)) << "resumes once the feeds are back";
}

TEST(BridgeServer, SolverFailureStopsAndIsLogged) {
  ServerThread bridge({}, [] { return std::make_unique<FailingSolver>(); });
  SpeedClient client;
  ASSERT_TRUE(client.connect(bridge.controller_port()));
  Feeder feed(bridge.joint_port(), bridge.skeleton_port(), person_at(Vector3(3, 0, 0)));
  ASSERT_TRUE(wait_for([&] { return bridge.stats().stop_cycles_solver > 20; }, 2.0));
  for (int k = 0; k < 3; ++k) {
    const auto r = client.next(0.5);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->message.percent, 0);
  }
  const std::string log = bridge.log();
  EXPECT_NE(log.find("state solver_stop (failed: test backend always fails)"), std::string::npos) << log;
}

TEST(BridgeServer, ControllerKilledAndRestartedIsResentAtOnce) {
  ServerThread bridge;
  Feeder feed(bridge.joint_port(), bridge.skeleton_port(), nobody());
  const int full = reference(test_joints(), nobody()).percent;
  std::vector<double> resend_ms;
  for (int round = 0; round < 3; ++round) {
    SpeedClient client;
    ASSERT_TRUE(client.connect(bridge.controller_port()));
    const auto first = client.next(0.5);
    ASSERT_TRUE(first);
    resend_ms.push_back(1e3 * since(client.connected_at(), first->at));
    if (round > 0) {
      EXPECT_EQ(first->message.percent, full) << "the current value, at once";
    }
    ASSERT_TRUE(client.until([&](int p) { return p == full; }, 1.0));
    set_abortive_close(client.socket());  // killed: RST, no goodbye
    client.socket().close();
    const long cycles = bridge.stats().cycles;
    sleep_s(0.25);
    EXPECT_GT(bridge.stats().cycles, cycles + 30) << "keeps computing while disconnected";
  }
  const ServerStats s = bridge.stats();
  EXPECT_EQ(s.connections, 3);
  EXPECT_EQ(s.disconnects, 3);
  EXPECT_GT(s.messages_unsent, 0);
  std::printf("[ bridge   ] first SPEED after (re)connect: %.2f, %.2f, %.2f ms\n", resend_ms[0], resend_ms[1], resend_ms[2]);
  for (double ms : resend_ms) EXPECT_LT(ms, 50.0) << "resent at once, not at the next 100 ms period";

  // A new connection while the old one is still open replaces it (a rebooted controller whose
  // old socket never saw a reset).
  SpeedClient a, b;
  ASSERT_TRUE(a.connect(bridge.controller_port()));
  ASSERT_TRUE(a.next(0.5));
  ASSERT_TRUE(b.connect(bridge.controller_port()));
  ASSERT_TRUE(b.next(0.5));
  ASSERT_TRUE(wait_for([&] { return bridge.stats().disconnects == 4; }, 1.0));
}

// The robot side: SafetyWatcher's watchdog stops the robot when the PC goes silent.
TEST(BridgeController, WatchdogStopsTheRobotWhenThePcFallsSilent) {
  const sim::CaseStudyPath cs = sim::load_case_study_path(source_dir() + "/data/case_study/path.json");
  const sim::JointPath path = sim::make_joint_path(cs);
  Socket listener = listen_tcp("127.0.0.1", 0);
  Socket joints = bind_udp("127.0.0.1", 0);
  ControllerOptions options;
  options.speed_port = local_port(listener);
  options.joint_port = local_port(joints);
  options.watchdog_s = 0.2;
  SimulatedController controller(path, options);
  std::atomic<bool> stop{false};
  std::vector<ControllerSample> history;
  history.reserve(2000);
  std::thread robot([&] { controller.run(stop, &history); });
  struct Joiner {
    std::atomic<bool>& stop;
    std::thread& thread;
    ~Joiner() {
      stop = true;
      if (thread.joinable()) thread.join();
    }
  } joiner{stop, robot};

  // A fake PC: accepts, sends 80 % five times at 10 Hz in split writes, then hangs silently.
  pollfd p{listener.fd(), POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 2000), 1);
  Socket pc(::accept(listener.fd(), nullptr, nullptr));
  ASSERT_TRUE(pc);
  for (int k = 0; k < 5; ++k) {
    const std::string line = "SPEED 80 " + std::to_string(k) + "\n";
    ASSERT_EQ(::send(pc.fd(), line.data(), 4, MSG_NOSIGNAL), 4);
    sleep_s(0.01);
    ASSERT_EQ(::send(pc.fd(), line.data() + 4, line.size() - 4, MSG_NOSIGNAL), static_cast<ssize_t>(line.size() - 4));
    sleep_s(0.09);
  }
  const Clock::time_point silent = Clock::now();
  ASSERT_TRUE(wait_for([&] { return controller.stats().watchdog_trips >= 2; }, 1.0)) << "first trip: before the first message";
  const double tripped_after = since(silent);
  sleep_s(0.05);
  stop = true;
  robot.join();
  EXPECT_EQ(controller.stats().messages, 5);
  EXPECT_EQ(controller.stats().percent, 80);
  EXPECT_GE(tripped_after, options.watchdog_s - 0.1 - 0.01);  // the last message came ≤ 0.1 s before
  EXPECT_LE(tripped_after, options.watchdog_s + 0.05);
  ASSERT_FALSE(history.empty());
  EXPECT_EQ(history.back().percent, 0) << "stopped by the watchdog";
  EXPECT_TRUE(history.back().watchdog);
  bool moved = false;
  for (const ControllerSample& s : history) moved = moved || s.percent == 80;
  EXPECT_TRUE(moved);
}

// Any formulation runs in the bridge. With x' = J(q) q̇_nom and ε = 0, eq. (12) is eq. (14)
// (q̇(δ) = δ q̇_nom, the same rows) and eq. (11) can only do as well or better.
TEST(BridgeServer, Eq12AndEq11RunWithTheControllersOwnMotionAsTask) {
  int mid = 0;
  const SkeletonMessage person = mid_person(&mid);
  struct Pair {
    Formulation formulation;
    const char* solver;
  };
  for (const Pair pair : {Pair{Formulation::Eq12, "closed-form"}, Pair{Formulation::Eq11, "glpk-simplex"},
                          Pair{Formulation::Eq11, "native"}}) {
    const test::Backend* backend = test::find_backend(pair.solver);
    if (backend == nullptr) continue;  // not in this build
    CycleOptions cycle = cycle_options();
    cycle.formulation = pair.formulation;
    ServerThread bridge({}, backend->make, nullptr, cycle);
    SpeedClient client;
    ASSERT_TRUE(client.connect(bridge.controller_port()));
    Feeder feed(bridge.joint_port(), bridge.skeleton_port(), person);
    const auto r = client.until([](int p) { return p > 0; }, 1.5);
    ASSERT_TRUE(r) << to_string(pair.formulation) << "/" << pair.solver << " never left 0 %: " << bridge.log();
    const auto next = client.next(0.5);
    ASSERT_TRUE(next);
    if (pair.formulation == Formulation::Eq12) {
      EXPECT_EQ(next->message.percent, mid) << "eq12 with ε = 0 is eq14";
    } else {
      EXPECT_GE(next->message.percent, mid) << "eq11/" << pair.solver << " below eq14";
    }
    EXPECT_EQ(bridge.stats().stop_cycles_solver, 0) << pair.solver;
  }
}

// ---------------------------------------------------------------- fuzz

// Seeded random and malformed bytes on every input (both UDP feeds and the controller's TCP
// connection) while a valid feed runs: all dropped and counted, no crash, δ unchanged.
TEST(BridgeServer, FuzzOnEveryInputIsDroppedCountedAndNeverChangesDelta) {
  ServerThread bridge;
  SpeedClient client;
  ASSERT_TRUE(client.connect(bridge.controller_port()));
  int mid = 0;
  const SkeletonMessage person = mid_person(&mid);
  Feeder feed(bridge.joint_port(), bridge.skeleton_port(), person);
  ASSERT_TRUE(client.until([&](int p) { return p == mid; }, 1.5)) << "expected " << mid;

  const int count = test::test_count(400);
  Socket udp = udp_sender();
  long fuzz_joints = 0, fuzz_skeletons = 0, tcp_bytes = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("BridgeServer.Fuzz", static_cast<std::uint64_t>(k));
    const bool joints = rng.chance(0.5);
    JointState js = test_joints();
    js.seq = 1u << 30;  // far ahead of the feed: rejected for content, not order
    SkeletonMessage sk = person_at(Vector3(2.5, 0, 0));  // far away: would raise δ if accepted
    sk.seq = 1u << 30;
    std::string bytes = joints ? format_joint_state(js) : format_skeleton(sk);
    std::vector<std::string> tokens;
    {
      std::istringstream in(bytes);
      for (std::string t; in >> t;) tokens.push_back(t);
    }
    const auto join = [](const std::vector<std::string>& t) {
      std::string s;
      for (const std::string& x : t) s += (s.empty() ? "" : " ") + x;
      return s;
    };
    const int kind = rng.integer(0, 7);
    const int first_value = 3;
    const int value = rng.integer(first_value, static_cast<int>(tokens.size()) - 1);
    switch (kind) {
      case 0:  // random bytes, sometimes longer than any datagram
        bytes.resize(static_cast<size_t>(rng.chance(0.2) ? rng.integer(5000, 9000) : rng.integer(0, 600)));
        for (char& c : bytes) c = static_cast<char>(rng.integer(0, 255));
        if (bytes.rfind("JOINTS", 0) == 0 || bytes.rfind("SKELETON", 0) == 0) bytes[0] = '?';
        break;
      case 1:  // truncated before its last value
        bytes = bytes.substr(0, static_cast<size_t>(rng.integer(0, static_cast<int>(bytes.rfind(' ')))));
        break;
      case 2: {  // a non-finite or non-numeric value
        const char* bad[] = {"nan", "inf", "-inf", "1e999", "0x10", "1,5", "", "--1", "1e", "."};
        tokens[static_cast<size_t>(value)] = bad[rng.integer(0, 9)];
        if (tokens[static_cast<size_t>(value)].empty()) tokens.erase(tokens.begin() + value);
        bytes = join(tokens);
        break;
      }
      case 3:  // out of range
        tokens[static_cast<size_t>(value)] = joints ? "1000" : "-50";
        bytes = join(tokens);
        break;
      case 4:  // wrong count
        tokens[2] = std::to_string(joints ? rng.integer(-3, 5) : rng.integer(5, 99)) ;
        if (joints && tokens[2] == "6") tokens[2] = "7";
        bytes = join(tokens);
        break;
      case 5:  // one value too many
        tokens.push_back("0");
        bytes = join(tokens);
        break;
      case 6:  // a control byte inside
        bytes.insert(static_cast<size_t>(rng.integer(1, static_cast<int>(bytes.size()) - 2)), 1,
                     static_cast<char>(rng.integer(0, 8)));
        break;
      default:  // oversized: valid content padded past the limit
        bytes.insert(bytes.size() - 1, std::string(joints ? kMaxJointDatagram : kMaxSkeletonDatagram, ' '));
        break;
    }
    if (kind == 0 && rng.chance(0.3)) {  // garbage on the controller's TCP connection too
      ASSERT_GT(::send(client.socket().fd(), bytes.data(), std::max<size_t>(bytes.size(), 1), MSG_NOSIGNAL), 0);
      tcp_bytes += static_cast<long>(std::max<size_t>(bytes.size(), 1));
    }
    ASSERT_TRUE(send_datagram(udp, "127.0.0.1", joints ? bridge.joint_port() : bridge.skeleton_port(), bytes));
    ++(joints ? fuzz_joints : fuzz_skeletons);
    if (k % 20 == 19) sleep_s(0.002);  // pace: stay within the socket buffer, lose nothing
  }
  // Every fuzz datagram counted as rejected; the valid feed still accepted; δ never changed.
  ASSERT_TRUE(wait_for([&] {
    const ServerStats s = bridge.stats();
    return s.joint_rejected_total() >= fuzz_joints && s.skeleton_rejected_total() >= fuzz_skeletons &&
           s.controller_bytes_ignored >= tcp_bytes;
  }, 3.0));
  const long accepted_before = bridge.stats().joint_accepted;
  int messages = 0;
  while (const auto r = client.next(0.15)) {
    EXPECT_EQ(r->message.percent, mid) << "a rejected input changed the value sent";
    if (++messages >= 3) break;
  }
  const ServerStats s = bridge.stats();
  EXPECT_GE(messages, 1);
  EXPECT_EQ(s.joint_rejected_total(), fuzz_joints);
  EXPECT_EQ(s.skeleton_rejected_total(), fuzz_skeletons);
  EXPECT_EQ(s.controller_bytes_ignored, tcp_bytes);
  EXPECT_GT(s.joint_accepted, accepted_before) << "the bridge still takes valid input";
  std::printf("[ bridge   ] fuzz: %ld joint + %ld skeleton datagrams rejected (malformed %ld/%ld, oversized %ld/%ld, "
              "out of range %ld/%ld, wrong size %ld/%ld), %ld TCP bytes ignored\n",
              fuzz_joints, fuzz_skeletons, s.joint_rejected[1], s.skeleton_rejected[1], s.joint_rejected[2],
              s.skeleton_rejected[2], s.joint_rejected[3], s.skeleton_rejected[3], s.joint_rejected[4],
              s.skeleton_rejected[4], tcp_bytes);
  for (int r = 1; r < ServerStats::kReasons - 1; ++r) {
    EXPECT_GT(s.joint_rejected[r] + s.skeleton_rejected[r], 0) << "reason " << to_string(static_cast<Rejection>(r)) << " never exercised";
  }
  const std::string log = bridge.log();
  EXPECT_NE(log.find("rejected joint datagram"), std::string::npos);
  EXPECT_NE(log.find("rejected skeleton datagram"), std::string::npos);
}

// ---------------------------------------------------------------- load

// Inputs far faster than the cycle: the stop still reaches the controller within one message
// period and the messages keep their rate. Prints the distributions (not a speed claim: the
// bounds are the protocol's, with room for a shared machine).
TEST(BridgeServer, LoadFarFasterThanTheCycleKeepsDeltaTimely) {
  ServerOptions options;
  ServerThread bridge(options);
  SpeedClient client;
  ASSERT_TRUE(client.connect(bridge.controller_port()));
  Feeder feed(bridge.joint_port(), bridge.skeleton_port(), nobody(), /*flood=*/true);
  const int full = reference(test_joints(), nobody()).percent;
  ASSERT_EQ(reference(test_joints(), near_person()).percent, 0);
  ASSERT_TRUE(client.until([&](int p) { return p == full; }, 2.0));

  test::Randomizer rng("BridgeServer.Load", 0);
  std::vector<double> reaction_ms, interval_ms;
  std::optional<Clock::time_point> previous;
  const auto record = [&](const SpeedClient::Received& r) {
    if (previous) interval_ms.push_back(1e3 * since(*previous, r.at));
    previous = r.at;
  };
  const long cycles0 = bridge.stats().cycles;
  const long inputs0 = bridge.stats().joint_accepted + bridge.stats().skeleton_accepted;
  const Clock::time_point t0 = Clock::now();
  const int trials = 8;
  for (int k = 0; k < trials; ++k) {
    feed.set_skeleton(near_person());
    std::optional<SpeedClient::Received> zero;
    while (const auto r = client.next(1.0)) {
      record(*r);
      if (r->message.percent == 0) {
        zero = r;
        break;
      }
    }
    ASSERT_TRUE(zero) << "trial " << k;
    const auto switched = feed.switched_at();
    ASSERT_TRUE(switched);
    reaction_ms.push_back(1e3 * since(*switched, zero->at));
    feed.set_skeleton(nobody());
    while (const auto r = client.next(1.0)) {
      record(*r);
      if (r->message.percent == full) break;
    }
    sleep_s(rng.uniform(0.0, 0.1));  // vary the phase against the message period
  }
  const double elapsed = since(t0);
  const ServerStats s = bridge.stats();
  const double input_rate = static_cast<double>(s.joint_accepted + s.skeleton_accepted - inputs0) / elapsed;
  const double cycle_rate = static_cast<double>(s.cycles - cycles0) / elapsed;
  const Quantiles reaction = quantiles(reaction_ms), interval = quantiles(interval_ms);
  std::printf("[ bridge   ] load: %.0f accepted inputs/s (%.0f per cycle), %.0f cycles/s, %ld late cycles, "
              "max cycle start lateness %.0f us, max cycle %.1f us\n",
              input_rate, input_rate / cycle_rate, cycle_rate, s.late_cycles, s.max_lateness_us, s.max_cycle_us);
  std::printf("[ bridge   ] load: person steps in -> SPEED 0 at the controller [ms]: median %.1f p90 %.1f max %.1f (%d trials)\n",
              reaction.median, reaction.p90, reaction.max, trials);
  std::printf("[ bridge   ] load: SPEED message interval [ms]: median %.1f p90 %.1f p99 %.1f max %.1f (%zu intervals)\n",
              interval.median, interval.p90, interval.p99, interval.max, interval_ms.size());
  std::printf("[ bridge   ] load: cycle start lateness histogram [us]:");
  for (int b = 0; b < ServerStats::kLatencyBins; ++b)
    if (s.lateness_histogram[b] > 0) std::printf(" [%d,%d):%ld", (1 << b) - 1, (1 << (b + 1)) - 1, s.lateness_histogram[b]);
  std::printf("\n");

  EXPECT_GT(input_rate / cycle_rate, 5.0) << "not a load test: inputs were not far faster than the cycle";
  const double period_ms = 1e3 / options.message_rate_hz;
  EXPECT_LE(reaction.max, period_ms + 2e3 * options.cycle_s + 50.0) << "a stop waited more than one message period";
  EXPECT_LE(interval.max, 1.5 * period_ms + 50.0);
  EXPECT_GE(interval.median, 0.9 * period_ms);
}

// ---------------------------------------------------------------- the case study over sockets

struct StopInterval {
  double start, end;
};

template <class Sample, class T, class P>
std::vector<StopInterval> stops_of(const std::vector<Sample>& h, T time, P percent, double from, double to) {
  std::vector<StopInterval> out;
  bool moving_seen = false, stopped = false;
  for (const Sample& s : h) {
    const double t = time(s);
    if (t > to) break;
    const bool stop = percent(s) <= 0;
    if (!stop) moving_seen = true;
    if (!moving_seen || t < from) continue;  // the start-up wait for the first message is not a stop
    if (stop && !stopped) out.push_back({t, to});
    if (!stop && stopped) out.back().end = t;
    stopped = stop;
  }
  return out;
}

// Bridge + simulated controller + replayed operator over loopback give the stops of the
// in-process case study (pathsafe::sim::simulate, same law), within the message rate.
TEST(BridgeCaseStudy, StopsMatchTheInProcessRunWithinTheMessageRate) {
  const sim::CaseStudyPath cs = sim::load_case_study_path(source_dir() + "/data/case_study/path.json");
  const sim::JointPath path = sim::make_joint_path(cs);

  // An operator who reaches for the tool early (so the window is short): walks in, touches, leaves.
  const sim::CellLayout cell;
  const Eigen::Vector2d touch(cell.touch_point.x(), cell.touch_point.y());
  const Eigen::Vector2d outside = touch + Eigen::Vector2d(1.6, 0.0);
  const Eigen::Vector2d reach = touch + Eigen::Vector2d(cell.reach_distance, 0.0);
  const double facing = 3.14159265358979323846;  // toward −x, the robot
  const std::vector<sim::OperatorKey> keys = {
      {0.0, outside, facing, 0.0, cell.touch_point}, {0.8, outside, facing, 0.0, cell.touch_point},
      {1.8, reach, facing, 0.0, cell.touch_point},   {2.4, reach, facing, 1.0, cell.touch_point},
      {3.6, reach, facing, 1.0, cell.touch_point},   {4.2, reach, facing, 0.0, cell.touch_point},
      {5.2, outside, facing, 0.0, cell.touch_point}, {7.0, outside, facing, 0.0, cell.touch_point},
  };
  const pc::SkeletonTrajectory person = sim::animate(sim::OperatorParameters{}, cell, keys);
  const fs::path csv = scratch_dir() / "early_touch.csv";
  pc::write_skeleton_csv(person, csv.string());
  const pc::SkeletonTrajectory replay = pc::load_skeleton_csv(csv.string());
  const double window = 6.5;

  // In process.
  ClosedFormSolver solver;
  sim::CaseStudyOptions sim_options;
  sim_options.horizon = window;
  CycleOptions law_options = cycle_options();
  law_options.max_obstacles = 64;
  pc::PaperLaw law("eq14-nearest", path.robot(), law_options, solver);
  std::vector<sim::CaseStudySample> expected_history;
  sim::simulate(path, &replay, pc::default_body(), law, sim_options, &expected_history);
  const auto expected = stops_of(
      expected_history, [](const sim::CaseStudySample& s) { return s.t; },
      [](const sim::CaseStudySample& s) { return s.delta_applied; }, 0.0, window);
  ASSERT_FALSE(expected.empty()) << "the operator must cause a stop for this test to mean anything";

  // Over sockets.
  ServerOptions options;
  options.cycle_s = sim_options.dt;
  options.message_rate_hz = sim_options.message_rate_hz;
  options.resume_distance = sim_options.resume_distance;
  // Staleness has its own test; here a stalled controller thread on a busy machine must not
  // pass for a person-driven stop.
  options.max_joint_age_s = 0.5;
  ServerThread bridge(options, nullptr, &replay, law_options);
  ControllerOptions co;
  co.speed_port = bridge.controller_port();
  co.joint_port = bridge.joint_port();
  co.horizon_s = window + 0.5;
  co.apply_delay_s = sim_options.t_comm;  // the link delay the in-process run models
  SimulatedController controller(path, co);
  std::vector<ControllerSample> history;
  history.reserve(4000);
  std::atomic<bool> stop{false};
  controller.run(stop, &history);
  // The replay's t = 0 is when the robot starts moving (its first message with p > 0 applied);
  // the in-process robot starts at t = 0 with its first message already there.
  double t_start = 0.0;
  for (const ControllerSample& s : history) {
    if (s.percent > 0) {
      t_start = s.t;
      break;
    }
  }
  const auto got = stops_of(
      history, [&](const ControllerSample& s) { return s.t - t_start; },
      [](const ControllerSample& s) { return s.percent; }, 0.0, window);

  const double tolerance = 2.0 / options.message_rate_hz + sim_options.t_comm + 0.05;
  std::string table;
  for (const auto& e : expected) table += " in-process [" + std::to_string(e.start) + ", " + std::to_string(e.end) + "]";
  for (const auto& g : got) table += " sockets [" + std::to_string(g.start) + ", " + std::to_string(g.end) + "]";
  std::printf("[ bridge   ] stops:%s\n", table.c_str());
  {
    std::ofstream dump(scratch_dir() / "case_study_bridge.log");
    dump << bridge.log();
    std::ofstream c(scratch_dir() / "case_study_controller.csv");
    for (const ControllerSample& s : history) c << s.t - t_start << ',' << s.tau << ',' << s.percent << '\n';
    std::ofstream e(scratch_dir() / "case_study_inprocess.csv");
    for (const auto& s : expected_history) e << s.t << ',' << s.tau << ',' << s.delta_computed << ',' << s.delta_applied << ',' << s.min_clearance << '\n';
  }
  ASSERT_EQ(bridge.stats().stop_cycles_stale, 0) << "the controller thread stalled for more than 0.5 s (machine overloaded?)";
  ASSERT_EQ(got.size(), expected.size()) << table;
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i].start, expected[i].start, tolerance) << table;
    EXPECT_NEAR(got[i].end, expected[i].end, tolerance) << table;
  }
  const ControllerStats cst = controller.stats();
  EXPECT_EQ(cst.malformed, 0);
  EXPECT_GT(cst.messages, static_cast<long>(window * options.message_rate_hz * 0.9));
  EXPECT_EQ(cst.connections, 1);
  EXPECT_EQ(bridge.stats().joint_rejected_total(), 0);
}

// ---------------------------------------------------------------- the command line

CliRun run_serve(std::vector<std::string> args) {
  args.insert(args.begin(), "serve");
  return pathsafe::test::run_program(pathsafe::test::shell_quote(cli_path()), args, "timeout 20");
}

TEST(BridgeCli, ServeRunsForItsDurationAndLogsEveryMessage) {
  if (cli_path().empty() || !fs::exists(cli_path())) GTEST_SKIP() << "pathsafe executable not built";
  const CliRun r = run_serve({"--port", "0", "--joint-port", "0", "--skeleton-port", "0", "--duration", "0.35"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("listening: controller tcp 127.0.0.1:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unsent (no controller) SPEED 0 0 (period, no_input)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("summary: cycles"), std::string::npos) << r.out;
}

TEST(BridgeCli, BadInputIsOneLineAndExitTwo) {
  if (cli_path().empty() || !fs::exists(cli_path())) GTEST_SKIP() << "pathsafe executable not built";
  Socket taken = listen_tcp("127.0.0.1", 0);
  const std::string port = std::to_string(local_port(taken));
  const fs::path bad_csv = scratch_dir() / "bad_skeleton.csv";
  std::ofstream(bad_csv) << "t,head_x\n0,1\n";
  struct Case {
    std::vector<std::string> args;
    std::string mentions;
  };
  const std::vector<Case> cases = {
      {{"--robot", "missing.json"}, "missing.json"},
      {{"--formulation", "eq99"}, "eq99"},
      {{"--solver", "nope"}, "nope"},
      {{"--capsule-rule", "round"}, "round"},
      {{"--rate", "0"}, "rate"},
      {{"--max-skeleton-age", "-1"}, "skeleton age"},
      {{"--port", "70000"}, "--port"},
      {{"--address", "not-an-ip"}, "not-an-ip"},
      {{"--port", port}, port},
      {{"--replay", bad_csv.string()}, "bad_skeleton.csv"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    for (const char* a : {"--duration", "0.2"}) args.push_back(a);
    for (const char* opt : {"--port", "--joint-port", "--skeleton-port"}) {
      if (std::find(args.begin(), args.end(), opt) == args.end()) {
        args.push_back(opt);
        args.push_back("0");
      }
    }
    const CliRun r = run_serve(args);
    EXPECT_EQ(r.code, 2) << c.args[0] << " " << c.args[1] << ": " << r.err << r.out;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(c.mentions), std::string::npos) << r.err;
  }
}

}  // namespace
