#include "support/randomizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "support/reference.hpp"
#include "support/robots.hpp"

namespace pathsafe::test {

namespace {

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// FNV-1a: a stable hash of the stream name (std::hash is not specified across platforms).
std::uint64_t stable_hash(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace

std::uint64_t test_seed() {
  if (const char* env = std::getenv("PATHSAFE_TEST_SEED")) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(env, &end, 10);
    if (end != env) return v;
  }
  return kDefaultSeed;
}

int test_count(int default_count) {
  if (const char* env = std::getenv("PATHSAFE_TEST_COUNT")) {
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    if (end != env && v > 0) return static_cast<int>(std::min<long>(v, 100000000L));
  }
  return default_count;
}

int test_first() {
  if (const char* env = std::getenv("PATHSAFE_TEST_FIRST")) {
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    if (end != env && v >= 0) return static_cast<int>(std::min<long>(v, 100000000L));
  }
  return 0;
}

Randomizer::Randomizer(const std::string& stream, std::uint64_t k) : Randomizer(stream, k, test_seed()) {}

Randomizer::Randomizer(const std::string& stream, std::uint64_t k, std::uint64_t seed)
    : stream_(stream), seed_(seed), case_(k), engine_(splitmix(splitmix(seed_ ^ stable_hash(stream)) + k)) {}

std::string Randomizer::context() const {
  return "PATHSAFE_TEST_SEED=" + std::to_string(seed_) + " (stream '" + stream_ + "', case " +
         std::to_string(case_) + ")";
}

double Randomizer::uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
int Randomizer::integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(engine_); }
bool Randomizer::chance(double p) { return uniform(0.0, 1.0) < p; }
// One draw per statement: argument evaluation order is unspecified, and a seed must give
// the same case on every compiler.
Vector3 Randomizer::vector(double lo, double hi) {
  const double x = uniform(lo, hi);
  const double y = uniform(lo, hi);
  const double z = uniform(lo, hi);
  return Vector3(x, y, z);
}

Vector3 Randomizer::unit_vector() {
  std::normal_distribution<double> normal;
  for (;;) {
    const double x = normal(engine_);
    const double y = normal(engine_);
    const double z = normal(engine_);
    const Vector3 v(x, y, z);
    if (v.norm() > 1e-6) return v.normalized();
  }
}

Vector3 Randomizer::orthogonal_unit(const Vector3& n) {
  for (;;) {
    const Vector3 u = unit_vector();
    const Vector3 w = u - u.dot(n) / n.squaredNorm() * n;
    if (w.norm() > 1e-3) return w.normalized();
  }
}

JointVector Randomizer::joint_vector(int n, double lo, double hi) {
  JointVector v(n);
  for (int i = 0; i < n; ++i) v[i] = uniform(lo, hi);
  return v;
}

Robot Randomizer::robot(int min_dof, int max_dof, double tool_probability) {
  Robot robot;
  robot.name = "random chain";
  const int n = integer(min_dof, max_dof);
  for (int i = 0; i < n; ++i) {
    DhJoint j;
    j.a = chance(0.25) ? 0.0 : uniform(-0.5, 0.5);
    j.d = chance(0.25) ? 0.0 : uniform(-0.5, 0.5);
    j.alpha = uniform(-kPi, kPi);
    j.theta_offset = uniform(-kPi, kPi);
    j.braking_time = uniform(0.05, 0.5);
    robot.joints.push_back(j);
  }
  if (chance(tool_probability)) robot.tool = vector(-0.2, 0.2);
  return robot;
}

Obstacle Randomizer::obstacle_near(const Kinematics& kin, double capsule_probability, double min_gap,
                                   double max_gap) {
  const int link = integer(1, kin.link_count());
  const double s = uniform(0.0, 1.0);
  const Vector3 r_s = kin.point[link - 1] + s * (kin.point[link] - kin.point[link - 1]);
  const double gap = uniform(min_gap, max_gap);
  const Vector3 n = unit_vector();
  if (!chance(capsule_probability)) return Obstacle::point(r_s + gap * n);
  const double radius = uniform(0.02, 0.2);
  const Vector3 c = r_s + (gap + radius) * n;           // the axis passes through c
  const Vector3 axis = orthogonal_unit(n);               // … perpendicular to n at c
  const double lo = uniform(0.0, 0.4), hi = uniform(0.0, 0.4);
  if (chance(0.1)) return Obstacle::capsule(c, c, radius);  // a sphere
  return Obstacle::capsule(c - lo * axis, c + hi * axis, radius);
}

double chain_clearance(const Kinematics& kin, const Obstacle& obstacle) {
  // Dense sampling along every link of the exact point-to-solid distance, refined by a
  // ternary search (distance to a convex solid along a segment is convex in s).
  double best = std::numeric_limits<double>::infinity();
  for (int i = 1; i <= kin.link_count(); ++i) {
    const Vector3 a = kin.point[i - 1], b = kin.point[i];
    auto dist = [&](double s) {
      const Vector3 p = a + s * (b - a);
      return reference_point_segment_distance(obstacle.c0, obstacle.c1, p) - obstacle.radius;
    };
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 100; ++it) {
      const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
      if (dist(m1) < dist(m2)) hi = m2; else lo = m1;
    }
    best = std::min({best, dist(0.5 * (lo + hi)), dist(0.0), dist(1.0)});
  }
  return best;
}

}  // namespace pathsafe::test
