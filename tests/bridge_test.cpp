// The external-PC bridge (docs/bridge.md) over loopback sockets on a virtual clock
// (support/bridge_rig.hpp): the wire formats and their rejections, the fail-safe rules (no
// input, stale input, solver failure), controller reconnects, the robot-side watchdog, a
// seeded fuzz of every input, a flood of inputs, the faults of docs/bridge.md ("Faults": late and
// stale frames, a slow solver, 10⁵ garbage datagrams, a flood of connections), and the case study
// through real sockets,
// which gives the in-process simulation's δ sequence exactly. Ports are ephemeral; the only
// real-time bound is on loopback delivery.

#include "pathsafe/config.hpp"

#if PATHSAFE_HAS_BRIDGE && PATHSAFE_HAS_CERES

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
#include "support/case_study_paths.hpp"
#include "support/bridge_rig.hpp"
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

SkeletonMessage nobody() {
  SkeletonMessage m;
  for (pc::SkeletonFrame& p : m.person)
    for (Vector3& j : p.joint) j.setZero();
  return m;
}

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

// ---------------------------------------------------------------- the server, on a virtual clock

using test::SteppedBridge;

std::unique_ptr<Solver> closed_form() { return std::make_unique<ClosedFormSolver>(); }

int full_percent() { return reference(test_joints(), nobody()).percent; }

/// The joint state and the skeleton, both sent before every cycle.
std::function<void()> feed(SteppedBridge& b, const SkeletonMessage& skeleton) {
  return [&b, skeleton] {
    b.send_joints(test_joints());
    b.send_skeleton(skeleton);
  };
}

TEST(BridgeServer, NoValidInputSinceStartSendsZero) {
  SteppedBridge b(irb140(), cycle_options(), closed_form());
  b.connect_client();
  b.run_until(0.3);
  ASSERT_EQ(b.received().size(), 4u) << "on connect, then at 0, 0.1 and 0.2 s";
  for (const auto& r : b.received()) EXPECT_EQ(r.message.percent, 0) << "no input yet, t = " << r.t;
  // Joints alone are not enough: nobody has said the cell is empty.
  b.run_until(0.6, [&] { b.send_joints(test_joints()); });
  for (const auto& r : b.received()) EXPECT_EQ(r.message.percent, 0) << "no skeleton yet, t = " << r.t;
  EXPECT_EQ(b.stats().state, SafetyState::NoInput);
  b.received().clear();
  b.run_until(0.8, feed(b, nobody()));  // "nobody there", said explicitly
  ASSERT_EQ(b.received().size(), 2u);
  EXPECT_EQ(b.received()[0].message.percent, 0) << "at 0.6 s: the window since 0.5 s held stops";
  EXPECT_EQ(b.received()[1].message.percent, full_percent()) << "the first message whose window had the feeds whole";
  EXPECT_EQ(b.stats().state, SafetyState::Running);
  EXPECT_EQ(b.stats().stop_cycles_no_input, 150);
}

// A cut feed stops δ at the first cycle at which its latest input is older than the max age,
// the next message carries it, and the bridge resumes once the feed is back.
TEST(BridgeServer, SensorFeedCutStopsAtTheConfiguredAge) {
  ServerOptions options;
  options.max_joint_age_s = 0.06;
  options.max_skeleton_age_s = 0.15;
  SteppedBridge b(irb140(), cycle_options(), closed_form(), options);
  b.connect_client();
  const int full = full_percent();
  ASSERT_GT(full, 0);
  struct Cut {
    bool skeleton;
    double age;
  };
  for (const Cut cut : {Cut{true, options.max_skeleton_age_s}, Cut{false, options.max_joint_age_s}}) {
    b.run_until(b.t() + 0.2, feed(b, nobody()));
    ASSERT_EQ(b.stats().last_delta, full / 100.0) << "running before the cut";
    const double last_input = b.t() - b.cycle_s();  // the cut feed's last datagram arrived then
    double zero_at = -1.0;
    b.received().clear();
    while (b.t() < last_input + 1.0) {
      if (cut.skeleton) {
        b.send_joints(test_joints());
      } else {
        b.send_skeleton(nobody());
      }
      const double t = b.t();
      b.cycle();
      if (zero_at < 0.0 && b.stats().last_delta == 0.0) zero_at = t;
    }
    ASSERT_GT(zero_at, 0.0) << (cut.skeleton ? "skeleton" : "joints") << " cut never stopped";
    EXPECT_GT(zero_at - last_input, cut.age - 1e-9) << "stopped before the input was stale";
    EXPECT_LE(zero_at - last_input, cut.age + b.cycle_s() + 1e-9) << "stopped later than the first stale cycle";
    const auto zero = std::find_if(b.received().begin(), b.received().end(), [](const auto& r) { return r.message.percent == 0; });
    ASSERT_NE(zero, b.received().end());
    EXPECT_LE(zero->t - zero_at, 1.0 / options.message_rate_hz) << "the stop waited more than one message period";
    EXPECT_EQ(b.stats().state, SafetyState::StaleInput);
  }
  EXPECT_GT(b.stats().stop_cycles_stale, 0);
  b.received().clear();
  b.run_until(b.t() + 0.2, feed(b, nobody()));
  ASSERT_FALSE(b.received().empty());
  EXPECT_EQ(b.received().back().message.percent, full) << "resumes once the feeds are back";
}

TEST(BridgeServer, SolverFailureStopsAndIsLogged) {
  SteppedBridge b(irb140(), cycle_options(), std::make_unique<FailingSolver>());
  b.connect_client();
  b.run_until(0.3, feed(b, person_at(Vector3(3, 0, 0))));
  EXPECT_EQ(b.stats().stop_cycles_solver, 75);
  for (const auto& r : b.received()) EXPECT_EQ(r.message.percent, 0) << "t = " << r.t;
  EXPECT_NE(b.log().find("state solver_stop (failed: test backend always fails)"), std::string::npos) << b.log();
}

