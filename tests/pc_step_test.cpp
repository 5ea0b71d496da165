// pc::PcStep, the external PC's cycle that the simulation and the bridge both run: the
// look-ahead over the path, the SpeedRefresh floor before the hysteresis, the stop on stale
// input, the sender's window minimum, and no allocation per cycle. Re-derived here with a law
// whose δ is a known function of the state and a path whose states are known in closed form.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "allocation/counter.hpp"
#include "pathsafe/pc/pc_step.hpp"
#include "pathsafe/pc/scaling_law.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "support/randomizer.hpp"
#include "support/robots.hpp"

namespace pathsafe {
namespace {

// δ = 1 / (1 + ‖q̇_nom‖): slower is safer, as for every paper law. Clearance and status are set
// by the test; `calls` counts evaluations.
class SpeedLaw final : public pc::ScalingLaw {
 public:
  std::string name() const override { return "speed"; }
  void compute(const pc::LawInput& in, pc::LawOutput& out) noexcept override {
    ++calls;
    out.status = status;
    out.delta = fixed_delta >= 0.0 ? fixed_delta : 1.0 / (1.0 + in.qdot_nom->norm());
    out.min_clearance = clearance;
    out.compute_us = 1.0;
  }
  double delta_at_speed(double speed) const { return 1.0 / (1.0 + speed); }
  int calls = 0;
  double fixed_delta = -1.0;  // ≥ 0: returned as is
  double clearance = 1.0;
  Status status = Status::Optimal;
};

// q(τ) = q0 + d τ²/2, q̇_nom(τ) = d τ for τ ≤ T: a ramp from rest, its speed ‖d‖ τ largest at the
// end of any window. Look-ahead times: the grid and the window's end.
class RampPath final : public pc::PathPreview {
 public:
  explicit RampPath(int dof) : q0_(JointVector::Constant(dof, 0.1)), d_(JointVector::Constant(dof, 0.5)) {}
  int dof() const noexcept override { return static_cast<int>(q0_.size()); }
  double duration() const noexcept override { return 2.0; }
  void evaluate(double tau, JointVector& q, JointVector& qdot) const noexcept override {
    tau = std::clamp(tau, 0.0, duration());
    q = q0_ + 0.5 * tau * tau * d_;
    qdot = tau * d_;
  }
  int lookahead_times(double tau, double horizon, double step, double* out, int capacity) const noexcept override {
    int n = 0;
    const double end = std::min(tau + horizon, duration());
    for (double t = tau + step; t < end - 1e-12 && n < capacity - 1; t += step) out[n++] = t;
    if (end > tau && n < capacity) out[n++] = end;
    return n;
  }
  double speed(double tau) const { return std::min(tau, duration()) * d_.norm(); }

