#pragma once
/// \file control/mode_filter.hpp
/// Conditions on the mode candidates beyond the paper's (i), (ii') and (iii), applied at every selection: the support
/// margin of planar/support_margin.hpp ([modes] min_support_margin) and the rest clearance of
/// planar/lift_clearance.hpp ([modes] min_lift_clearance).
///
/// Tutorial
/// --------
///     snakecpp::SupportCondition c;  c.min_margin = 0.01;  c.predict = true;
///     c.min_lift_clearance = 0.5;    // of the lift height, with c.lift the lift shape the modes are commanded with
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
/// Why the rest clearance besides the margin: the margin puts every grounded tyre on the floor, but the body rests
/// where its lift shape and its weight put it, on the face of the lower hull of its tyres under the centre of mass;
/// when that face holds a lifted tyre the mode stands on a wheel the model takes as lifted, with a margin of 20 mm
/// (docs/robustness.md: the failure of seed 14 of robust_mujoco). The condition designs the lift shape each candidate
/// would be commanded with (planar/lift_shape.hpp, the one solve of the bench and of snake-controller) at the
/// measured joint angles and, with `lift_predict`, along the predicted hold, and asks its lifted tyres to stay at
/// least `min_lift_clearance` of the lift height off the floor at rest. When no candidate passes both conditions,
/// the fallback keeps those that pass the margin (or its fallback), and among them those within
/// `lift_fallback_band` of the best clearance.
///
/// The 3D model has no support condition yet: its filter lets every candidate through, and the config refuses
/// [modes] min_support_margin and min_lift_clearance for it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "snakecpp/control/model_traits.hpp"
#include "snakecpp/control/settings.hpp"
#include "snakecpp/planar/lift_clearance.hpp"
#include "snakecpp/planar/lift_shape.hpp"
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

