// The controller of eq. (9) on the 3D model, its mode candidates, the 3D kinematic simulator, the closed loop on
// the handcart example and the [spatial] config section.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "snakecpp/control/setup.hpp"
#include "snakecpp/control/spatial_controller.hpp"
#include "snakecpp/spatial/modes.hpp"
#include "snakecpp/spatial/simulator.hpp"
#include "paper_setting.hpp"

using namespace snakecpp;
using snakecpp::test::kL;
using namespace snakecpp::spatial;

namespace {

// The handcart's U-shaped start (examples/handcart.toml).
JointVector<double> handcart_phi_bar() {
  JointVector<double> q = JointVector<double>::Zero(21);
  const double mid[9] = {0.253354, 0.456038, 0.304025, 0.506708, 0.202683, 0.456038, 0.354696, 0.405367, 0.202683};
  for (int i = 0; i < 9; ++i) q(3 + i) = mid[i];
  q(15) = -0.55;
  q(17) = 0.55;
  q(18) = 0.55;
  q(20) = -0.55;
  return q;
}

Grounded mode_of(std::initializer_list<int> wheels) {
  Grounded g;
  for (int i : wheels) g.set(i);
  return g;
}

}  // namespace

TEST(SpatialModes, CandidatesSatisfyTheConditionsAndNoOtherMaskDoes) {
  SpatialModeld m(15, kL, 3, 3);  // middle: wheels 2..11
  SpatialModeRules rules;         // n_g = n_l = 4, n_c = 2, pin_ends
  const auto modes = spatial_candidate_modes(m, rules);
  // Independent count: every mask over all 15 wheels, conditions written out here.
  int count = 0;
  for (unsigned long mask = 0; mask < (1ul << 15); ++mask) {
    const Grounded g(mask);
    bool ok = true;
    for (int i = 0; i < 15; ++i) ok = ok && (!g.test(i) || (i >= 2 && i <= 11));
    const int ns = static_cast<int>(g.count());
    ok = ok && ns >= 4 && ns <= 6 && g.test(2) && g.test(11);
    int run = 0, worst = 0;
    for (int i = 2; i <= 11; ++i) {
      run = g.test(i) ? 0 : run + 1;
      worst = std::max(worst, run);
    }
    ok = ok && worst <= 2;
    count += ok;
    EXPECT_EQ(ok, is_spatial_candidate(g, m, rules)) << "mask " << mask;
  }
  EXPECT_EQ(static_cast<int>(modes.size()), count);
  EXPECT_GT(count, 10);
  rules.n_g = 2;
  EXPECT_THROW(spatial_candidate_modes(m, rules), std::invalid_argument);
}

TEST(SpatialController, EtaMatchesFiniteDifferencesOfVu) {
  SpatialModeld m(15, kL, 3, 3);
  SpatialGains g;
  g.ku << 0.6, 2.0, 3.0;
  g.c_phi = 0.3;  // several joints past c_phi: the joint-limit term is active
  SpatialController c(m, g);
  const JointVector<double> q = handcart_phi_bar();
  const Vector6<double> head = m.place(Vector3<double>(0, 0, 0), q);
  const Grounded mode = mode_of({2, 5, 8, 11});
  JointVector<double> eta;
  c.subtask_cost(head, q, mode, &eta);
  ASSERT_EQ(eta.size(), 21);
  const double h = 1e-5;
  for (int j = 0; j < 21; ++j) {
    JointVector<double> qp = q, qm = q;
    qp(j) += h;
    qm(j) -= h;
    const double fd = (c.subtask_cost(head, qp, mode) - c.subtask_cost(head, qm, mode)) / (2 * h);
    EXPECT_NEAR(eta(j), fd, 1e-6 * (1 + std::abs(fd))) << "joint " << j;
  }
}

