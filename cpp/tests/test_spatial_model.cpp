// The 3D head-and-tail model (appendix, eqs. 22-25) against finite differences of its own forward kinematics,
// and the planar model as its special case with no raised joints.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <random>

#include "snakecpp/planar/model.hpp"
#include "snakecpp/spatial/model.hpp"
#include "paper_setting.hpp"

using namespace snakecpp;
using snakecpp::test::kL;
using namespace snakecpp::spatial;

namespace {

JointVector<double> random_phi_bar(const SpatialModeld& m, std::mt19937& rng, double amp = 0.6) {
  std::uniform_real_distribution<double> d(-amp, amp);
  JointVector<double> q(m.n_j());
  for (int i = 0; i < m.n_j(); ++i) q(i) = d(rng);
  return q;
}

Vector6<double> random_rate(std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-1, 1);
  Vector6<double> v;
  for (int i = 0; i < 6; ++i) v(i) = d(rng);
  return v;
}

JointVector<double> random_joint_rate(int n_j, std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-1, 1);
  JointVector<double> v(n_j);
  for (int i = 0; i < n_j; ++i) v(i) = d(rng);
  return v;
}

// vee((R+ - R-) / 2h R^T): the world angular velocity of a frame by central differences.
Vector3<double> omega_fd(const Matrix3<double>& Rp, const Matrix3<double>& Rm, const Matrix3<double>& R, double h) {
  const Matrix3<double> W = (Rp - Rm) / (2 * h) * R.transpose();
  return Vector3<double>(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
}

struct Case {
  int n, n_h, n_t;
};

}  // namespace

TEST(SpatialModel, IndexMapAndGroundedMiddle) {
  SpatialModeld m(15, kL, 3, 3);
  EXPECT_EQ(m.n_j(), 21);
  EXPECT_EQ(m.n_s(), 12);  // the paper's 1-based n_s
  EXPECT_EQ(m.first_ground_wheel(), 2);
  EXPECT_EQ(m.last_ground_wheel(), 11);
  EXPECT_EQ(m.pitch_column(0), 15);
  EXPECT_EQ(m.pitch_column(2), 17);
  EXPECT_EQ(m.pitch_column(3), -1);
  EXPECT_EQ(m.pitch_column(10), -1);
  EXPECT_EQ(m.pitch_column(11), 18);  // paper's pitch joint n_s = 12
  EXPECT_EQ(m.pitch_column(13), 20);  // paper's pitch joint n - 1 = 14
  EXPECT_THROW(SpatialModeld(15, kL, 8, 8), std::invalid_argument);
  EXPECT_THROW(SpatialModeld(15, kL, -1, 0), std::invalid_argument);
  EXPECT_THROW(SpatialModeld(3, kL, 0, 0), std::invalid_argument);
  Grounded g;
  g.set(1);
  EXPECT_THROW(m.count_grounded(g), std::invalid_argument);  // wheel 1 is under the raised head
  EXPECT_THROW(m.tail_pose(Vector6<double>::Zero(), JointVector<double>::Zero(20)), std::invalid_argument);
}

TEST(SpatialModel, StraightRobotGeometryAndPitchSign) {
  SpatialModeld m(6, kL, 2, 0);
  JointVector<double> q = JointVector<double>::Zero(m.n_j());
  const auto w = m.wheel_positions(Vector6<double>::Zero(), q);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(w(i, 0), -(2 * i + 2) * kL, 1e-12);
  // A positive pitch at pitch joint 1 (on grounded wheel 1) raises the head above the flat middle.
  q(m.pitch_column(1)) = 0.3;
  const Vector6<double> head = m.place(Vector3<double>(0, 0, 0), q);
  EXPECT_GT(head(2), 0.0);
  EXPECT_NEAR(head(2), 4 * kL * std::sin(0.3), 1e-12);  // 4 links ahead of wheel 1, all tilted by 0.3
  EXPECT_NEAR(head(4), -0.3, 1e-12);                    // nose up = negative pitch (rpy.hpp)
  EXPECT_NEAR(m.floor_violation(head, q), 0, 1e-12);
  const auto w2 = m.wheel_positions(head, q);
  EXPECT_NEAR(w2(0, 2), 2 * kL * std::sin(0.3), 1e-12);  // wheel 0 lifted
  for (int i = 1; i < 6; ++i) EXPECT_NEAR(w2(i, 2), 0, 1e-12);
}

