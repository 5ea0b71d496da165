// pc::SkeletonVelocity, the joints' velocity from the tracker's frames: exact for constant
// velocity (also at irregular frame times), the noise reduced as the least-squares slope
// predicts, not measured before N frames, a new track on a gap, a time that does not advance,
// a jump or a non-finite value, and no allocation per frame; body_obstacles carries the
// velocities into the capsules.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "allocation/counter.hpp"
#include "pathsafe/pc/skeleton.hpp"
#include "pathsafe/pc/skeleton_velocity.hpp"
#include "support/randomizer.hpp"

namespace pathsafe {
namespace {

using pc::kSkeletonJoints;
using pc::SkeletonFrame;
using pc::SkeletonVelocities;
using pc::SkeletonVelocity;

constexpr double kFrame = 1.0 / 30.0;  // [s], the tracker's period

SkeletonVelocities zeros() {
  SkeletonVelocities z;
  z.fill(Vector3::Zero());  // Eigen leaves a default Vector3 uninitialised
  return z;
}

// Every joint at p_j + v_j (t − t0); at rest at the origin unless set.
struct LinearSkeleton {
  SkeletonFrame at(double t) const {
    SkeletonFrame f;
    f.t = t;
    for (int j = 0; j < kSkeletonJoints; ++j) f.joint[j] = p[j] + (t - t0) * v[j];
    return f;
  }
  double t0 = 0.0;
  SkeletonVelocities p = zeros(), v = zeros();
};

LinearSkeleton random_skeleton(test::Randomizer& rng, double t0) {
  LinearSkeleton s;
  s.t0 = t0;
  for (int j = 0; j < kSkeletonJoints; ++j) {
    s.p[j] = rng.vector(-2.0, 2.0);
    s.v[j] = rng.vector(-1.5, 1.5);
  }
  return s;
}

void expect_velocities(const SkeletonVelocity& est, const SkeletonVelocities& v, double tol, const std::string& ctx) {
  ASSERT_NE(est.velocities(), nullptr) << ctx;
  for (int j = 0; j < kSkeletonJoints; ++j) {
    EXPECT_LE(((*est.velocities())[j] - v[j]).norm(), tol) << "joint " << j << ", " << ctx;
  }
}

TEST(SkeletonVelocity, ConstantVelocityIsExactFromTheNthFrameAtAnyFrameTimes) {
  const int cases = test::test_count(50);
  for (int k = 0; k < cases; ++k) {
    test::Randomizer rng("SkeletonVelocity.ConstantVelocity", static_cast<std::uint64_t>(k));
    const LinearSkeleton s = random_skeleton(rng, rng.uniform(0.0, 3600.0));
    SkeletonVelocity est;
    double t = s.t0;
    for (int frame = 0; frame < 12; ++frame) {
      est.add(s.at(t));
      if (frame + 1 >= est.options().frames) expect_velocities(est, s.v, 1e-9, rng.context());
      t += kFrame * rng.uniform(0.5, 1.5);  // a jittered tracker, never a gap
    }
  }
}

TEST(SkeletonVelocity, LagIsHalfTheWindow) {
  LinearSkeleton s;
  SkeletonVelocity est;
  for (int frame = 0; frame < 5; ++frame) est.add(s.at(frame * kFrame));
  EXPECT_NEAR(est.lag(), 2.0 * kFrame, 1e-15);
}

TEST(SkeletonVelocity, NotMeasuredBeforeNFrames) {
  for (int n : {2, 3, 5, SkeletonVelocity::kMaxFrames}) {
    test::Randomizer rng("SkeletonVelocity.NotMeasured", static_cast<std::uint64_t>(n));
    const LinearSkeleton s = random_skeleton(rng, 1.0);
    SkeletonVelocity est(pc::SkeletonVelocityOptions{n});
    for (int frame = 0; frame < n - 1; ++frame) {
      est.add(s.at(1.0 + frame * kFrame));
      EXPECT_FALSE(est.measured()) << "N " << n << ", frame " << frame;
      EXPECT_EQ(est.velocities(), nullptr);
      EXPECT_EQ(est.lag(), 0.0);
      EXPECT_EQ(est.frames(), frame + 1);
    }
    est.add(s.at(1.0 + (n - 1) * kFrame));
    EXPECT_TRUE(est.measured()) << "N " << n;
    expect_velocities(est, s.v, 1e-9, "N " + std::to_string(n));
  }
}

// Stationary joints under independent noise σ: the estimate's RMS is σ / √Σ(t_k − t̄)², which for
// five frames at 30 Hz is 9.49 σ s⁻¹, against √2 σ / h = 42.4 σ s⁻¹ for the last two frames.
TEST(SkeletonVelocity, TrackerNoiseIsAttenuatedAsTheLeastSquaresSlopePredicts) {
  test::Randomizer rng("SkeletonVelocity.Noise", 0);
  std::normal_distribution<double> noise(0.0, 0.01);  // σ = 1 cm
  SkeletonVelocity est;
  SkeletonFrame previous;
  double sum_line = 0.0, sum_difference = 0.0;
  long samples = 0;
  for (int frame = 0; frame < 2000; ++frame) {
    SkeletonFrame f;
    f.t = frame * kFrame;
    for (Vector3& p : f.joint) p = Vector3(noise(rng.engine()), noise(rng.engine()), noise(rng.engine()));
    est.add(f);
    if (est.measured()) {
      for (int j = 0; j < kSkeletonJoints; ++j) {
        sum_line += (*est.velocities())[j].squaredNorm();
        sum_difference += ((f.joint[j] - previous.joint[j]) / kFrame).squaredNorm();
        samples += 3;
      }
    }
    previous = f;
  }
  const double rms_line = std::sqrt(sum_line / static_cast<double>(samples));
  const double rms_difference = std::sqrt(sum_difference / static_cast<double>(samples));
  const double predicted = 0.01 / std::sqrt(10.0 * kFrame * kFrame);
  EXPECT_NEAR(rms_line, predicted, 0.05 * predicted) << rng.context();
  EXPECT_NEAR(rms_difference, std::sqrt(2.0) * 0.01 / kFrame, 0.05 * rms_difference);
  EXPECT_LT(rms_line, 0.25 * rms_difference);
}

// Feeds N frames of `s` from t, then checks measured.
void fill(SkeletonVelocity& est, const LinearSkeleton& s, double t) {
  for (int frame = 0; frame < est.options().frames; ++frame) est.add(s.at(t + frame * kFrame));
  ASSERT_TRUE(est.measured());
}

TEST(SkeletonVelocity, AGapStartsANewTrack) {
  test::Randomizer rng("SkeletonVelocity.Gap", 0);
  const LinearSkeleton before = random_skeleton(rng, 0.0);
  LinearSkeleton after = random_skeleton(rng, 0.0);
  SkeletonVelocity est;
  fill(est, before, 0.0);
  const double t = 4.0 * kFrame + est.options().max_gap + 1e-3;
  after.t0 = t;
  after.p = before.at(4.0 * kFrame).joint;  // same place, other velocity: only the gap tells
  est.add(after.at(t));
  EXPECT_FALSE(est.measured());
  EXPECT_EQ(est.frames(), 1);
  for (int frame = 1; frame < est.options().frames; ++frame) est.add(after.at(t + frame * kFrame));
  expect_velocities(est, after.v, 1e-9, "after the gap");  // nothing of the old track remains
}

TEST(SkeletonVelocity, TwoLostFramesAreNoGap) {
  test::Randomizer rng("SkeletonVelocity.Lost", 0);
  const LinearSkeleton s = random_skeleton(rng, 0.0);
  SkeletonVelocity est;
  fill(est, s, 0.0);
  est.add(s.at(7.0 * kFrame));  // frames 5 and 6 lost
  EXPECT_TRUE(est.measured());
  expect_velocities(est, s.v, 1e-9, "two frames lost");
}

TEST(SkeletonVelocity, ATimeThatDoesNotAdvanceStartsANewTrack) {
  test::Randomizer rng("SkeletonVelocity.Backwards", 0);
  const LinearSkeleton s = random_skeleton(rng, 0.0);
  for (double back : {0.0, kFrame, 10.0}) {
    SkeletonVelocity est;
    fill(est, s, 10.0);
    est.add(s.at(10.0 + 4.0 * kFrame - back));
    EXPECT_FALSE(est.measured()) << "back " << back;
    EXPECT_EQ(est.frames(), 1);
  }
}

TEST(SkeletonVelocity, AJumpFasterThanTheLimitStartsANewTrack) {
  LinearSkeleton s;
  SkeletonVelocity est;
  fill(est, s, 0.0);
  SkeletonFrame f = s.at(5.0 * kFrame);
  f.joint[static_cast<int>(pc::SkeletonJoint::RightHand)] += Vector3(0.0, 0.0, 1.01 * 5.0 * kFrame);  // > 5 m/s
  est.add(f);
  EXPECT_FALSE(est.measured());
  EXPECT_EQ(est.frames(), 1);

  SkeletonVelocity slower;
  fill(slower, s, 0.0);
  f = s.at(5.0 * kFrame);
  f.joint[static_cast<int>(pc::SkeletonJoint::RightHand)] += Vector3(0.0, 0.0, 0.99 * 5.0 * kFrame);
  slower.add(f);
  EXPECT_TRUE(slower.measured());
}

TEST(SkeletonVelocity, ANonFiniteFrameNeverGivesAVelocity) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  LinearSkeleton s;
  SkeletonVelocity est;
  fill(est, s, 0.0);
  SkeletonFrame f = s.at(5.0 * kFrame);
  f.joint[3].x() = nan;
  est.add(f);
  for (int frame = 6; frame < 10; ++frame) {
    est.add(s.at(frame * kFrame));
    EXPECT_FALSE(est.measured()) << frame;  // the NaN frame ends a track, the next starts one
  }
  est.add(s.at(10.0 * kFrame));
  EXPECT_TRUE(est.measured());
  SkeletonFrame late = s.at(11.0 * kFrame);
  late.t = nan;
  est.add(late);
  EXPECT_FALSE(est.measured());
}

TEST(SkeletonVelocity, NoAllocationPerFrame) {
  test::Randomizer rng("SkeletonVelocity.Allocation", 0);
  const LinearSkeleton s = random_skeleton(rng, 0.0);
  SkeletonVelocity est;
  std::vector<SkeletonFrame> frames;
  for (int frame = 0; frame < 40; ++frame) frames.push_back(s.at(frame * kFrame + (frame >= 20 ? 1.0 : 0.0)));
  const allocation::Counts c = allocation::count([&] {
    for (const SkeletonFrame& f : frames) est.add(f);
  });
  EXPECT_EQ(c.total(), 0);
  EXPECT_TRUE(est.measured());
}

TEST(SkeletonVelocity, BadOptionsAreRejectedByName) {
  const auto rejects = [](pc::SkeletonVelocityOptions o, const std::string& field) {
    try {
      SkeletonVelocity est(o);
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(field + ":", 0), 0u) << e.what();
    }
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  rejects({1}, "frames");
  rejects({SkeletonVelocity::kMaxFrames + 1}, "frames");
  rejects({5, 0.0}, "max_gap");
  rejects({5, nan}, "max_gap");
  rejects({5, 0.1, -1.0}, "max_joint_speed");
  rejects({5, 0.1, std::numeric_limits<double>::infinity()}, "max_joint_speed");
}

TEST(SkeletonVelocity, BodyCapsulesCarryTheirJointsVelocities) {
  test::Randomizer rng("SkeletonVelocity.Body", 0);
  const LinearSkeleton s = random_skeleton(rng, 0.0);
  const pc::BodyModel body = pc::default_body();
  const SkeletonFrame f = s.at(0.5);
  std::vector<Obstacle> with(static_cast<std::size_t>(body.size())), without(with.size());
  ASSERT_EQ(pc::body_obstacles(body, f, &s.v, with.data()), body.size());
  ASSERT_EQ(pc::body_obstacles(body, f, nullptr, without.data()), body.size());
  for (int k = 0; k < body.size(); ++k) {
    const pc::BodyCapsule& c = body.capsules[static_cast<std::size_t>(k)];
    const Obstacle& o = with[static_cast<std::size_t>(k)];
    EXPECT_TRUE(o.has_velocity) << c.name;
    EXPECT_EQ(o.v0, s.v[static_cast<int>(c.from)]) << c.name;
    EXPECT_EQ(o.v1, s.v[static_cast<int>(c.to)]) << c.name;
    EXPECT_EQ(o.c0, without[static_cast<std::size_t>(k)].c0);
    EXPECT_EQ(o.c1, without[static_cast<std::size_t>(k)].c1);
    EXPECT_EQ(o.radius, without[static_cast<std::size_t>(k)].radius);
    EXPECT_FALSE(without[static_cast<std::size_t>(k)].has_velocity);
    EXPECT_EQ(without[static_cast<std::size_t>(k)].v0, Vector3::Zero());
  }
}

}  // namespace
}  // namespace pathsafe