TEST(BridgeServer, ControllerKilledAndRestartedIsResentAtOnce) {
  SteppedBridge b(irb140(), cycle_options(), closed_form());
  const int full = full_percent();
  for (int round = 0; round < 3; ++round) {
    const double connect_at = b.t();
    b.connect_client();
    ASSERT_FALSE(b.received().empty());
    EXPECT_EQ(b.received().front().t, connect_at) << "on connect, in the same cycle";
    if (round > 0) {
      EXPECT_EQ(b.received().front().message.percent, full) << "the current value";
    }
    b.run_until(b.t() + 0.15, feed(b, nobody()));
    EXPECT_EQ(b.received().back().message.percent, full);
    b.kill_client();
    const long cycles = b.stats().cycles;
    b.run_until(b.t() + 0.25, feed(b, nobody()));
    EXPECT_EQ(b.stats().cycles, cycles + 63) << "keeps computing while disconnected";
  }
  const ServerStats s = b.stats();
  EXPECT_EQ(s.connections, 3);
  EXPECT_EQ(s.disconnects, 3);
  EXPECT_GT(s.messages_unsent, 0);
  // A new connection while the old one is still open replaces it (a rebooted controller whose
  // old socket never saw a reset).
  b.connect_client();
  Socket old = std::move(b.client_socket());
  b.connect_client();
  EXPECT_EQ(b.stats().disconnects, 4);
  EXPECT_NE(b.log().find("controller disconnected: replaced by a new connection"), std::string::npos);
}

// The robot side: SafetyWatcher's watchdog stops the robot when the PC goes silent, exactly at
// the first cycle more than watchdog_s after the last valid line.
TEST(BridgeController, WatchdogStopsTheRobotWhenThePcFallsSilent) {
  const sim::JointPath& path = test::full_case_study_path();
  Socket listener = listen_tcp("127.0.0.1", 0);
  Socket joints = bind_udp("127.0.0.1", 0);
  ControllerOptions options;
  options.speed_port = local_port(listener);
  options.joint_port = local_port(joints);
  options.watchdog_s = 0.2;
  SimulatedController controller(path, options);
  const auto until = [&](double t, const std::function<bool()>& done) {
    for (int k = 0; k < 40000 && !done(); ++k) {
      std::this_thread::sleep_for(std::chrono::microseconds(50));
      controller.receive(t);
    }
    return done();
  };
  // A fake PC: accepts, sends 80 % five times at 10 Hz in split writes, then falls silent.
  controller.receive(0.0);
  pollfd p{listener.fd(), POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 2000), 1);
  Socket pc(::accept(listener.fd(), nullptr, nullptr));
  ASSERT_TRUE(pc);
  ASSERT_TRUE(until(0.0, [&] { return controller.connected(); }));
  const double dt = options.cycle_s;
  std::vector<ControllerSample> history;
  double last_line = -1.0;
  for (long k = 0; k * dt < 1.2; ++k) {
    const double t = static_cast<double>(k) * dt;
    const long sent = controller.stats().messages;
    if (k >= 10 && k % 25 == 10 && sent < 5) {
      const std::string line = "SPEED 80 " + std::to_string(sent) + "\n";
      ASSERT_EQ(::send(pc.fd(), line.data(), 4, MSG_NOSIGNAL), 4);
      controller.receive(t);  // half a line: nothing applied yet
      ASSERT_EQ(::send(pc.fd(), line.data() + 4, line.size() - 4, MSG_NOSIGNAL), static_cast<ssize_t>(line.size() - 4));
      ASSERT_TRUE(until(t, [&] { return controller.stats().messages == sent + 1; }));
      last_line = t;
    } else {
      controller.receive(t);
    }
    controller.advance(t, dt, &history);
  }
  const ControllerStats s = controller.stats();
  EXPECT_EQ(s.messages, 5);
  EXPECT_EQ(s.watchdog_trips, 2) << "before the first line, and when the PC fell silent";
  double tripped = -1.0;
  for (const ControllerSample& h : history) {
    if (h.t > last_line && h.watchdog) {
      tripped = h.t;
      break;
    }
    if (h.t >= 10 * dt) {
      EXPECT_EQ(h.percent, 80) << "t = " << h.t;
    }
  }
  EXPECT_GT(tripped - last_line, options.watchdog_s);
  EXPECT_LE(tripped - last_line, options.watchdog_s + dt + 1e-9);
  EXPECT_EQ(history.back().percent, 0) << "stopped by the watchdog";
  EXPECT_EQ(history.front().percent, 0) << "stopped before the first line";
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
    SteppedBridge b(irb140(), cycle, backend->make());
    b.connect_client();
    b.run_until(0.2, feed(b, person));
    const int p = b.received().back().message.percent;
    if (pair.formulation == Formulation::Eq12) {
      EXPECT_EQ(p, mid) << "eq12 with ε = 0 is eq14";
    } else {
      EXPECT_GE(p, mid) << "eq11/" << pair.solver << " below eq14";
    }
    EXPECT_EQ(b.stats().stop_cycles_solver, 0) << pair.solver;
  }
}

// A replayed recording starts with the robot's motion: before it the cell is empty.
TEST(BridgeServer, ReplayStartsWhenTheRobotMoves) {
  const auto [tcp, dir] = tcp_motion(test_joints());
  pc::SkeletonFrame frame;
  for (Vector3& j : frame.joint) j = tcp + 0.05 * dir;  // on the tool from the first frame on
  const pc::SkeletonTrajectory replay(std::vector<pc::SkeletonFrame>{frame});
  SteppedBridge b(irb140(), cycle_options(), closed_form(), {}, &replay);
  JointState moving = test_joints();
  moving.q[0] += 1e-3;
  b.run_until(0.2, [&] { b.send_joints(test_joints()); });
  EXPECT_EQ(b.stats().last_delta, full_percent() / 100.0) << "at rest: the replay has not started";
  const double started = b.t();
  b.send_joints(moving);
  b.cycle();
  EXPECT_EQ(b.stats().last_delta, 0.0) << "the recording's first frame, in the cycle the motion shows";
  EXPECT_NE(b.log().find("state hysteresis_hold"), std::string::npos);
  EXPECT_GT(started, 0.0);
}

