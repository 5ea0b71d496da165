// The task factorisation (null_space.hpp): the certified mode, which skips the SVD when
// 1 / ‖R⁻¹‖_F proves full rank, gives the SVD's rank, authority and status on matrices whose
// smallest singular value is placed around kSingularValueMin, and the same A⁺ b and null spaces
// (of A and of Aᵀ) where it is taken. Matrices are U diag(σ) Vᵀ with random orthogonal U, V (Eigen's QR of a
// seeded Gaussian), so σ_min is known independently of the code under test.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "pathsafe/eq12.hpp"
#include "pathsafe/null_space.hpp"
#include "pathsafe/tolerances.hpp"
#include "support/randomizer.hpp"

namespace pathsafe {
namespace {

Eigen::MatrixXd random_orthogonal(test::Randomizer& rnd, int n) {
  Eigen::MatrixXd G(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) G(i, j) = rnd.uniform(-1.0, 1.0);
  return Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ();
}

// An m × n matrix with singular values from 1 down to sigma_min (log-spaced), random U and V.
Eigen::MatrixXd with_singular_values(test::Randomizer& rnd, int m, int n, double sigma_min) {
  const int q = std::min(m, n);
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(m, n);
  for (int i = 0; i < q; ++i) S(i, i) = q == 1 ? sigma_min : std::pow(sigma_min, static_cast<double>(i) / (q - 1));
  return random_orthogonal(rnd, m) * S * random_orthogonal(rnd, n).transpose();
}

// σ_min placed below, at and above the thresholds, and where the certified bound (within √q of
// σ_min) is just inconclusive or just conclusive.
const std::vector<double> kSigmaMin = {0.0,    1e-9,   5e-7,  0.999e-6, 1.001e-6, 1.5e-6, 2.4e-6,
                                       2.6e-6, 3.5e-6, 1e-5,  1e-3,     0.1,      1.0};

struct Shape {
  int m, n;
};
// m ≤ 6: every size null_space.cpp factors at compile-time sizes (3 × 6, 6 × 3, 3 × 7, 6 × 7,
// 6 × 8), and sizes it factors at run time.
const std::vector<Shape> kShapes = {{6, 6}, {6, 7}, {3, 6}, {3, 7}, {6, 8}, {6, 12}, {6, 3}, {1, 4}, {5, 48}};

}  // namespace

TEST(NullSpace, CertifiedModeGivesTheSvdsRankAndAuthority) {
  int certified = 0, cases = 0;
  for (const Shape& shape : kShapes) {
    for (double sigma_min : kSigmaMin) {
      for (int k = 0; k < 4; ++k) {
        test::Randomizer rnd("NullSpace.Certified", static_cast<std::uint64_t>(k * 1000 + shape.m * 50 + shape.n));
        const TaskNullSpace::Input A = with_singular_values(rnd, shape.m, shape.n, sigma_min);
        TaskNullSpace svd, fast;
        svd.compute(A, false);
        fast.compute(A, true);
        const std::string where = std::to_string(shape.m) + "x" + std::to_string(shape.n) + ", sigma_min " +
                                  std::to_string(sigma_min) + ", " + rnd.context();
        ++cases;
        EXPECT_TRUE(svd.has_svd()) << where;
        EXPECT_EQ(fast.rank(), svd.rank()) << where;
        EXPECT_EQ(fast.authority(), svd.authority()) << where;
        if (sigma_min < kSingularValueMin) {
          EXPECT_TRUE(fast.has_svd()) << "no bound can certify sigma_min < 1e-6: " << where;
        }
        if (sigma_min >= 1e-3) {
          EXPECT_FALSE(fast.has_svd()) << "a well-conditioned J must not need the SVD: " << where;
        }
        if (fast.has_svd()) continue;
        ++certified;
        // Same A⁺ b and the same null space (its projector) as the SVD.
        Eigen::VectorXd b(shape.m);
        for (int i = 0; i < shape.m; ++i) b[i] = rnd.uniform(-1.0, 1.0);
        JointVector x_svd, x_fast;
        svd.solve(b, x_svd);
        fast.solve(b, x_fast);
        EXPECT_LE((x_fast - x_svd).norm(), 1e-9 * (1.0 + x_svd.norm())) << where;
        const Eigen::MatrixXd N_svd = svd.null_basis(), N_fast = fast.null_basis();
        ASSERT_EQ(N_fast.cols(), N_svd.cols()) << where;
        EXPECT_LE((N_fast * N_fast.transpose() - N_svd * N_svd.transpose()).norm(), 1e-9) << where;
        // The left null space (U's columns from the rank on), which eq. 11's consistency test reads.
        const int left = shape.m - fast.rank();
        const Eigen::MatrixXd L_svd = svd.matrixU().rightCols(left), L_fast = fast.matrixU().rightCols(left);
        EXPECT_LE((L_fast * L_fast.transpose() - L_svd * L_svd.transpose()).norm(), 1e-9) << where;
      }
    }
  }
  EXPECT_GT(certified, cases / 3);  // the certified mode is the common case
}

TEST(NullSpace, Eq12StatusEqualsTheSvdsNearTheThreshold) {
  for (double sigma_min : kSigmaMin) {
    for (int k = 0; k < 8; ++k) {
      test::Randomizer rnd("NullSpace.Eq12Status", static_cast<std::uint64_t>(k));
      const Eigen::MatrixXd A = with_singular_values(rnd, 6, 6, sigma_min);
      const TaskJacobian J = A;
      TaskVector xdot(6), feedback(6);
      for (int i = 0; i < 6; ++i) xdot[i] = rnd.uniform(-1.0, 1.0), feedback[i] = rnd.uniform(-0.1, 0.1);
      JointVector u, w;
      const Status status = eq12_line(J, xdot, feedback, u, w);
      // The independent decision: Eigen's own SVD of J.
      const Eigen::JacobiSVD<Eigen::MatrixXd> reference(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const bool regular = reference.singularValues().minCoeff() >= kSingularValueMin;
      const std::string where = "sigma_min " + std::to_string(sigma_min) + ", " + rnd.context();
      EXPECT_EQ(status, regular ? Status::Optimal : Status::Singular) << where;
      if (status != Status::Optimal) continue;
      const Eigen::VectorXd u_ref = reference.solve(Eigen::VectorXd(xdot));
      const Eigen::VectorXd w_ref = reference.solve(Eigen::VectorXd(feedback));
      // Relative to the inverse's size: J⁻¹ b is ~1/σ_min large.
      EXPECT_LE((Eigen::VectorXd(u) - u_ref).norm(), 1e-8 * (1.0 + u_ref.norm())) << where;
      EXPECT_LE((Eigen::VectorXd(w) - w_ref).norm(), 1e-8 * (1.0 + w_ref.norm())) << where;
    }
  }
}

}  // namespace pathsafe
