// SymmetricMinEigenvalue (min_eigenvalue.hpp) against Eigen's general symmetric eigen-solver: random Gram
// matrices of every size the controller meets, clustered and exactly multiple smallest eigenvalues, matrices that
// are already diagonal or tridiagonal, rank loss, the paper robot's own Gram matrices, another scalar type.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "snakecpp/math/min_eigenvalue.hpp"
#include "snakecpp/planar/modes.hpp"
#include "snakecpp/planar/model.hpp"
#include "paper_setting.hpp"

using namespace snakecpp;

namespace {
using Dyn = Eigen::MatrixXd;

double eigen_lambda_min(const Dyn& G) {
  return Eigen::SelfAdjointEigenSolver<Dyn>(G, Eigen::EigenvaluesOnly).eigenvalues()(0);
}
double eigen_lambda_max(const Dyn& G) {
  return Eigen::SelfAdjointEigenSolver<Dyn>(G, Eigen::EigenvaluesOnly).eigenvalues()(G.rows() - 1);
}

// Q diag(lambda) Q^T with a random orthogonal Q.
Dyn with_spectrum(const Eigen::VectorXd& lambda, std::mt19937& rng) {
  std::normal_distribution<double> N(0, 1);
  const int m = static_cast<int>(lambda.size());
  Dyn X(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) X(i, j) = N(rng);
  const Dyn Q = Eigen::HouseholderQR<Dyn>(X).householderQ();
  return Q * lambda.asDiagonal() * Q.transpose();
}
}  // namespace

TEST(MinEigenvalue, MatchesEigenOnRandomGramMatricesOfEverySize) {
  std::mt19937 rng(11);
  std::normal_distribution<double> N(0, 1);
  SymmetricMinEigenvalue<double, 35> lmin;
  double worst = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const int m = 1 + trial % 12, cols = m + 1 + trial % 5;
    Dyn B(m, cols);
    // Rows of different scale, like Bt: the heading row of J_2 is ~sqrt(n) larger than the position rows.
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < cols; ++j) B(i, j) = N(rng) * (i == m - 1 ? 3.0 : 0.1);
    const Dyn G = B * B.transpose();
    ASSERT_TRUE(lmin.compute(G)) << "trial " << trial;
    const double err = std::abs(lmin.value() - eigen_lambda_min(G)) / eigen_lambda_max(G);
    worst = std::max(worst, err);
    EXPECT_LE(lmin.iterations(), 12) << "trial " << trial << " m " << m;
  }
  EXPECT_LT(worst, 1e-14);
}

TEST(MinEigenvalue, ClusteredAndMultipleSmallestEigenvalues) {
  std::mt19937 rng(3);
  SymmetricMinEigenvalue<double, 35> lmin;
  for (int m = 2; m <= 12; ++m) {
    for (double spread : {0.0, 1e-12, 1e-6, 1e-2, 0.2}) {
      Eigen::VectorXd lambda(m);
      for (int i = 0; i < m; ++i) lambda(i) = 1e-3 * (1 + spread * i) + (i >= std::max(1, m - 2) ? 5.0 : 0.0);
      const Dyn G = with_spectrum(lambda, rng);
      ASSERT_TRUE(lmin.compute(G)) << "m " << m << " spread " << spread;
      EXPECT_NEAR(lmin.value(), eigen_lambda_min(G), 1e-14 * eigen_lambda_max(G)) << "m " << m << " spread " << spread;
      EXPECT_NEAR(lmin.value(), 1e-3, 1e-13) << "m " << m << " spread " << spread;
      EXPECT_LE(lmin.iterations(), (SymmetricMinEigenvalue<double, 35>::kMaxIterations + 1));
    }
  }
}