TEST(SpatialController, ClosedLoopOfEq10) {
  // With B_bar of full row rank, the input gives A_bar w_dot = A_bar (w_d_dot + K_p e): the simulated w_bar moves
  // with r = w_d_dot + K_p e to first order in dt (A_bar has full column rank).
  SpatialModeld m(15, kL, 3, 3);
  SpatialGains g;
  g.u_lim = 0;  // no input constraint here
  SpatialController c(m, g);
  SpatialSimulator sim(m, 4);
  const JointVector<double> q = handcart_phi_bar();
  SpatialState s{m.place(Vector3<double>(0, 0, 0), q), q};
  const Grounded mode = mode_of({2, 5, 8, 11});
  const Vector12<double> w0 = m.regulated(s.head, s.phi_bar);
  Vector12<double> w_d = w0, w_d_dot;
  w_d(2) += 0.002;   // head 2 mm too low
  w_d(10) += 0.003;  // tail pitch error
  w_d_dot << 0.02, 0, 0, 0, 0, 0, 0.02, 0.01, 0, 0, 0, 0.05;
  const SpatialControlInput& in = c.input(s.head, s.phi_bar, mode, w_d, w_d_dot);
  ASSERT_FALSE(in.stopped) << to_string(in.status);
  const Vector12<double> r = w_d_dot + g.Kp.cwiseProduct(in.error);
  const JointVector<double> u = in.u;
  for (double dt : {1e-3, 5e-4}) {
    SpatialState s2 = s;
    sim.step(s2, u, mode, dt);
    Vector12<double> rate = (m.regulated(s2.head, s2.phi_bar) - w0) / dt;
    for (int a = 0; a < 12; ++a)
      if (a % 6 >= 3) rate(a) = wrap_angle(m.regulated(s2.head, s2.phi_bar)(a) - w0(a)) / dt;
    EXPECT_LT((rate - r).norm(), 40 * dt * (1 + r.norm())) << "dt " << dt << "\nrate " << rate.transpose()
                                                           << "\nr    " << r.transpose();
  }
}

TEST(SpatialController, InputConstraintNonFiniteAndSingularGiveZero) {
  SpatialModeld m(15, kL, 3, 3);
  SpatialGains g;
  SpatialController c(m, g);
  const JointVector<double> q = handcart_phi_bar();
  const Vector6<double> head = m.place(Vector3<double>(0, 0, 0), q);
  const Grounded mode = mode_of({2, 5, 8, 11});
  Vector12<double> w_d = m.regulated(head, q), w_d_dot = Vector12<double>::Zero();
  w_d_dot(0) = 5.0;  // 5 m/s: far beyond u_lim
  const SpatialControlInput& a = c.input(head, q, mode, w_d, w_d_dot);
  EXPECT_TRUE(a.stopped);
  EXPECT_EQ(a.status, InputStatus::input_limit);
  EXPECT_EQ(a.u.norm(), 0.0);
  EXPECT_GT(a.u_raw.norm(), g.u_lim);
  w_d_dot(0) = std::nan("");
  const SpatialControlInput& b = c.input(head, q, mode, w_d, w_d_dot);
  EXPECT_TRUE(b.stopped);
  EXPECT_EQ(b.status, InputStatus::non_finite);
  EXPECT_TRUE(b.u.allFinite());
  EXPECT_EQ(b.u.norm(), 0.0);
  // 9 + n_sigma rows > n_j: B_bar cannot have full row rank (n = 9, n_h = n_t = 2: n_j = 13, middle 1..6).
  SpatialModeld small(9, kL, 2, 2);
  SpatialController cs(small, g);
  JointVector<double> qs = JointVector<double>::Zero(13);
  for (int i = 0; i < 9; ++i) qs(i) = 0.3 * std::sin(1.0 + i);
  const Vector6<double> hs = small.place(Vector3<double>(0, 0, 0), qs);
  const SpatialControlInput& d = cs.input(hs, qs, mode_of({1, 2, 3, 4, 5}), small.regulated(hs, qs),
                                          Vector12<double>::Zero());
  EXPECT_TRUE(d.stopped);
  EXPECT_EQ(d.status, InputStatus::singular);
  EXPECT_EQ(d.u.norm(), 0.0);
}

