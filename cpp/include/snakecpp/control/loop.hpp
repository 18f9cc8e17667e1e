#pragma once
/// \file control/loop.hpp
/// The control loop of every engine and both models: mode selection every t_sigma (eqs. 17-19, predictive or the
/// paper's), the candidate conditions (mode_filter.hpp), the controller of eq. (9) with the input constraint (20),
/// the rule on a stop, and one record per step.
///
/// Tutorial
/// --------
///     auto cfg = snakecpp::config::load_file("examples/tracking.toml");
///     snakecpp::ControlLoop<snakecpp::PlanarModeld> loop(snakecpp::planar_loop_spec(cfg));   // control/setup.hpp
///     auto s = loop.initial_state();
///     snakecpp::KinematicSimulator sim(loop.model(), 4);
///     for (int k = 0; k < cfg.steps(); ++k) {
///       const auto& rec = loop.step(s.head, s.phi);          // measured head pose and joint angles
///       sim.step(s, rec.u, rec.grounded, rec.dt);            // or: send rec.u to the servos
///     }
///
/// The engine (control/engine.hpp: the kinematic simulator, MuJoCo, the servo bus of `snake-controller`) measures
/// the state, calls `step`, and applies u and the grounded / lifted allocation of the record. Time is the step count
/// times dt, so a real-time loop and a simulation make the same decisions from the same measurements.
///
/// One step k (t = k dt):
///   1. at k mod round(t_sigma / dt) = 0: the candidates that pass the mode filter compete; the one of largest J
///      (eq. 19; with no horizon, V_m of eq. 17) is selected;
///   2. w_d, w_d_dot from the target at the reference time t_ref; u of eq. (9) with the input constraint (20);
///   3. `[control] reselect_on_stop`: when this step is stopped (or scaled, under constraint = "scale"), the
///      allowed candidates whose input is neither compete at once, and the best one runs this step (the t_sigma
///      grid stays). Without it, the paper's rule: u = 0 until the next selection.
/// The reference time is t under `[control] constraint = "stop"` (the paper's eq. 20: u = 0 past u_lim). Under
/// `constraint = "scale"` eq. (20) scales u to u_lim and t_ref advances by the same fraction of dt, catching up its
/// lag when the input has room (control/reference_time.hpp says why); the record carries t_ref.
/// When the engine also measures the second control point (a mocap marker on the tail), the controller's error is
/// taken against that measurement instead of the forward kinematics of the measured joints: the target is shifted
/// by (forward kinematics - measured) before eq. (9), so the error is w_d - w_measured.
///
/// After construction `step` allocates nothing.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "snakecpp/control/mode_filter.hpp"
#include "snakecpp/control/mode_selection.hpp"
#include "snakecpp/control/model_traits.hpp"
#include "snakecpp/control/reference_time.hpp"

namespace snakecpp {

/// Everything the loop decided at one control step: one row of log.csv.
template <int Dim>
struct StepRecordT {
  using W = Eigen::Matrix<double, Dim, 1>;
  int step = 0;                  ///< step index k
  double t = 0;                  ///< time k dt [s]
  double t_ref = 0;              ///< the time the target was read at: t, or behind it under constraint = "scale" [s]
  double dt = 0;                 ///< the control period [s]
  W w = W::Zero();               ///< measured regulated variables (head, second point), angles wrapped
  W w_d = W::Zero();             ///< target, angles wrapped
  W error = W::Zero();           ///< w_d - w, angles wrapped
  VectorN<double> phi;           ///< measured joint angles (planar phi, 3D phi_bar) [rad]
  VectorN<double> u;             ///< joint input sent (zero when stopped) [rad/s]
  int mode = 0;                  ///< index of the mode in the candidate list
  Grounded grounded;             ///< the mode's grounded wheels
  double V_m = 0;                ///< mode cost (17) of the current mode now
  double J = 0;                  ///< objective (19) of the mode when it was selected
  double V_u = 0;                ///< subtask cost (12)
  bool stopped = false;          ///< the input was zeroed
  InputStatus status = InputStatus::ok;  ///< why
  bool selected = false;         ///< a mode selection ran at this step
  double slip = 0;               ///< largest grounded-wheel side slip over the step [m/s], filled by the engine
  int candidates_ok = 0;         ///< candidates that passed the mode filter at the last selection
  int wheels = 0;                ///< the robot's wheel count (the size of the grounded mask)
};

/// The planar record (six regulated variables).
using StepRecord = StepRecordT<6>;

/// What a loop is made of (control/setup.hpp builds one from a config).
template <class Model>
struct LoopSpec {
  using Traits = ModelTraits<Model>;
  Model model;                           ///< the kinematic model
  int wheel = 0;                         ///< wheel of the second control point (3D: the tail wheel, n - 1)
  typename Traits::Gains gains;          ///< the controller's constants
  std::vector<Grounded> modes;           ///< the candidates of (i), (ii'), (iii)
  typename Traits::Target target;        ///< w_d(t)
  typename Traits::State initial;        ///< the state the target starts from
  LoopSettings settings;                 ///< timing and the stop rule
  PredictionSettings prediction;         ///< eq. (19)'s horizon and terms
  SupportCondition support;              ///< the mode filter
};

template <class Model>
class ControlLoop {
 public:
  using Traits = ModelTraits<Model>;
  using Head = typename Traits::Head;
  using Joints = typename Traits::Joints;
  using Point = typename Traits::Point;
  using W = typename Traits::W;
  using State = typename Traits::State;
  using Record = StepRecordT<Traits::kW>;

