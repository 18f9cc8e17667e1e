// The controller of Section IV: eta against finite differences of V_u, the closed loop of eq. (10), the input
// constraint (20), bad input, mode selection (17)-(19) and convergence in the kinematic simulator.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>

#include "snakecpp/io/config/config.hpp"
#include "snakecpp/control/loop.hpp"
#include "snakecpp/control/two_point_controller.hpp"
#include "snakecpp/control/setup.hpp"
#include "snakecpp/planar/simulator.hpp"
#include "snakecpp/control/mode_selection.hpp"
#include "snakecpp/planar/modes.hpp"
#include "paper_setting.hpp"

using namespace snakecpp;
using snakecpp::test::kL;
using snakecpp::test::paper_phi;

TEST(Controller, EtaMatchesFiniteDifferencesOfTheSubtaskCost) {
  PlanarModeld m(9, kL);
  ControllerGains g;
  g.ku << 0.6, 0.8, 0.5;  // all three terms on
  TwoPointController c(m, 8, g);
  const auto modes = candidate_modes(9, 8, ModeRules{});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-1.3, 1.3);  // beyond c_phi = pi/4 for some joints
  for (int trial = 0; trial < 10; ++trial) {
    VectorN<double> phi(9);
    for (int i = 0; i < 9; ++i) phi(i) = d(rng);
    const Vector3<double> head(0.1, -0.2, d(rng));
    const Grounded mode = modes[trial * 11 % modes.size()];
    VectorN<double> eta;
    c.subtask_cost(head, phi, mode, &eta);
    const double h = 1e-6;
    for (int j = 0; j < 9; ++j) {
      VectorN<double> e = VectorN<double>::Zero(9);
      e(j) = h;
      const double fd = (c.subtask_cost(head, phi + e, mode) - c.subtask_cost(head, phi - e, mode)) / (2 * h);
      EXPECT_NEAR(eta(j), fd, 1e-6 * std::max(1.0, std::abs(fd))) << "trial " << trial << " joint " << j;
    }
  }
}

TEST(Controller, JointLimitCostIsThePaperEquation13) {
  VectorN<double> phi(4);
  phi << 0.1, -1.0, 1.2, 0.5;
  const double c = 0.5;
  VectorN<double> grad;
  const double v = joint_limit_cost<double>(phi, c, &grad);
  EXPECT_NEAR(v, -(0.5 * 0.5 + 0.7 * 0.7), 1e-15);  // only |phi| > c counts; |0.5| = c does not
  EXPECT_NEAR(grad(1), 2 * 0.5, 1e-15);             // pushes -1.0 up
  EXPECT_NEAR(grad(2), -2 * 0.7, 1e-15);            // pushes 1.2 down
  EXPECT_EQ(grad(0), 0.0);
  EXPECT_EQ(grad(3), 0.0);
}

// With Bt of full row rank, Bt u = At (w_d_dot + K_p e): the closed loop of eq. (10); the redundant input lies in
// the null space of Bt.
TEST(Controller, InputRealisesTheClosedLoopOfEquation10) {
  PlanarModeld m(9, kL);
  ControllerGains g;
  g.u_lim = 0;  // no input constraint here
  TwoPointController c(m, 8, g);
  const auto modes = candidate_modes(9, 8, ModeRules{});
  const Vector3<double> head(0, 0, kPi<double>);
  const VectorN<double> phi = paper_phi();
  Vector6<double> w_d = c.regulated(head, phi);
  w_d(0) += 0.01;
  w_d(5) += 0.05;
  Vector6<double> w_d_dot;
  w_d_dot << -0.003, -0.003, -0.013, -0.016, -0.0036, 0.0087;
  int regular = 0;
  for (const auto& mode : modes) {
    const auto in = c.input(head, phi, mode, w_d, w_d_dot);
    // phi(0) has phi_7 = phi_8 = 0: for many modes the tail is then exactly in singular configuration II
    // (s_min(Bt) ~ 1e-17), and the controller must say so.
    if (in.s_min_B < 1e-9) {
      EXPECT_EQ(in.status, InputStatus::singular);
      continue;
    }
    ASSERT_EQ(in.status, InputStatus::ok);
    ++regular;
    MatrixA6<double> At;
    MatrixBn<double> Bt;
    m.two_point_matrices(head, phi, mode, 8, At, Bt);
    const Vector6<double> r = w_d_dot + g.Kp.cwiseProduct(in.error);
    EXPECT_LT((Bt * in.u - At * r).norm(), 1e-9 * std::max(1.0, (At * r).norm()));
  }
  EXPECT_GE(regular, 40);
}

