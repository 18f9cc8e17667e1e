#pragma once
/// \file control/experiment.hpp
/// One experiment: the loop closed through an engine for a number of steps, one log row per step. Behind
/// `snakecpp simulate` for every config (planar or 3D, kinematic or MuJoCo).
///
/// Tutorial
/// --------
///     snakecpp::ControlLoop<snakecpp::PlanarModeld> loop(snakecpp::planar_loop_spec(cfg));
///     snakecpp::KinematicEngine<snakecpp::PlanarModeld> engine(loop.model(), loop.initial_state(), {}, cfg.control.dt);
///     snakecpp::LogWriter log(path, snakecpp::experiment_log_layout(loop, engine));
///     snakecpp::run_experiment(loop, engine, log, cfg.steps());
///
/// Each step: the engine measures; the loop decides (mode, u); the engine applies u and the lift pattern for dt and
/// reports the slip; the row is written (the loop's extra columns, then the engine's). The input that reaches the
/// engine is finite by construction (the controller zeroes a non-finite one); the runner checks it anyway, so that
/// no engine is ever handed NaN.
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/control/engine.hpp"
#include "snakecpp/control/loop.hpp"
#include "snakecpp/io/log_writer.hpp"

namespace snakecpp {

/// The loop's own extra columns: with the support condition on, how many candidates passed it at the last selection;
/// under constraint = "scale", the reference time t_ref.
template <class Model>
std::vector<std::string> loop_extra_columns(const ControlLoop<Model>& loop) {
  std::vector<std::string> c;
  if (loop.filter().enabled()) c.push_back("candidates_ok");
  if (loop.scales_reference()) c.push_back("t_ref");
  return c;
}

/// The values of loop_extra_columns(loop) for record `rec`, into out[0..).
template <class Model>
void loop_extras(const ControlLoop<Model>& loop, const typename ControlLoop<Model>::Record& rec, double* out) {
  if (loop.filter().enabled()) *out++ = rec.candidates_ok;
  if (loop.scales_reference()) *out++ = rec.t_ref;
}

/// The log layout of `loop` driving `engine`: the loop's extra columns, then the engine's.
template <class Model>
LogLayout experiment_log_layout(const ControlLoop<Model>& loop, const Engine<Model>& engine) {
  std::vector<std::string> extra = loop_extra_columns(loop);
  for (const auto& e : engine.extra_columns()) extra.push_back(e);
  return log_layout(loop.model(), extra);
}

/// Progress of a run: called with (steps done, steps in all) every `every` steps and at the end.
using ProgressFn = std::function<void(int, int)>;

/// Runs `steps` control periods of `loop` on `engine`, writing every row to `log`; returns the steps done (all of
/// them, or an exception: a log write failure, an engine error, a non-finite input).
template <class Model>
int run_experiment(ControlLoop<Model>& loop, Engine<Model>& engine, LogWriter& log, int steps,
                   const ProgressFn& progress = nullptr, int every = 20) {
  using Traits = ModelTraits<Model>;
  const int nj = Traits::joint_count(loop.model());
  typename Traits::Head head;
  typename Traits::Joints q(nj);
  typename Traits::Point point;
  const std::size_t loop_extra = loop_extra_columns(loop).size();
  std::vector<double> extra(log.layout().extra.size(), 0.0);
  if (extra.size() != loop_extra + engine.extra_columns().size())
    throw std::invalid_argument("run_experiment: the log's extra columns are not the loop's and the engine's");
  const bool with_point = engine.measures_point();
  const double dt = loop.settings().dt;
  for (int k = 0; k < steps; ++k) {
    engine.measure(head, q);
    if (q.size() != nj)
      throw std::runtime_error("engine: measure() gave " + std::to_string(q.size()) + " joint angles, need " +
                               std::to_string(nj));
    if (with_point) engine.measure_point(point);
    const auto& rec = with_point ? loop.step(head, q, point) : loop.step(head, q);
    if (!rec.u.allFinite()) throw std::runtime_error("step " + std::to_string(k) + ": non-finite input (not sent)");
    loop.set_slip(engine.apply(rec.u, rec.grounded, dt));
    loop_extras(loop, rec, extra.data());
    if (extra.size() > loop_extra) engine.extras(extra.data() + loop_extra);
    log.write(rec, extra.data(), extra.size());
    if (progress && every > 0 && ((k + 1) % every == 0 || k + 1 == steps)) progress(k + 1, steps);
  }
  return steps;
}

}  // namespace snakecpp
