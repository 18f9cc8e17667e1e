#pragma once
/// \file control_loop.hpp
/// The control loop every engine shares: mode selection every t_sigma, the controller every dt, the log record.
///
/// Tutorial
/// --------
///     auto cfg = snakecpp::config::load_file("examples/tracking.toml");
///     snakecpp::ControlLoop loop(cfg);
///     snakecpp::RobotState s = loop.initial_state();
///     snakecpp::KinematicSimulator sim(loop.model(), cfg.sim.substeps);
///     for (int k = 0; k < cfg.steps(); ++k) {
///       const auto& rec = loop.step(s.head, s.phi);          // measured head pose and joint angles
///       sim.step(s, rec.u, rec.grounded, cfg.control.dt);    // or: send rec.u to the servos
///     }
///
/// The engine (the kinematic simulator, the servo bus of `snake-controller`, MuJoCo) measures the state, calls
/// `step`, and applies `u` and the grounded / lifted allocation of the record. Time is the step count times dt, so
/// a real-time loop and a simulation make the same decisions from the same measurements.
#include <string>
#include <vector>

#include "snakecpp/angles.hpp"
#include "snakecpp/config/config.hpp"
#include "snakecpp/controller.hpp"
#include "snakecpp/mode_selection.hpp"
#include "snakecpp/modes.hpp"

namespace snakecpp {

/// Everything the loop decided at one control step: one row of log.csv.
struct StepRecord {
  int step = 0;                  ///< step index k
  double t = 0;                  ///< time k dt [s]
  Vector6<double> w;             ///< regulated variables (x_h, y_h, theta_h, x_k, y_k, theta_k), angles wrapped
  Vector6<double> w_d;           ///< target, angles wrapped
  Vector6<double> error;         ///< w_d - w, angles wrapped
  VectorN<double> phi;           ///< measured yaw angles
  VectorN<double> u;             ///< joint input sent (zero when stopped)
  int mode = 0;                  ///< index of the mode in the candidate list
  Grounded grounded;             ///< the mode's grounded wheels
  double V_m = 0;                ///< mode cost (17) of the current mode now
  double J = 0;                  ///< objective (19) of the mode when it was selected
  double V_u = 0;                ///< subtask cost (12)
  bool stopped = false;          ///< the input was zeroed
  InputStatus status = InputStatus::ok;  ///< why
  bool selected = false;         ///< a mode selection ran at this step
  double slip = 0;               ///< largest grounded-wheel side slip over the step [m/s], filled by the engine
};

/// Controller gains from the [control] section.
inline ControllerGains gains_from(const config::Control& c, double joint_limit = kPi<double> / 2) {
  ControllerGains g;
  for (int i = 0; i < 6; ++i) g.Kp(i) = c.Kp[i];
  g.kv = c.kv;
  g.ku << c.ku[0], c.ku[1], c.ku[2];
  g.km << c.km[0], c.km[1];
  g.c_phi = c.c_phi;
  g.u_lim = c.u_lim;
  g.redundancy = c.redundancy == "clamped" ? Redundancy::clamped : Redundancy::gradient;
  g.scale_redundant = c.scale_redundant;
  g.joint_limit = joint_limit;
  g.limit_margin = c.limit_margin;
  g.limit_gain = c.limit_gain;
  return g;
}

/// The target of the [target] section, starting at the regulated variables w0 of the initial state.
inline PiecewiseLinearTarget target_from(const config::Target& t, const Vector6<double>& w0) {
  std::vector<double> times;
  std::vector<Vector6<double>> points;
  if (t.type == "linear") {
    times.push_back(t.t_end);
    points.push_back(Eigen::Map<const Vector6<double>>(t.w_e.data()));
  } else {
    times = t.times;
    for (const auto& p : t.points) points.push_back(Eigen::Map<const Vector6<double>>(p.data()));
  }
  if (t.relative)
    for (auto& p : points) p += w0;
  return PiecewiseLinearTarget(w0, times, points);
}

class ControlLoop {
 public:
  /// A loop configured from `cfg` (model, candidates, controller, selector, target).
  explicit ControlLoop(const config::Config& cfg)
      : cfg_(cfg),
        model_(cfg.robot.n, cfg.robot.link_length),
        modes_(candidate_modes(cfg.robot.n, cfg.wheel(), ModeRules{cfg.modes.n_g, cfg.modes.n_l, cfg.modes.n_c, cfg.modes.head_link_in_run})),
        controller_(model_, cfg.wheel(), gains_from(cfg.control, cfg.robot.joint_limit)),
        selector_(model_, cfg.wheel(), gains_from(cfg.control, cfg.robot.joint_limit),
                  PredictionSettings{static_cast<int>(std::lround(cfg.control.horizon / cfg.control.dt)),
                                     cfg.control.dt, 1, cfg.control.predict_joint_weight,
                                     cfg.control.predict_stop_weight, cfg.control.predict_centre_weight,
                                     cfg.control.predict_error_weight}),
        target_(target_from(cfg.target, wrapped_w(controller_.regulated(initial_state().head, initial_state().phi)))),
        steps_per_mode_(std::max(1, static_cast<int>(std::lround(cfg.control.t_sigma / cfg.control.dt)))) {
    if (modes_.empty()) throw std::invalid_argument("modes: no candidate satisfies (i), (ii') and (iii)");
  }

