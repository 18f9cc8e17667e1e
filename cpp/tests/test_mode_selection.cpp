// The mode selection's rules beyond eq. (19)'s V_m: the selection on a stop (PredictiveModeSelector::select_unstopped,
// ControlLoop with reselect_on_stop: only the modes whose input is within u_lim compete, the best of them by J wins,
// none when every mode stops; the loop leaves a stop in the step where it begins), and the terms of J for what
// physics punishes (joint speed, a floor on V_m, switches charged against the current mode).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "snakecpp/io/config/config.hpp"
#include "snakecpp/control/setup.hpp"
#include "snakecpp/control/two_point_controller.hpp"
#include "snakecpp/planar/simulator.hpp"
#include "snakecpp/control/mode_selection.hpp"
#include "snakecpp/planar/modes.hpp"
#include "paper_setting.hpp"

using namespace snakecpp;
using snakecpp::test::kL;
using snakecpp::test::paper_phi;

namespace {

// The paper's shape with its head 3 cm off the target: the input of eq. (9) differs from mode to mode.
struct OffTarget {
  PlanarModeld model{9, kL};
  std::vector<Grounded> modes = candidate_modes(9, 8, ModeRules{});
  Vector3<double> head{0.03, 0.0, 0.0};
  PiecewiseLinearTarget target;
  Vector6<double> w_d, w_d_dot;

  OffTarget() : target(make_target()) { target.at(0.0, w_d, w_d_dot); }
  PiecewiseLinearTarget make_target() {
    TwoPointController c(model, 8, ControllerGains{});
    const Vector6<double> w0 = c.regulated(Vector3<double>(0, 0, 0), paper_phi());
    return PiecewiseLinearTarget(w0, {120.0}, {w0});
  }
  // |u_raw| of every candidate with the input constraint off.
  std::vector<double> input_norms() {
    ControllerGains g;
    g.u_lim = 0;
    TwoPointController c(model, 8, g);
    std::vector<double> out;
    for (const auto& m : modes) {
      const ControlInput in = c.input(head, paper_phi(), m, w_d, w_d_dot);
      out.push_back(in.status == InputStatus::ok ? in.u_raw.norm() : std::numeric_limits<double>::infinity());
    }
    return out;
  }
};

}  // namespace

TEST(ModeSelection, UnstoppedSelectionTakesTheBestModeWithinTheInputLimit) {
  OffTarget s;
  std::vector<double> norms = s.input_norms();
  std::vector<double> sorted = norms;
  std::sort(sorted.begin(), sorted.end());
  ControllerGains g;
  g.u_lim = sorted[sorted.size() / 2];  // half of the candidates stop
  TwoPointController c(s.model, 8, g);
  PredictiveModeSelector<PlanarModeld> sel(s.model, 8, g, PredictionSettings{0, 0.05, 1, 0, 0});
  const RobotState state{s.head, paper_phi()};
  const auto [index, J] = sel.select_unstopped(0.0, state, s.modes, s.target);
  ASSERT_GE(index, 0);
  EXPECT_FALSE(c.input(s.head, paper_phi(), s.modes[index], s.w_d, s.w_d_dot).stopped);
  // Brute force: the largest V_m (horizon 0: J = V_m) over the candidates not stopped.
  double best = -std::numeric_limits<double>::infinity();
  int stopped = 0;
  for (const auto& m : s.modes) {
    if (c.input(s.head, paper_phi(), m, s.w_d, s.w_d_dot).stopped) {
      ++stopped;
      continue;
    }
    best = std::max(best, c.mode_cost(s.head, paper_phi(), m));
  }
  EXPECT_GT(stopped, 0);
  EXPECT_DOUBLE_EQ(J, best);
  // The plain selection is free to pick a stopped mode; here it does (the largest V_m is not the smallest |u|).
  const auto plain = sel.select(0.0, state, s.modes, s.target);
  EXPECT_GE(plain.second, J);
}

