#pragma once
/// \file control/mode_selection.hpp
/// Mode selection by the optimisation of eqs. (18)-(19), with a prediction horizon, for either model.
///
/// J(sigma) = phi(q_hat(t_p)) + integral_{t_k}^{t_p} Gamma(q_hat, u) dtau,  phi = Gamma = V_m   (eq. 19)
///
/// With t_p = t_k (horizon 0) this is the paper's selection, the largest V_m now. With t_p > t_k each candidate is
/// simulated forward under the controller, in the kinematic model, with its mode held; the integral is a left
/// Riemann sum over control periods. The paper's authors dropped the horizon to save computation; for the planar
/// n = 9 robot one prediction over all 80 candidates fits in a control period (docs/speed.md).
///
/// Optional terms, off by default (weights 0), extend J with what the prediction sees and V_m does not, all
/// subtracted from J:
///   - joint_weight  * max(0, max_tau max_k |phi_k| - c_phi)     (the worst predicted joint excursion)
///   - stop_weight   * (fraction of predicted steps stopped by eq. (20), or `limited` by the clamped resolution;
///                      under constraint = "scale", a scaled step counts the fraction 1 - scale)
///   - centre_weight * sum_k phi_k(t_p)^2                         (joint centring at the end of the horizon)
///   - error_weight  * max_tau max(|e_h|, |e_k|)                   (the worst predicted position error [m])
///   - speed_weight  * mean_tau max(0, max_k |u_k| - speed_free)    (predicted joint speed [rad/s])
///   - vm_weight     * (fraction of predicted steps with V_m < vm_floor)
///   - switch_weight * (wheels whose state differs from the current mode's) / wheels
/// Why the last three, from the MuJoCo bench (docs/robustness.md measures each): a tyre slips more the faster the
/// joints turn (0.2 mm/s of side slip below 0.5 rad/s, 10 mm/s above 2 rad/s); a mode with V_m near 0 is near
/// singular configuration I, where eq. (9) needs large joint speeds for small task velocities and the physics
/// follows the model least; and every wheel lifted or lowered at a switch rocks the body on its tyres.
/// With the clamped resolution (two_point_controller.hpp) the prediction sees where the joint limits would cost
/// tracking accuracy, and error_weight steers away from those modes (docs/joint_limits.md).
///
/// Tutorial
/// --------
///     snakecpp::PredictiveModeSelector<snakecpp::PlanarModeld> sel(model, wheel, gains, {40, 0.05, 1});
///     double J = sel.objective(t, state, candidate, target);
///     auto [index, J_best] = sel.select(t, state, candidates, target);
///
/// Cost: one predicted step is one controller step plus one RK4 step of the simulator.
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "snakecpp/control/best_candidate.hpp"
#include "snakecpp/control/model_traits.hpp"
#include "snakecpp/control/reference_time.hpp"

namespace snakecpp {

template <class Model>
class PredictiveModeSelector {
 public:
  using Traits = ModelTraits<Model>;
  using State = typename Traits::State;
  using Target = typename Traits::Target;

  /// A selector that predicts with its own controller (same gains) and simulator.
  /// \throws std::invalid_argument on a horizon outside 0..kMaxPredictionSteps or dt <= 0.
  PredictiveModeSelector(const Model& model, int wheel, const typename Traits::Gains& gains,
                         const PredictionSettings& settings)
      : controller_(Traits::make_controller(model, wheel, gains)),
        sim_(model, settings.substeps),
        settings_(settings),
        wheels_(Traits::wheel_count(model)) {
    if (settings.steps < 0 || settings.steps > kMaxPredictionSteps)
      throw std::invalid_argument("horizon steps = " + std::to_string(settings.steps) +
                                  " is out of range: need 0 <= steps <= " + std::to_string(kMaxPredictionSteps));
    if (!(settings.dt > 0)) throw std::invalid_argument("dt must be > 0");
  }

  /// The settings.
  const PredictionSettings& settings() const { return settings_; }
  /// The controller the prediction runs.
  typename Traits::Controller& controller() { return controller_; }

  /// J of eq. (19) for one candidate, predicted from `state` with the target at time t. Under
  /// `constraint = "scale"` t is the reference time, `lag` how far it runs behind, and the prediction advances the
  /// reference as the loop does (control/reference_time.hpp).
  /// `current`, when given, is the mode the robot is in; a switch away from it costs switch_weight per wheel changed.
  double objective(double t, const State& state, const Grounded& mode, const Target& target, double lag = 0,
                   const Grounded* current = nullptr) {
    const auto& q0 = Traits::joints(state);
    const double switching = current ? settings_.switch_weight * static_cast<double>((*current ^ mode).count()) /
                                           static_cast<double>(wheels_)
                                     : 0.0;
    if (settings_.steps == 0) return controller_.mode_cost(state.head, q0, mode) - switching;
    const double c_phi = controller_.gains().c_phi;
    double integral = 0, worst_phi = 0, worst_e = 0;
    double stops = 0;  // stopped (or limited) steps count 1, a scaled step the fraction of the reference it lost
    double speed_excess = 0;  // sum over steps of max(0, max_k |u_k| - speed_free) [rad/s]
    int low_vm = 0;           // steps with V_m < vm_floor
    hold(t, state, mode, target, lag, settings_.steps, pred_, [&](const typename Traits::Input& in, const State& after) {
      integral += in.V_m * settings_.dt;
      stops += in.stopped || in.status == InputStatus::limited ? 1.0 : 1.0 - std::min(1.0, in.scale);
      worst_e = std::max({worst_e, Traits::head_position_error(in.error), Traits::point_position_error(in.error)});
      speed_excess += std::max(0.0, in.u.cwiseAbs().maxCoeff() - settings_.speed_free);
      low_vm += in.V_m < settings_.vm_floor ? 1 : 0;
      worst_phi = std::max(worst_phi, Traits::joints(after).cwiseAbs().maxCoeff());
    });
    double J = controller_.mode_cost(pred_.head, Traits::joints(pred_), mode) + integral;
    J -= settings_.joint_weight * std::max(0.0, worst_phi - c_phi);
    J -= settings_.stop_weight * stops / settings_.steps;
    J -= settings_.centre_weight * Traits::joints(pred_).squaredNorm();
    J -= settings_.error_weight * worst_e;
    J -= settings_.speed_weight * speed_excess / settings_.steps;
    J -= settings_.vm_weight * static_cast<double>(low_vm) / settings_.steps;
    return J - switching;
  }

