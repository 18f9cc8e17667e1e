// rest_clearance (planar/lift_clearance.hpp): where a body held in a lift shape rests under its weight, and how far its
// lifted tyres stay off the floor then; and the mode filter's [modes] min_lift_clearance built on it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "snakecpp/control/mode_filter.hpp"
#include "snakecpp/io/config/config.hpp"
#include "snakecpp/planar/lift_clearance.hpp"
#include "snakecpp/planar/modes.hpp"

using namespace snakecpp;

namespace {
constexpr double kL = 0.0685;
const MassModel kMass;  // [robot] defaults: 0.1 kg links, 0.01 kg tyres, 26 mm track

Grounded all_but(int n, std::initializer_list<int> lifted) {
  Grounded g;
  for (int i = 0; i < n; ++i) g.set(static_cast<std::size_t>(i));
  for (int i : lifted) g.reset(static_cast<std::size_t>(i));
  return g;
}

Grounded from_string(const char* s) {  // "101010100": wheel 0 first, 1 = grounded
  Grounded g;
  for (int i = 0; s[i]; ++i)
    if (s[i] == '1') g.set(static_cast<std::size_t>(i));
  return g;
}

/// A straight body of 9 units with the pitch angles given by hand (not solved): pitch joint k bends by `a` at
/// wheel k, so everything behind wheel k rises by a times its distance behind it (first order).
LiftShape straight_with_pitch(const PlanarModeld& model, int k, double a) {
  LiftShape shape;
  tyre_height_matrix(model, VectorN<double>::Zero(model.n()), kMass.wheel_track, shape.M);
  shape.pitch = VectorN<double>::Zero(model.n() - 1);
  shape.pitch(k) = a;
  return shape;
}

// The joint angles the MuJoCo bench measured at t = 9 s of seed 14 of bench/campaigns/robust_mujoco.toml, in mode
// 101010100 (docs/robustness.md).
VectorN<double> seed14_at_9s() {
  VectorN<double> phi(9);
  phi << 0.65, -0.6105, -0.7586, 0.6988, -0.614, 0.7487, 0.3845, 0.4587, -0.2335;
  return phi;
}
}  // namespace

// A straight body, tyre points at x = -2 l (i + 1), its centre of mass at -9.09 l. A bend of a at pitch joint k
// raises the body behind wheel k: the tyres are on two planes, z = 0 ahead of wheel k and a (x_k - x) behind it, and
// the body rests on the one under its centre of mass.
TEST(RestClearance, RestsOnTheFaceUnderTheCentreOfMass) {
  const PlanarModeld model(9, kL);
  const VectorN<double> straight = VectorN<double>::Zero(9);
  const double a = 0.02, com_x = centre_of_mass(model, straight, kMass)(0);
  ASSERT_LT(com_x, -2 * kL * 4);  // behind wheel 3 ...
  ASSERT_GT(com_x, -2 * kL * 5);  // ... ahead of wheel 4
  // Bent at wheel 4, behind the centre of mass: it rests on the front face, so lifted wheel 6 stands at a (x_4 - x_6).
  EXPECT_NEAR(rest_clearance(model, straight, all_but(9, {6}), kMass, straight_with_pitch(model, 4, a)),
              a * 4 * kL, 1e-12);
  // Bent at wheel 3, ahead of it: it rests on the rear face, so lifted wheel 6 is on the floor and lifted wheel 1,
  // in front, stands at a (x_1 - x_3) above the rear face's plane.
  EXPECT_NEAR(rest_clearance(model, straight, all_but(9, {6}), kMass, straight_with_pitch(model, 3, a)), 0.0, 1e-12);
  EXPECT_NEAR(rest_clearance(model, straight, all_but(9, {1}), kMass, straight_with_pitch(model, 3, a)),
              a * 4 * kL, 1e-12);
  // The tail's own joint bent down: the tail wheel would be under the floor, so the body rests on it (< 0).
  EXPECT_NEAR(rest_clearance(model, straight, all_but(9, {8}), kMass, straight_with_pitch(model, 7, -a)),
              -a * 2 * kL, 1e-12);
  // A bend at the head end tilts the body as one piece: nothing is lifted against the rest.
  EXPECT_NEAR(rest_clearance(model, straight, all_but(9, {8}), kMass, straight_with_pitch(model, 0, a)), 0.0, 1e-12);
}