// ---------------------------------------------------------------- fuzz

/// A corrupted datagram of the given feed (kind 0: random bytes, sometimes longer than any
/// datagram; 1: truncated; 2: a non-finite or non-numeric value; 3: out of range; 4: wrong
/// count; 5: one value too many; 6: a control byte; 7: oversized), whose content would change
/// δ if it were accepted.
std::string fuzzed_datagram(test::Randomizer& rng, bool joints, int& kind) {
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
  kind = rng.integer(0, 7);
  const int first_value = 3;
  const int value = rng.integer(first_value, static_cast<int>(tokens.size()) - 1);
  switch (kind) {
    case 0:
      bytes.resize(static_cast<size_t>(rng.chance(0.2) ? rng.integer(5000, 9000) : rng.integer(0, 600)));
      for (char& c : bytes) c = static_cast<char>(rng.integer(0, 255));
      if (bytes.rfind("JOINTS", 0) == 0 || bytes.rfind("SKELETON", 0) == 0) bytes[0] = '?';
      break;
    case 1:
      bytes = bytes.substr(0, static_cast<size_t>(rng.integer(0, static_cast<int>(bytes.rfind(' ')))));
      break;
    case 2: {
      const char* bad[] = {"nan", "inf", "-inf", "1e999", "0x10", "1,5", "", "--1", "1e", "."};
      tokens[static_cast<size_t>(value)] = bad[rng.integer(0, 9)];
      if (tokens[static_cast<size_t>(value)].empty()) tokens.erase(tokens.begin() + value);
      bytes = join(tokens);
      break;
    }
    case 3:
      tokens[static_cast<size_t>(value)] = joints ? "1000" : "-50";
      bytes = join(tokens);
      break;
    case 4:
      tokens[2] = std::to_string(joints ? rng.integer(-3, 5) : rng.integer(5, 99));
      if (joints && tokens[2] == "6") tokens[2] = "7";
      bytes = join(tokens);
      break;
    case 5:
      tokens.push_back("0");
      bytes = join(tokens);
      break;
    case 6:
      bytes.insert(static_cast<size_t>(rng.integer(1, static_cast<int>(bytes.size()) - 2)), 1,
                   static_cast<char>(rng.integer(0, 8)));
      break;
    default:
      bytes.insert(bytes.size() - 1, std::string(joints ? kMaxJointDatagram : kMaxSkeletonDatagram, ' '));
      break;
  }
  return bytes;
}


// Seeded random and malformed bytes on every input (both UDP feeds and the controller's TCP
// connection) while a valid feed runs: all dropped and counted, no crash, δ unchanged.
TEST(BridgeServer, FuzzOnEveryInputIsDroppedCountedAndNeverChangesDelta) {
  SteppedBridge b(irb140(), cycle_options(), closed_form());
  b.connect_client();
  int mid = 0;
  const SkeletonMessage person = mid_person(&mid);
  b.run_until(0.1, feed(b, person));
  ASSERT_EQ(b.received().back().message.percent, mid);
  b.received().clear();

  const int count = test::test_count(400);
  long fuzz_joints = 0, fuzz_skeletons = 0, tcp_bytes = 0;
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("BridgeServer.Fuzz", static_cast<std::uint64_t>(k));
    const bool joints = rng.chance(0.5);
    int kind = 0;
    const std::string bytes = fuzzed_datagram(rng, joints, kind);
    if (kind == 0 && rng.chance(0.3)) {
      // garbage on the controller's TCP connection too
      const size_t n = std::max<size_t>(bytes.size(), 1);
      ASSERT_GT(::send(b.client_socket().fd(), bytes.data(), n, MSG_NOSIGNAL), 0);
      tcp_bytes += static_cast<long>(n);
    }
    if (joints) {
      b.send_joint_bytes(bytes);
      ++fuzz_joints;
    } else {
      b.send_skeleton_bytes(bytes);
      ++fuzz_skeletons;
    }
    if (k % 20 == 19) {  // a valid feed between the fuzz, and a cycle
      feed(b, person)();
      b.take_inputs(tcp_bytes);
      b.cycle();
    }
  }
  b.take_inputs(tcp_bytes);
  b.run_until(b.t() + 0.3, feed(b, person));
  const ServerStats s = b.stats();
  EXPECT_EQ(s.joint_rejected_total(), fuzz_joints);
  EXPECT_EQ(s.skeleton_rejected_total(), fuzz_skeletons);
  EXPECT_EQ(s.controller_bytes_ignored, tcp_bytes);
  ASSERT_GE(b.received().size(), 3u);
  for (const auto& r : b.received()) EXPECT_EQ(r.message.percent, mid) << "a rejected input changed the value sent";
  std::printf("[ bridge   ] fuzz: %ld joint + %ld skeleton datagrams rejected (malformed %ld/%ld, oversized %ld/%ld, "
              "out of range %ld/%ld, wrong size %ld/%ld), %ld TCP bytes ignored\n",
              fuzz_joints, fuzz_skeletons, s.joint_rejected[1], s.skeleton_rejected[1], s.joint_rejected[2],
              s.skeleton_rejected[2], s.joint_rejected[3], s.skeleton_rejected[3], s.joint_rejected[4],
              s.skeleton_rejected[4], tcp_bytes);
  for (int r = 1; r < ServerStats::kReasons - 1; ++r) {
    EXPECT_GT(s.joint_rejected[r] + s.skeleton_rejected[r], 0) << "reason " << to_string(static_cast<Rejection>(r)) << " never exercised";
  }
  EXPECT_NE(b.log().find("rejected joint datagram"), std::string::npos);
  EXPECT_NE(b.log().find("rejected skeleton datagram"), std::string::npos);
}