TEST(Controller, InputConstraintZeroesLargeInputs) {
  PlanarModeld m(9, kL);
  ControllerGains g;
  g.u_lim = 1e-3;
  TwoPointController c(m, 8, g);
  const auto modes = candidate_modes(9, 8, ModeRules{});
  const Vector3<double> head(0, 0, kPi<double>);
  Vector6<double> w_d = c.regulated(head, paper_phi());
  w_d(0) += 0.05;
  const auto in = c.input(head, paper_phi(), modes[0], w_d, Vector6<double>::Zero());
  EXPECT_TRUE(in.stopped);
  EXPECT_EQ(in.status, InputStatus::input_limit);
  EXPECT_EQ(in.u.norm(), 0.0);
  EXPECT_GT(in.u_raw.norm(), 1e-3);
}

TEST(Controller, NonFiniteInputGivesZeroNeverNaN) {
  PlanarModeld m(9, kL);
  TwoPointController c(m, 8, ControllerGains{});
  const auto modes = candidate_modes(9, 8, ModeRules{});
  VectorN<double> phi = paper_phi();
  phi(3) = std::nan("");
  const auto in = c.input(Vector3<double>(0, 0, 1), phi, modes[0], Vector6<double>::Zero(), Vector6<double>::Zero());
  EXPECT_TRUE(in.stopped);
  EXPECT_EQ(in.status, InputStatus::non_finite);
  EXPECT_TRUE(in.u.allFinite());
  EXPECT_EQ(in.u.norm(), 0.0);
  Vector6<double> w_d = Vector6<double>::Zero();
  w_d(4) = std::numeric_limits<double>::infinity();
  const auto in2 = c.input(Vector3<double>(0, 0, 1), paper_phi(), modes[0], w_d, Vector6<double>::Zero());
  EXPECT_EQ(in2.status, InputStatus::non_finite);
  EXPECT_TRUE(in2.u.allFinite());
}

// A straight robot with every candidate mode: At loses column rank (singular configuration I) but Bt keeps its
// rank; with too many grounded wheels (n_sigma + 3 > n) Bt cannot have full row rank: status singular, u = 0.
TEST(Controller, RankDeficientBtStops) {
  PlanarModeld m(6, kL);
  TwoPointController c(m, 5, ControllerGains{});
  Grounded g;
  for (int i = 0; i < 5; ++i) g.set(i);  // 5 grounded + 3 rows = 8 > 6 columns
  VectorN<double> phi = VectorN<double>::Constant(6, 0.3);
  const Vector3<double> head(0, 0, 0);
  const auto in = c.input(head, phi, g, c.regulated(head, phi), Vector6<double>::Zero());
  EXPECT_TRUE(in.stopped);
  EXPECT_EQ(in.status, InputStatus::singular);
  EXPECT_EQ(in.u.norm(), 0.0);
  EXPECT_EQ(c.mode_cost(head, phi, g), 0.0);
}