TEST(RestClearance, CentreOfMassOutsideTheGroundedTyresIsMinusInfinity) {
  const PlanarModeld model(9, kL);
  const VectorN<double> straight = VectorN<double>::Zero(9);
  const LiftShape flat = straight_with_pitch(model, 0, 0.0);
  EXPECT_EQ(rest_clearance(model, straight, all_but(9, {0, 1, 2, 3, 4, 5}), kMass, flat),
            -std::numeric_limits<double>::infinity());
  EXPECT_EQ(rest_clearance(model, straight, all_but(9, {}), kMass, flat), std::numeric_limits<double>::infinity());
}

TEST(RestClearance, StraightBodyInItsSolvedShapeLiftsByTheLiftHeight) {
  const PlanarModeld model(9, kL);
  const VectorN<double> straight = VectorN<double>::Zero(9);
  LiftShapeSettings s;
  s.lift_height = 0.005;
  s.track = kMass.wheel_track;
  LiftShape shape;
  const Grounded g = all_but(9, {1, 3, 5, 7});
  solve_lift_shape(model, straight, g, s, shape);
  EXPECT_NEAR(rest_clearance(model, straight, g, kMass, shape), s.lift_height, 1e-5);
}

// What the bench measured: at t = 9 s of seed 14 the mode 101010100 had a support margin of 20 mm and a solved shape
// that designs every lifted tyre 3.8 mm or more up, the pitch servos held that shape to 0.03 deg, and the body rested
// on the tail wheel's right tyre (-0.01 mm, 1.3 N) with wheels 2 and 4 off the floor (up to 3.4 mm). The rest
// clearance sees it from the joint angles alone.
TEST(RestClearance, SeesTheTailWheelTheBenchFoundOnTheFloor) {
  const PlanarModeld model(9, kL);
  const VectorN<double> phi = seed14_at_9s();
  const Grounded g = from_string("101010100");
  LiftShapeSettings s;
  s.lift_height = 2 * kL * std::sin(2 * kPi<double> / 180);  // the bench's [engine] lift_angle = 2 deg: 4.8 mm
  s.track = kMass.wheel_track;
  LiftShape shape;
  solve_lift_shape(model, phi, g, s, shape);
  EXPECT_GT(support_margin(model, phi, g, kMass), 0.019);
  double designed = std::numeric_limits<double>::infinity();
  for (int j = 0; j < 9; ++j)
    if (!g.test(static_cast<std::size_t>(j)))
      designed = std::min({designed, shape.tyre_heights(2 * j), shape.tyre_heights(2 * j + 1)});
  EXPECT_GT(designed, 0.0038);
  EXPECT_LT(rest_clearance(model, phi, g, kMass, shape), 0.0005);  // at or below the floor: it rests on it
}

namespace {
SupportCondition lift_condition(double fraction) {
  SupportCondition c;
  c.min_lift_clearance = fraction;
  c.lift.lift_height = 0.0048;
  return c;
}

struct Fixture {
  PlanarModeld model{9, kL};
  std::vector<Grounded> modes = candidate_modes(9, 8, ModeRules{});
  ControllerGains gains;
  RobotState state{Vector3<double>(0, 0, 0), seed14_at_9s()};
  PiecewiseLinearTarget target{Vector6<double>::Zero(), std::vector<double>{120.0},
                               std::vector<Vector6<double>>{Vector6<double>::Zero()}};
  std::vector<char> out = std::vector<char>(modes.size(), 0);

  /// The rest clearance of every candidate at the state's joint angles, in the shape of `c`.
  std::vector<double> clearances(const SupportCondition& c) {
    std::vector<double> q;
    LiftShapeSettings s = c.lift;
    s.track = c.mass.wheel_track;
    LiftShape shape;
    for (const auto& g : modes) {
      solve_lift_shape(model, state.phi, g, s, shape);
      q.push_back(rest_clearance(model, state.phi, g, c.mass, shape));
    }
    return q;
  }
};
}  // namespace

