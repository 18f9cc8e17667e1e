// The planar model (Section III) against finite differences of its own forward kinematics, and instantiated
// with ceres::Jet so that the calibration can differentiate it.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>

#include "snakecpp/math/angles.hpp"
#include "snakecpp/planar/modes.hpp"
#include "snakecpp/planar/model.hpp"
#include "paper_setting.hpp"

using namespace snakecpp;
using snakecpp::test::kL;

namespace {

VectorN<double> random_phi(int n, std::mt19937& rng, double amp = 0.8) {
  std::uniform_real_distribution<double> d(-amp, amp);
  VectorN<double> phi(n);
  for (int i = 0; i < n; ++i) phi(i) = d(rng);
  return phi;
}

Vector3<double> random_head(std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-3, 3);
  return Vector3<double>(d(rng) * 0.1, d(rng) * 0.1, d(rng));
}

// The velocity of wheel i's axle by central differences along (p_h_dot, phi_dot).
Vector3<double> wheel_velocity_fd(const PlanarModeld& m, const Vector3<double>& head, const VectorN<double>& phi,
                                  const Vector3<double>& head_dot, const VectorN<double>& phi_dot, int i) {
  const double h = 1e-6;
  const auto plus = m.wheel_poses(head + h * head_dot, phi + h * phi_dot);
  const auto minus = m.wheel_poses(head - h * head_dot, phi - h * phi_dot);
  return (plus.row(i) - minus.row(i)).transpose() / (2 * h);
}

}  // namespace

TEST(PlanarModel, GeometryOfTheStraightRobot) {
  PlanarModeld m(9, kL);
  const Vector3<double> head(0, 0, 0);  // facing +x: the body extends to -x
  const auto w = m.wheel_poses(head, VectorN<double>::Zero(9));
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(w(i, 0), -(2 * i + 2) * kL, 1e-12) << "wheel " << i;  // l to joint 0, l to wheel 0, 2l per unit
    EXPECT_NEAR(w(i, 1), 0, 1e-12);
  }
  // The tail wheel is the rear end of link 2n: 2n l behind the head tip.
  EXPECT_NEAR(w(8, 0), -18 * kL, 1e-12);
}

TEST(PlanarModel, RejectsBadArguments) {
  EXPECT_THROW(PlanarModeld(3, kL), std::invalid_argument);
  EXPECT_THROW(PlanarModeld(kMaxWheels + 1, kL), std::invalid_argument);
  EXPECT_THROW(PlanarModeld(9, 0.0), std::invalid_argument);
  EXPECT_THROW(PlanarModeld(9, std::nan("")), std::invalid_argument);
  PlanarModeld m(9, kL);
  EXPECT_THROW(m.wheel_poses(Vector3<double>::Zero(), VectorN<double>::Zero(8)), std::invalid_argument);
  EXPECT_THROW(m.point_pose(Vector3<double>::Zero(), VectorN<double>::Zero(9), 9), std::invalid_argument);
  MatrixA6<double> At;
  MatrixBn<double> Bt;
  EXPECT_THROW(m.two_point_matrices(Vector3<double>::Zero(), VectorN<double>::Zero(9), Grounded(), 8, At, Bt),
               std::invalid_argument);
}