TEST(Controller, SelectModeIsTheArgmaxOfModeCost) {
  PlanarModeld m(9, kL);
  TwoPointController c(m, 8, ControllerGains{});
  const auto modes = candidate_modes(9, 8, ModeRules{});
  const Vector3<double> head(0, 0, kPi<double>);
  const auto [index, v] = c.select_mode(head, paper_phi(), modes);
  for (const auto& mode : modes) EXPECT_LE(c.mode_cost(head, paper_phi(), mode), v + 1e-15);
  EXPECT_DOUBLE_EQ(c.mode_cost(head, paper_phi(), modes[index]), v);
  EXPECT_THROW(c.select_mode(head, paper_phi(), {}), std::invalid_argument);
  // V_m with k_m = (0, 1) is the smallest singular value of Bt.
  MatrixA6<double> At;
  MatrixBn<double> Bt;
  m.two_point_matrices(head, paper_phi(), modes[index], 8, At, Bt);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Bt);
  EXPECT_NEAR(v, svd.singularValues().minCoeff(), 1e-12);
}

TEST(ModeSelection, ZeroHorizonIsThePaperSelection) {
  PlanarModeld m(9, kL);
  TwoPointController c(m, 8, ControllerGains{});
  PredictiveModeSelector<PlanarModeld> sel(m, 8, ControllerGains{}, PredictionSettings{0, 0.05, 1, 0, 0});
  const auto modes = candidate_modes(9, 8, ModeRules{});
  const Vector3<double> head(0, 0, kPi<double>);
  const Vector6<double> w0 = c.regulated(head, paper_phi());
  PiecewiseLinearTarget target(w0, {120.0}, {w0});
  const auto a = c.select_mode(head, paper_phi(), modes);
  const auto b = sel.select(0.0, RobotState{head, paper_phi()}, modes, target);
  EXPECT_EQ(a.first, b.first);
  EXPECT_DOUBLE_EQ(a.second, b.second);
}

TEST(ModeSelection, HorizonIntegratesModeCost) {
  // With a target that stays at w0 the controller holds still, so V_m is constant over the horizon and
  // J = V_m (1 + horizon): eq. (19) with phi = Gamma = V_m.
  PlanarModeld m(9, kL);
  TwoPointController c(m, 8, ControllerGains{});
  const int steps = 10;
  const double dt = 0.05;
  PredictiveModeSelector<PlanarModeld> sel(m, 8, ControllerGains{}, PredictionSettings{steps, dt, 1, 0, 0});
  const auto modes = candidate_modes(9, 8, ModeRules{});
  const Vector3<double> head(0, 0, kPi<double>);
  const Vector6<double> w0 = c.regulated(head, paper_phi());
  PiecewiseLinearTarget target(w0, {120.0}, {w0});
  const double vm = c.mode_cost(head, paper_phi(), modes[3]);
  // kv > 0 moves the joints in the null space even at rest; switch it off for an exact check.
  ControllerGains g;
  g.kv = 0;
  PredictiveModeSelector<PlanarModeld> still(m, 8, g, PredictionSettings{steps, dt, 1, 0, 0});
  EXPECT_NEAR(still.objective(0.0, RobotState{head, paper_phi()}, modes[3], target), vm * (1 + steps * dt), 1e-9);
}

// Tracking from an initial error in the kinematic simulator: the error decays as exp(-K_p t) (eq. 10) while the
// mode keeps Bt of full rank.
TEST(Controller, ErrorDecaysAtTheRateOfKp) {
  auto cfg = config::parse(R"(
[control]
u_lim = 0.0
t_sigma = 100.0
duration = 1.0
[target]
type = "linear"
relative = true
w_e = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
t_end = 100.0
)");
  ControlLoop<PlanarModeld> loop(planar_loop_spec(cfg));
  KinematicSimulator sim(loop.model(), 8);
  RobotState s = loop.initial_state();
  s.head(0) += 0.004;  // a 4 mm error in x_h, with the target built from the unperturbed state
  const StepRecord first = loop.step(s.head, s.phi);
  sim.step(s, first.u, first.grounded, cfg.control.dt);
  StepRecord last;
  for (int k = 1; k < 10; ++k) {
    last = loop.step(s.head, s.phi);
    sim.step(s, last.u, last.grounded, cfg.control.dt);
  }
  // u is held over each period (zero-order hold), so eq. (10) becomes e_{k+1} = (1 - K_p dt) e_k:
  // after 9 more periods of 0.05 s at K_p = 4, 0.8^9 = 0.134 of the initial error (exp(-1.8) = 0.165 would be
  // the continuous-time rate).
  const double ratio = std::abs(last.error(0)) / std::abs(first.error(0));
  EXPECT_NEAR(ratio, std::pow(1 - 4.0 * 0.05, 9), 0.003);
}

