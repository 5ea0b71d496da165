// The case study of section IV as a closed loop (sim/include/pathsafe/sim/case_study.hpp):
// the nominal law against the analytic trapezoid time, δ = 1 with nobody there, the stop and
// the hysteresis in front of a static operator, eq. 14 `sound` under the modelled latency
// (and what leaving t_comm out of the braking time does), violations of a moving operator
// counted and reported, SpeedRefresh never rounding up, every law running, and the
// `pathsafe case-study` command's files and bad input.
//
// Most tests use the first iteration of the listing only (4 targets, 2.8 s) to stay fast; the
// tests that need the whole cycle say so.

#include "pathsafe/config.hpp"

#if PATHSAFE_HAS_CERES

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pathsafe/cycle.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/sim/case_study.hpp"
#include "pathsafe/sim/case_study_path.hpp"
#include "pathsafe/sim/operator.hpp"
#include "pathsafe/pc/scaling_law.hpp"
#include "pathsafe/pc/skeleton.hpp"
#include "pathsafe/pc/speed_link.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "support/case_study_paths.hpp"
#include "support/randomizer.hpp"
#include "support/process.hpp"
#include "support/urdf_writer.hpp"
#if PATHSAFE_HAS_GLPK
#include "pathsafe/solvers/glpk.hpp"
#endif