// ---------------------------------------------------------------- load

// Inputs far faster than the cycle (40 joint states and 10 frames per 4 ms): the newest is the
// one in force, a person stepping in stops δ in that very cycle, and the messages keep their
// period exactly.
TEST(BridgeServer, InputsFarFasterThanTheCycleUseTheNewest) {
  SteppedBridge b(irb140(), cycle_options(), closed_form());
  b.connect_client();
  const int full = full_percent();
  ASSERT_EQ(reference(test_joints(), near_person()).percent, 0);
  // Every frame but the newest shows the opposite: taking any other would change δ.
  bool near = false;
  const auto flood = [&] {
    for (int k = 0; k < 40; ++k) b.send_joints(test_joints());
    for (int k = 0; k < 10; ++k) b.send_skeleton((k == 9) == near ? near_person() : nobody());
  };
  test::Randomizer rng("BridgeServer.Flood", 0);
  for (int trial = 0; trial < 4; ++trial) {
    near = false;
    b.run_until(b.t() + rng.uniform(0.2, 0.4), flood);
    ASSERT_EQ(b.stats().last_delta, full / 100.0) << "trial " << trial << ": the newest frame is in force";
    near = true;
    const double stepped_in = b.t();
    flood();
    b.cycle();
    EXPECT_EQ(b.stats().last_delta, 0.0) << "trial " << trial << ": the newest frame is in force";
    b.received().clear();
    b.run_until(stepped_in + 0.1 + 1e-9, flood);
    ASSERT_FALSE(b.received().empty());
    EXPECT_EQ(b.received().front().message.percent, 0) << "trial " << trial << ": within one message period";
  }
  std::vector<double> at;
  b.received().clear();
  near = false;
  b.run_until(b.t() + 1.0, flood);
  for (const auto& r : b.received()) at.push_back(r.t);
  for (size_t k = 1; k < at.size(); ++k) EXPECT_NEAR(at[k] - at[k - 1], 0.1, 1e-9) << "one message per period";
  EXPECT_GT(b.stats().joint_accepted, 40 * b.stats().cycles / 2);
}

// ---------------------------------------------------------------- faults
// Each fault on the virtual clock, with the same two demands (docs/bridge.md, "Faults"): δ is
// never above what a fresh, valid input gives (the person's `mid` value here), and a stop
// arrives within the configured age of the last valid input (plus the solver's overrun when the
// loop falls behind). Each prints its figures as one "[ bridge   ] fault" line.

/// The percent the bridge holds now (after the hysteresis).
int held_percent(const SteppedBridge& b) { return pc::speed_percent(b.stats().last_delta); }

// Late, duplicated and replayed skeleton frames: a datagram not newer than the frame in force is
// dropped (`reordered`), and stays dropped once that frame is stale, so a tracker stuck resending
// its last frame, with delayed frames from before in between, stops δ at the configured age and
// never restarts it; a restarted tracker (seq 1 again) does.
TEST(BridgeFaults, StaleOrReorderedFramesNeverRaiseDeltaAndStopAtTheAge) {
  ServerOptions options;
  options.max_skeleton_age_s = 0.15;
  SteppedBridge b(irb140(), cycle_options(), closed_form(), options);
  b.connect_client();
  int mid = 0;
  const SkeletonMessage person = mid_person(&mid);
  ASSERT_LT(mid, full_percent()) << "a frame showing nobody would raise δ";
  b.run_until(0.3, feed(b, person));
  ASSERT_EQ(held_percent(b), mid);

  // Every cycle a fresh frame, then a late one from before showing nobody.
  const std::uint64_t early = b.last_skeleton_seq() / 2;
  ASSERT_GT(early, 1u);
  long late = 0;
  b.received().clear();
  b.run_until(0.8, [&] {
    feed(b, person)();
    b.send_skeleton(nobody(), early + static_cast<std::uint64_t>(late++ % 5));
  });
  for (const auto& r : b.received()) EXPECT_EQ(r.message.percent, mid) << "a late frame changed δ, t = " << r.t;
  EXPECT_EQ(b.stats().skeleton_rejected[static_cast<size_t>(Rejection::Reordered)], late);

  // The tracker sticks: its last datagram again and again, and the late ones keep coming.
  const std::uint64_t stuck = b.last_skeleton_seq();
  const double last_fresh = b.t() - b.cycle_s();
  double zero_at = -1.0;
  b.received().clear();
  while (b.t() < last_fresh + 0.8) {
    b.send_joints(test_joints());
    b.send_skeleton(person, stuck);
    b.send_skeleton(nobody(), early);
    const double t = b.t();
    b.cycle();
    if (zero_at < 0.0 && b.stats().last_delta == 0.0) zero_at = t;
    if (zero_at >= 0.0) {
      EXPECT_EQ(b.stats().last_delta, 0.0) << "a stale or late frame restarted δ at t = " << t;
    }
    EXPECT_LE(held_percent(b), mid) << "t = " << t;
  }
  ASSERT_GT(zero_at, 0.0) << "a stuck tracker never stopped δ";
  EXPECT_GT(zero_at - last_fresh, options.max_skeleton_age_s - 1e-9);
  EXPECT_LE(zero_at - last_fresh, options.max_skeleton_age_s + b.cycle_s() + 1e-9);
  const auto zero = std::find_if(b.received().begin(), b.received().end(), [](const auto& r) { return r.message.percent == 0; });
  ASSERT_NE(zero, b.received().end());
  EXPECT_LE(zero->t - zero_at, 1.0 / options.message_rate_hz + 1e-9);
  for (const auto& r : b.received()) EXPECT_LE(r.message.percent, mid) << "t = " << r.t;

  // A restarted tracker counts from 1 again: accepted, δ back to the person's value.
  std::uint64_t seq = 1;
  b.run_until(b.t() + 0.3, [&] {
    b.send_joints(test_joints());
    b.send_skeleton(person, seq++);
  });
  EXPECT_EQ(b.received().back().message.percent, mid) << "a restarted tracker is taken";
  std::printf("[ bridge   ] fault reordered/stale: %ld late or repeated frames dropped, stuck tracker stopped %.3f s after its "
              "last fresh frame (max age %.3f s), zero sent %.3f s later, restarted tracker taken\n",
              b.stats().skeleton_rejected[static_cast<size_t>(Rejection::Reordered)], zero_at - last_fresh,
              options.max_skeleton_age_s, zero->t - zero_at);
}