/// The planar filter: the support margin and the rest clearance, at the measured shape and (with `predict`,
/// `lift_predict`) along the predicted hold.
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
    if (c_.lift_enabled() && !(c_.lift.lift_height > 0))
      throw std::invalid_argument("min_lift_clearance needs a lift shape with lift_height > 0");
    c_.lift.track = c_.mass.wheel_track;  // the rest clearance reads the shape's tyres where the margin has them
  }

  /// Whether [modes] min_support_margin or min_lift_clearance is set.
  bool enabled() const { return c_.enabled(); }
  /// Selections at which no candidate passed.
  int fallbacks() const { return fallbacks_; }
  /// Candidates left out, summed over the selections.
  long filtered_out() const { return filtered_out_; }

  /// Sizes the workspace for `count` candidates (once, at setup: the selection then allocates nothing).
  void prepare(std::size_t count) {
    margins_.assign(count, 0.0);
    clearances_.assign(count, 0.0);
    margin_ok_.assign(count, 1);
  }

  /// Marks in `out` (one entry per candidate, sized by the caller) the candidates that may run; returns how many
  /// passed the conditions (0 when the fallback was taken). Allocates nothing.
  int allowed(double t, const RobotState& state, const std::vector<Grounded>& modes, const PiecewiseLinearTarget& target,
              std::vector<char>& out) {
    const int count = static_cast<int>(modes.size());
    if (!c_.enabled()) {
      std::fill(out.begin(), out.end(), 1);
      return count;
    }
    constexpr double kInf = std::numeric_limits<double>::infinity();
    double best = -kInf;
    int ok = 0;
    for (int c = 0; c < count; ++c) {
      double m = c_.margin_enabled() ? support_margin(model_, state.phi, modes[c], c_.mass) : kInf;
      double q = c_.lift_enabled() ? clearance(state.phi, modes[c]) : kInf;
      const bool now = m >= min_margin() && q >= min_clearance();
      if (now && ((c_.predict && c_.margin_enabled()) || (c_.lift_predict && c_.lift_enabled()))) {
        predict(t, state, modes[c], target, m, q);
      }
      margins_[c] = m;
      clearances_[c] = q;
      best = std::max(best, m);
      out[c] = m >= min_margin() && q >= min_clearance();
      ok += out[c];
    }
    filtered_out_ += count - ok;
    if (ok == 0) {
      ++fallbacks_;
      // The margin first (a mode that tips is worse than one that drags a wheel), then the clearance among those.
      bool any_margin = false;
      for (int c = 0; c < count; ++c) {
        margin_ok_[c] = margins_[c] >= min_margin();
        any_margin = any_margin || margin_ok_[c];
      }
      if (!any_margin)
        for (int c = 0; c < count; ++c) margin_ok_[c] = margins_[c] >= best - c_.fallback_band;
      double best_q = -kInf;
      for (int c = 0; c < count; ++c)
        if (margin_ok_[c]) best_q = std::max(best_q, clearances_[c]);
      const double band = c_.lift_enabled() ? c_.lift_fallback_band * c_.lift.lift_height : kInf;
      for (int c = 0; c < count; ++c)
        out[c] = margin_ok_[c] && (clearances_[c] >= best_q - band || clearances_[c] >= min_clearance());
    }
    return ok;
  }

  /// The rest clearance [m] of `mode` at yaw angles `phi` in the lift shape it would be commanded with.
  double clearance(const VectorN<double>& phi, const Grounded& mode) {
    solve_lift_shape(model_, phi, mode, c_.lift, shape_);
    return rest_clearance(model_, phi, mode, c_.mass, shape_);
  }

  /// The smallest support margin of `mode` along the kinematic prediction of one hold from `state` at time t.
  double predicted_margin(double t, const RobotState& state, const Grounded& mode, const PiecewiseLinearTarget& target) {
    double m = support_margin(model_, state.phi, mode, c_.mass), q = std::numeric_limits<double>::infinity();
    predict(t, state, mode, target, m, q, true, false);
    return m;
  }

 private:
  /// The smallest margin [m] that passes (-infinity when the condition is off).
  double min_margin() const { return c_.margin_enabled() ? c_.min_margin : -std::numeric_limits<double>::infinity(); }
  /// The smallest clearance [m] that passes (-infinity when the condition is off).
  double min_clearance() const {
    return c_.lift_enabled() ? c_.min_lift_clearance * c_.lift.lift_height : -std::numeric_limits<double>::infinity();
  }

  /// Lowers `m` (margin) and `q` (clearance) to their smallest values along the kinematic prediction of one hold of
  /// `mode` from `state` at time t, for the conditions whose prediction is on (or as `margin`, `lift` say).
  void predict(double t, const RobotState& state, const Grounded& mode, const PiecewiseLinearTarget& target, double& m,
               double& q) {
    predict(t, state, mode, target, m, q, c_.predict && c_.margin_enabled(), c_.lift_predict && c_.lift_enabled());
  }
  void predict(double t, const RobotState& state, const Grounded& mode, const PiecewiseLinearTarget& target, double& m,
               double& q, bool margin, bool lift) {
    pred_ = state;
    Vector6<double> w_d, w_d_dot;
    for (int j = 0; j < hold_; ++j) {
      target.at(t + j * dt_, w_d, w_d_dot);
      in_ = controller_.input(pred_.head, pred_.phi, mode, w_d, w_d_dot);
      sim_.step(pred_, in_.u, mode, dt_);
      if ((j + 1) % c_.predict_every == 0 || j + 1 == hold_) {
        if (margin) m = std::min(m, support_margin(model_, pred_.phi, mode, c_.mass));
        if (lift) q = std::min(q, clearance(pred_.phi, mode));
      }
    }
  }

  PlanarModeld model_;
  TwoPointController controller_;
  KinematicSimulator sim_;
  SupportCondition c_;
  int hold_;
  double dt_;
  std::vector<double> margins_, clearances_;  ///< per candidate, sized by prepare()
  std::vector<char> margin_ok_;               ///< per candidate: passes the margin (or its fallback)
  LiftShape shape_;
  RobotState pred_;
  ControlInput in_;
  int fallbacks_ = 0;
  long filtered_out_ = 0;
};

}  // namespace snakecpp