TEST(SpatialModel, TailJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(1);
  for (const Case& c : {Case{15, 3, 3}, Case{9, 2, 2}, Case{9, 0, 0}, Case{8, 0, 3}, Case{10, 4, 0}}) {
    SpatialModeld m(c.n, kL, c.n_h, c.n_t);
    for (int trial = 0; trial < 10; ++trial) {
      const JointVector<double> q = random_phi_bar(m, rng);
      const Vector6<double> head = m.place(Vector3<double>(0.1, -0.2, 0.7), q);
      const Vector6<double> hd = random_rate(rng);
      const JointVector<double> qd = random_joint_rate(m.n_j(), rng);
      Matrix6<double> J1;
      Matrix6J<double> J2;
      m.tail_jacobians(head, q, J1, J2);
      ASSERT_EQ(J2.cols(), m.n_j());
      const double h = 1e-6;
      const Vector6<double> tp = m.tail_pose(head + h * hd, q + h * qd), tm = m.tail_pose(head - h * hd, q - h * qd);
      Vector6<double> fd = (tp - tm) / (2 * h);
      for (int a = 3; a < 6; ++a) fd(a) = wrap_angle(tp(a) - tm(a)) / (2 * h);
      const Vector6<double> model = J1 * hd + J2 * qd;
      EXPECT_LT((model - fd).norm(), 1e-7 * (1 + fd.norm())) << "n " << c.n << " n_h " << c.n_h << " n_t " << c.n_t
                                                             << "\nmodel " << model.transpose() << "\nfd    "
                                                             << fd.transpose();
    }
  }
}

TEST(SpatialModel, HeadConstraintRowsMatchFiniteDifferences) {
  // Every row of eq. (22) is d^T (velocity) with the sign rule A' = -d^T J_h, B' = d^T J_phi, so for ANY rates
  // B' qd - A' hd = d^T v (FD), wheels: d = axle, v = axle centre; floor rows: z of wheel g0, omega_x,y of the middle.
  std::mt19937 rng(2);
  for (const Case& c : {Case{15, 3, 3}, Case{9, 2, 2}, Case{9, 0, 0}, Case{8, 0, 3}, Case{10, 4, 0}}) {
    SpatialModeld m(c.n, kL, c.n_h, c.n_t);
    Grounded g;
    for (int i = m.first_ground_wheel(); i <= m.last_ground_wheel(); ++i) g.set(i);
    g.reset(m.first_ground_wheel() + 1);  // a lifted wheel in the middle
    const int ns = m.count_grounded(g);
    for (int trial = 0; trial < 10; ++trial) {
      const JointVector<double> q = random_phi_bar(m, rng);
      const Vector6<double> head = m.place(Vector3<double>(-0.3, 0.2, -2.0), q);
      const Vector6<double> hd = random_rate(rng);
      const JointVector<double> qd = random_joint_rate(m.n_j(), rng);
      MatrixAprime<double> A;
      MatrixBprime<double> B;
      m.head_constraints(head, q, g, A, B);
      ASSERT_EQ(A.rows(), ns + 3);
      ASSERT_EQ(B.rows(), ns + 3);
      ASSERT_EQ(B.cols(), m.n_j());
      const double h = 1e-6;
      ChainKinematics<double> k0, kp, km;
      m.forward(head, q, k0);
      m.forward(head + h * hd, q + h * qd, kp);
      m.forward(head - h * hd, q - h * qd, km);
      const BarVector<double> lhs = B * qd - A * hd;
      int r = 0;
      for (int i = 0; i < m.n(); ++i) {
        if (!g.test(i)) continue;
        const Vector3<double> v = (kp.wheel_pos[i] - km.wheel_pos[i]) / (2 * h);
        EXPECT_NEAR(lhs(r), k0.wheel_axle[i].dot(v), 1e-7) << "wheel " << i;
        // On the floor the axle is horizontal.
        EXPECT_NEAR(k0.wheel_axle[i](2), 0, 1e-12);
        EXPECT_NEAR(k0.wheel_pos[i](2), 0, 1e-12);
        ++r;
      }
      const Vector3<double> vz = (kp.mid_origin - km.mid_origin) / (2 * h);
      EXPECT_NEAR(lhs(r), vz(2), 1e-7) << "floor row z";
      const Vector3<double> w = omega_fd(kp.R_mid, km.R_mid, k0.R_mid, h);
      EXPECT_NEAR(lhs(r + 1), w(0), 1e-7) << "floor row omega_x";
      EXPECT_NEAR(lhs(r + 2), w(1), 1e-7) << "floor row omega_y";
    }
  }
}