  /// A loop from its parts. \throws std::invalid_argument on an empty candidate set or bad timing.
  explicit ControlLoop(LoopSpec<Model> spec)
      : spec_(std::move(spec)),
        controller_(Traits::make_controller(spec_.model, spec_.wheel, spec_.gains)),
        selector_(spec_.model, spec_.wheel, spec_.gains, spec_.prediction),
        filter_(spec_.model, spec_.wheel, spec_.gains, spec_.support, steps_per_mode_of(spec_.settings),
                spec_.settings.dt),
        steps_per_mode_(steps_per_mode_of(spec_.settings)),
        allowed_(spec_.modes.size(), 1) {
    if (spec_.modes.empty()) throw std::invalid_argument("modes: no candidate satisfies (i), (ii') and (iii)");
    if (!(spec_.settings.dt > 0) || !(spec_.settings.dt <= 1))
      throw std::invalid_argument("dt must be in (0, 1]");
    if (!(spec_.settings.t_sigma >= spec_.settings.dt)) throw std::invalid_argument("t_sigma must be >= dt");
    if (!(spec_.gains.catch_up * spec_.settings.dt <= 1))
      throw std::invalid_argument("catch_up * dt must be <= 1 (the reference would overtake the time)");
    if (Traits::joints(spec_.initial).size() != Traits::joint_count(spec_.model))
      throw std::invalid_argument("the initial state has " + std::to_string(Traits::joints(spec_.initial).size()) +
                                  " joint angles, the model " + std::to_string(Traits::joint_count(spec_.model)));
    filter_.prepare(spec_.modes.size());
    rec_.dt = spec_.settings.dt;
    rec_.wheels = Traits::wheel_count(spec_.model);
    rec_.phi.setZero(Traits::joint_count(spec_.model));
    rec_.u.setZero(Traits::joint_count(spec_.model));
    rec_.candidates_ok = static_cast<int>(spec_.modes.size());
  }

  /// The model.
  const Model& model() const { return spec_.model; }
  /// The wheel of the second control point.
  int wheel() const { return spec_.wheel; }
  /// The mode candidates.
  const std::vector<Grounded>& modes() const { return spec_.modes; }
  /// The controller.
  typename Traits::Controller& controller() { return controller_; }
  /// The target.
  const typename Traits::Target& target() const { return spec_.target; }
  /// The state the target starts from.
  const State& initial_state() const { return spec_.initial; }
  /// Timing and stop rule.
  const LoopSettings& settings() const { return spec_.settings; }
  /// The parts the loop was made of.
  const LoopSpec<Model>& spec() const { return spec_; }
  /// The mode filter (its counters).
  const ModeFilter<Model>& filter() const { return filter_; }
  /// The last record.
  const Record& record() const { return rec_; }
  /// Control steps between mode selections, round(t_sigma / dt).
  int steps_per_mode() const { return steps_per_mode_; }

  /// The engine's slip of the last step, into its record (the loop cannot know it).
  void set_slip(double slip) { rec_.slip = slip; }

  /// Restarts at step 0 (the next step selects a mode).
  void reset() {
    k_ = 0;
    ref_ = ReferenceTime{};
  }

  /// Whether eq. (20) scales (and the reference time runs behind t) rather than stops.
  bool scales_reference() const { return spec_.gains.constraint == InputConstraint::scale; }

  /// One control step from the measured head pose and joint angles (see the file comment).
  const Record& step(const Head& head, const Joints& q) { return step_impl(head, q, nullptr); }

  /// One control step with the second control point measured too (the error is taken against it).
  const Record& step(const Head& head, const Joints& q, const Point& measured_point) {
    return step_impl(head, q, &measured_point);
  }

 private:
  static int steps_per_mode_of(const LoopSettings& s) {
    return std::max(1, static_cast<int>(std::lround(s.t_sigma / s.dt)));
  }

