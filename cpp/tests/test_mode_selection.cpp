// The selection on a stop (PredictiveModeSelector::select_unstopped, ControlLoop with reselect_on_stop): only the
// modes whose input is within u_lim compete, the best of them by J wins, none when every mode stops; the loop
// leaves a stop in the step where it begins.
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