TEST(SpatialModel, ConsistentRatesKeepTheMiddleOnTheFloor) {
  // A motion that satisfies eq. (22) (least squares for the head rate) leaves the middle on the floor to second order.
  std::mt19937 rng(3);
  SpatialModeld m(15, kL, 3, 3);
  Grounded g;
  for (int i : {2, 6, 11}) g.set(i);  // 3 wheels + 3 floor rows: A' is square, the head rate is exact
  const JointVector<double> q = random_phi_bar(m, rng, 0.4);
  const Vector6<double> head = m.place(Vector3<double>(0, 0, 0.3), q);
  const JointVector<double> qd = random_joint_rate(m.n_j(), rng);
  MatrixAprime<double> A;
  MatrixBprime<double> B;
  m.head_constraints(head, q, g, A, B);
  const Vector6<double> hd = A.colPivHouseholderQr().solve(B * qd);
  EXPECT_LT((A * hd - B * qd).norm(), 1e-10);
  for (double h : {1e-2, 5e-3}) {
    const double viol = m.floor_violation(head + h * hd, q + h * qd);
    EXPECT_LT(viol, 50 * h * h) << "h " << h;
  }
}

TEST(SpatialModel, StackedMatricesOfEq25) {
  std::mt19937 rng(4);
  SpatialModeld m(15, kL, 3, 3);
  Grounded g;
  for (int i : {2, 4, 7, 9, 11}) g.set(i);
  const JointVector<double> q = random_phi_bar(m, rng);
  const Vector6<double> head = m.place(Vector3<double>(0.5, 0.5, 1.0), q);
  MatrixAbar<double> Ab;
  MatrixBbar<double> Bb;
  m.two_point_matrices(head, q, g, Ab, Bb);
  ASSERT_EQ(Ab.rows(), 5 + 9);
  ASSERT_EQ(Ab.cols(), 12);
  ASSERT_EQ(Bb.cols(), 21);
  MatrixAprime<double> A;
  MatrixBprime<double> B;
  m.head_constraints(head, q, g, A, B);
  Matrix6<double> J1;
  Matrix6J<double> J2;
  m.tail_jacobians(head, q, J1, J2);
  EXPECT_EQ((Ab.topLeftCorner(8, 6) - A).norm(), 0.0);
  EXPECT_EQ(Ab.topRightCorner(8, 6).norm(), 0.0);
  EXPECT_EQ((Ab.bottomLeftCorner(6, 6) + J1).norm(), 0.0);
  EXPECT_EQ((Ab.bottomRightCorner(6, 6) - Matrix6<double>::Identity()).norm(), 0.0);
  EXPECT_EQ((Bb.topRows(8) - B).norm(), 0.0);
  EXPECT_EQ((Bb.bottomRows(6) - J2).norm(), 0.0);
  // And along a motion: the bottom rows give w_bar_dot, i.e. B_bar qd - A_bar w_bar_dot vanishes there.
  const Vector6<double> hd = random_rate(rng);
  const JointVector<double> qd = random_joint_rate(21, rng);
  const double h = 1e-6;
  const Vector12<double> wp = m.regulated(head + h * hd, q + h * qd), wm = m.regulated(head - h * hd, q - h * qd);
  Vector12<double> wdot = (wp - wm) / (2 * h);
  for (int a : {9, 10, 11}) wdot(a) = wrap_angle(wp(a) - wm(a)) / (2 * h);
  const BarVector<double> res = Bb * qd - Ab * wdot;
  EXPECT_LT(res.tail(6).norm(), 1e-7);
}