  /// Eq. (18) over the allowed candidates, as best_candidate() over all: (index, score) of the largest score, ties to
  /// the first, a NaN never wins; (-1, -inf) when no allowed candidate scores above -inf.
  template <typename Score>
  std::pair<int, double> best_allowed(Score&& score) {
    int best = -1;
    double best_score = -std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < spec_.modes.size(); ++c) {
      if (!allowed_[c]) continue;
      const double v = score(spec_.modes[c]);
      if (v > best_score) {
        best_score = v;
        best = static_cast<int>(c);
      }
    }
    return {best, best_score};
  }

  const Record& step_impl(const Head& head, const Joints& q, const Point* measured_point) {
    const double t = k_ * spec_.settings.dt;
    const bool scale = scales_reference();
    const double t_ref = scale ? ref_.t_ref(t) : t;
    const double lag = scale ? ref_.lag : 0.0;
    rec_.step = k_;
    rec_.t = t;
    rec_.t_ref = t_ref;
    rec_.selected = false;
    const State s = Traits::state(head, q);
    if (k_ % steps_per_mode_ == 0) {
      rec_.candidates_ok = filter_.allowed(t_ref, s, spec_.modes, spec_.target, allowed_);
      // The switch term compares each candidate with the mode the robot is in (none before the first). The
      // candidates never change after construction, so a pointer into them stays valid while mode_ moves on.
      const Grounded* in_mode = k_ > 0 ? &spec_.modes[mode_] : nullptr;
      const auto [index, J] = best_allowed(
          [&](const Grounded& g) { return selector_.objective(t_ref, s, g, spec_.target, lag, in_mode); });
      mode_ = index < 0 ? first_allowed() : index;
      J_ = J;
      rec_.selected = true;
    }
    W w_d, w_d_dot;
    spec_.target.at(t_ref, w_d, w_d_dot);
    const double rate = scale ? ref_.rate(spec_.gains) : 1.0;
    if (scale) w_d_dot *= rate;
    const W w_fk = controller_.regulated(head, q);
    W w = w_fk, w_d_used = w_d;
    if (measured_point) {
      w = Traits::with_point(w_fk, *measured_point);
      w_d_used = w_d + Traits::wrapped(W(w_fk - w));
    }
    in_ = controller_.input(head, q, spec_.modes[mode_], w_d_used, w_d_dot);
    if ((in_.stopped || in_.status == InputStatus::scaled) && spec_.settings.reselect_on_stop) {
      // Leave a stop at once: eq. (20) would otherwise hold u = 0 while the target runs away, and the growing error
      // keeps |u| past u_lim in every mode (the latch). Under "scale", leave a scaled mode too: a mode that needs
      // more than u_lim is usually near singular configuration II, and creeping on in it at a fraction of the
      // reference's rate loses more time than another mode that the input can follow. Only allowed modes whose
      // input is neither stopped nor scaled compete; if there is none, the input stays as it is.
      const Grounded* in_mode = &spec_.modes[mode_];
      const auto [index, J] = best_allowed([&](const Grounded& g) {
        if (selector_.binds_now(t_ref, s, g, spec_.target)) return -std::numeric_limits<double>::infinity();
        return selector_.objective(t_ref, s, g, spec_.target, lag, in_mode);
      });
      if (index >= 0) {
        mode_ = index;
        J_ = J;
        rec_.selected = true;
        in_ = controller_.input(head, q, spec_.modes[mode_], w_d_used, w_d_dot);
      }
    }
    if (scale) ref_.advance(rate * in_.scale, spec_.settings.dt);
    rec_.w = Traits::wrapped(w);
    rec_.w_d = Traits::wrapped(w_d);
    rec_.error = in_.error;
    rec_.phi = q;
    rec_.u = in_.u;
    rec_.mode = mode_;
    rec_.grounded = spec_.modes[mode_];
    rec_.V_m = in_.V_m;
    rec_.J = J_;
    rec_.V_u = in_.V_u;
    rec_.stopped = in_.stopped;
    rec_.status = in_.status;
    rec_.slip = 0;
    ++k_;
    return rec_;
  }

  int first_allowed() const {
    for (std::size_t c = 0; c < allowed_.size(); ++c)
      if (allowed_[c]) return static_cast<int>(c);
    return 0;
  }

  LoopSpec<Model> spec_;
  typename Traits::Controller controller_;
  PredictiveModeSelector<Model> selector_;
  ModeFilter<Model> filter_;
  int steps_per_mode_;
  std::vector<char> allowed_;
  typename Traits::Input in_;
  int k_ = 0;
  ReferenceTime ref_;  ///< constraint = "scale": the reference time
  int mode_ = 0;
  double J_ = 0;
  Record rec_;
};

}  // namespace snakecpp
