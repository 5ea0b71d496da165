// Closest points (Ericson §5.1.2, §5.1.9) against brute force and explicit degenerate cases.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "pathsafe/geometry.hpp"
#include "support/print.hpp"
#include "support/randomizer.hpp"
#include "support/reference.hpp"

namespace pathsafe {
namespace {

std::string segments(const Vector3& p1, const Vector3& q1, const Vector3& p2, const Vector3& q2) {
  return "segments " + test::to_json(p1) + "–" + test::to_json(q1) + " and " + test::to_json(p2) + "–" +
         test::to_json(q2);
}

// Checks a SegmentSegment answer for internal consistency: parameters in [0, 1], points on the
// segments at those parameters, distance = ‖c1 − c2‖.
void expect_consistent(const SegmentSegment& r, const Vector3& p1, const Vector3& q1, const Vector3& p2,
                       const Vector3& q2, const std::string& what) {
  EXPECT_GE(r.s, 0.0) << what;
  EXPECT_LE(r.s, 1.0) << what;
  EXPECT_GE(r.t, 0.0) << what;
  EXPECT_LE(r.t, 1.0) << what;
  EXPECT_LE((r.c1 - (p1 + r.s * (q1 - p1))).norm(), 1e-12) << what;
  EXPECT_LE((r.c2 - (p2 + r.t * (q2 - p2))).norm(), 1e-12) << what;
  EXPECT_NEAR(r.distance, (r.c1 - r.c2).norm(), 1e-15) << what;
}

// closest_points_segments, checked for consistency (expect_consistent) under `what`.
SegmentSegment consistent_closest(const Vector3& p1, const Vector3& q1, const Vector3& p2, const Vector3& q2,
                                  const std::string& what) {
  const SegmentSegment r = closest_points_segments(p1, q1, p2, q2);
  expect_consistent(r, p1, q1, p2, q2, what);
  return r;
}

// --- point to segment --------------------------------------------------------------------

TEST(Geometry, ClosestPointOnSegmentExplicitCases) {
  const Vector3 a(0, 0, 0), b(2, 0, 0);
  SegmentPoint r = closest_point_on_segment(a, b, Vector3(1, 1, 0));  // interior
  EXPECT_DOUBLE_EQ(r.s, 0.5);
  EXPECT_LE((r.closest - Vector3(1, 0, 0)).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(r.distance, 1.0);
  r = closest_point_on_segment(a, b, Vector3(-3, 4, 0));  // before a: clamps to s = 0
  EXPECT_EQ(r.s, 0.0);
  EXPECT_DOUBLE_EQ(r.distance, 5.0);
  r = closest_point_on_segment(a, b, Vector3(5, 0, 4));  // beyond b: clamps to s = 1
  EXPECT_EQ(r.s, 1.0);
  EXPECT_DOUBLE_EQ(r.distance, 5.0);
  r = closest_point_on_segment(a, b, Vector3(1.5, 0, 0));  // on the segment
  EXPECT_DOUBLE_EQ(r.s, 0.75);
  EXPECT_EQ(r.distance, 0.0);
  const Vector3 c(1, 2, 3);
  r = closest_point_on_segment(c, c, Vector3(1, 2, 5));  // zero length: the point itself
  EXPECT_EQ(r.s, 0.0);
  EXPECT_EQ(r.closest, c);
  EXPECT_DOUBLE_EQ(r.distance, 2.0);
}

TEST(Geometry, ClosestPointOnSegmentMatchesBruteForce) {
  const int count = test::test_count(300);
  constexpr int kSamples = 20000;
  for (int k = 0; k < count; ++k) {
    test::Randomizer rnd("Geometry.ClosestPointOnSegmentMatchesBruteForce", k);
    const Vector3 a = rnd.vector(-1, 1);
    const Vector3 b = rnd.chance(0.1) ? a : Vector3(rnd.vector(-1, 1));
    const Vector3 p = rnd.vector(-2, 2);
    const SegmentPoint r = closest_point_on_segment(a, b, p);
    double brute = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= kSamples; ++i) brute = std::min(brute, (a + (double(i) / kSamples) * (b - a) - p).norm());
    const double grid_error = 0.5 * (b - a).norm() / kSamples;  // Lipschitz bound of the grid
    const std::string what = rnd.context() + " segment " + test::to_json(a) + "–" + test::to_json(b) +
                             " point " + test::to_json(p);
    EXPECT_GE(r.s, 0.0) << what;
    EXPECT_LE(r.s, 1.0) << what;
    EXPECT_LE((r.closest - (a + r.s * (b - a))).norm(), 1e-12) << what;
    EXPECT_NEAR(r.distance, (p - r.closest).norm(), 1e-15) << what;
    EXPECT_LE(r.distance, brute + 1e-12) << what;
    EXPECT_GE(r.distance, brute - grid_error - 1e-12) << what;
  }
}

// --- segment to segment ------------------------------------------------------------------

TEST(Geometry, ParallelOverlappingSegments) {
  const Vector3 p1(0, 0, 0), q1(2, 0, 0), p2(1, 1, 0), q2(3, 1, 0);
  const SegmentSegment r = consistent_closest(p1, q1, p2, q2, "parallel overlapping");
  EXPECT_NEAR(r.distance, 1.0, 1e-15);
  EXPECT_GE(r.c1.x(), 1.0 - 1e-15);  // any pair over the overlap [1, 2] is a closest pair
  EXPECT_LE(r.c1.x(), 2.0 + 1e-15);
  EXPECT_LE((r.c2 - r.c1 - Vector3(0, 1, 0)).norm(), 1e-15);
  // Anti-parallel, same overlap.
  const SegmentSegment r2 = consistent_closest(p1, q1, q2, p2, "anti-parallel overlapping");
  EXPECT_NEAR(r2.distance, 1.0, 1e-15);
}

TEST(Geometry, ParallelDisjointSegments) {
  const Vector3 p1(0, 0, 0), q1(1, 0, 0), p2(3, 1, 0), q2(5, 1, 0);
  for (int flip = 0; flip < 4; ++flip) {
    const Vector3 a1 = flip & 1 ? q1 : p1, b1 = flip & 1 ? p1 : q1;
    const Vector3 a2 = flip & 2 ? q2 : p2, b2 = flip & 2 ? p2 : q2;
    const SegmentSegment r = consistent_closest(a1, b1, a2, b2, "parallel disjoint, flip " + std::to_string(flip));
    EXPECT_NEAR(r.distance, std::sqrt(5.0), 1e-15) << flip;
    EXPECT_LE((r.c1 - Vector3(1, 0, 0)).norm(), 1e-15) << flip;
    EXPECT_LE((r.c2 - Vector3(3, 1, 0)).norm(), 1e-15) << flip;
  }
}

TEST(Geometry, CrossingSegmentsHaveDistanceZero) {
  const Vector3 p1(-1, 0, 0), q1(1, 0, 0), p2(0, -1, 0), q2(0, 3, 0);
  const SegmentSegment r = consistent_closest(p1, q1, p2, q2, "crossing");
  EXPECT_NEAR(r.distance, 0.0, 1e-15);
  EXPECT_NEAR(r.s, 0.5, 1e-15);
  EXPECT_NEAR(r.t, 0.25, 1e-15);
}

TEST(Geometry, SkewSegments) {
  {  // interior closest points
    const Vector3 p1(-1, 0, 0), q1(1, 0, 0), p2(0, -1, 2), q2(0, 1, 2);
    const SegmentSegment r = consistent_closest(p1, q1, p2, q2, "skew interior");
    EXPECT_NEAR(r.distance, 2.0, 1e-15);
    EXPECT_NEAR(r.s, 0.5, 1e-15);
    EXPECT_NEAR(r.t, 0.5, 1e-15);
  }
  {  // the infinite lines' closest point is outside the first segment: clamped to its end
    const Vector3 p1(-1, 0, 0), q1(1, 0, 0), p2(3, -1, 2), q2(3, 1, 2);
    const SegmentSegment r = consistent_closest(p1, q1, p2, q2, "skew clamped");
    EXPECT_NEAR(r.distance, std::sqrt(8.0), 1e-15);
    EXPECT_EQ(r.s, 1.0);
    EXPECT_NEAR(r.t, 0.5, 1e-15);
  }
  {  // both clamped: end to end
    const Vector3 p1(0, 0, 0), q1(1, 0, 0), p2(2, 1, 1), q2(2, 5, 1);
    const SegmentSegment r = consistent_closest(p1, q1, p2, q2, "skew end to end");
    EXPECT_NEAR(r.distance, std::sqrt(3.0), 1e-15);
    EXPECT_EQ(r.s, 1.0);
    EXPECT_EQ(r.t, 0.0);
  }
}

TEST(Geometry, ZeroLengthSegments) {
  const Vector3 point(0.5, 1, 0), p(-1, 0, 0), q(1, 0, 0);
  {  // first is a point
    const SegmentSegment r = consistent_closest(point, point, p, q, "first zero-length");
    EXPECT_NEAR(r.distance, 1.0, 1e-15);
    EXPECT_NEAR(r.t, 0.75, 1e-15);
    EXPECT_EQ(r.c1, point);
  }
  {  // second is a point
    const SegmentSegment r = consistent_closest(p, q, point, point, "second zero-length");
    EXPECT_NEAR(r.distance, 1.0, 1e-15);
    EXPECT_NEAR(r.s, 0.75, 1e-15);
    EXPECT_EQ(r.c2, point);
  }
  {  // second is a point beyond the first's end
    const Vector3 far(4, 4, 0);
    const SegmentSegment r = closest_points_segments(p, q, far, far);
    EXPECT_NEAR(r.distance, 5.0, 1e-15);
    EXPECT_EQ(r.s, 1.0);
  }
  {  // both are points
    const Vector3 other(0.5, 1, 2);
    const SegmentSegment r = consistent_closest(point, point, other, other, "both zero-length");
    EXPECT_DOUBLE_EQ(r.distance, 2.0);
    EXPECT_EQ(r.c1, point);
    EXPECT_EQ(r.c2, other);
  }
}

TEST(Geometry, CollinearSegments) {
  {  // overlapping
    const Vector3 p1(0, 0, 0), q1(2, 0, 0), p2(1, 0, 0), q2(3, 0, 0);
    const SegmentSegment r = consistent_closest(p1, q1, p2, q2, "collinear overlapping");
    EXPECT_NEAR(r.distance, 0.0, 1e-15);
  }
  {  // disjoint, both orders and directions
    const Vector3 p1(0, 0, 0), q1(1, 0, 0), p2(2, 0, 0), q2(3, 0, 0);
    for (int flip = 0; flip < 4; ++flip) {
      const Vector3 a1 = flip & 1 ? q1 : p1, b1 = flip & 1 ? p1 : q1;
      const Vector3 a2 = flip & 2 ? q2 : p2, b2 = flip & 2 ? p2 : q2;
      SegmentSegment r = consistent_closest(a1, b1, a2, b2, "collinear disjoint");
      EXPECT_NEAR(r.distance, 1.0, 1e-15) << flip;
      EXPECT_LE((r.c1 - Vector3(1, 0, 0)).norm(), 1e-15) << flip;
      EXPECT_LE((r.c2 - Vector3(2, 0, 0)).norm(), 1e-15) << flip;
      r = closest_points_segments(a2, b2, a1, b1);
      EXPECT_NEAR(r.distance, 1.0, 1e-15) << flip;
    }
  }
  {  // one inside the other
    const Vector3 p1(0, 0, 0), q1(4, 0, 0), p2(1, 0, 0), q2(2, 0, 0);
    EXPECT_NEAR(closest_points_segments(p1, q1, p2, q2).distance, 0.0, 1e-15);
    EXPECT_NEAR(closest_points_segments(p2, q2, p1, q1).distance, 0.0, 1e-15);
  }
}

TEST(Geometry, NearlyParallelCrossingSegments) {
  // Two unit segments crossing at their midpoints at a tiny angle θ. Above the library's
  // parallel threshold (sin²θ > 1e-14) the answer must be exact up to the rounding of
  // a e − b² (cancellation: an error of order ε/θ in the distance); below it the parallel branch
  // takes s = 0, whose error is bounded by the segment length times θ (< 1e-7 m here): an
  // accepted numerical range, documented by this test.
  for (double theta : {1e-3, 1e-5, 1e-6, 1e-9}) {
    const Vector3 p1(-0.5, 0, 0), q1(0.5, 0, 0);
    const Vector3 dir(std::cos(theta), std::sin(theta), 0);
    const Vector3 p2 = -0.5 * dir, q2 = 0.5 * dir;
    const SegmentSegment r = consistent_closest(p1, q1, p2, q2, "nearly parallel");
    if (theta * theta > 1e-13) {
      EXPECT_NEAR(r.distance, 0.0, 1e-12 + 1e-15 / theta) << "θ = " << theta;
    } else {
      EXPECT_LE(r.distance, 1.0 * theta) << "θ = " << theta;
    }
  }
}

TEST(Geometry, ClosestPointsSegmentsMatchBruteForce) {
  // Brute force over both parameters on a grid, then a fine 1-D sweep over s of the exact
  // point-to-segment distance (reference.hpp, plain projection). Every sampled pair is an
  // upper bound of the true minimum, so the library's distance must be ≤ every sample; the
  // grid can overestimate by at most (|d1| h1 + |d2| h2) / 2 (Lipschitz), which bounds it below.
  const int count = test::test_count(300);
  constexpr int kGrid = 200;
  constexpr int kSweep = 20000;
  for (int k = 0; k < count; ++k) {
    test::Randomizer rnd("Geometry.ClosestPointsSegmentsMatchBruteForce", k);
    const Vector3 p1 = rnd.vector(-1, 1);
    const Vector3 q1 = rnd.chance(0.05) ? p1 : Vector3(rnd.vector(-1, 1));
    Vector3 p2 = rnd.vector(-1, 1);
    Vector3 q2 = rnd.chance(0.05) ? p2 : Vector3(rnd.vector(-1, 1));
    if (rnd.chance(0.15)) q2 = p2 + rnd.uniform(-2, 2) * (q1 - p1);  // parallel (or a point)
    if (rnd.chance(0.05)) {  // collinear
      p2 = p1 + rnd.uniform(-2, 2) * (q1 - p1);
      q2 = p1 + rnd.uniform(-2, 2) * (q1 - p1);
    }
    const SegmentSegment r = closest_points_segments(p1, q1, p2, q2);
    const std::string what = rnd.context() + " " + segments(p1, q1, p2, q2);
    expect_consistent(r, p1, q1, p2, q2, what);

    const Vector3 d1 = q1 - p1, d2 = q2 - p2;
    double grid = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= kGrid; ++i) {
      const Vector3 a = p1 + (double(i) / kGrid) * d1;
      for (int j = 0; j <= kGrid; ++j) grid = std::min(grid, (a - (p2 + (double(j) / kGrid) * d2)).norm());
    }
    const double grid_error = 0.5 * (d1.norm() + d2.norm()) / kGrid;
    EXPECT_LE(r.distance, grid + 1e-9) << what;
    EXPECT_GE(r.distance, grid - grid_error - 1e-12) << what;

    double sweep = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= kSweep; ++i) {
      sweep = std::min(sweep, test::reference_point_segment_distance(p2, q2, p1 + (double(i) / kSweep) * d1));
    }
    EXPECT_LE(r.distance, sweep + 1e-9) << what;
    EXPECT_GE(r.distance, sweep - 0.5 * d1.norm() / kSweep - 1e-12) << what;
  }
}

}  // namespace
}  // namespace pathsafe