TEST(SpatialModel, PlanarModelIsTheSpecialCaseWithNoRaisedJoints) {
  // n_h = n_t = 0 at zero pitch: the wheel poses, A, B of eq. (2) and J1, J2 of eq. (6) for the tail wheel.
  // Row map: the wheel rows of A' are planar rows (same sign), columns (x, y, yaw) = (0, 1, 5) of p_bar_h;
  // J1' rows/cols (0, 1, 5) and J2' rows (0, 1, 5) are planar J1, J2 (the tail yaw is wrapped, the planar not).
  std::mt19937 rng(5);
  for (int n : {4, 9, 15}) {
    SpatialModeld s(n, kL, 0, 0);
    PlanarModeld p(n, kL);
    ASSERT_EQ(s.n_j(), n);
    for (int trial = 0; trial < 10; ++trial) {
      const JointVector<double> q = random_phi_bar(s, rng, 0.9);
      VectorN<double> phi = q;
      std::uniform_real_distribution<double> d(-3, 3);
      const Vector3<double> hp(0.1 * d(rng), 0.1 * d(rng), d(rng));
      Vector6<double> head;
      head << hp(0), hp(1), 0, 0, 0, hp(2);
      EXPECT_NEAR(s.floor_violation(head, q), 0, 1e-12);
      const auto ws = s.wheel_positions(head, q);
      const auto wp = p.wheel_poses(hp, phi);
      for (int i = 0; i < n; ++i) {
        EXPECT_NEAR(ws(i, 0), wp(i, 0), 1e-12);
        EXPECT_NEAR(ws(i, 1), wp(i, 1), 1e-12);
        EXPECT_NEAR(ws(i, 2), 0, 1e-12);
      }
      const Vector6<double> tail = s.tail_pose(head, q);
      EXPECT_NEAR(wrap_angle(tail(5) - wp(n - 1, 2)), 0, 1e-12);
      EXPECT_NEAR(tail(3), 0, 1e-12);
      EXPECT_NEAR(tail(4), 0, 1e-12);
      Grounded g;
      for (int i = 0; i < n; ++i) g.set(i);
      MatrixAprime<double> A;
      MatrixBprime<double> B;
      s.head_constraints(head, q, g, A, B);
      MatrixN3<double> Ap;
      MatrixNN<double> Bp;
      p.head_constraints(hp, phi, Ap, Bp);
      for (int i = 0; i < n; ++i) {
        EXPECT_NEAR(A(i, 0), Ap(i, 0), 1e-12);
        EXPECT_NEAR(A(i, 1), Ap(i, 1), 1e-12);
        EXPECT_NEAR(A(i, 5), Ap(i, 2), 1e-12);
        for (int j = 0; j < n; ++j) EXPECT_NEAR(B(i, j), Bp(i, j), 1e-12) << "B(" << i << "," << j << ")";
      }
      Matrix6<double> J1;
      Matrix6J<double> J2;
      s.tail_jacobians(head, q, J1, J2);
      Matrix3<double> J1p;
      Matrix3N<double> J2p;
      p.point_jacobians(hp, phi, n - 1, J1p, J2p);
      const int map[3] = {0, 1, 5};
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) EXPECT_NEAR(J1(map[a], map[b]), J1p(a, b), 1e-12);
        for (int j = 0; j < n; ++j) EXPECT_NEAR(J2(map[a], j), J2p(a, j), 1e-12);
      }
    }
  }
}