TEST(SpatialSimulator, RaisedJointsFollowCommandsAndGroundedWheelsDoNotSlip) {
  SpatialModeld m(15, kL, 3, 3);
  SpatialSimulator sim(m, 4);
  SpatialGains g;
  SpatialController c(m, g);
  const JointVector<double> q = handcart_phi_bar();
  SpatialState s{m.place(Vector3<double>(0.2, 0.1, 0.3), q), q};
  const Grounded mode = mode_of({2, 4, 7, 9, 11});
  Vector12<double> w_d = m.regulated(s.head, s.phi_bar), w_d_dot = Vector12<double>::Zero();
  w_d_dot(0) = w_d_dot(6) = 0.01;
  const SpatialControlInput& in = c.input(s.head, s.phi_bar, mode, w_d, w_d_dot);
  ASSERT_FALSE(in.stopped);
  const JointVector<double> u = in.u;
  const auto before = m.wheel_positions(s.head, s.phi_bar);
  const double slip = sim.step(s, u, mode, 0.01);
  EXPECT_LT((s.phi_bar - (q + 0.01 * u)).norm(), 1e-15);  // every joint, raised ones included, follows u
  EXPECT_LT(slip, 1e-3);  // the input makes the constraints consistent at the start; slip is O(dt) after
  EXPECT_LT(m.floor_violation(s.head, s.phi_bar), 1e-12);
  // Grounded wheels move along their heading: lateral displacement O(dt^2).
  ChainKinematics<double> k;
  m.forward(s.head, s.phi_bar, k);
  const auto after = m.wheel_positions(s.head, s.phi_bar);
  for (int i = 0; i < 15; ++i) {
    if (!mode.test(i)) continue;
    const Eigen::Vector3d d = (after.row(i) - before.row(i)).transpose();
    EXPECT_LT(std::abs(d.dot(k.wheel_axle[i])), 1e-6) << "wheel " << i;
    EXPECT_NEAR(after(i, 2), 0.0, 1e-12);
  }
}

TEST(ControlLoop3D, HandcartExampleHoldsTheHandleAndTracks) {
  const config::Config cfg = config::load_file(std::string(SNAKECPP_SOURCE_DIR) + "/examples/handcart.toml");
  ControlLoop<SpatialModeld> loop(spatial_loop_spec(cfg));
  const SpatialModeld& m = loop.model();
  ASSERT_EQ(m.n(), 15);
  ASSERT_EQ(m.n_j(), 21);
  KinematicEngine<SpatialModeld> engine(m, loop.initial_state(), kinematic_engine_options(cfg), cfg.control.dt);
  double worst_pos = 0, worst_ang = 0, worst_rel = 0;
  int stops = 0;
  // Relative pose of the tail in the head frame once gripped: it must not change while the cart is pushed.
  Eigen::Vector3d rel0 = Eigen::Vector3d::Zero();
  bool have_rel = false;
  Vector6<double> head;
  JointVector<double> q(m.n_j());
  for (int k = 0; k < cfg.steps(); ++k) {
    engine.measure(head, q);
    const auto& r = loop.step(head, q);
    ASSERT_TRUE(r.u.allFinite());
    engine.apply(r.u, r.grounded, cfg.control.dt);
    stops += r.stopped;
    for (int a = 0; a < 12; ++a) {
      if (a % 6 < 3) worst_pos = std::max(worst_pos, std::abs(r.error(a)));
      else worst_ang = std::max(worst_ang, std::abs(r.error(a)));
    }
    if (r.t >= cfg.target.grip_time) {
      const Matrix3<double> Rh = rpy_to_rotation<double>(Vector3<double>(r.w.segment<3>(3)));
      const Eigen::Vector3d rel = Rh.transpose() * (r.w.segment<3>(6) - r.w.head<3>());
      if (!have_rel) {
        rel0 = rel;
        have_rel = true;
      }
      worst_rel = std::max(worst_rel, (rel - rel0).norm());
    }
  }
  const SpatialState& s = engine.state();
  const Vector12<double> w = m.regulated(s.head, s.phi_bar);
  // Measured with this config: position errors <= 1.3 mm, angles <= 1.0e-3 rad, relative pose within 1.7 mm,
  // a few stopped steps of 1200; the bounds leave a factor 2 to 3.
  EXPECT_LT(worst_pos, 3e-3);
  EXPECT_LT(worst_ang, 3e-3);
  EXPECT_LT(worst_rel, 4e-3);
  EXPECT_LT(stops, 10);
  const SpatialState& s0 = loop.initial_state();
  EXPECT_NEAR(w(0), m.regulated(s0.head, s0.phi_bar)(0) + cfg.target.distance, 3e-3);  // pushed 0.5 m ahead
  EXPECT_NEAR(w(6), m.regulated(s0.head, s0.phi_bar)(6) + cfg.target.distance, 3e-3);
  EXPECT_NEAR(w(2), 0.16, 3e-3);  // the handle height
  EXPECT_NEAR(w(8), 0.16, 3e-3);
  EXPECT_LT(engine.simulator().max_drift(), 1e-9);
  std::printf("handcart: worst position error %.3g m, angle %.3g rad, relative pose %.3g m, stops %d of %d, "
              "drift %.3g\n", worst_pos, worst_ang, worst_rel, stops, cfg.steps(), engine.simulator().max_drift());
}