/// closed-form, taking `cost` s of the test's clock per solve: a backend over the cycle budget.
class SlowSolver final : public Solver {
 public:
  SlowSolver(double cost, double* clock) : cost_(cost), clock_(clock) {}
  std::string_view name() const noexcept override { return "slow"; }
  bool supports(Formulation f, CapsuleRule rule) const noexcept override { return inner_.supports(f, rule); }
  double tolerance() const noexcept override { return inner_.tolerance(); }
  void prepare(const Robot& robot, int max_rows) override { inner_.prepare(robot, max_rows); }
  void solve(const Problem& problem, Solution& out) noexcept override {
    inner_.solve(problem, out);
    *clock_ += cost_;
  }

 private:
  ClosedFormSolver inner_;
  double cost_;
  double* clock_;
};

// A solver that takes 2.5 cycles: the loop of Server::run falls behind (late cycles, then the
// missed slots skipped), δ stays the person's, and a cut skeleton feed still stops δ at the
// first cycle after the max age, at most one overrun later.
TEST(BridgeFaults, SlowSolverOverTheCycleBudgetStillStopsAtTheAge) {
  const double cost = 0.010;
  double clock = 0.0;  // the bridge's time, which the solver advances [s]
  ServerOptions options;
  options.max_skeleton_age_s = 0.15;
  SteppedBridge b(irb140(), cycle_options(), std::make_unique<SlowSolver>(cost, &clock), options);
  b.connect_client();
  int mid = 0;
  const SkeletonMessage person = mid_person(&mid);
  const double dt = b.cycle_s();
  double next = b.t();
  long cycles = 0;
  // Server::run: a cycle when its slot has come, late by however long the last solve took.
  const auto run_until = [&](double t_end, bool skeleton, const std::function<void(double)>& after) {
    while (clock < t_end) {
      if (clock < next) {
        clock = next;  // idle until the slot
        continue;
      }
      const double start = clock;
      b.send_joints(test_joints());
      if (skeleton) b.send_skeleton(person);
      b.skip_to(next);
      b.cycle_late(start - b.t());
      ++cycles;
      next += dt;
      if (next + dt < start) next = start + dt;  // fell behind: skip, do not burst
      if (after) after(start);
    }
  };
  double last_fresh = 0.0;  // the start of the last cycle that took a frame: its arrival
  run_until(0.5, true, [&](double start) {
    EXPECT_LE(held_percent(b), mid) << "t = " << start;
    last_fresh = start;
  });
  ASSERT_EQ(held_percent(b), mid);
  EXPECT_GT(b.stats().late_cycles, 0);
  EXPECT_GT(b.stats().max_lateness_us, 1e6 * (cost - dt));

  double zero_at = -1.0;
  b.received().clear();
  run_until(last_fresh + 0.6, false, [&](double start) {
    if (zero_at < 0.0 && b.stats().last_delta == 0.0) zero_at = start;
    EXPECT_LE(held_percent(b), mid) << "t = " << start;
  });
  ASSERT_GT(zero_at, 0.0);
  EXPECT_GT(zero_at - last_fresh, options.max_skeleton_age_s - 1e-9);
  EXPECT_LE(zero_at - last_fresh, options.max_skeleton_age_s + cost + dt + 1e-9);
  const auto zero = std::find_if(b.received().begin(), b.received().end(), [](const auto& r) { return r.message.percent == 0; });
  ASSERT_NE(zero, b.received().end());
  EXPECT_LE(zero->t - zero_at, 1.0 / options.message_rate_hz + cost + 1e-9);
  EXPECT_EQ(b.stats().cycles, cycles);
  std::printf("[ bridge   ] fault slow solver (%.1f ms per solve, cycle %.1f ms): %ld of %ld cycles late, worst %.1f ms; "
              "skeleton cut stopped %.3f s after the last frame (max age %.3f s), zero sent %.3f s later\n",
              cost * 1e3, dt * 1e3, b.stats().late_cycles, cycles, b.stats().max_lateness_us / 1e3, zero_at - last_fresh,
              options.max_skeleton_age_s, zero->t - zero_at);
}