  /// The configuration.
  const config::Config& config() const { return cfg_; }
  /// The model.
  const PlanarModeld& model() const { return model_; }
  /// The mode candidates.
  const std::vector<Grounded>& modes() const { return modes_; }
  /// The controller.
  TwoPointController& controller() { return controller_; }
  /// The target.
  const PiecewiseLinearTarget& target() const { return target_; }
  /// The last record.
  const StepRecord& record() const { return rec_; }
  /// Control steps between mode selections, round(t_sigma / dt).
  int steps_per_mode() const { return steps_per_mode_; }

  /// The initial state of [initial].
  RobotState initial_state() const {
    RobotState s;
    s.head = Eigen::Map<const Vector3<double>>(cfg_.initial.head.data());
    s.phi = Eigen::Map<const Eigen::VectorXd>(cfg_.initial.phi.data(), cfg_.robot.n);
    return s;
  }

  /// Restarts at step 0 (the next step selects a mode).
  void reset() { k_ = 0; }

  /// One control step from the measured head pose and yaw angles. Selects a mode when k is a multiple of
  /// round(t_sigma / dt), then evaluates eq. (9) with the input constraint; with `[control] reselect_on_stop`, a
  /// step that eq. (20) stops selects again at once among the modes it does not stop (the regular selection
  /// times stay on the t_sigma grid).
  const StepRecord& step(const Vector3<double>& head, const VectorN<double>& phi) {
    rec_.step = k_;
    rec_.t = k_ * cfg_.control.dt;
    rec_.selected = false;
    if (k_ % steps_per_mode_ == 0) {
      RobotState s{head, phi};
      const auto [index, J] = selector_.select(rec_.t, s, modes_, target_);
      mode_ = index;
      J_ = J;
      rec_.selected = true;
    }
    Vector6<double> w_d, w_d_dot;
    target_.at(rec_.t, w_d, w_d_dot);
    ControlInput in = controller_.input(head, phi, modes_[mode_], w_d, w_d_dot);
    if (in.stopped && cfg_.control.reselect_on_stop) {
      // Leave a stop at once (eq. 20 would otherwise hold u = 0 while the target runs away, and the growing error
      // keeps |u| past u_lim in every mode: the latch). Only modes whose input is within u_lim now compete.
      const auto [index, J] = selector_.select_unstopped(rec_.t, RobotState{head, phi}, modes_, target_);
      if (index >= 0) {
        mode_ = index;
        J_ = J;
        rec_.selected = true;
        in = controller_.input(head, phi, modes_[mode_], w_d, w_d_dot);
      }
    }
    rec_.w = wrapped_w(controller_.regulated(head, phi));
    rec_.w_d = wrapped_w(w_d);
    rec_.error = in.error;
    rec_.phi = phi;
    rec_.u = in.u;
    rec_.mode = mode_;
    rec_.grounded = modes_[mode_];
    rec_.V_m = in.V_m;
    rec_.J = J_;
    rec_.V_u = in.V_u;
    rec_.stopped = in.stopped;
    rec_.status = in.status;
    rec_.slip = 0;
    ++k_;
    return rec_;
  }

 private:
  config::Config cfg_;
  PlanarModeld model_;
  std::vector<Grounded> modes_;
  TwoPointController controller_;
  PredictiveModeSelector selector_;
  PiecewiseLinearTarget target_;
  int steps_per_mode_;
  int k_ = 0;
  int mode_ = 0;
  double J_ = 0;
  StepRecord rec_;
};

}  // namespace snakecpp