TEST(MinEigenvalue, DiagonalAndTridiagonalInput) {
  SymmetricMinEigenvalue<double, 35> lmin;
  Dyn D = Eigen::VectorXd::LinSpaced(6, 6.0, 1.0).asDiagonal();  // 6, 5, ..., 1: no reflection needed
  ASSERT_TRUE(lmin.compute(D));
  EXPECT_NEAR(lmin.value(), 1.0, 1e-15);
  Dyn T = Dyn::Zero(5, 5);  // the 1-2-1 matrix: lambda_k = 2 - 2 cos(k pi / 6)
  for (int i = 0; i < 5; ++i) {
    T(i, i) = 2;
    if (i + 1 < 5) T(i, i + 1) = T(i + 1, i) = -1;
  }
  ASSERT_TRUE(lmin.compute(T));
  EXPECT_NEAR(lmin.value(), 2 - 2 * std::cos(kPi<double> / 6), 1e-15);
  Dyn one(1, 1);
  one(0, 0) = 0.25;
  ASSERT_TRUE(lmin.compute(one));
  EXPECT_EQ(lmin.value(), 0.25);
}

TEST(MinEigenvalue, RejectsMatricesThatAreNotPositiveDefinite) {
  std::mt19937 rng(5);
  SymmetricMinEigenvalue<double, 35> lmin;
  Eigen::VectorXd lambda(5);
  lambda << 0.0, 1, 2, 3, 4;  // singular
  EXPECT_FALSE(lmin.compute(with_spectrum(lambda, rng)));
  lambda << -1e-3, 1, 2, 3, 4;  // indefinite
  EXPECT_FALSE(lmin.compute(with_spectrum(lambda, rng)));
  EXPECT_FALSE(lmin.compute(Dyn::Zero(4, 4)));
  EXPECT_FALSE(lmin.compute(Dyn::Identity(36, 36)));  // larger than MaxSize
  EXPECT_FALSE(lmin.compute(Dyn::Identity(3, 4)));    // not square
}

// The matrices the controller factors: G = Bt Bt^T of the paper robot (n = 9, tail wheel) in every candidate mode
// at random shapes. The condition number of G reaches 1e5 here (docs/speed.md).
TEST(MinEigenvalue, PaperRobotGramMatrices) {
  PlanarModeld model(9, test::kL);
  const auto modes = candidate_modes(9, 8, ModeRules{});
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> U(-1.2, 1.2);
  SymmetricMinEigenvalue<double, kMaxTwoPointRows> lmin;
  MatrixA6<double> At;
  MatrixBn<double> Bt;
  double worst = 0;
  long iterations = 0, evaluations = 0;
  for (int trial = 0; trial < 200; ++trial) {
    VectorN<double> phi(9);
    for (int i = 0; i < 9; ++i) phi(i) = U(rng);
    const Vector3<double> head(U(rng), U(rng), 3 * U(rng));
    for (std::size_t k = 0; k < modes.size(); k += 7) {
      model.two_point_matrices(head, phi, modes[k], 8, At, Bt);
      const Dyn G = Bt * Bt.transpose();
      const double ref = eigen_lambda_min(G);
      if (!(ref > 1e-14 * G.trace())) continue;  // the controller takes its SVD path there
      ASSERT_TRUE(lmin.compute(G));
      worst = std::max(worst, std::abs(lmin.value() - ref) / eigen_lambda_max(G));
      iterations += lmin.iterations();
      ++evaluations;
    }
  }
  EXPECT_GT(evaluations, 2000);
  EXPECT_LT(worst, 1e-14);
  // Cubic convergence from 0: a handful of pivot sweeps on average (the speed of the controller step rests on it).
  EXPECT_LT(static_cast<double>(iterations) / evaluations, 6.0);
}

TEST(MinEigenvalue, LongDoubleAgreesWithDouble) {
  std::mt19937 rng(23);
  std::normal_distribution<double> N(0, 1);
  Dyn B(7, 9);
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 9; ++j) B(i, j) = N(rng);
  const Dyn G = B * B.transpose();
  SymmetricMinEigenvalue<double, 8> ld;
  SymmetricMinEigenvalue<long double, 8> lld;
  ASSERT_TRUE(ld.compute(G));
  ASSERT_TRUE(lld.compute(G.cast<long double>()));
  EXPECT_NEAR(static_cast<double>(lld.value()), ld.value(), 1e-14 * eigen_lambda_max(G));
}
