#pragma once
// Seeded random inputs for the property tests: every failing random case prints its seed and
// the case, so a bug report becomes a regression test.
//
//   PATHSAFE_TEST_SEED=<u64>   base seed of every randomized test (default kDefaultSeed)
//   PATHSAFE_TEST_COUNT=<int>  number of random cases of every randomized test (default: the
//                              test's own count, chosen to keep the suite fast)
//   PATHSAFE_TEST_FIRST=<int>  first case of the soak tests (default 0): one stream split
//                              into ranges runs on several cores and covers the same cases
//
// Each test names its own stream (the test name), and each case k gets its own engine
// seeded from (seed, stream, k): `case_rng(k)` reproduces case k alone.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "pathsafe/kinematics.hpp"
#include "pathsafe/obstacle.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe::test {

inline constexpr std::uint64_t kDefaultSeed = 20130903;  // IROS 2013

/// PATHSAFE_TEST_SEED, or kDefaultSeed.
std::uint64_t test_seed();
/// PATHSAFE_TEST_COUNT, or `default_count`.
int test_count(int default_count);
/// PATHSAFE_TEST_FIRST, or 0.
int test_first();

class Randomizer {
 public:
  /// Engine for `stream` (usually the test name) under the base seed, case `k`.
  Randomizer(const std::string& stream, std::uint64_t k);
  /// The same under base seed `seed` instead of PATHSAFE_TEST_SEED (a pinned finding).
  Randomizer(const std::string& stream, std::uint64_t k, std::uint64_t seed);

  /// "PATHSAFE_TEST_SEED=<seed> (stream '<name>', case <k>)" for failure messages.
  std::string context() const;
  std::uint64_t seed() const noexcept { return seed_; }

  double uniform(double lo, double hi);
  int integer(int lo, int hi);  ///< inclusive
  bool chance(double p);
  Vector3 vector(double lo, double hi);
  Vector3 unit_vector();
  /// A unit vector orthogonal to `n` (n ≠ 0).
  Vector3 orthogonal_unit(const Vector3& n);
  JointVector joint_vector(int n, double lo, double hi);

  /// Random DH chain: `min_dof`..`max_dof` joints, a, d ∈ [−0.5, 0.5] m (each exactly 0 with
  /// probability 0.25, so zero-length links occur), α, θ_offset ∈ [−π, π], braking times
  /// ∈ [0.05, 0.5] s; a tool with probability `tool_probability`.
  Robot robot(int min_dof, int max_dof, double tool_probability);

  /// A point obstacle or capsule (probability `capsule_probability`) placed near a random
  /// point of a random link, at a clearance (from that link point) in [min_gap, max_gap].
  /// The clearance to the rest of the chain may be smaller.
  Obstacle obstacle_near(const Kinematics& kin, double capsule_probability, double min_gap, double max_gap);

  std::mt19937_64& engine() noexcept { return engine_; }

 private:
  std::string stream_;
  std::uint64_t seed_;
  std::uint64_t case_;
  std::mt19937_64 engine_;
};

/// The chain's smallest clearance to `obstacle`, computed by the test's own geometry
/// (reference.hpp), not by the library.
double chain_clearance(const Kinematics& kin, const Obstacle& obstacle);

}  // namespace pathsafe::test