// Eq. (2): the velocity of every wheel satisfies A_i p_h_dot - B_i phi_dot = x_dot_i sin th_i - y_dot_i cos th_i.
TEST(PlanarModel, HeadConstraintsMatchFiniteDifferences) {
  std::mt19937 rng(1);
  for (int n : {4, 9, 15}) {
    PlanarModeld m(n, kL);
    for (int trial = 0; trial < 20; ++trial) {
      const Vector3<double> head = random_head(rng);
      const VectorN<double> phi = random_phi(n, rng);
      const Vector3<double> head_dot = random_head(rng);
      const VectorN<double> phi_dot = random_phi(n, rng, 1.0);
      MatrixN3<double> A;
      MatrixNN<double> B;
      m.head_constraints(head, phi, A, B);
      const auto w = m.wheel_poses(head, phi);
      for (int i = 0; i < n; ++i) {
        const Vector3<double> v = wheel_velocity_fd(m, head, phi, head_dot, phi_dot, i);
        const double lateral = v(0) * std::sin(w(i, 2)) - v(1) * std::cos(w(i, 2));
        EXPECT_NEAR(A.row(i).dot(head_dot) - B.row(i).dot(phi_dot), lateral, 1e-7) << "n " << n << " wheel " << i;
      }
      // B is lower triangular with -l on the diagonal: always full rank.
      for (int i = 0; i < n; ++i) {
        EXPECT_NEAR(B(i, i), -kL, 1e-15);
        for (int j = i + 1; j < n; ++j) EXPECT_EQ(B(i, j), 0.0);
      }
    }
  }
}

// Eq. (6): p_k_dot = J1 p_h_dot + J2 phi_dot for every wheel k.
TEST(PlanarModel, PointJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(2);
  const int n = 9;
  PlanarModeld m(n, kL);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector3<double> head = random_head(rng);
    const VectorN<double> phi = random_phi(n, rng);
    const Vector3<double> head_dot = random_head(rng);
    const VectorN<double> phi_dot = random_phi(n, rng, 1.0);
    for (int k = 0; k < n; ++k) {
      Matrix3<double> J1;
      Matrix3N<double> J2;
      m.point_jacobians(head, phi, k, J1, J2);
      const Vector3<double> fd = wheel_velocity_fd(m, head, phi, head_dot, phi_dot, k);
      const Vector3<double> an = J1 * head_dot + J2 * phi_dot;
      EXPECT_LT((fd - an).norm(), 1e-7) << "wheel " << k;
    }
  }
}

// Eq. (8) stacks the grounded rows of eq. (2) and eq. (6): At w_dot = Bt phi_dot holds for every motion that
// keeps the grounded wheels from slipping.
TEST(PlanarModel, TwoPointMatricesHoldForConstraintConsistentMotion) {
  std::mt19937 rng(3);
  const int n = 9, k = 8;
  PlanarModeld m(n, kL);
  const auto modes = candidate_modes(n, k, ModeRules{});
  for (int trial = 0; trial < 10; ++trial) {
    const Vector3<double> head = random_head(rng);
    const VectorN<double> phi = random_phi(n, rng);
    const Grounded g = modes[trial * 7 % modes.size()];
    MatrixA6<double> At;
    MatrixBn<double> Bt;
    m.two_point_matrices(head, phi, g, k, At, Bt);
    ASSERT_EQ(At.rows(), static_cast<int>(g.count()) + 3);
    ASSERT_EQ(Bt.cols(), n);
    // A motion: any phi_dot, and the head velocity that satisfies the grounded constraints (least squares is
    // exact when the grounded rows are consistent; pick phi_dot in the consistent set by solving for it).
    MatrixN3<double> A;
    MatrixNN<double> B;
    m.head_constraints(head, phi, A, B);
    const Vector3<double> head_dot = random_head(rng);
    // For all-grounded the consistent phi_dot is B^-1 A head_dot; it satisfies every subset of rows too.
    const Eigen::VectorXd phi_dot = B.fullPivLu().solve(A * head_dot);
    Vector6<double> w_dot;
    w_dot.head<3>() = head_dot;
    w_dot.tail<3>() = wheel_velocity_fd(m, head, phi, head_dot, phi_dot, k);
    EXPECT_LT((At * w_dot - Bt * phi_dot).norm(), 1e-7);
  }
}

