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
/// Where the selections of steps 1 and 3 run (`[control] selection`, control/selection_job.hpp computes them):
///   - "in_cycle" (the default, and `snakecpp simulate`'s): in the step, on the state at t_k, applied at once;
///   - "thread" (`snake-controller`'s default): in a thread of their own (control/selection_thread.hpp), so that a
///     real-time cycle never waits for one. The selection of step 1 runs on the state at t_k, forecast to
///     t_k + t_sigma under the mode in force (control/selection_job.hpp), and applies at t_k + t_sigma. The first
///     mode, from the state at t = 0, applies at once (in the step, or in select_first() before a real-time clock
///     starts), and the state at t = 0 also gives the selection that applies at t_sigma. A selection on a stop
///     applies as soon as it comes. In virtual time (set_selection_waits(true), the default) the step a result is
///     due at waits for it, so a run is reproducible; a real-time loop goes on in the mode it is in and applies a
///     late result when it comes (selection_timing() counts it).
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
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "snakecpp/control/model_traits.hpp"
#include "snakecpp/control/reference_time.hpp"
#include "snakecpp/control/selection_job.hpp"
#include "snakecpp/control/selection_thread.hpp"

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

/// How the selections of `[control] selection = "thread"` kept their time.
struct SelectionTimingStats {
  long skipped = 0;         ///< scheduled jobs not run: the thread still held the last one's
  long late = 0;            ///< steps at which a scheduled result was due and had not come
  int max_late_steps = 0;   ///< the most steps a result was applied after it was due
};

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
        selection_(workspace(spec_)),
        steps_per_mode_(steps_per_mode_of(spec_.settings)) {
    if (spec_.modes.empty()) throw std::invalid_argument("modes: no candidate satisfies (i), (ii') and (iii)");
    if (!(spec_.settings.dt > 0) || !(spec_.settings.dt <= 1))
      throw std::invalid_argument("dt must be in (0, 1]");
    if (!(spec_.settings.t_sigma >= spec_.settings.dt)) throw std::invalid_argument("t_sigma must be >= dt");
    if (!(spec_.gains.catch_up * spec_.settings.dt <= 1))
      throw std::invalid_argument("catch_up * dt must be <= 1 (the reference would overtake the time)");
    if (Traits::joints(spec_.initial).size() != Traits::joint_count(spec_.model))
      throw std::invalid_argument("the initial state has " + std::to_string(Traits::joints(spec_.initial).size()) +
                                  " joint angles, the model " + std::to_string(Traits::joint_count(spec_.model)));
    if (spec_.settings.selection == SelectionTiming::thread)
      thread_ = std::make_unique<SelectionThread<Model>>(workspace(spec_), spec_.modes, spec_.target);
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
  /// The mode filter (its counters). Under selection = "thread" the thread's, once its running job is done.
  const ModeFilter<Model>& filter() const {
    if (!thread_) return selection_.filter();
    thread_->wait();
    return thread_->workspace().filter();
  }
  /// Under selection = "thread": the thread's counters, once its running job is done (nullptr otherwise).
  const SelectionThreadStats* selection_thread_stats() const {
    if (!thread_) return nullptr;
    thread_->wait();
    return &thread_->stats();
  }
  /// How the selections kept their time (selection = "thread").
  const SelectionTimingStats& selection_timing() const { return timing_; }
  /// Whether the mode selection runs in a thread of its own (selection = "thread").
  bool selects_in_thread() const { return thread_ != nullptr; }
  /// Under selection = "thread": whether the step a result is due at waits for it (true, the default: a
  /// simulation in virtual time, where computing takes no time) or goes on in the mode it is in and applies the
  /// result at the first step after it came (false: a real-time loop, which must never wait).
  void set_selection_waits(bool waits) { waits_ = waits; }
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
    primed_ = false;
    if (thread_) {
      thread_->wait();
      if (thread_->ready()) thread_->release();
      has_pending_ = in_flight_ = false;
    }
  }

  /// Under selection = "thread": runs step 0's selection now, from this state, so that step 0 only applies it (a
  /// real-time loop calls it before it arms the servos: the first selection has no earlier state to run on, and
  /// would otherwise hold up the first cycle). Nothing under "in_cycle", or after step 0.
  void select_first(const Head& head, const Joints& q) {
    if (!thread_ || k_ != 0 || primed_) return;
    // At step 0 the reference time is 0 and has no lag, under either rule of eq. (20).
    first_ = selection_.run(job(0.0, 0.0, Traits::state(head, q), -1, false), spec_.modes, spec_.target);
    primed_ = true;
  }

  /// The first mode that select_first() chose (nullptr before it, or under "in_cycle").
  const Grounded* first_mode() const { return primed_ && first_.found ? &spec_.modes[first_.mode] : nullptr; }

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

  static SelectionWorkspace<Model> workspace(const LoopSpec<Model>& spec) {
    return SelectionWorkspace<Model>(spec.model, spec.wheel, spec.gains, spec.prediction, spec.support,
                                     steps_per_mode_of(spec.settings), spec.settings.dt, spec.modes.size());
  }

  /// Hands the job of this step to the selection thread (false if its slot is taken).
  bool post(double t_ref, double lag, const State& s, int current, bool on_stop) {
    return thread_->post(job(t_ref, lag, s, current, on_stop));
  }

  /// Takes a selection's result as the mode from this step on; whether it chose one.
  bool apply(const SelectionResult& r) {
    if (!r.on_stop) rec_.candidates_ok = r.candidates_ok;
    if (!r.found) return false;
    mode_ = r.mode;
    J_ = r.J;
    rec_.selected = true;
    return true;
  }

  /// Under selection = "thread", at step k_: the results that are due are applied; whether one chose a mode. A
  /// result is taken out of the slot as soon as it comes, so that the slot is free for a job on a stop. A job on a
  /// stop is due at once; a scheduled job of step j at j + steps_per_mode, and a result that came
  /// early waits for that step. A late one (a real-time loop does not wait for it) applies when it comes.
  /// (Step 0 is not here: its mode comes from the step's own workspace.)
  bool apply_due_selection() {
    const bool scheduled_due = k_ % steps_per_mode_ == 0;
    if (scheduled_due && waits_ && in_flight_) thread_->wait();
    bool chose = false;
    if (const SelectionResult* r = thread_->ready()) {
      if (r->on_stop) {
        chose = apply(*r);
      } else {
        pending_ = *r;
        has_pending_ = true;
        in_flight_ = false;
      }
      thread_->release();
    }
    if (has_pending_) {
      const int due = pending_.step + steps_per_mode_;
      if (k_ >= due) {
        timing_.max_late_steps = std::max(timing_.max_late_steps, k_ - due);
        chose = apply(pending_) || chose;
        has_pending_ = false;
      }
    } else if (in_flight_ && k_ >= job_due_) {
      ++timing_.late;
    }
    return chose;
  }

  /// Posts the scheduled job of step k_ (due at k_ + steps_per_mode); false if the slot was taken.
  bool post_scheduled(double t_ref, double lag, const State& s, int current) {
    job(t_ref, lag, s, current, false).forecast_steps = steps_per_mode_;
    if (!thread_->post(job_)) return false;
    in_flight_ = true;
    job_due_ = k_ + steps_per_mode_;
    return true;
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
    const bool scheduled = k_ % steps_per_mode_ == 0;
    // The switch term compares each candidate with the mode the robot is in (none before the first).
    const int current = k_ > 0 ? mode_ : -1;
    if (!thread_) {
      if (scheduled) apply(selection_.run(job(t_ref, lag, s, current, false), spec_.modes, spec_.target));
    } else {
      // The first mode, from the start state, applies at once; it runs here, in the step's own workspace, unless
      // select_first() ran it already. Every later selection comes from the thread.
      if (k_ == 0) apply(primed_ ? first_ : selection_.run(job(t_ref, lag, s, -1, false), spec_.modes, spec_.target));
      else apply_due_selection();
      // The job of this step, due at k + steps_per_mode; a slot still taken (the last job has not come) skips it.
      if (scheduled && !post_scheduled(t_ref, lag, s, mode_)) ++timing_.skipped;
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
      // input is neither stopped nor scaled compete (control/selection_job.hpp); if there is none, the input stays
      // as it is. Under "thread" the job goes to the thread when its slot is free; a loop that waits takes the
      // result in this step, a real-time loop at the first step after it came. A loop that waits first lets a
      // scheduled job still in the slot finish (its result is kept until it is due): otherwise whether this stop
      // is left would depend on how fast the thread was, and a virtual-time run would not reproduce.
      bool chose = false;
      if (!thread_) {
        chose = apply(selection_.run(job(t_ref, lag, s, mode_, true), spec_.modes, spec_.target));
      } else {
        if (waits_) {
          thread_->wait();
          chose = apply_due_selection();
        }
        if (post(t_ref, lag, s, mode_, true) && waits_) {
          thread_->wait();
          chose = apply_due_selection() || chose;
        }
      }
      if (chose) in_ = controller_.input(head, q, spec_.modes[mode_], w_d_used, w_d_dot);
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

  /// The job of the current step.
  SelectionJob<State>& job(double t_ref, double lag, const State& s, int current, bool on_stop) {
    job_.step = k_;
    job_.t_ref = t_ref;
    job_.lag = lag;
    job_.state = s;
    job_.current = current;
    job_.on_stop = on_stop;
    job_.forecast_steps = 0;
    return job_;
  }

  LoopSpec<Model> spec_;
  typename Traits::Controller controller_;
  SelectionWorkspace<Model> selection_;               ///< the selections in the step (under "thread": the first)
  std::unique_ptr<SelectionThread<Model>> thread_;    ///< selection = "thread": they run there
  SelectionJob<State> job_;                           ///< the job being built (no allocation per step)
  SelectionTimingStats timing_;
  bool waits_ = true;                                 ///< thread: a due step waits for its result
  bool primed_ = false;                               ///< thread: select_first() ran step 0's selection
  bool in_flight_ = false;                            ///< thread: a scheduled job is posted, its result not taken
  int job_due_ = 0;                                   ///< thread: the step that job is due at
  SelectionResult pending_;                           ///< thread: a scheduled result waiting for its step
  SelectionResult first_;                             ///< thread: select_first()'s result, for step 0
  bool has_pending_ = false;
  int steps_per_mode_;
  typename Traits::Input in_;
  int k_ = 0;
  ReferenceTime ref_;  ///< constraint = "scale": the reference time
  int mode_ = 0;
  double J_ = 0;
  Record rec_;
};

}  // namespace snakecpp