// 10⁵ garbage datagrams (the seeded kinds of fuzzed_datagram, on both feeds) between valid
// ones: every one dropped and counted, δ the person's in every message.
TEST(BridgeFaults, HundredThousandGarbageDatagramsNeverChangeDelta) {
  constexpr long kGarbage = 100000;
  constexpr int kPerCycle = 20;  // within the socket buffers between two reads
  SteppedBridge b(irb140(), cycle_options(), closed_form());
  b.connect_client();
  int mid = 0;
  const SkeletonMessage person = mid_person(&mid);
  b.run_until(0.1, feed(b, person));
  b.received().clear();
  long joints = 0, skeletons = 0;
  for (long k = 0; k < kGarbage; ++k) {
    test::Randomizer rng("BridgeFaults.Garbage", static_cast<std::uint64_t>(k));
    const bool to_joints = rng.chance(0.5);
    int kind = 0;
    const std::string bytes = fuzzed_datagram(rng, to_joints, kind);
    if (to_joints) {
      b.send_joint_bytes(bytes);
      ++joints;
    } else {
      b.send_skeleton_bytes(bytes);
      ++skeletons;
    }
    if (k % kPerCycle == kPerCycle - 1) {
      feed(b, person)();
      b.cycle();
      ASSERT_EQ(held_percent(b), mid) << "garbage changed δ at datagram " << k;
    }
  }
  b.run_until(b.t() + 0.2, feed(b, person));
  const ServerStats s = b.stats();
  EXPECT_EQ(s.joint_rejected_total(), joints);
  EXPECT_EQ(s.skeleton_rejected_total(), skeletons);
  ASSERT_GT(b.received().size(), 10u);
  for (const auto& r : b.received()) EXPECT_EQ(r.message.percent, mid) << "t = " << r.t;
  std::printf("[ bridge   ] fault garbage: %ld datagrams (%ld joint, %ld skeleton) over %ld cycles, all dropped, "
              "%zu messages all %d %%\n", kGarbage, joints, skeletons, s.cycles, b.received().size(), mid);
}

long open_descriptors() {
  long n = 0;
  for (const auto& entry : fs::directory_iterator("/proc/self/fd")) n += entry.is_symlink() ? 1 : 0;
  return n;
}