// The analytic dAt/dphi_m and dBt/dphi_m against central differences.
TEST(PlanarModel, TwoPointDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(4);
  for (int n : {7, 9}) {
    PlanarModeld m(n, kL);
    for (int k : {n - 1, n - 2}) {
      const auto modes = candidate_modes(n, k, ModeRules{3, 3, 2});
      ASSERT_FALSE(modes.empty());
      const Vector3<double> head = random_head(rng);
      const VectorN<double> phi = random_phi(n, rng);
      const Grounded g = modes[modes.size() / 2];
      MatrixA6<double> At, Ap, Am;
      MatrixBn<double> Bt, Bp, Bm;
      auto d = std::make_unique<TwoPointDerivatives<double>>();
      m.two_point_matrices(head, phi, g, k, At, Bt, d.get());
      const double h = 1e-6;
      for (int j = 0; j < n; ++j) {
        VectorN<double> e = VectorN<double>::Zero(n);
        e(j) = h;
        m.two_point_matrices(head, phi + e, g, k, Ap, Bp);
        m.two_point_matrices(head, phi - e, g, k, Am, Bm);
        EXPECT_LT(((Ap - Am) / (2 * h) - d->d_At[j]).cwiseAbs().maxCoeff(), 1e-7) << "dAt/dphi_" << j;
        EXPECT_LT(((Bp - Bm) / (2 * h) - d->d_Bt[j]).cwiseAbs().maxCoeff(), 1e-7) << "dBt/dphi_" << j;
      }
    }
  }
}

// The templates with ceres::Jet: the forward kinematics' derivative by autodiff equals the analytic Jacobian.
TEST(PlanarModel, InstantiatesWithCeresJet) {
  using Jet = ceres::Jet<double, 3>;
  const int n = 9;
  PlanarModeld m(n, kL);
  std::mt19937 rng(5);
  const Vector3<double> head = random_head(rng);
  const VectorN<double> phi = random_phi(n, rng);
  // Differentiate the tail pose with respect to the head pose.
  Vector3<Jet> hj;
  for (int i = 0; i < 3; ++i) hj(i) = Jet(head(i), i);
  VectorN<Jet> pj = phi.cast<Jet>();
  const PlanarModel<Jet> mj = m.cast<Jet>();
  const Vector3<Jet> tail = mj.point_pose(hj, pj, n - 1);
  Matrix3<double> J1;
  Matrix3N<double> J2;
  m.point_jacobians(head, phi, n - 1, J1, J2);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(tail(r).v(c), J1(r, c), 1e-12);
  // And the other members compile and agree in value.
  MatrixN3<Jet> A;
  MatrixNN<Jet> B;
  mj.head_constraints(hj, pj, A, B);
  MatrixN3<double> Ad;
  MatrixNN<double> Bd;
  m.head_constraints(head, phi, Ad, Bd);
  EXPECT_NEAR(A(4, 2).a, Ad(4, 2), 1e-14);
  EXPECT_NEAR(mj.centre_of_mass(hj, pj)(0).a, m.centre_of_mass(head, phi)(0), 1e-14);
}

TEST(Angles, WrapAngleForDoubleAndJet) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi<double>), kPi<double>);    // (-pi, pi]: pi stays
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi<double>), kPi<double>);
  EXPECT_NEAR(wrap_angle(7.0), 7.0 - 2 * kPi<double>, 1e-15);
  EXPECT_NEAR(wrap_angle(-4.0), -4.0 + 2 * kPi<double>, 1e-15);
  using Jet = ceres::Jet<double, 1>;
  const Jet w = wrap_angle(Jet(7.0, 0));
  EXPECT_NEAR(w.a, 7.0 - 2 * kPi<double>, 1e-15);
  EXPECT_DOUBLE_EQ(w.v(0), 1.0);  // wrapping is a shift: its derivative is 1
}

TEST(PlanarModel, CentreOfMassOfTheStraightRobot) {
  PlanarModeld m(9, kL);
  const auto c = m.centre_of_mass(Vector3<double>(0, 0, 0), VectorN<double>::Zero(9));
  EXPECT_NEAR(c(0), -9 * kL, 1e-12);  // the middle of 2n = 18 links
  EXPECT_NEAR(c(1), 0, 1e-12);
}