TEST(ModeSelection, UnstoppedSelectionReportsWhenEveryModeStops) {
  OffTarget s;
  ControllerGains g;
  g.u_lim = 1e-9;
  PredictiveModeSelector<PlanarModeld> sel(s.model, 8, g, PredictionSettings{0, 0.05, 1, 0, 0});
  const auto [index, J] = sel.select_unstopped(0.0, RobotState{s.head, paper_phi()}, s.modes, s.target);
  EXPECT_EQ(index, -1);
  EXPECT_EQ(J, -std::numeric_limits<double>::infinity());
  EXPECT_THROW(sel.select_unstopped(0.0, RobotState{s.head, paper_phi()}, {}, s.target), std::invalid_argument);
}

// In the loop: with u_lim between the smallest and the largest |u| over the modes, the mode selected at t = 0
// stops; with reselect_on_stop the same step runs another mode instead, within u_lim, and says so (`selected`).
TEST(ControlLoop, ReselectOnStopLeavesTheStopInTheSameStep) {
  OffTarget s;
  std::vector<double> norms = s.input_norms();
  ControllerGains g0;
  TwoPointController c0(s.model, 8, g0);
  const int first = c0.select_mode(s.head, paper_phi(), s.modes).first;
  const double u_first = norms[first];
  const double u_min = *std::min_element(norms.begin(), norms.end());
  ASSERT_LT(u_min, u_first) << "the test needs a mode with a smaller input than the selected one";
  const double u_lim = 0.5 * (u_min + u_first);
  const std::string toml = "[control]\nu_lim = " + std::to_string(u_lim) +
                           "\n[initial]\nhead = [0.0, 0.0, 0.0]\n[target]\ntype = \"linear\"\nrelative = true\n"
                           "w_e = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\nt_end = 100.0\n";
  for (const bool reselect : {false, true}) {
    auto cfg = config::parse(toml);
    cfg.control.reselect_on_stop = reselect;
    ControlLoop<PlanarModeld> loop(planar_loop_spec(cfg));
    const StepRecord& r = loop.step(s.head, paper_phi());
    if (!reselect) {
      EXPECT_TRUE(r.stopped);
      EXPECT_EQ(r.mode, first);
      EXPECT_EQ(r.u.norm(), 0.0);
    } else {
      EXPECT_FALSE(r.stopped);
      EXPECT_NE(r.mode, first);
      EXPECT_TRUE(r.selected);
      EXPECT_LE(r.u.norm(), u_lim);
      EXPECT_GT(r.u.norm(), 0.0);
    }
  }
}

TEST(Config, ReselectOnStopIsABooleanOffByDefault) {
  EXPECT_FALSE(config::parse("").control.reselect_on_stop);
  EXPECT_TRUE(config::parse("[control]\nreselect_on_stop = true\n").control.reselect_on_stop);
  EXPECT_THROW(config::parse("[control]\nreselect_on_stop = 1\n"), std::exception);
}

// The terms of J for what physics punishes (mode_selection.hpp): each subtracts exactly its weight times its measure,
// and costs nothing when its measure is zero.
namespace {

PredictionSettings horizon_of(int steps) {
  PredictionSettings p;
  p.steps = steps;
  p.dt = 0.05;
  return p;
}

}  // namespace

TEST(ModeSelection, SwitchTermCostsItsWeightPerWheelChanged) {
  OffTarget s;
  const RobotState state{s.head, paper_phi()};
  for (const int steps : {0, 10}) {
    PredictionSettings p = horizon_of(steps);
    PredictiveModeSelector<PlanarModeld> plain(s.model, 8, ControllerGains{}, p);
    p.switch_weight = 0.3;
    PredictiveModeSelector<PlanarModeld> sel(s.model, 8, ControllerGains{}, p);
    const Grounded& current = s.modes[0];
    for (const Grounded& m : {s.modes[0], s.modes[5], s.modes[17]}) {
      const double base = plain.objective(0.0, state, m, s.target);
      const double changed = static_cast<double>((current ^ m).count());
      EXPECT_NEAR(sel.objective(0.0, state, m, s.target, 0.0, &current), base - 0.3 * changed / 9, 1e-12);
      // Without a current mode (the first selection) nothing is charged.
      EXPECT_DOUBLE_EQ(sel.objective(0.0, state, m, s.target), base);
    }
  }
}