TEST(SpatialConfig, ErrorsNameTheKey) {
  const std::string base = R"(
[robot]
n = 15
[control]
duration = 10.0
[initial]
phi = [0.0, 0.0, 0.0, 0.3, 0.4, 0.3, 0.5, 0.2, 0.4, 0.3, 0.4, 0.2, 0.0, 0.0, 0.0]
)";
  auto expect_error = [&](const std::string& spatial, const std::string& needle, const std::string& control = "") {
    try {
      std::string text = base;
      text.replace(text.find("duration = 10.0"), 15, "duration = 10.0\n" + control);
      (void)spatial_loop_spec(config::parse(text + spatial));
      ADD_FAILURE() << "no error for " << spatial;
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("", "has no [spatial] section");
  expect_error("[spatial]\nn_h = 3\nn_t = 3\n", "[spatial] pitch is required");
  expect_error("[spatial]\npitch = [0.1, 0.2]\n", "[spatial] pitch must have 6 values");
  expect_error("[spatial]\npitch = [0, 0, 0, 0, 0, 2.0]\n", "[spatial] pitch[5] = 2 is out of range");
  expect_error("[spatial]\nn_h = 15\npitch = []\n", "[spatial] n_h = 15 is out of range");
  expect_error("[spatial]\npitch = [0, 0, 0, 0, 0, 0]\nbogus = 1\n", "unknown key [spatial] bogus");
  expect_error("[spatial]\npitch = [0, 0, 0, 0, 0, 0]\n", "[control] Kp must have 12 values", "Kp = [1, 2]");
  // The keys that moved out of [spatial] name their new place.
  expect_error("[spatial]\npitch = [0, 0, 0, 0, 0, 0]\nKp = 4.0\n", "use [control] Kp");
  expect_error("[spatial]\npitch = [0, 0, 0, 0, 0, 0]\ntarget = \"handcart\"\n", "use [target] type");
  expect_error("[spatial]\npitch = [0, 0, 0, 0, 0, 0]\nreselect_on_stop = true\n", "use [control] reselect_on_stop");
  expect_error("[spatial]\npitch = [0, 0, 0, 0, 0, 0]\n[target]\ntype = \"circle\"\n",
               "[target] type = \"circle\" is not allowed");
  expect_error("[spatial]\npitch = [0, 0, 0, 0, 0, 0]\n[target]\ntype = \"waypoints\"\ntimes = [1.0]\n",
               "[target] points must have one 12-vector per time");
  expect_error("[spatial]\npitch = [0, 0, 0, 0, 0, 0]\n[target]\ntype = \"linear\"\n", "\"linear\" is planar");
  expect_error("[spatial]\npitch = [0, 0, 0, 0, 0, 0]\n[modes]\nmin_support_margin = 0.01\n",
               "min_support_margin is planar only");
  expect_error("[spatial]\nn_h = 7\nn_t = 7\npitch = [0,0,0,0,0,0,0,0,0,0,0,0,0,0]\n", "grounded middle");
  const config::Config ok = config::parse(base + "[spatial]\npitch = [-0.5, 0, 0.5, 0.5, 0, -0.5]\n");
  EXPECT_EQ(ok.spatial->n_h, 3);
  EXPECT_EQ(ok.steps(), 200);
  const auto spec = spatial_loop_spec(ok);
  EXPECT_EQ(spec.initial.phi_bar(17), 0.5);
}
