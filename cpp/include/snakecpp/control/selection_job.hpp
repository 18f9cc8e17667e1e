#pragma once
/// \file control/selection_job.hpp
/// One mode selection as a unit of work: what it is computed from (a job), what it decides (a result), and the
/// workspace that computes it (the mode filter, the predictive selector of eq. (19) and the filter's mask). The
/// control loop (control/loop.hpp) runs jobs in the step, or hands them to a thread of their own
/// (control/selection_thread.hpp) and applies the results later; either way the same `SelectionWorkspace::run` decides.
///
/// Tutorial
/// --------
///     SelectionWorkspace<PlanarModeld> ws(model, wheel, gains, prediction, support, steps_per_mode, dt, modes.size());
///     SelectionJob<RobotState> job;                 // the state and the reference time at step k
///     job.step = k;  job.t_ref = t_ref;  job.state = {head, phi};  job.current = mode;   // -1: no mode yet
///     SelectionResult r = ws.run(job, modes, target);
///     if (r.found) mode = r.mode;
///
/// Two kinds of job:
///   - scheduled (every t_sigma): the candidates that pass the mode filter compete, and the one of largest J wins
///     (eq. 18; with no allowed candidate scoring above -inf, the first allowed one). A job whose result applies
///     later than its state was measured (`forecast_steps`, the selection thread's t_sigma) is computed from the
///     forecast of the state at that step under the mode in force (PredictiveModeSelector::forecast): from the
///     state it was posted with, the paper's gains tracked Section V to 4.4 mm instead of 0.09 mm, because each
///     mode was chosen for a shape the robot had left two seconds before;
///   - on a stop (`[control] reselect_on_stop`): the allowed candidates of the last scheduled job whose input
///     eq. (20) does not bind now compete; there may be none (`found` false).
///
/// After construction `run` allocates nothing, so a thread can run it on preallocated jobs.
#include <limits>
#include <utility>
#include <vector>

#include "snakecpp/control/mode_filter.hpp"
#include "snakecpp/control/mode_selection.hpp"
#include "snakecpp/control/model_traits.hpp"

namespace snakecpp {

/// What one selection is computed from: the loop's state at a step.
template <class State>
struct SelectionJob {
  int step = 0;          ///< the step k whose state this is
  double t_ref = 0;      ///< the reference time at k [s]
  double lag = 0;        ///< constraint = "scale": how far t_ref runs behind t [s]
  State state{};         ///< the measured state at k
  int current = -1;      ///< the mode the robot is in (the switch term); -1 before the first
  bool on_stop = false;  ///< a selection on a stop (else a scheduled one)
  /// A scheduled job whose result applies this many steps after `step`: the candidates compete from the forecast
  /// of the state at that step under the mode `current` (0: from the state at `step`, the paper's).
  int forecast_steps = 0;
};

/// What one selection decided.
struct SelectionResult {
  int step = 0;             ///< the job's step
  bool on_stop = false;     ///< the job's kind
  bool found = false;       ///< a mode was chosen (a scheduled job always chooses one)
  int mode = 0;             ///< its index in the candidate list
  double J = 0;             ///< its objective (19)
  int candidates_ok = 0;    ///< candidates that passed the mode filter at the last scheduled job
};

/// The filter, the selector and the filter's mask of one selection; see the file comment.
template <class Model>
class SelectionWorkspace {
 public:
  using Traits = ModelTraits<Model>;
  using State = typename Traits::State;
  using Job = SelectionJob<State>;

  /// A workspace for `candidates` modes of `model` (the filter predicts holds of `steps_per_mode` steps of `dt`).
  SelectionWorkspace(const Model& model, int wheel, const typename Traits::Gains& gains,
                     const PredictionSettings& prediction, const SupportCondition& support, int steps_per_mode,
                     double dt, std::size_t candidates)
      : selector_(model, wheel, gains, prediction),
        filter_(model, wheel, gains, support, steps_per_mode, dt),
        allowed_(candidates, 1),
        candidates_ok_(static_cast<int>(candidates)) {
    filter_.prepare(candidates);
  }

  /// The mode filter (its counters).
  const ModeFilter<Model>& filter() const { return filter_; }

  /// Runs one job over `modes` (the candidates this workspace was sized for) with the target `target`.
  SelectionResult run(const Job& job, const std::vector<Grounded>& modes, const typename Traits::Target& target) {
    SelectionResult r;
    r.step = job.step;
    r.on_stop = job.on_stop;
    const Grounded* in_mode = job.current >= 0 ? &modes[static_cast<std::size_t>(job.current)] : nullptr;
    if (!job.on_stop) {
      double t_ref = job.t_ref, lag = job.lag;
      const State& s = job.forecast_steps > 0 && in_mode
                           ? selector_.forecast(job.t_ref, job.state, *in_mode, target, lag, job.forecast_steps, t_ref)
                           : job.state;
      candidates_ok_ = filter_.allowed(t_ref, s, modes, target, allowed_);
      const auto [index, J] = best_allowed(modes, [&](const Grounded& g) {
        return selector_.objective(t_ref, s, g, target, lag, in_mode);
      });
      r.found = true;
      r.mode = index < 0 ? first_allowed() : index;
      r.J = J;
    } else {
      // Leave a stop at once (control/loop.hpp says why): only allowed modes that eq. (20) does not bind compete.
      const auto [index, J] = best_allowed(modes, [&](const Grounded& g) {
        if (selector_.binds_now(job.t_ref, job.state, g, target)) return -std::numeric_limits<double>::infinity();
        return selector_.objective(job.t_ref, job.state, g, target, job.lag, in_mode);
      });
      r.found = index >= 0;
      r.mode = index;
      r.J = J;
    }
    r.candidates_ok = candidates_ok_;
    return r;
  }

 private:
  /// Eq. (18) over the allowed candidates, as best_candidate() over all: (index, score) of the largest score, ties
  /// to the first, a NaN never wins; (-1, -inf) when no allowed candidate scores above -inf.
  template <typename Score>
  std::pair<int, double> best_allowed(const std::vector<Grounded>& modes, Score&& score) {
    int best = -1;
    double best_score = -std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < modes.size(); ++c) {
      if (!allowed_[c]) continue;
      const double v = score(modes[c]);
      if (v > best_score) {
        best_score = v;
        best = static_cast<int>(c);
      }
    }
    return {best, best_score};
  }

  int first_allowed() const {
    for (std::size_t c = 0; c < allowed_.size(); ++c)
      if (allowed_[c]) return static_cast<int>(c);
    return 0;
  }

  PredictiveModeSelector<Model> selector_;
  ModeFilter<Model> filter_;
  std::vector<char> allowed_;
  int candidates_ok_;
};

}  // namespace snakecpp
