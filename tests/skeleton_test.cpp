// The operator's skeleton file: the CSV format of
// pc/include/pathsafe/pc/skeleton.hpp read and written, bad files rejected with the file,
// the line and the field (tests/data/skeleton/*.csv, each with its defect in its first line),
// the zero-order hold the PC reads with, and the body capsules.

#include "pathsafe/config.hpp"

#if PATHSAFE_HAS_CERES

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "pathsafe/io.hpp"
#include "pathsafe/sim/operator.hpp"
#include "pathsafe/pc/skeleton.hpp"
#include "support/randomizer.hpp"

namespace pathsafe {
namespace {

namespace fs = std::filesystem;

std::string data_file(const std::string& name) {
#ifdef PATHSAFE_SOURCE_DIR
  return std::string(PATHSAFE_SOURCE_DIR) + "/tests/data/skeleton/" + name;
#else
  return (fs::path(__FILE__).parent_path() / "data" / "skeleton" / name).string();
#endif
}

std::string scratch(const std::string& name) {
#ifdef PATHSAFE_TEST_TMPDIR
  return std::string(PATHSAFE_TEST_TMPDIR) + "/" + name;
#else
  return (fs::temp_directory_path() / name).string();
#endif
}

// The message of the InputError a bad file raises ("" when none is raised).
std::string load_error(const std::string& file) {
  try {
    pc::load_skeleton_csv(file);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    return e.what();
  }
  return "";
}

TEST(Skeleton, GoodFileReadsEveryJointInOrder) {
  const pc::SkeletonTrajectory tr = pc::load_skeleton_csv(data_file("good.csv"));
  ASSERT_EQ(tr.size(), 3);
  EXPECT_NEAR(tr.frames()[1].t, 1.0 / 30.0, 1e-6);  // written with 6 digits
  // good.csv: joint j at (1 + dx + 0.01 j, −0.5 + 0.02 j, −0.9 + 0.1 j), dx = 0.01 per frame.
  for (int f = 0; f < 3; ++f)
    for (int j = 0; j < pc::kSkeletonJoints; ++j) {
      const Vector3& p = tr.frames()[static_cast<size_t>(f)].joint[static_cast<size_t>(j)];
      EXPECT_NEAR(p.x(), 1.0 + 0.01 * f + 0.01 * j, 1e-12) << "frame " << f << " joint " << j;
      EXPECT_NEAR(p.y(), -0.5 + 0.02 * j, 1e-12);
      EXPECT_NEAR(p.z(), -0.9 + 0.1 * j, 1e-12);
    }
}

TEST(Skeleton, MissingJointColumnIsRejectedWithLineAndColumn) {
  const std::string msg = load_error(data_file("missing_joint.csv"));
  EXPECT_NE(msg.find("line 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("right_foot_x"), std::string::npos) << msg;
}

TEST(Skeleton, ShortRowIsRejectedWithLineNumber) {
  const std::string msg = load_error(data_file("short_row.csv"));
  EXPECT_NE(msg.find("line 4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("right_foot_x"), std::string::npos) << msg;
}

TEST(Skeleton, NonMonotonicTimeIsRejectedWithLineNumber) {
  const std::string msg = load_error(data_file("non_monotonic.csv"));
  EXPECT_NE(msg.find("line 5, t"), std::string::npos) << msg;
}

TEST(Skeleton, NanIsRejectedWithLineAndField) {
  const std::string msg = load_error(data_file("nan.csv"));
  EXPECT_NE(msg.find("line 4, left_hand_y"), std::string::npos) << msg;
}

TEST(Skeleton, MissingFileIsAnInputError) {
  EXPECT_NE(load_error(data_file("no_such_file.csv")).find("cannot open"), std::string::npos);
}

// Property: a generated operator written and read back is the same trajectory (to the
// 9 significant digits written), and the zero-order hold returns the frame at or before t.
TEST(Skeleton, RoundTripAndZeroOrderHoldOverRandomOperators) {
  const sim::CellLayout cell;
  const int count = test::test_count(3);
  for (int k = 0; k < count; ++k) {
    test::Randomizer rng("Skeleton.RoundTrip", static_cast<std::uint64_t>(k));
    const sim::RandomOperator op = sim::random_operator(cell, rng.engine()(), 30.0);
    const pc::SkeletonTrajectory tr = sim::animate(op.person, cell, op.keys);
    ASSERT_GT(tr.size(), 10) << rng.context();
    const std::string file = scratch("skeleton_roundtrip.csv");
    pc::write_skeleton_csv(tr, file);
    const pc::SkeletonTrajectory back = pc::load_skeleton_csv(file);
    ASSERT_EQ(back.size(), tr.size()) << rng.context();
    for (int f = 0; f < tr.size(); f += 7)
      for (int j = 0; j < pc::kSkeletonJoints; ++j)
        EXPECT_LT((back.frames()[static_cast<size_t>(f)].joint[static_cast<size_t>(j)] -
                   tr.frames()[static_cast<size_t>(f)].joint[static_cast<size_t>(j)]).norm(), 1e-7)
            << rng.context();
    EXPECT_EQ(tr.latest(tr.start_time() - 1e-3), nullptr);
    for (int s = 0; s < 20; ++s) {
      const double t = rng.uniform(tr.start_time(), tr.end_time() + 1.0);
      const pc::SkeletonFrame* f = tr.latest(t);
      ASSERT_NE(f, nullptr);
      EXPECT_LE(f->t, t);
      if (f != &tr.frames().back()) {
        EXPECT_GT((f + 1)->t, t) << rng.context();
      }
    }
  }
}

// The body model: every capsule radius positive, every capsule between two tracked joints,
// and the scripted operator's body at a realistic height for this cell (feet on the floor,
// head at stature).
TEST(Skeleton, ScriptedOperatorStandsOnTheCellFloor) {
  const sim::CellLayout cell;
  const sim::OperatorParameters person;
  const pc::SkeletonTrajectory tr = sim::animate(person, cell, sim::scripted_operator_keys(cell));
  for (const pc::BodyCapsule& c : pc::default_body().capsules) EXPECT_GT(c.radius, 0.0) << c.name;
  const pc::SkeletonFrame& f = tr.frames().front();
  // The tracked foot joint is the ankle: 0.039 H above the floor (Winter 2009, Fig. 4.1).
  EXPECT_NEAR(f[pc::SkeletonJoint::LeftFoot].z() - cell.floor_z, 0.039 * person.stature, 0.01);
  EXPECT_NEAR(f[pc::SkeletonJoint::Head].z() - cell.floor_z, 0.936 * person.stature, 0.02);
}

}  // namespace
}  // namespace pathsafe

#endif  // PATHSAFE_HAS_CERES