// 200 connections in waves of the listen backlog, some sending garbage, some reset at once:
// each new one replaces the last and is sent the current value, which is never above the
// person's; the loop never misses a cycle, no descriptor leaks, and the real controller,
// reconnecting, gets the person's value at once.
TEST(BridgeFaults, AFloodOfConnectionsNeverRaisesDeltaOrLeaks) {
  constexpr int kWaves = 50, kPerWave = 4;
  SteppedBridge b(irb140(), cycle_options(), closed_form());
  b.connect_client();
  int mid = 0;
  const SkeletonMessage person = mid_person(&mid);
  b.run_until(0.2, feed(b, person));
  b.kill_client();
  const long descriptors = open_descriptors();
  const long connections = b.stats().connections;
  const long cycles_before = b.stats().cycles;
  long cycles = 0, lines = 0;
  for (int wave = 0; wave < kWaves; ++wave) {
    std::vector<Socket> flood;
    for (int i = 0; i < kPerWave; ++i) flood.push_back(start_connect("127.0.0.1", b.server().controller_port()));
    const long expected = connections + static_cast<long>(wave + 1) * kPerWave;
    for (int k = 0; k < 2000 && b.stats().connections < expected; ++k) {
      feed(b, person)();
      b.cycle();
      ++cycles;
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    ASSERT_EQ(b.stats().connections, expected) << "wave " << wave;
    for (size_t i = 0; i < flood.size(); ++i) {
      if (i % 4 == 1) {
        const char junk[] = "SPEED 100 0\n\x01\xff garbage";
        (void)::send(flood[i].fd(), junk, sizeof junk - 1, MSG_NOSIGNAL);
      }
      if (i % 4 == 2) set_abortive_close(flood[i]);
      char buffer[512];
      const ssize_t n = ::recv(flood[i].fd(), buffer, sizeof buffer, MSG_DONTWAIT);
      LineFramer framer;
      if (n > 0) {
        framer.feed(buffer, static_cast<size_t>(n), [&](std::string_view line) {
          SpeedMessage m;
          ASSERT_EQ(parse_speed(line, m), Rejection::None) << line;
          EXPECT_LE(m.percent, mid) << "wave " << wave;
          ++lines;
        }, [] { ADD_FAILURE() << "an over-long line"; });
      }
    }
  }
  feed(b, person)();
  b.cycle();
  ++cycles;
  EXPECT_EQ(b.stats().cycles - cycles_before, cycles) << "a cycle was missed";
  EXPECT_LE(open_descriptors(), descriptors + 1) << "descriptors leak (the last connection may stay open)";
  b.connect_client();
  ASSERT_FALSE(b.received().empty());
  EXPECT_EQ(b.received().front().message.percent, mid) << "the controller gets the current value at once";
  EXPECT_GT(lines, 0);
  std::printf("[ bridge   ] fault connection flood: %d connections over %ld cycles, %ld SPEED lines read by them, all "
              "<= %d %%, descriptors %ld -> %ld\n", kWaves * kPerWave, cycles, lines, mid, descriptors, open_descriptors());
}

// ---------------------------------------------------------------- the case study over sockets

// The simulated controller, one cycle at a time on the rig's clock.
struct SteppedController {
  SteppedController(SteppedBridge& b, const pc::PathPreview& path, double apply_delay) : bridge(b), controller(path, [&] {
    ControllerOptions o;
    o.speed_port = b.server().controller_port();
    o.joint_port = b.server().joint_port();
    o.apply_delay_s = apply_delay;
    return o;
  }()) {}
  /// Connects at the rig's current time (the server accepts and sends the value at once).
  void connect() {
    wait([&] {
      controller.receive(bridge.t());
      bridge.take_inputs();
      return controller.connected() && bridge.stats().connections == 1;
    });
    read_all(bridge.t());
  }
  /// Reads, at time t, until it has every line the bridge sent.
  void read_all(double t) {
    wait([&] {
      controller.receive(t);
      return controller.stats().messages >= bridge.stats().messages_sent;
    });
  }
  static void wait(const std::function<bool()>& done) {
    for (int k = 0; k < 40000 && !done(); ++k) std::this_thread::sleep_for(std::chrono::microseconds(50));
    ASSERT_TRUE(done()) << "loopback delivery between the bridge and the controller";
  }
  SteppedBridge& bridge;
  SimulatedController controller;
};

/// δ per cycle (t ≥ 0) of the in-process case study.
std::vector<double> simulated_deltas(const sim::JointPath& path, const pc::SkeletonTrajectory& person,
                                     const CycleOptions& law_options, const sim::CaseStudyOptions& o,
                                     std::vector<sim::CaseStudySample>* history = nullptr) {
  ClosedFormSolver solver;
  pc::PaperLaw law("eq14-sound", path.robot(), law_options, solver);
  std::vector<sim::CaseStudySample> h;
  sim::simulate(path, &person, pc::default_body(), law, o, &h);
  std::vector<double> deltas;
  for (const sim::CaseStudySample& s : h) deltas.push_back(s.delta_computed);
  if (history) *history = std::move(h);
  return deltas;
}

// The bridge, the simulated controller and a tracker over loopback, on one virtual clock, give
// the δ sequence of the in-process case study (sim::simulate, same law) to the last bit: the
// PC step is one, and the wire formats carry doubles exactly. The operator stands next to the
// path, where the look-ahead changes δ at the ramps (checked: without it the sequence differs).
TEST(BridgeCaseStudy, SameDeltaSequenceAsTheSimulation) {
  const sim::JointPath& path = test::short_case_study_path();
  // The hand over the path, where the robot slows down and stops.
  const pc::SkeletonTrajectory person = test::static_operator({0.92, 0.0}, 1.0, {0.57, 0.0, -0.05}, 20.0);
  CycleOptions law_options = cycle_options();
  law_options.capsule_rule = CapsuleRule::Sound;
  law_options.max_obstacles = 64;
  sim::CaseStudyOptions sim_options;
  sim_options.horizon = 6.0;  // the operator stays: the robot stops there for good
  std::vector<sim::CaseStudySample> expected;
  const std::vector<double> deltas = simulated_deltas(path, person, law_options, sim_options, &expected);
  sim::CaseStudyOptions printed = sim_options;
  printed.lookahead = 0.0;
  ASSERT_NE(simulated_deltas(path, person, law_options, printed), deltas) << "the look-ahead must matter here";

  ServerOptions options;
  options.cycle_s = sim_options.dt;
  options.message_rate_hz = sim_options.message_rate_hz;
  options.resume_distance = sim_options.resume_distance;
  // The simulation's pre-roll: the PC and the link run before the robot starts.
  const double pre_roll = 1.0 / sim_options.message_rate_hz + sim_options.t_comm + sim_options.dt;
  const long first = -static_cast<long>(std::ceil(pre_roll / sim_options.dt));
  SteppedBridge b(path.robot(), law_options, closed_form(), options, nullptr, &path, first);
  SteppedController robot(b, path, sim_options.t_comm);
  robot.connect();

  size_t i = 0;
  int stops = 0;
  while (i < expected.size()) {
    const double t = b.t();
    const double tau = robot.controller.tau();
    robot.controller.send_state();
    const pc::SkeletonFrame* f = person.latest(t);
    SkeletonMessage frame = nobody();
    frame.persons = f != nullptr ? 1 : 0;
    if (f != nullptr) frame.person[0] = *f;
    b.send_skeleton(frame);
    b.cycle();
    robot.read_all(t);
    if (t >= 0.0) {
      const sim::CaseStudySample& e = expected[i++];
      ASSERT_EQ(e.t, t);
      ASSERT_EQ(tau, e.tau) << "t = " << t;
      ASSERT_EQ(b.stats().last_delta, e.delta_computed) << "t = " << t;
      stops += e.delta_computed == 0.0;
    }
    if (robot.controller.advance(t, sim_options.dt)) break;
  }
  EXPECT_EQ(i, expected.size());
  EXPECT_GT(stops, 0) << "the operator must cause a stop for this test to mean anything";
  EXPECT_GT(b.stats().lookahead_cycles, 0) << "the bridge ran the look-ahead";
  EXPECT_EQ(b.stats().joint_rejected_total(), 0);
  EXPECT_EQ(robot.controller.stats().malformed, 0);
}

// Without the path time the bridge has no look-ahead, and says so once.
TEST(BridgeServer, JointStatesWithoutPathTimeGetNoLookaheadAndTheLogSaysSo) {
  const sim::JointPath& path = test::full_case_study_path();
  SteppedBridge b(path.robot(), cycle_options(), closed_form(), {}, nullptr, &path);
  JointState state;
  path.evaluate(1.0, state.q, state.qdot_nom);
  b.run_until(0.1, [&] {
    b.send_joints(state);
    b.send_skeleton(nobody());
  });
  EXPECT_EQ(b.stats().lookahead_cycles, 0);
  state.tau = 1.0;
  b.run_until(0.2, [&] {
    b.send_joints(state);
    b.send_skeleton(nobody());
  });
  EXPECT_EQ(b.stats().lookahead_cycles, 25);
  const std::string log = b.log();
  EXPECT_NE(log.find("joint states carry no path time (T tau): no look-ahead"), std::string::npos) << log;
}

// ---------------------------------------------------------------- the person's motion

/// Every obstacle the law got carries velocity v at both ends (tol) or, `measured` false, none.
void expect_obstacle_velocity(const pc::LawInput& in, bool measured, const Vector3& v, const std::string& ctx) {
  ASSERT_GT(in.obstacle_count, 0) << ctx;
  for (int o = 0; o < in.obstacle_count; ++o) {
    const Obstacle& ob = in.obstacles[o];
    ASSERT_EQ(ob.has_velocity, measured) << "obstacle " << o << ", " << ctx;
    if (!measured) continue;
    EXPECT_LE((ob.v0 - v).norm(), 1e-9) << "obstacle " << o << ", " << ctx;
    EXPECT_LE((ob.v1 - v).norm(), 1e-9) << "obstacle " << o << ", " << ctx;
  }
}

// SKELETON datagrams of a person moving at constant velocity, one per 32 ms (the tracker's
// frames on the 4 ms grid): from the N-th frame on the law's capsules carry that velocity, the
// age is the time since the frame arrived, and a change of the person count starts anew.
TEST(BridgeServer, VelocityOfAMovingSkeletonReachesTheLaw) {
  CycleOptions o = cycle_options();
  o.human_motion.model = HumanMotion::Measured;
  SteppedBridge b(irb140(), o, closed_form());
  const Vector3 c(1.5, 0.5, 0.4), v(-0.6, 0.2, 0.1);
  const int every = 8;
  const int needed = pc::SkeletonVelocityOptions{}.frames;
  int frames = 0;
  double frame_t = 0.0;
  for (int k = 0; k < 10 * every; ++k) {
    b.send_joints(test_joints());
    if (k % every == 0) {
      b.send_skeleton(person_at(c + b.t() * v));
      ++frames;
      frame_t = b.t();
    }
    const double t = b.t();
    b.cycle();
    const pc::LawInput& in = b.server().last_law_input();
    const std::string ctx = "cycle " + std::to_string(k) + ", frames " + std::to_string(frames);
    ASSERT_EQ(in.obstacle_count, pc::default_body().size()) << ctx;
    EXPECT_NEAR(in.obstacle_age, t - frame_t, 1e-9) << ctx;
    expect_obstacle_velocity(in, frames >= needed, v, ctx);
  }
  b.send_joints(test_joints());
  b.send_skeleton(nobody());
  b.cycle();
  EXPECT_EQ(b.server().last_law_input().obstacle_count, 0);
  for (int k = 0; k < needed * every; ++k) {
    b.send_joints(test_joints());
    if (k % every == 0) b.send_skeleton(person_at(c + b.t() * v));
    b.cycle();
    expect_obstacle_velocity(b.server().last_law_input(), k >= (needed - 1) * every, v,
                             "after nobody, cycle " + std::to_string(k));
  }
}

// A replayed recording feeds the same estimator, with the recording's own frame times.
TEST(BridgeServer, ReplayedFramesCarryTheirVelocity) {
  const Vector3 c(1.5, -0.5, 0.3), v(0.3, 0.4, -0.2);
  std::vector<pc::SkeletonFrame> frames(30);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    frames[k].t = 0.001 + static_cast<double>(k) / 30.0;  // off the 4 ms grid: no tie at a frame
    for (Vector3& j : frames[k].joint) j = c + frames[k].t * v;
  }
  const pc::SkeletonTrajectory replay(frames);
  SteppedBridge b(irb140(), cycle_options(), closed_form(), {}, &replay);
  JointState moving = test_joints();
  b.send_joints(moving);
  b.cycle();  // the first joint state: at rest
  const double origin = b.t();
  const int needed = pc::SkeletonVelocityOptions{}.frames;
  while (b.t() - origin < 0.5) {
    moving.q[0] += 1e-4;
    b.send_joints(moving);
    const double t_replay = b.t() - origin;
    b.cycle();
    const pc::LawInput& in = b.server().last_law_input();
    const pc::SkeletonFrame* f = replay.latest(t_replay);
    if (f == nullptr) {
      EXPECT_EQ(in.obstacle_count, 0) << "before the first frame";
      continue;
    }
    const int seen = static_cast<int>(f - replay.frames().data()) + 1;
    EXPECT_NEAR(in.obstacle_age, t_replay - f->t, 1e-9) << "t " << t_replay;
    expect_obstacle_velocity(in, seen >= needed, v, "replay t " + std::to_string(t_replay));
  }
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
  const CliRun urdf = run_serve({"--port", "0", "--joint-port", "0", "--skeleton-port", "0", "--duration", "0.1",
                                 "--robot", "data/robots/abb_irb140_urdf.json"});
  EXPECT_EQ(urdf.code, 0) << urdf.err;
  EXPECT_EQ(urdf.err, "");
}