TEST(ModeSelection, SpeedTermChargesTheMeanJointSpeedBeyondItsFreeSpeed) {
  OffTarget s;
  const RobotState state{s.head, paper_phi()};
  const int steps = 10;
  PredictionSettings p = horizon_of(steps);
  ControllerGains g;
  g.u_lim = 0;  // eq. (20) off: 3 cm off target would stop some modes, and a stopped step has no speed
  PredictiveModeSelector<PlanarModeld> plain(s.model, 8, g, p);
  // The predicted inputs, replayed with the same controller and simulator as the selector's.
  TwoPointController c(s.model, 8, g);
  KinematicSimulator sim(s.model, p.substeps);
  const Grounded& mode = s.modes[3];
  RobotState pred = state;
  double speed_sum = 0, speed_max = 0;
  for (int j = 0; j < steps; ++j) {
    Vector6<double> w_d, w_d_dot;
    s.target.at(j * p.dt, w_d, w_d_dot);
    const ControlInput in = c.input(pred.head, pred.phi, mode, w_d, w_d_dot);
    speed_sum += in.u.cwiseAbs().maxCoeff();
    speed_max = std::max(speed_max, in.u.cwiseAbs().maxCoeff());
    sim.step(pred, in.u, mode, p.dt);
  }
  ASSERT_GT(speed_sum, 0.0);
  const double base = plain.objective(0.0, state, mode, s.target);
  p.speed_weight = 2.0;
  p.speed_free = 0.0;
  PredictiveModeSelector<PlanarModeld> charged(s.model, 8, g, p);
  EXPECT_NEAR(charged.objective(0.0, state, mode, s.target), base - 2.0 * speed_sum / steps, 1e-9);
  p.speed_free = speed_max;  // no predicted step is faster than this: free
  PredictiveModeSelector<PlanarModeld> unpaid(s.model, 8, g, p);
  EXPECT_DOUBLE_EQ(unpaid.objective(0.0, state, mode, s.target), base);
}

TEST(ModeSelection, VmFloorTermChargesTheFractionOfStepsBelowTheFloor) {
  OffTarget s;
  const RobotState state{s.head, paper_phi()};
  PredictionSettings p = horizon_of(10);
  PredictiveModeSelector<PlanarModeld> plain(s.model, 8, ControllerGains{}, p);
  const Grounded& mode = s.modes[3];
  const double base = plain.objective(0.0, state, mode, s.target);
  p.vm_weight = 0.5;
  p.vm_floor = 1e9;  // every step is below it
  PredictiveModeSelector<PlanarModeld> all(s.model, 8, ControllerGains{}, p);
  EXPECT_NEAR(all.objective(0.0, state, mode, s.target), base - 0.5, 1e-12);
  p.vm_floor = 0.0;  // none is
  PredictiveModeSelector<PlanarModeld> none(s.model, 8, ControllerGains{}, p);
  EXPECT_DOUBLE_EQ(none.objective(0.0, state, mode, s.target), base);
}

// In the loop the switch term compares each candidate with the mode the robot is in: charged enough, the loop keeps
// its first mode through every later selection; uncharged, the same run switches.
TEST(ModeSelection, LoopChargesSwitchesAgainstTheCurrentMode) {
  const auto count_switches = [](double weight) {
    auto cfg = config::parse(std::string(R"(
[control]
horizon = 0.5
predict_switch_weight = )") + std::to_string(weight) + "\n");
    ControlLoop<PlanarModeld> loop(planar_loop_spec(cfg));
    KinematicSimulator sim(loop.model(), 4);
    RobotState s = loop.initial_state();
    int switches = 0, previous = -1;
    for (int k = 0; k < 400; ++k) {
      const auto& rec = loop.step(s.head, s.phi);
      if (previous >= 0 && rec.mode != previous) ++switches;
      previous = rec.mode;
      sim.step(s, rec.u, rec.grounded, rec.dt);
    }
    return switches;
  };
  EXPECT_GT(count_switches(0.0), 0);
  EXPECT_EQ(count_switches(1000.0), 0);
}