  /// The state the loop will measure `steps` periods on if it holds `mode` from `state` (the target at time t,
  /// `lag` as in objective) and the kinematic model holds: what a selection that applies `steps` periods after its
  /// state was measured should be computed from (control/selection_job.hpp). `t_ref` and `lag` are advanced to that
  /// step as the loop would advance them. The result lives in the selector until its next call.
  const State& forecast(double t, const State& state, const Grounded& mode, const Target& target, double& lag,
                        int steps, double& t_ref) {
    const double dt = settings_.dt;
    const double lag_end = hold(t, state, mode, target, lag, steps, ahead_, [](const auto&, const auto&) {});
    const bool scale = controller_.gains().constraint == InputConstraint::scale;
    t_ref = scale ? t + lag + steps * dt - lag_end : t + steps * dt;
    lag = scale ? lag_end : 0.0;
    return ahead_;
  }

  /// Whether eq. (20) binds for `mode` at `state` now (with the target at time t): the input is stopped, or, under
  /// constraint = "scale", scaled down to u_lim.
  bool binds_now(double t, const State& state, const Grounded& mode, const Target& target) {
    typename Traits::W w_d, w_d_dot;
    target.at(t, w_d, w_d_dot);
    const auto& in = controller_.input(state.head, Traits::joints(state), mode, w_d, w_d_dot);
    return in.stopped || in.status == InputStatus::scaled;
  }

  /// The candidate of largest J: (index, J). \throws std::invalid_argument on an empty candidate set.
  std::pair<int, double> select(double t, const State& state, const std::vector<Grounded>& modes,
                                const Target& target) {
    return best_candidate(modes, [&](const Grounded& g) { return objective(t, state, g, target); });
  }

  /// The candidate of largest J among those for which eq. (20) does not bind now (binds_now): (index, J), or
  /// (-1, -inf) when it binds for every candidate. The loop does the same over its allowed candidates on a stop
  /// (`[control] reselect_on_stop`), so the robot leaves a stop at once instead of at the next t_sigma, before the
  /// target has run away and the error has grown the input past u_lim for every mode (the latch of eq. 20).
  std::pair<int, double> select_unstopped(double t, const State& state, const std::vector<Grounded>& modes,
                                          const Target& target) {
    const auto best = best_candidate(modes, [&](const Grounded& g) {
      if (binds_now(t, state, g, target)) return -std::numeric_limits<double>::infinity();
      return objective(t, state, g, target);
    });
    if (!(best.second > -std::numeric_limits<double>::infinity())) return {-1, best.second};
    return best;
  }

 private:
  /// Holds `mode` for `steps` periods from `state` into `pred` under the controller, advancing the reference time
  /// as the loop does (control/reference_time.hpp); `each(input, state after)` sees every predicted step. Returns
  /// the lag at the end (0 under constraint = "stop").
  template <typename Each>
  double hold(double t, const State& state, const Grounded& mode, const Target& target, double lag, int steps,
              State& pred, Each&& each) {
    const auto& gains = controller_.gains();
    const bool scale = gains.constraint == InputConstraint::scale;
    ReferenceTime ref{lag};
    pred = state;
    typename Traits::W w_d, w_d_dot;
    for (int j = 0; j < steps; ++j) {
      const double rate = scale ? ref.rate(gains) : 1.0;
      // t_ref at predicted step j is (t + lag + j dt) - lag_j: the time of step j minus its own lag.
      target.at(scale ? ref.t_ref(t + lag + j * settings_.dt) : t + j * settings_.dt, w_d, w_d_dot);
      if (scale) w_d_dot *= rate;
      in_ = controller_.input(pred.head, Traits::joints(pred), mode, w_d, w_d_dot);
      if (scale) ref.advance(rate * in_.scale, settings_.dt);
      sim_.step(pred, in_.u, mode, settings_.dt);
      each(in_, pred);
    }
    return scale ? ref.lag : 0.0;
  }

  typename Traits::Controller controller_;
  typename Traits::Simulator sim_;
  PredictionSettings settings_;
  int wheels_;  ///< the robot's wheel count (the switch term's denominator)
  State pred_;
  State ahead_;  ///< forecast()'s state
  typename Traits::Input in_;
};

}  // namespace snakecpp
