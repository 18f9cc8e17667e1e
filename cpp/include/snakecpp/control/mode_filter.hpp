#pragma once
/// \file control/mode_filter.hpp
/// Conditions on the mode candidates beyond the paper's (i), (ii') and (iii), applied at every selection: today the
/// support margin of planar/support_margin.hpp ([modes] min_support_margin).
///
/// Tutorial
/// --------
///     snakecpp::SupportCondition c;  c.min_margin = 0.01;  c.predict = true;
///     snakecpp::ModeFilter<snakecpp::PlanarModeld> filter(model, wheel, gains, c, steps_per_mode, dt);
///     std::vector<char> allowed(modes.size());
///     int ok = filter.allowed(t, state, modes, target, allowed);    // allowed[c] = 1 where candidate c may run
///
/// Why a filter and not a term of J: a mode whose centre of mass lies outside its grounded tyres tips onto a lifted
/// wheel at once, whatever it scores; on MuJoCo such modes were selected in 7-19 % of the steps and gave the slip
/// bursts of docs/mujoco.md. With `predict`, the margin must also hold along the kinematic prediction of the whole
/// hold (t_sigma): the body keeps bending while a mode is held, and a margin that is fine at the selection can be
/// gone a second later. When no candidate passes, those within `fallback_band` of the best margin are offered
/// instead (the loop must run something), and `fallbacks()` counts it.
///
/// The 3D model has no support condition yet: its filter lets every candidate through, and the config refuses
/// [modes] min_support_margin for it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "snakecpp/control/model_traits.hpp"
#include "snakecpp/control/settings.hpp"
#include "snakecpp/planar/support_margin.hpp"

namespace snakecpp {

/// The filter of a model without conditions: every candidate passes.
template <class Model>
class ModeFilter {
 public:
  using Traits = ModelTraits<Model>;
  ModeFilter(const Model&, int, const typename Traits::Gains&, const SupportCondition&, int, double) {}
  bool enabled() const { return false; }
  void prepare(std::size_t) {}
  int allowed(double, const typename Traits::State&, const std::vector<Grounded>& modes,
              const typename Traits::Target&, std::vector<char>& out) {
    std::fill(out.begin(), out.end(), 1);
    return static_cast<int>(modes.size());
  }
  int fallbacks() const { return 0; }
  long filtered_out() const { return 0; }
};

/// The planar filter: the support margin, at the measured shape and (with `predict`) along the predicted hold.
template <>
class ModeFilter<PlanarModeld> {
 public:
  using Traits = ModelTraits<PlanarModeld>;

  /// A filter for candidates of `model` (its own controller and one-substep simulator predict the hold of
  /// `steps_per_mode` steps of `dt`).
  ModeFilter(const PlanarModeld& model, int wheel, const ControllerGains& gains, const SupportCondition& c,
             int steps_per_mode, double dt)
      : model_(model), controller_(model, wheel, gains), sim_(model, 1), c_(c), hold_(steps_per_mode), dt_(dt) {
    c_.mass.validate();
    if (c_.predict_every < 1) throw std::invalid_argument("support predict_every must be >= 1");
  }

  /// Whether [modes] min_support_margin is set.
  bool enabled() const { return c_.enabled(); }
  /// Selections at which no candidate passed.
  int fallbacks() const { return fallbacks_; }
  /// Candidates left out, summed over the selections.
  long filtered_out() const { return filtered_out_; }

  /// Sizes the workspace for `count` candidates (once, at setup: the selection then allocates nothing).
  void prepare(std::size_t count) { margins_.assign(count, 0.0); }

  /// Marks in `out` (one entry per candidate, sized by the caller) the candidates that may run; returns how many
  /// passed the condition (0 when the fallback was taken). Allocates nothing.
  int allowed(double t, const RobotState& state, const std::vector<Grounded>& modes, const PiecewiseLinearTarget& target,
              std::vector<char>& out) {
    const int count = static_cast<int>(modes.size());
    if (!c_.enabled()) {
      std::fill(out.begin(), out.end(), 1);
      return count;
    }
    double best = -std::numeric_limits<double>::infinity();
    int ok = 0;
    for (int c = 0; c < count; ++c) {
      double m = support_margin(model_, state.phi, modes[c], c_.mass);
      if (c_.predict && m >= c_.min_margin) m = std::min(m, predicted_margin(t, state, modes[c], target));
      margins_[c] = m;
      best = std::max(best, m);
      out[c] = m >= c_.min_margin;
      ok += out[c];
    }
    filtered_out_ += count - ok;
    if (ok == 0) {
      ++fallbacks_;
      for (int c = 0; c < count; ++c) out[c] = margins_[c] >= best - c_.fallback_band;
    }
    return ok;
  }

  /// The smallest support margin of `mode` along the kinematic prediction of one hold from `state` at time t.
  double predicted_margin(double t, const RobotState& state, const Grounded& mode, const PiecewiseLinearTarget& target) {
    double worst = support_margin(model_, state.phi, mode, c_.mass);
    pred_ = state;
    Vector6<double> w_d, w_d_dot;
    for (int j = 0; j < hold_; ++j) {
      target.at(t + j * dt_, w_d, w_d_dot);
      in_ = controller_.input(pred_.head, pred_.phi, mode, w_d, w_d_dot);
      sim_.step(pred_, in_.u, mode, dt_);
      if ((j + 1) % c_.predict_every == 0 || j + 1 == hold_)
        worst = std::min(worst, support_margin(model_, pred_.phi, mode, c_.mass));
    }
    return worst;
  }

 private:
  PlanarModeld model_;
  TwoPointController controller_;
  KinematicSimulator sim_;
  SupportCondition c_;
  int hold_;
  double dt_;
  std::vector<double> margins_;  ///< per candidate, sized by prepare()
  RobotState pred_;
  ControlInput in_;
  int fallbacks_ = 0;
  long filtered_out_ = 0;
};

}  // namespace snakecpp