TEST(KinematicSimulator, FollowsTheJointInputAndReportsSlip) {
  PlanarModeld m(9, kL);
  KinematicSimulator sim(m, 4);
  RobotState s{Vector3<double>(0, 0, kPi<double>), paper_phi()};
  MatrixN3<double> A;
  MatrixNN<double> B;
  m.head_constraints(s.head, s.phi, A, B);
  // All wheels grounded, u consistent with a head velocity: no slip at the start of the step.
  const Vector3<double> v(-0.01, 0.0, 0.0);
  const VectorN<double> u = B.fullPivLu().solve(A * v);
  Grounded all;
  for (int i = 0; i < 9; ++i) all.set(i);
  double slip = 0;
  const Vector3<double> vh = sim.head_velocity(s.head, s.phi, all, u, &slip);
  EXPECT_LT((vh - v).norm(), 1e-12);
  EXPECT_LT(slip, 1e-12);
  // An arbitrary u with all wheels grounded is inconsistent: the residual is reported as slip.
  const VectorN<double> bad = VectorN<double>::Constant(9, 0.2);
  sim.head_velocity(s.head, s.phi, all, bad, &slip);
  EXPECT_GT(slip, 1e-3);
  const VectorN<double> phi0 = s.phi;
  sim.step(s, u, all, 0.05);
  EXPECT_LT((s.phi - (phi0 + 0.05 * u)).norm(), 1e-14);
}

TEST(Target, PiecewiseLinearWithShorterWayAnglesAndFiniteKnots) {
  Vector6<double> w0, w1;
  w0 << 0, 0, 3.0, 1, 0, -3.0;
  w1 << 1, 2, -3.0, 2, 0, 3.0;  // angles 0.28 rad away the short way round (through +-pi)
  PiecewiseLinearTarget target(w0, {10.0}, {w1});
  Vector6<double> w, w_dot;
  target.at(5.0, w, w_dot);
  EXPECT_NEAR(w(0), 0.5, 1e-12);
  EXPECT_NEAR(w(1), 1.0, 1e-12);
  EXPECT_NEAR(w(2), 3.0 + (2 * kPi<double> - 6.0) / 2, 1e-12);  // up through pi, not down through 0
  EXPECT_NEAR(w(5), -3.0 - (2 * kPi<double> - 6.0) / 2, 1e-12);
  EXPECT_NEAR(w_dot(0), 0.1, 1e-12);
  target.at(11.0, w, w_dot);  // after the last knot: at rest
  EXPECT_EQ(w_dot.norm(), 0.0);
  EXPECT_NEAR(w(0), 1.0, 1e-12);
  Vector6<double> bad = w1;
  bad(3) = std::nan("");
  EXPECT_THROW(PiecewiseLinearTarget(w0, {10.0}, {bad}), std::invalid_argument);
  EXPECT_THROW(PiecewiseLinearTarget(bad, {10.0}, {w1}), std::invalid_argument);
  EXPECT_THROW(PiecewiseLinearTarget(w0, {std::numeric_limits<double>::infinity()}, {w1}), std::invalid_argument);
  EXPECT_THROW(PiecewiseLinearTarget(w0, {10.0, 10.0}, {w1, w1}), std::invalid_argument);
}
