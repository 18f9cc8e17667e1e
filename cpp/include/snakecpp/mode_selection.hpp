#pragma once
/// \file mode_selection.hpp
/// Mode selection by the optimisation of eqs. (18)-(19), with a prediction horizon.
///
/// J(sigma) = phi(q_hat(t_p)) + integral_{t_k}^{t_p} Gamma(q_hat, u) dtau,  phi = Gamma = V_m   (eq. 19)
///
/// With t_p = t_k (horizon 0) this is the paper's selection, the largest V_m now (TwoPointController::select_mode).
/// With t_p > t_k each candidate is simulated forward under the controller, in the kinematic model, with its mode
/// held; the integral is a left Riemann sum over control periods. The paper's authors dropped the horizon to save
/// computation; here one prediction over all candidates fits in a control period (see bench/).
///
/// Two optional terms, off by default (weights 0), extend J with what the prediction sees and V_m does not:
///   - joint_weight * max(0, max_tau max_k |phi_k| - c_phi)   (the worst predicted joint excursion)
///   - stop_weight  * (fraction of predicted steps stopped by eq. (20), or `limited` by the clamped resolution)
///   - centre_weight * sum_k phi_k(t_p)^2                      (joint centring at the end of the horizon)
///   - error_weight * max_tau max(|e_h|, |e_k|)                 (the worst predicted position error [m])
/// all subtracted from J. With the clamped resolution (controller.hpp) the prediction sees where the joint
/// limits would cost tracking accuracy, and error_weight steers away from those modes (docs/joint_limits.md).
///
/// Cost: one predicted step is one controller step plus one RK4 step of the simulator; both are O(n^2) with
/// no SVD on the fast path (controller.hpp), so 80 candidates x 40 steps for n = 9 stay within a 50 ms period.
///
///     PredictiveModeSelector sel(model, wheel, gains, {40, 0.05, 1, 0.0, 0.0});
///     auto [index, J] = sel.select(t, state, candidates, target);
#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

#include "snakecpp/controller.hpp"
#include "snakecpp/kinematic_simulator.hpp"
#include "snakecpp/modes.hpp"
#include "snakecpp/target.hpp"

namespace snakecpp {

/// Settings of the predictive selection.
struct PredictionSettings {
  int steps = 0;              ///< horizon in control periods (t_p - t_k = steps * dt); 0 = the paper's t_p = t_k
  double dt = 0.05;           ///< control period [s]
  int substeps = 1;           ///< RK4 substeps per period inside the prediction
  double joint_weight = 0.0;  ///< weight of the worst predicted joint excursion beyond c_phi
  double stop_weight = 0.0;   ///< weight of the fraction of predicted stopped (or, clamped, limited) steps
  double centre_weight = 0.0; ///< weight of sum_k phi_k^2 at the end of the horizon (joint centring)
  double error_weight = 0.0;  ///< weight of the largest predicted position error [m] over the horizon
};

class PredictiveModeSelector {
 public:
  /// A selector that predicts with its own controller (same gains) and simulator.
  PredictiveModeSelector(const PlanarModeld& model, int wheel, const ControllerGains& gains,
                         const PredictionSettings& settings)
      : controller_(model, wheel, gains), sim_(model, settings.substeps), settings_(settings) {
    if (settings.steps < 0) throw std::invalid_argument("horizon steps must be >= 0");
    if (!(settings.dt > 0)) throw std::invalid_argument("dt must be > 0");
  }

  /// The settings.
  const PredictionSettings& settings() const { return settings_; }

  /// J of eq. (19) for one candidate, predicted from `state` at time t.
  double objective(double t, const RobotState& state, const Grounded& mode, const PiecewiseLinearTarget& target) {
    if (settings_.steps == 0) return controller_.mode_cost(state.head, state.phi, mode);
    const double c_phi = controller_.gains().c_phi;
    pred_ = state;
    double integral = 0, worst_phi = 0, worst_e = 0;
    int stops = 0;
    Vector6<double> w_d, w_d_dot;
    for (int j = 0; j < settings_.steps; ++j) {
      target.at(t + j * settings_.dt, w_d, w_d_dot);
      const ControlInput in = controller_.input(pred_.head, pred_.phi, mode, w_d, w_d_dot);
      integral += in.V_m * settings_.dt;
      stops += in.stopped || in.status == InputStatus::limited;
      worst_e = std::max({worst_e, in.error.head<2>().norm(), in.error.segment<2>(3).norm()});
      sim_.step(pred_, in.u, mode, settings_.dt);
      worst_phi = std::max(worst_phi, pred_.phi.cwiseAbs().maxCoeff());
    }
    double J = controller_.mode_cost(pred_.head, pred_.phi, mode) + integral;
    J -= settings_.joint_weight * std::max(0.0, worst_phi - c_phi);
    J -= settings_.stop_weight * static_cast<double>(stops) / settings_.steps;
    J -= settings_.centre_weight * pred_.phi.squaredNorm();
    J -= settings_.error_weight * worst_e;
    return J;
  }

  /// The candidate of largest J: (index, J). \throws std::invalid_argument on an empty candidate set.
  std::pair<int, double> select(double t, const RobotState& state, const std::vector<Grounded>& modes,
                                const PiecewiseLinearTarget& target) {
    return best_candidate(modes, [&](const Grounded& g) { return objective(t, state, g, target); });
  }

  /// The candidate of largest J among those whose input at `state` is not stopped by eq. (20) now: (index, J),
  /// or (-1, -inf) when every candidate stops. ControlLoop calls it on a stop (`[control] reselect_on_stop`), so
  /// the robot leaves a stop at once instead of at the next t_sigma, before the target has run away and the
  /// error has grown the input past u_lim for every mode (the latch of eq. 20).
  /// \throws std::invalid_argument on an empty candidate set.
  std::pair<int, double> select_unstopped(double t, const RobotState& state, const std::vector<Grounded>& modes,
                                          const PiecewiseLinearTarget& target) {
    Vector6<double> w_d, w_d_dot;
    target.at(t, w_d, w_d_dot);
    const auto best = best_candidate(modes, [&](const Grounded& g) {
      if (controller_.input(state.head, state.phi, g, w_d, w_d_dot).stopped)
        return -std::numeric_limits<double>::infinity();
      return objective(t, state, g, target);
    });
    if (!(best.second > -std::numeric_limits<double>::infinity())) return {-1, best.second};
    return best;
  }

 private:
  TwoPointController controller_;
  KinematicSimulator sim_;
  PredictionSettings settings_;
  RobotState pred_;
};

}  // namespace snakecpp