TEST(BridgeCli, HumanMotionOptionsAreAccepted) {
  if (cli_path().empty() || !fs::exists(cli_path())) GTEST_SKIP() << "pathsafe executable not built";
  for (const char* model : {"none", "worst-case", "measured"}) {
    const CliRun r = run_serve({"--port", "0", "--joint-port", "0", "--skeleton-port", "0", "--duration", "0.1",
                                "--human-motion", model, "--human-speed", "2.0", "--human-acceleration", "3",
                                "--intrusion", "0.1", "--sensing-uncertainty", "0.02", "--robot-uncertainty", "0"});
    EXPECT_EQ(r.code, 0) << model << ": " << r.err;
    EXPECT_EQ(r.err, "") << model;
  }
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
      {{"--robot", "tests/data/bad/robot_floating_joint.json"}, "floating_joint.urdf: joint \"j2\".type"},
      {{"--formulation", "eq99"}, "eq99"},
      {{"--solver", "nope"}, "nope"},
      {{"--capsule-rule", "round"}, "round"},
      {{"--rate", "0"}, "rate"},
      {{"--max-skeleton-age", "-1"}, "skeleton age"},
      {{"--port", "70000"}, "--port"},
      {{"--address", "not-an-ip"}, "not-an-ip"},
      {{"--port", port}, port},
      {{"--replay", bad_csv.string()}, "bad_skeleton.csv"},
      {{"--human-motion", "sideways"}, "--human-motion"},
      {{"--human-speed", "-1"}, "--human-speed"},
      {{"--human-acceleration", "nan"}, "--human-acceleration"},
      {{"--intrusion", "abc"}, "--intrusion"},
      {{"--sensing-uncertainty", "-0.01"}, "--sensing-uncertainty"},
      {{"--robot-uncertainty", "inf"}, "--robot-uncertainty"},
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

#endif  // PATHSAFE_HAS_BRIDGE && PATHSAFE_HAS_CERES