 private:
  JointVector q0_, d_;
};

struct Rig {
  explicit Rig(pc::PcStepOptions options = {}, bool with_path = true)
      : path(6), step(law, with_path ? &path : nullptr, options, 6) {
    path.evaluate(0.0, q, qdot);
  }
  pc::PcStepOutput update(double t, double tau) {
    path.evaluate(std::isfinite(tau) ? tau : 0.0, q, qdot);  // τ unknown to the PC: the robot at rest
    pc::PcStepInput in;
    in.state.t = t;
    in.state.q = &q;
    in.state.qdot_nom = &qdot;
    in.tau = tau;
    in.input_status = input_status;
    pc::PcStepOutput out;
    out.qdot = JointVector::Zero(6);
    step.update(in, out);
    return out;
  }
  SpeedLaw law;
  RampPath path;
  pc::PcStep step;
  JointVector q, qdot;
  Status input_status = Status::Optimal;
};

TEST(PcStep, LookaheadOffersTheSmallestDeltaOverTheHorizon) {
  for (int c = 0; c < test::test_count(20); ++c) {
    test::Randomizer rng("PcStep.Lookahead", static_cast<std::uint64_t>(c));
    pc::PcStepOptions o;
    o.t_comm = rng.uniform(0.0, 0.3);
    o.message_rate_hz = rng.uniform(5.0, 50.0);
    Rig rig(o);
    const double tau = rng.uniform(0.0, 2.2);
    const pc::PcStepOutput out = rig.update(0.0, tau);
    // The ramp's speed grows with τ: the window's end [τ, τ + H] ∩ [0, T] binds.
    const double H = o.t_comm + 2.0 / o.message_rate_hz;
    const double expected = rig.law.delta_at_speed(rig.path.speed(std::min(tau + H, rig.path.duration())));
    ASSERT_NEAR(out.delta, expected, 1e-15) << rng.context();
    ASSERT_EQ(out.offered, pc::speed_percent(expected) / 100.0) << rng.context();
    ASSERT_EQ(rig.step.lookahead(), H);
    ASSERT_EQ(out.lookahead_states > 0, std::min(tau, 2.0) < rig.path.duration()) << rng.context();
    ASSERT_EQ(rig.law.calls, 1 + out.lookahead_states);
    ASSERT_EQ(out.compute_us, 1.0 + out.lookahead_states) << "look-ahead time included";
  }
}

TEST(PcStep, NoLookaheadWithoutPathTimeOrWhenStreamingJoints) {
  const double at_rest = 1.0;  // the law at τ = 0, where the ramp starts from rest
  {
    Rig rig;
    EXPECT_EQ(rig.update(0.0, std::nan("")).delta, at_rest) << "τ unknown: the measured state only";
  }
  {
    pc::PcStepOptions o;
    o.lookahead = 0.0;
    Rig rig(o);
    EXPECT_EQ(rig.update(0.0, 0.0).delta, at_rest) << "lookahead 0: the paper's loop as printed";
  }
  {
    Rig rig({}, /*with_path=*/false);
    EXPECT_EQ(rig.update(0.0, 0.0).delta, at_rest);
  }
  {
    pc::PcStepOptions o;
    o.stream_joints = true;
    Rig rig(o);
    rig.law.fixed_delta = 0.4567;
    const pc::PcStepOutput out = rig.update(0.0, 0.0);
    EXPECT_EQ(out.delta, 0.4567);
    EXPECT_EQ(out.offered, 0.4567) << "Fig. 4: the PC's own δ, not a SpeedRefresh percent";
    EXPECT_EQ(out.lookahead_states, 0);
  }
}

TEST(PcStep, HysteresisActsOnTheFlooredValueAndHoldsUntilClear) {
  pc::PcStepOptions o;
  o.resume_distance = 0.25;
  o.lookahead = 0.0;
  Rig rig(o);
  rig.law.fixed_delta = 0.004;  // SpeedRefresh 0: a stop for the controller
  rig.law.clearance = 0.2;
  pc::PcStepOutput out = rig.update(0.0, 0.0);
  EXPECT_EQ(out.offered, 0.0);
  EXPECT_EQ(out.held, 0.0);
  EXPECT_TRUE(out.holding);
  rig.law.fixed_delta = 0.5;
  out = rig.update(0.004, 0.0);
  EXPECT_EQ(out.held, 0.0) << "still closer than d_resume";
  rig.law.clearance = 0.25;
  out = rig.update(0.008, 0.0);
  EXPECT_EQ(out.held, 0.5);
  EXPECT_FALSE(out.holding);
}

// Stale input is a stop without evaluating the law; a failed law (here at every state, the
// look-ahead's included) is a stop with its status. Either way the hysteresis then holds.
TEST(PcStep, StaleInputOrAFailedLawIsAStop) {
  struct Case {
    Status input, law;
    int law_calls;  // −1: any
  };
  for (const Case c : {Case{Status::StaleInput, Status::Optimal, 0}, Case{Status::Optimal, Status::Failed, -1}}) {
    Rig rig;
    rig.input_status = c.input;
    rig.law.status = c.law;
    const pc::PcStepOutput out = rig.update(0.0, 0.5);
    const Status expected = c.input != Status::Optimal ? c.input : c.law;
    EXPECT_EQ(out.status, expected);
    EXPECT_EQ(out.delta, 0.0) << to_string(expected);
    EXPECT_EQ(out.held, 0.0) << to_string(expected);
    EXPECT_EQ(out.message, 0) << to_string(expected);
    if (c.law_calls >= 0) {
      EXPECT_EQ(rig.law.calls, c.law_calls) << "the law is not evaluated on stale input";
    }
    if (c.input != Status::Optimal) {
      EXPECT_TRUE(out.holding) << "held until fresh data shows the distance";
    }
  }
}

// Messages on multiples of the period, each the floored minimum of what was offered since the
// previous one.
TEST(PcStep, SenderSendsTheWindowMinimumOnThePeriod) {
  pc::PcStepOptions o;
  o.lookahead = 0.0;
  o.resume_distance = 0.0;
  Rig rig(o);
  test::Randomizer rng("PcStep.Sender", 0);
  const double dt = 0.004;
  double window = 1.0;
  int messages = 0;
  for (int k = 0; k < 500; ++k) {
    rig.law.fixed_delta = rng.uniform(0.05, 1.0);
    const pc::PcStepOutput out = rig.update(k * dt, 0.0);
    window = std::min(window, out.held);
    if (k % 25 == 0) {
      ASSERT_EQ(out.message, pc::speed_percent(window)) << "k = " << k;
      window = 1.0;
      ++messages;
    } else {
      ASSERT_EQ(out.message, -1) << "k = " << k;
    }
  }
  EXPECT_EQ(messages, 20);
}

TEST(PcStep, UpdateWithAPaperLawAndLookaheadAllocatesNothing) {
  ClosedFormSolver solver;
  CycleOptions options;
  options.capsule_rule = CapsuleRule::Sound;
  pc::PaperLaw law("eq14-sound", test::irb140_table1(), options, solver);
  RampPath path(6);
  pc::PcStep step(law, &path, {}, 6);
  std::vector<Obstacle> person(3);
  for (int k = 0; k < 3; ++k) person[static_cast<size_t>(k)] = Obstacle::capsule(Vector3(0.5, 0.1 * k, 0.3), Vector3(0.5, 0.1 * k, 1.2), 0.1);
  JointVector q(6), qdot(6);
  pc::PcStepInput in;
  in.state.q = &q;
  in.state.qdot_nom = &qdot;
  in.state.obstacles = person.data();
  in.state.obstacle_count = 3;
  pc::PcStepOutput out;
  out.qdot = JointVector::Zero(6);
  int ahead = 0;
  const allocation::Counts c = allocation::count([&] {
    for (int k = 0; k < 400; ++k) {
      in.state.t = 0.004 * k;
      in.tau = 0.004 * k;
      path.evaluate(in.tau, q, qdot);
      step.update(in, out);
      ahead += out.lookahead_states;
    }
  });
  EXPECT_EQ(c.allocations(), 0);
  EXPECT_GT(ahead, 0) << "the look-ahead ran";
}

}  // namespace
}  // namespace pathsafe