namespace pathsafe {
namespace {

namespace fs = std::filesystem;
using sim::CaseStudyOptions;
using sim::CaseStudySample;
using sim::CaseStudySummary;
using test::cli_path;
using test::slurp;
using test::source_dir;
using CliRun = test::ProcessRun;

fs::path scratch_dir() { return test::scratch_dir("case_study"); }

std::string path_file() { return test::case_study_path_file(); }

const sim::JointPath& full_path() { return test::full_case_study_path(); }
const sim::JointPath& short_path() { return test::short_case_study_path(); }

// eq. 14 through the library's cycle, with the latency allowances of the braking time given.
struct Eq14Law {
  ClosedFormSolver solver;
  std::unique_ptr<pc::PaperLaw> law;
  Eq14Law(CapsuleRule rule, double t_react, double t_comm, const Robot& robot) {
    CycleOptions o;
    o.formulation = Formulation::Eq14;
    o.capsule_rule = rule;
    o.t_react = t_react;
    o.t_comm = t_comm;
    o.max_obstacles = pc::default_body().size();
    law = std::make_unique<pc::PaperLaw>(rule == CapsuleRule::Sound ? "eq14-sound" : "eq14-nearest", robot, o, solver);
  }
};

// The analytic time of a fine-point MoveL (trapezoid, or triangle when too short), written
// here from the kinematics of constant acceleration, independently of the library.
double trapezoid_time(double length, double v, double a) {
  if (length <= 0.0) return 0.0;
  if (length >= v * v / a) return length / v + v / a;
  return 2.0 * std::sqrt(length / a);
}

TEST(CaseStudy, NominalFinishesTheCycleInItsAnalyticTime) {
  const sim::CaseStudyPath cs = sim::load_case_study_path(path_file());
  const double line = (cs.p1 - cs.p0).norm();
  // The listing: 2 lines and 2 offset steps per iteration, the last step not followed by a line.
  const int lines = 2 * cs.iterations, steps = 2 * cs.iterations - 1;
  const double analytic = lines * trapezoid_time(line, cs.speed, cs.acceleration) +
                          steps * trapezoid_time(cs.step, cs.speed, cs.acceleration);
  EXPECT_NEAR(analytic, 47.8, 1e-9);  // data/case_study/README.md, "Nominal cycle time"

  pc::NominalLaw law(full_path().robot());
  CaseStudyOptions o;
  std::vector<CaseStudySample> history;
  const CaseStudySummary s = sim::simulate(full_path(), nullptr, pc::default_body(), law, o, &history);
  ASSERT_TRUE(s.finished);
  // τ advances by Δt per cycle at δ = 1: the cycle on which τ reaches the analytic time.
  const double expected = std::ceil(analytic / o.dt - 1e-6) * o.dt;
  EXPECT_NEAR(s.completion_time_s, expected, 1e-9);
  EXPECT_EQ(s.stops, 0);
  EXPECT_EQ(s.time_stopped_s, 0.0);
  ASSERT_FALSE(history.empty());
  // The last target, Offs(p0, −310 mm, 0, 0), reached to within the last 4 ms of the ramp.
  EXPECT_NEAR(history.back().tcp.x(), cs.p0.x() - 31 * cs.step, 1e-4);
  EXPECT_NEAR(history.back().tcp.y(), cs.p0.y(), 1e-4);
}

// Nobody in the cell: every safety law computes and applies δ = 1 at every cycle (the PC's
// pre-roll has delivered a message before the motion starts) and finishes in nominal time.
TEST(CaseStudy, NoOperatorMeansDeltaOneThroughout) {
  const sim::JointPath& path = short_path();
  const Robot& robot = path.robot();
  const CaseStudyOptions o;
  pc::NominalLaw nominal(robot);
  const double nominal_time = sim::simulate(path, nullptr, pc::default_body(), nominal, o).completion_time_s;

  Eq14Law nearest(CapsuleRule::Nearest, o.t_react, o.t_comm, robot), sound(CapsuleRule::Sound, o.t_react, o.t_comm, robot);
  pc::ZoneLaw zone(robot, pc::ZoneParameters{});
  pc::SsmLaw ssm(robot, pc::SsmParameters{});
  ClosedFormSolver eq12_solver;
  CycleOptions eq12_options;
  eq12_options.formulation = Formulation::Eq12;
  eq12_options.t_react = o.t_react;
  eq12_options.t_comm = o.t_comm;
  pc::PaperLaw eq12("eq12", robot, eq12_options, eq12_solver);
  const pc::SkeletonTrajectory nobody;  // empty: the same as nullptr
  for (pc::ScalingLaw* law : std::vector<pc::ScalingLaw*>{&zone, &ssm, nearest.law.get(), sound.law.get(), &eq12}) {
    std::vector<CaseStudySample> history;
    const CaseStudySummary s = sim::simulate(path, &nobody, pc::default_body(), *law, o, &history);
    ASSERT_TRUE(s.finished) << law->name();
    EXPECT_NEAR(s.completion_time_s, nominal_time + (law->drives_joints() ? std::lround(o.t_comm / o.dt) * o.dt : 0.0),
                1e-9)
        << law->name();
    int not_one = 0;
    for (const CaseStudySample& h : history) not_one += h.delta_computed != 1.0 || h.delta_applied != 1.0;
    EXPECT_EQ(not_one, 0) << law->name();
    EXPECT_EQ(s.stops, 0) << law->name();
    EXPECT_EQ(s.law_stops, 0) << law->name();
    EXPECT_EQ(s.criterion_violations, 0) << law->name();
    EXPECT_FALSE(std::isfinite(s.min_clearance_m)) << law->name();
  }
}

// Sees what the PC hands the law each cycle; δ = 1 and no safety function, so the loop is nominal.
class RecordingLaw final : public pc::ScalingLaw {
 public:
  struct Seen {
    double t, age;
    int count;
    bool measured;
    Vector3 v;             ///< v0 of the first obstacle
    double spread;         ///< largest |v0 − v|, |v1 − v| over the obstacles [m/s]
  };
  std::string name() const override { return "recording"; }
  bool is_safety_law() const noexcept override { return false; }
  void compute(const pc::LawInput& in, pc::LawOutput& out) noexcept override {
    Seen s{in.t, in.obstacle_age, in.obstacle_count, in.obstacle_count > 0 && in.obstacles[0].has_velocity,
           in.obstacle_count > 0 ? in.obstacles[0].v0 : Vector3::Zero(), 0.0};
    for (int o = 0; o < in.obstacle_count; ++o) {
      s.measured = s.measured && in.obstacles[o].has_velocity;
      s.spread = std::max({s.spread, (in.obstacles[o].v0 - s.v).norm(), (in.obstacles[o].v1 - s.v).norm()});
    }
    seen.push_back(s);
    out.status = Status::Optimal;
    out.delta = 1.0;
    out.min_clearance = std::numeric_limits<double>::infinity();
    out.compute_us = 0.0;
  }
  std::vector<Seen> seen;
};

// The PC reads the latest frame (zero-order hold), estimates the joints' velocities from the
// frames it has seen (pc::SkeletonVelocity) and hands the law the capsules with them from the
// 5th frame on, and the frame's age t − t_frame.
TEST(CaseStudy, ThePcHandsTheLawTheOperatorsVelocityAndTheFramesAge) {
  const Vector3 c(3.0, 3.0, 0.0), v(0.2, -0.1, 0.05);
  std::vector<pc::SkeletonFrame> frames(100);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    frames[k].t = 0.0005 + static_cast<double>(k) / 30.0;  // off the 4 ms grid
    for (Vector3& j : frames[k].joint) j = c + frames[k].t * v;
  }
  const pc::SkeletonTrajectory person(frames);
  RecordingLaw law;
  law.seen.reserve(4096);
  sim::simulate(short_path(), &person, pc::default_body(), law, CaseStudyOptions{});
  const int needed = pc::SkeletonVelocityOptions{}.frames;
  int checked = 0;
  for (const RecordingLaw::Seen& s : law.seen) {
    const pc::SkeletonFrame* f = person.latest(s.t);
    if (f == nullptr) {
      EXPECT_EQ(s.count, 0) << "t " << s.t;
      continue;
    }
    const int seen_frames = static_cast<int>(f - person.frames().data()) + 1;
    ASSERT_EQ(s.count, pc::default_body().size()) << "t " << s.t;
    EXPECT_NEAR(s.age, s.t - f->t, 1e-12) << "t " << s.t;
    ASSERT_EQ(s.measured, seen_frames >= needed) << "t " << s.t << ", frame " << seen_frames;
    if (s.measured) {
      EXPECT_LE((s.v - v).norm(), 1e-9) << "t " << s.t;
      EXPECT_LE(s.spread, 1e-9) << "t " << s.t;
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}

// The operator stands with the right hand on the first line of the path, then withdraws the
// arm and steps back (t = 12 … 14 s). Under eq. 15 the robot slows down as it closes in
// (δ ∝ clearance) until δ < 1 %, which SpeedRefresh sends as 0: a stop before contact, which
// engages the hysteresis. It stays stopped while the hand is there and resumes on the first
// cycle at which the clearance reaches the resume distance (within one tracker frame), not
// before; a larger resume distance resumes later. The zone law (a stop at its protective
// field) shows the same hysteresis from farther away.
TEST(CaseStudy, StaticOperatorInThePathStopsBeforeContactAndResumesAtTheResumeDistance) {
  const sim::JointPath& path = short_path();
  const Vector3 target(0.57, 0.0, -0.05);  // the hand sphere covers the line p0 → p1
  const Eigen::Vector2d stand(0.92, 0.0), back(1.8, 0.0);
  const double heading = M_PI;
  const std::vector<sim::OperatorKey> keys = {{-1.0, stand, heading, 1.0, target},
                                              {12.0, stand, heading, 1.0, target},
                                              {14.0, back, heading, 0.0, target},
                                              {60.0, back, heading, 0.0, target}};
  const pc::SkeletonTrajectory person = sim::animate(sim::OperatorParameters{}, sim::CellLayout{}, keys);

  for (const bool zone : {false, true}) {
  double previous_resume = -1.0;
  // Zone: above its protective field (0.40 m), or the field, not the hysteresis, holds the stop.
  for (double resume_distance : zone ? std::vector<double>{0.5, 0.7} : std::vector<double>{0.25, 0.45}) {
    CaseStudyOptions o;
    o.resume_distance = resume_distance;
    o.horizon = 40.0;
    Eq14Law eq14(CapsuleRule::Sound, o.t_react, o.t_comm, path.robot());
    pc::ZoneLaw zone_law(path.robot(), pc::ZoneParameters{});
    pc::ScalingLaw& law = zone ? static_cast<pc::ScalingLaw&>(zone_law) : *eq14.law;
    std::vector<CaseStudySample> h;
    const CaseStudySummary s = sim::simulate(path, &person, pc::default_body(), law, o, &h);
    SCOPED_TRACE(law.name() + ", resume distance " + std::to_string(resume_distance));
    ASSERT_TRUE(s.finished);
    EXPECT_GE(s.stops, 1);
    EXPECT_GT(s.min_clearance_m, 0.0) << "contact";
    EXPECT_EQ(s.criterion_violations, 0);

    // k0: the hysteresis engages (δ computed 0); k1: the first cycle after it with δ > 0.
    size_t k0 = 0;
    while (k0 < h.size() && h[k0].delta_computed > 0.0) ++k0;
    ASSERT_LT(k0, h.size()) << "δ never reached 0: the hysteresis was not exercised";
    size_t k1 = k0;
    while (k1 < h.size() && h[k1].delta_computed == 0.0) ++k1;
    ASSERT_LT(k1, h.size()) << "never resumed";
    EXPECT_GT(h[k1].t, 12.0) << "resumed while the hand was still on the path";
    // The robot stands still while held, so the true clearance is the PC's up to the tracker's
    // zero-order hold (the person moving away: the true clearance is the larger one).
    EXPECT_GE(h[k1].min_clearance, resume_distance - 1e-9);
    size_t cross = k0;
    while (cross < k1 && h[cross].min_clearance < resume_distance) ++cross;
    EXPECT_LE(h[k1].t - h[cross].t, 1.0 / 30.0 + 2 * o.dt) << "held longer than the resume distance requires";
    // While held, the robot does not move: applied δ is 0 from one link delay after k0 on.
    for (size_t k = k0; k < k1; ++k) {
      if (h[k].t >= h[k0].t + o.t_comm + 2.0 / o.message_rate_hz) {
        ASSERT_EQ(h[k].delta_applied, 0.0) << h[k].t;
      }
    }
    EXPECT_GT(h[k1].t, previous_resume);
    previous_resume = h[k1].t;
  }
  }
}

// Static operators (seeded random poses around the path, and case 0 with the hand on the
// path) under the modelled latency: the PC sees each pose from before the motion starts, δ
// travels as SpeedRefresh at 10 Hz with t_comm = 0.1 s. eq. 14 `sound` with t_react + t_comm
// in its braking time never violates the criterion (eq. 2 with the braking time in force, at
// every 4 ms sample). Two ways of leaving the latency out are measured: a PC that ignores
// t_comm (braking time t_b + t_react, look-ahead 2/rate only), and the loop exactly as
// printed (no look-ahead: a δ computed at a fine point is still in force on the ramp). Both
// counts are reported; the second must show violations. The first need not: the rows'
// f = d² is (1 + 2ρ/d) times stricter than the exact criterion's ‖c − r‖² − ρ², more than
// the factor 1.17 that t_comm adds to the braking time, so its effect shows as a smaller
// worst margin (asserted) rather than as violations.
TEST(CaseStudy, StaticOperatorWithLatencyEq14SoundNeverViolatesTheCriterion) {
  const sim::JointPath& path = short_path();
  const Robot& robot = path.robot();
  const int count = test::test_count(6);
  int without_t_comm = 0, without_lookahead = 0, stopped_cases = 0, closer_without_t_comm = 0;
  std::ostringstream cases;
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("CaseStudy.StaticOperatorWithLatency", static_cast<std::uint64_t>(k));
    Eigen::Vector2d pelvis(0.92, 0.0);
    double reach = 1.0;
    Vector3 target(0.57, 0.0, -0.05);
    if (k > 0) {  // the hand over the path, where the robot slows down without stopping
      const double a = rng.uniform(-0.8, 0.8), r = rng.uniform(0.5, 0.8);
      pelvis = Eigen::Vector2d(0.6 + r * std::cos(a), r * std::sin(a));
      reach = rng.uniform(0.7, 1.0);
      target = Vector3(rng.uniform(0.55, 0.65), rng.uniform(-0.1, 0.1), rng.uniform(0.05, 0.25));
    }
    CaseStudyOptions o;
    o.horizon = 10.0;
    const pc::SkeletonTrajectory person = test::static_operator(pelvis, reach, target, o.horizon + 1.0);

    Eq14Law sound(CapsuleRule::Sound, o.t_react, o.t_comm, robot);
    std::vector<CaseStudySample> h;
    const CaseStudySummary s = sim::simulate(path, &person, pc::default_body(), *sound.law, o, &h);
    EXPECT_EQ(s.criterion_violations, 0) << rng.context() << " worst " << s.criterion_worst_margin_m;
    stopped_cases += s.time_stopped_s > 0.0;

    Eq14Law no_comm(CapsuleRule::Sound, o.t_react, 0.0, robot);  // the link still delays 0.1 s
    CaseStudyOptions ignores_t_comm = o;
    ignores_t_comm.lookahead = 2.0 / o.message_rate_hz;
    std::vector<CaseStudySample> h_comm;
    const int v_comm =
        sim::simulate(path, &person, pc::default_body(), *no_comm.law, ignores_t_comm, &h_comm).criterion_violations;
    without_t_comm += v_comm;
    const auto worst_margin = [](const std::vector<CaseStudySample>& x) {
      double m = std::numeric_limits<double>::infinity();
      for (const CaseStudySample& c : x) m = std::min(m, c.criterion_margin);
      return m;
    };
    const double m_with = worst_margin(h), m_without = worst_margin(h_comm);
    closer_without_t_comm += std::isfinite(m_with) && m_without < m_with - 1e-9;

    CaseStudyOptions printed = o;
    printed.lookahead = 0.0;
    const int v_look = sim::simulate(path, &person, pc::default_body(), *sound.law, printed).criterion_violations;
    without_lookahead += v_look;
    cases << "  case " << k << ": min clearance " << s.min_clearance_m << " m, time " << s.completion_time_s
          << " s, stopped " << s.time_stopped_s << " s, worst margin " << m_with << " m; ignoring t_comm: " << v_comm << " violations, worst margin "
          << m_without << " m; without look-ahead: "
          << v_look << "\n";
  }
  std::cout << "[ report   ] static operators: " << count << " cases (" << stopped_cases
            << " with a stop); criterion violations at 4 ms samples: eq14-sound 0 by assertion, "
            << without_t_comm << " with t_comm left out (braking time and look-ahead), " << without_lookahead
            << " without the look-ahead (the loop as printed)\n"
            << cases.str();
  ::testing::Test::RecordProperty("violations_without_t_comm", without_t_comm);

  ::testing::Test::RecordProperty("violations_without_lookahead", without_lookahead);
  EXPECT_GT(closer_without_t_comm, 0) << "leaving t_comm out should bring the robot closer to violating eq. 2";
  EXPECT_GT(without_lookahead, 0) << "the ramps should show violations without the look-ahead";
}

// The scripted operator walks in and touches the moving tool. The paper's criterion ignores
// the person's own speed, so violations may occur under a 100 ms link: they are counted at
// every cycle where the history shows a negative margin while moving, reported in the
// summary with their worst margin, and the nominal law (no safety) shows many more.
TEST(CaseStudy, MovingOperatorViolationsAreCountedAndReported) {
  const sim::JointPath& path = full_path();
  const sim::CellLayout cell;
  const pc::SkeletonTrajectory person = sim::animate(sim::OperatorParameters{}, cell, sim::scripted_operator_keys(cell));
  const CaseStudyOptions o;
  Eq14Law sound(CapsuleRule::Sound, o.t_react, o.t_comm, path.robot());
  std::vector<CaseStudySample> h;
  const CaseStudySummary s = sim::simulate(path, &person, pc::default_body(), *sound.law, o, &h);
  ASSERT_TRUE(s.finished);
  int counted = 0;
  double worst = 0.0;
  for (const CaseStudySample& x : h)
    if (x.criterion_margin < 0.0) {
      ++counted;
      worst = std::min(worst, x.criterion_margin);
    }
  EXPECT_EQ(s.criterion_violations, counted);
  EXPECT_DOUBLE_EQ(s.criterion_worst_margin_m, worst);
  EXPECT_GT(s.completion_time_s, path.duration()) << "the operator should slow the robot down";

  pc::NominalLaw nominal(path.robot());
  const CaseStudySummary n = sim::simulate(path, &person, pc::default_body(), nominal, o);
  EXPECT_GT(n.criterion_violations, s.criterion_violations);
  EXPECT_LT(n.min_clearance_m, 0.0) << "the nominal robot should run into the hand";
  std::cout << "[ report   ] scripted operator: eq14-sound " << s.criterion_violations << " criterion violations (worst "
            << s.criterion_worst_margin_m << " m), " << s.iso_violations << " ISO; nominal " << n.criterion_violations
            << " (worst " << n.criterion_worst_margin_m << " m)\n";
  ::testing::Test::RecordProperty("eq14_sound_criterion_violations", s.criterion_violations);
}

// eq. 12 (and eq. 11 where an LP backend is built) on the case-study path: never singular
// (σ_min ≥ 0.154 along the whole path), never a stop without an operator, and they run with
// a static operator next to the path.
TEST(CaseStudy, Eq12AndEq11RunWithoutSingularityAlongThePath) {
  EXPECT_GE(full_path().report().min_sigma_min, 0.154 - 5e-4);
  const CaseStudyOptions o;
  ClosedFormSolver closed_form;
  CycleOptions c;
  c.formulation = Formulation::Eq12;
  c.t_react = o.t_react;
  c.t_comm = o.t_comm;
  c.max_obstacles = pc::default_body().size();
  pc::PaperLaw eq12("eq12", full_path().robot(), c, closed_form);
  const CaseStudySummary s = sim::simulate(full_path(), nullptr, pc::default_body(), eq12, o);
  EXPECT_TRUE(s.finished);
  EXPECT_EQ(s.law_stops, 0);
  EXPECT_NEAR(s.completion_time_s, full_path().duration() + std::lround(o.t_comm / o.dt) * o.dt, o.dt + 1e-9);

  const pc::SkeletonTrajectory person = test::static_operator({1.1, -0.3}, 0.5, {0.6, 0.0, 0.0}, 20.0);
  std::vector<pc::ScalingLaw*> laws{&eq12};
#if PATHSAFE_HAS_GLPK
  GlpkSimplexSolver glpk;
  CycleOptions c11 = c;
  c11.formulation = Formulation::Eq11;
  pc::PaperLaw eq11("eq11", short_path().robot(), c11, glpk);
  laws.push_back(&eq11);
#endif
  for (pc::ScalingLaw* law : laws) {
    const CaseStudySummary r = sim::simulate(short_path(), &person, pc::default_body(), *law, o);
    EXPECT_TRUE(r.finished) << law->name();
    EXPECT_EQ(r.law_stops, 0) << law->name();
    EXPECT_GT(r.completion_time_s, short_path().duration()) << law->name() << ": the operator should slow it";
  }
}

// SpeedRefresh p is the floor of 100 δ: never above δ, never more than 1 % below it.
TEST(SpeedRefresh, QuantizationNeverRoundsUpPastDelta) {
  const int count = test::test_count(20000);
  test::Randomizer rng("SpeedRefresh.Quantization", 0);
  std::vector<double> deltas = {0.0, 1.0, 1e-300, 0.01, 0.29, 0.57, 0.99, std::nextafter(1.0, 0.0)};
  for (int p = 0; p <= 100; ++p) {  // every exact percent and its neighbours
    deltas.push_back(p / 100.0);
    deltas.push_back(std::nextafter(p / 100.0, 0.0));
    deltas.push_back(std::nextafter(p / 100.0, 2.0));
  }
  for (int k = 0; k < count; ++k) deltas.push_back(rng.uniform(0.0, 1.0));
  for (double d : deltas) {
    if (d < 0.0 || d > 1.0) continue;
    const int p = pc::speed_percent(d);
    ASSERT_GE(p, 0);
    ASSERT_LE(p, 100);
    ASSERT_LE(p / 100.0, d) << "rounded up: δ = " << d << ", p = " << p << ", " << rng.context();
    ASSERT_GT(p / 100.0, d - 0.01 - 1e-12) << "more than 1 % below: δ = " << d << ", p = " << p;
  }
  EXPECT_EQ(pc::speed_percent(std::nan("")), 0);
  EXPECT_EQ(pc::speed_percent(-0.5), 0);
  EXPECT_EQ(pc::speed_percent(1.5), 100);
}

// The link over a seeded δ sequence offered every 4 ms: the percent applied at t is at most
// every δ offered in the 10 Hz window of the message in force (sent at the latest multiple
// of 0.1 s at or before t − t_comm), and exactly that window's minimum, floored.
TEST(SpeedRefresh, AppliedPercentIsTheFlooredMinimumOfTheWindowInForce) {
  const int count = test::test_count(5);
  const double dt = 0.004, rate = 10.0, t_comm = 0.1;
  const int per_message = 25, delay = 25;  // 0.1 s / 4 ms
  for (int c = 0; c < count; ++c) {
    test::Randomizer rng("SpeedRefresh.Window", static_cast<std::uint64_t>(c));
    pc::SpeedSender sender(rate);
    pc::SpeedDelay wire(t_comm, 0);
    std::vector<double> offered;
    for (int k = 0; k < 2000; ++k) {
      const double t = k * dt;
      // Plateaus, drops to 0 and noise, as a law produces.
      const double d = rng.chance(0.05) ? 0.0 : rng.chance(0.5) ? rng.uniform(0.0, 1.0) : (offered.empty() ? 1.0 : offered.back());
      offered.push_back(d);
      const int message = sender.offer(t, d);
      if (message >= 0) wire.push(t, message);
      const int applied = wire.applied_percent(t);
      const int send = ((k - delay) / per_message) * per_message;  // latest send cycle ≤ k − delay
      if (k - delay < 0) {
        EXPECT_EQ(applied, 0) << "before the first message arrives";
        continue;
      }
      double window_min = 1.0;
      for (int j = std::max(0, send - per_message + 1); j <= send; ++j) window_min = std::min(window_min, offered[static_cast<size_t>(j)]);
      if (send == 0) window_min = offered[0];
      ASSERT_LE(applied / 100.0, window_min) << "t = " << t << ", " << rng.context();
      ASSERT_EQ(applied, pc::speed_percent(window_min)) << "t = " << t << ", " << rng.context();
    }
  }
}

// ---- the command line ----

test::ProcessRun run_cli(std::vector<std::string> args) {
  args.insert(args.begin(), "case-study");
  return test::run_cli(args);
}

#define REQUIRE_CASE_STUDY_CLI()                                                    \
  do {                                                                              \
    if (cli_path().empty() || !fs::exists(cli_path())) GTEST_SKIP() << "pathsafe not built"; \
  } while (0)

int lines_of(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(CaseStudyCli, BadInputExitsTwoWithOneLineNamingTheFileAndField) {
  REQUIRE_CASE_STUDY_CLI();
  const std::string out = (scratch_dir() / "bad").string();
  const std::string nan_csv = source_dir() + "/tests/data/skeleton/nan.csv";
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> expect;  // substrings of the one-line message
  };
  const std::vector<Case> cases = {
      {{"--out", out, "--operator", nan_csv}, {"nan.csv", "line 4", "left_hand_y"}},
      {{"--out", out, "--operator", source_dir() + "/tests/data/skeleton/non_monotonic.csv"}, {"non_monotonic.csv", "line 5"}},
      {{"--out", out, "--operator", "no/such/operator.csv"}, {"no/such/operator.csv"}},
      {{"--out", out, "--path", "no/such/path.json"}, {"no/such/path.json"}},
      {{"--out", out, "--law", "nominal,bogus"}, {"--law", "bogus"}},
      {{"--out", out, "--t-comm", "-0.1"}, {"--t-comm"}},
      {{"--out", out, "--resume-distance", "nan"}, {"--resume-distance"}},
      {{"--out", out, "--monte-carlo", "-2"}, {"--monte-carlo"}},
      {{"--out", out, "--formulation", "eq99"}, {"--formulation"}},
      {{"--out", out, "--formulation", "exact", "--solver", "ipopt"}, {"--formulation"}},
      {{"--law", "nominal"}, {"--out"}},
  };
  for (const Case& c : cases) {
    const CliRun r = run_cli(c.args);
    std::string joined;
    for (const std::string& a : c.args) joined += a + " ";
    EXPECT_EQ(r.code, 2) << joined << "\n" << r.err;
    EXPECT_EQ(lines_of(r.err), 1) << joined << "\n" << r.err;
    for (const std::string& e : c.expect) EXPECT_NE(r.err.find(e), std::string::npos) << joined << "\n" << r.err;
  }
}

// One law over the whole cycle with the scripted operator: the files the command promises,
// and the same numbers as the library's loop (the violations are reported, not hidden).
TEST(CaseStudyCli, WritesSummaryAndHistoriesMatchingTheLibrary) {
  REQUIRE_CASE_STUDY_CLI();
  const fs::path dir = scratch_dir() / "eq14";
  const CliRun r = run_cli({"--out", dir.string(), "--law", "eq14-sound", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("eq14-sound"), std::string::npos) << r.out;

  const nlohmann::json summary = nlohmann::json::parse(slurp(dir / "summary.json"));
  ASSERT_TRUE(summary.is_array());
  ASSERT_EQ(summary.size(), 1u);
  const nlohmann::json& j = summary[0];
  for (const char* key : {"law", "completion_time_s", "productivity", "stops", "time_stopped_s", "min_clearance_m",
                          "criterion_violations", "criterion_worst_margin_m", "iso_violations", "iso_worst_margin_m",
                          "compute_us_median", "compute_us_p99"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["law"], "eq14-sound");

  const sim::CellLayout cell;
  const pc::SkeletonTrajectory person = sim::animate(sim::OperatorParameters{}, cell, sim::scripted_operator_keys(cell));
  const CaseStudyOptions o;
  Eq14Law sound(CapsuleRule::Sound, o.t_react, o.t_comm, full_path().robot());
  const CaseStudySummary s = sim::simulate(full_path(), &person, pc::default_body(), *sound.law, o);
  EXPECT_EQ(j["criterion_violations"].get<int>(), s.criterion_violations);
  EXPECT_EQ(j["iso_violations"].get<int>(), s.iso_violations);
  EXPECT_EQ(j["stops"].get<int>(), s.stops);
  EXPECT_NEAR(j["completion_time_s"].get<double>(), s.completion_time_s, 1e-9);
  EXPECT_NEAR(j["productivity"].get<double>(), full_path().duration() / s.completion_time_s, 1e-9);

  std::ifstream csv(dir / "eq14-sound.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,tau,delta_computed,delta_applied,min_clearance,tcp_x,tcp_y,tcp_z,q1,q2,q3,q4,q5,q6");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, s.cycles);
  EXPECT_TRUE(fs::exists(dir / "operator.csv"));
  EXPECT_NO_THROW(pc::load_skeleton_csv((dir / "operator.csv").string()));
}

// --monte-carlo on a one-iteration copy of the path: monte_carlo.json with a spread per law.
TEST(CaseStudyCli, MonteCarloWritesMeanAndSpreadPerLaw) {
  REQUIRE_CASE_STUDY_CLI();
  const fs::path dir = scratch_dir() / "mc";
  fs::create_directories(dir);
  nlohmann::json p = nlohmann::json::parse(slurp(path_file()));
  p["robot"] = source_dir() + "/data/robots/abb_irb140.json";
  p["iterations"] = 1;
  p["repetitions"] = 6;  // 6 × 2.8 s + returns: the random operators enter within the cycle
  std::ofstream(dir / "path.json") << p.dump();
  const CliRun r = run_cli({"--out", dir.string(), "--path", (dir / "path.json").string(), "--law", "nominal,eq14-sound",
                         "--monte-carlo", "3", "--seed", "7"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("monte carlo 3/3"), std::string::npos) << r.err;  // progress on stderr
  EXPECT_NE(r.out.find("monte carlo"), std::string::npos) << r.out;
  const nlohmann::json mc = nlohmann::json::parse(slurp(dir / "monte_carlo.json"));
  EXPECT_EQ(mc["runs"], 3);
  ASSERT_EQ(mc["laws"].size(), 2u);
  for (const nlohmann::json& law : mc["laws"]) {
    for (const char* key : {"completion_time_s", "productivity", "stops", "criterion_violations", "iso_violations"}) {
      ASSERT_TRUE(law.contains(key)) << key;
      EXPECT_LE(law[key]["min"].get<double>(), law[key]["mean"].get<double>()) << key;
      EXPECT_LE(law[key]["mean"].get<double>(), law[key]["max"].get<double>()) << key;
      EXPECT_GE(law[key]["stddev"].get<double>(), 0.0) << key;
    }
  }
  EXPECT_NEAR(mc["laws"][0]["productivity"]["mean"].get<double>(), 1.0, 1e-12);  // nominal
}

// --robot with the Table I robot written as a URDF: the same case study as with its DH file.
TEST(CaseStudyCli, RobotOptionTakesTheUrdfForm) {
  REQUIRE_CASE_STUDY_CLI();
  const fs::path dir = scratch_dir() / "urdf";
  fs::create_directories(dir);
  const Robot dh = load_robot(source_dir() + "/data/robots/abb_irb140.json");
  std::ofstream(dir / "irb140.urdf") << test::urdf_of(dh);
  std::ofstream(dir / "irb140.json") << test::sidecar_of(dh, "irb140.urdf");
  nlohmann::json p = nlohmann::json::parse(slurp(path_file()));
  p["robot"] = source_dir() + "/data/robots/abb_irb140.json";
  p["iterations"] = 1;
  std::ofstream(dir / "path.json") << p.dump();
  nlohmann::json summary[2];
  for (int form = 0; form < 2; ++form) {
    const fs::path out = dir / (form == 0 ? "dh" : "urdf");
    std::vector<std::string> args = {"--out", out.string(), "--path", (dir / "path.json").string(), "--law",
                                     "eq14-sound,eq11", "--quiet"};
    if (form == 1) args.insert(args.end(), {"--robot", (dir / "irb140.json").string()});
    const CliRun r = run_cli(args);
    ASSERT_EQ(r.code, 0) << r.err;
    summary[form] = nlohmann::json::parse(slurp(out / "summary.json"));
  }
  ASSERT_EQ(summary[0].size(), summary[1].size());
  for (size_t k = 0; k < summary[0].size(); ++k) {
    for (const char* key : {"completion_time_s", "stops", "min_clearance_m", "criterion_violations", "iso_violations"}) {
      EXPECT_NEAR(summary[1][k][key].get<double>(), summary[0][k][key].get<double>(), 1e-9)
          << summary[0][k]["law"] << " " << key;
    }
  }
  const CliRun bad = run_cli({"--out", (dir / "bad").string(), "--robot", (dir / "nowhere.json").string()});
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_EQ(lines_of(bad.err), 1) << bad.err;
  EXPECT_NE(bad.err.find("nowhere.json"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace pathsafe

#endif  // PATHSAFE_HAS_CERES