TEST(RestClearance, FilterLeavesOutExactlyTheModesThatRestTooLow) {
  Fixture f;
  const SupportCondition c = lift_condition(0.5);
  ModeFilter<PlanarModeld> filter(f.model, 8, f.gains, c, 40, 0.05);
  filter.prepare(f.modes.size());
  const int ok = filter.allowed(0.0, f.state, f.modes, f.target, f.out);
  const std::vector<double> q = f.clearances(c);
  int expected = 0, seed14_mode = -1;
  for (std::size_t i = 0; i < f.modes.size(); ++i) {
    const bool pass = q[i] >= 0.5 * c.lift.lift_height;
    expected += pass;
    EXPECT_EQ(f.out[i] != 0, pass) << "candidate " << i;
    if (f.modes[i] == from_string("101010100")) seed14_mode = static_cast<int>(i);
  }
  EXPECT_EQ(ok, expected);
  EXPECT_GT(ok, 0);
  EXPECT_LT(ok, static_cast<int>(f.modes.size()));  // the condition leaves some out here ...
  ASSERT_GE(seed14_mode, 0);
  EXPECT_FALSE(f.out[seed14_mode]);                // ... among them the mode seed 14 rested on a lifted wheel in
  EXPECT_EQ(filter.fallbacks(), 0);

  // Off (the default): every candidate passes.
  ModeFilter<PlanarModeld> off(f.model, 8, f.gains, SupportCondition{}, 40, 0.05);
  off.prepare(f.modes.size());
  EXPECT_EQ(off.allowed(0.0, f.state, f.modes, f.target, f.out), static_cast<int>(f.modes.size()));
}

// A margin no candidate has (the margins here are at most 36 mm): the fallback keeps the candidates within
// fallback_band of the best margin, and among them those that pass the clearance or come within lift_fallback_band
// of the best clearance among them.
TEST(RestClearance, FilterFallsBackToTheBestMarginsThenTheBestClearances) {
  Fixture f;
  SupportCondition c = lift_condition(0.5);
  c.min_margin = 0.1;
  const std::vector<double> q = f.clearances(c);
  std::vector<double> m;
  for (const auto& g : f.modes) m.push_back(support_margin(f.model, f.state.phi, g, c.mass));
  const double best_m = *std::max_element(m.begin(), m.end());
  ASSERT_LT(best_m, c.min_margin);
  double best_q = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < f.modes.size(); ++i)
    if (m[i] >= best_m - c.fallback_band) best_q = std::max(best_q, q[i]);
  ModeFilter<PlanarModeld> filter(f.model, 8, f.gains, c, 40, 0.05);
  filter.prepare(f.modes.size());
  EXPECT_EQ(filter.allowed(0.0, f.state, f.modes, f.target, f.out), 0);
  EXPECT_EQ(filter.fallbacks(), 1);
  int offered = 0;
  for (std::size_t i = 0; i < f.modes.size(); ++i) {
    const bool expected = m[i] >= best_m - c.fallback_band &&
                          (q[i] >= best_q - c.lift_fallback_band * c.lift.lift_height ||
                           q[i] >= c.min_lift_clearance * c.lift.lift_height);
    EXPECT_EQ(f.out[i] != 0, expected) << "candidate " << i;
    offered += f.out[i];
  }
  EXPECT_GT(offered, 0);
}

TEST(RestClearance, ConfigKeyIsOffByDefaultAndChecked) {
  using config::parse;
  const config::Config d = parse("");
  EXPECT_FALSE(d.support().lift_enabled());
  const config::Config c = parse("[modes]\nmin_lift_clearance = 0.5\nlift_clearance_predict = true\n");
  EXPECT_DOUBLE_EQ(c.support().min_lift_clearance, 0.5);
  EXPECT_TRUE(c.support().lift_predict);
  EXPECT_NEAR(c.support().lift.lift_height, 2 * kL * std::sin(c.engine.lift_angle), 1e-15);
  auto error_of = [](const std::string& text) {
    try {
      parse(text);
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("[modes]\nmin_lift_clearance = 1.5\n").find("[modes] min_lift_clearance = 1.5 is out of range"),
            std::string::npos);
  EXPECT_NE(error_of("[modes]\nlift_clearance_predict = true\n").find("needs min_lift_clearance"), std::string::npos);
  EXPECT_NE(error_of("[spatial]\npitch = [0, 0, 0, 0, 0, 0]\n[modes]\nmin_lift_clearance = 0.5\n")
                .find("min_lift_clearance is planar only"),
            std::string::npos);
}
