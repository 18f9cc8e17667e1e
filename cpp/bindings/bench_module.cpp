// snakecpp._bench: timing of the core measured inside C++ (no Python in the timed loop), for bench/bench_core.py,
// which times the NumPy baseline in the same process and reports the ratios. A module of its own: the benchmarks
// are not part of the library's API (snakecpp._core).
//
// The clock is the CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID, POSIX), not the wall clock: on a
// machine shared with other work a wall-clock figure measures the scheduler as much as the code (a 2-core machine
// with four compilers running gave this thread a quarter of a core). bench_core.py times NumPy with
// time.thread_time(), the same clock, so the ratio compares like with like.
#include <time.h>

#include <algorithm>

#include "common.hpp"
#include "snakecpp/control/kinematic_engine.hpp"
#include "snakecpp/control/setup.hpp"

namespace snakecpp::python {

namespace {
// CPU time of this thread [s].
double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Thread CPU seconds per call of f, the best of `repeats` batches of `iterations` calls (the least disturbed
// batch: cache and frequency effects of other work still reach the thread's CPU time).
template <typename F>
double seconds_per_call(F&& f, int iterations, int repeats) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const double t0 = thread_seconds();
    for (int i = 0; i < iterations; ++i) f(i);
    best = std::min(best, (thread_seconds() - t0) / iterations);
  }
  return best;
}
/// The whole kinematic experiment of `cfg`, without a log.
inline void run_kinematic(const config::Config& cfg) {
  ControlLoop<PlanarModeld> loop(planar_loop_spec(cfg));
  KinematicEngine<PlanarModeld> engine(loop.model(), loop.initial_state(), kinematic_engine_options(cfg),
                                       cfg.control.dt);
  Vector3<double> head;
  VectorN<double> phi(cfg.robot.n);
  for (int k = 0; k < cfg.steps(); ++k) {
    engine.measure(head, phi);
    const auto& rec = loop.step(head, phi);
    engine.apply(rec.u, rec.grounded, cfg.control.dt);
  }
}

}  // namespace
}  // namespace snakecpp::python

PYBIND11_MODULE(_bench, b) {
  using namespace snakecpp;
  using namespace snakecpp::python;
  b.doc() = "Timings measured in C++ (thread CPU seconds per call, best of `repeats` batches), for bench/.";
  b.def(
      "controller_step",
      [](const config::Config& cfg, int iterations, int repeats) {
        ControlLoop<PlanarModeld> loop(planar_loop_spec(cfg));
        const RobotState s = loop.initial_state();
        auto& c = loop.controller();
        const auto& modes = loop.modes();
        const int mode = c.select_mode(s.head, s.phi, modes).first;
        Vector6<double> w_d, w_d_dot;
        loop.target().at(1.0, w_d, w_d_dot);
        volatile double sink = 0;
        py::gil_scoped_release release;
        return seconds_per_call(
            [&](int) { sink = sink + c.input(s.head, s.phi, modes[mode], w_d, w_d_dot).u(0); }, iterations, repeats);
      },
      py::arg("config"), py::arg("iterations") = 20000, py::arg("repeats") = 5,
      "One controller evaluation, eq. (9) + (20), at the initial state in the best mode.");
  b.def(
      "controller_steps_along_run",
      [](const config::Config& cfg, int repeats) {
        // Record every controller call of the whole experiment (state, mode, target), then time input() over the
        // recorded calls: the step as the loop meets it, with the mode switching and the state moving, rather
        // than one state repeated (which would flatter any warm start).
        const int n = cfg.robot.n, steps = cfg.steps();
        Eigen::MatrixXd head(steps, 3), phi(steps, n), w_d(steps, 6), w_d_dot(steps, 6);
        Eigen::VectorXi mode(steps);
        std::vector<Grounded> grounded(steps);
        ControlLoop<PlanarModeld> loop(planar_loop_spec(cfg));
        KinematicEngine<PlanarModeld> engine(loop.model(), loop.initial_state(), kinematic_engine_options(cfg),
                                             cfg.control.dt);
        Vector3<double> h0;
        VectorN<double> q0(n);
        // The loop's steps that select a mode, timed as the loop runs them while the run is recorded: the mode
        // filter (the support margin and the rest clearance, now and along the predicted hold, where the config
        // asks for them) and then the predictive J over the candidates left. mode_selection() and
        // predictive_selection() below time one selector alone, at one state.
        std::vector<double> selecting;
        selecting.reserve(static_cast<std::size_t>(steps));
        for (int k = 0; k < steps; ++k) {
          engine.measure(h0, q0);
          head.row(k) = h0.transpose();
          phi.row(k) = q0.transpose();
          const double t0 = thread_seconds();
          const auto& rec = loop.step(h0, q0);
          const double took = thread_seconds() - t0;
          if (rec.selected) selecting.push_back(took);
          Vector6<double> wd, wdd;
          loop.target().at(rec.t, wd, wdd);
          w_d.row(k) = wd.transpose();
          w_d_dot.row(k) = wdd.transpose();
          mode(k) = rec.mode;
          grounded[k] = rec.grounded;
          engine.apply(rec.u, rec.grounded, cfg.control.dt);
        }
        auto& c = loop.controller();
        volatile double sink = 0;
        double seconds;
        {
          py::gil_scoped_release release;
          std::vector<Vector3<double>> h(steps);
          std::vector<VectorN<double>> q(steps);
          std::vector<Vector6<double>> a(steps), ad(steps);
          for (int k = 0; k < steps; ++k) {
            h[k] = head.row(k).transpose();
            q[k] = phi.row(k).transpose();
            a[k] = w_d.row(k).transpose();
            ad[k] = w_d_dot.row(k).transpose();
          }
          seconds = seconds_per_call(
              [&](int) {
                for (int k = 0; k < steps; ++k) sink = sink + c.input(h[k], q[k], grounded[k], a[k], ad[k]).u(0);
              },
              1, repeats) / steps;
        }
        py::dict out;
        out["seconds_per_step"] = seconds;
        out["head"] = head;
        out["phi"] = phi;
        out["mode"] = mode;
        out["w_d"] = w_d;
        out["w_d_dot"] = w_d_dot;
        out["selecting_seconds"] = selecting;
        return out;
      },
      py::arg("config"), py::arg("repeats") = 5,
      "Every controller call of the whole experiment timed in a row (thread CPU seconds per call, best of "
      "`repeats` passes), with the recorded calls (head, phi, mode index, w_d, w_d_dot) for a NumPy replay, and "
      "the thread CPU seconds of every loop step of the recording run that selected a mode (filter and J).");
  b.def(
      "mode_selection",
      [](const config::Config& cfg, int iterations, int repeats) {
        ControlLoop<PlanarModeld> loop(planar_loop_spec(cfg));
        const RobotState s = loop.initial_state();
        volatile int sink = 0;
        py::gil_scoped_release release;
        return seconds_per_call(
            [&](int) { sink = sink + loop.controller().select_mode(s.head, s.phi, loop.modes()).first; }, iterations,
            repeats);
      },
      py::arg("config"), py::arg("iterations") = 200, py::arg("repeats") = 5,
      "One selection over all candidates by eq. (17) (t_p = t_k).");
  b.def(
      "predictive_selection",
      [](const config::Config& cfg, int steps, int iterations, int repeats) {
        ControlLoop<PlanarModeld> loop(planar_loop_spec(cfg));
        const RobotState s = loop.initial_state();
        PredictionSettings p = cfg.prediction();
        p.steps = steps;
        PredictiveModeSelector<PlanarModeld> sel(loop.model(), cfg.wheel(), cfg.control.gains, p);
        volatile int sink = 0;
        py::gil_scoped_release release;
        return seconds_per_call([&](int) { sink = sink + sel.select(0.0, s, loop.modes(), loop.target()).first; },
                                iterations, repeats);
      },
      py::arg("config"), py::arg("steps"), py::arg("iterations") = 3, py::arg("repeats") = 3,
      "One predictive selection over all candidates with a horizon of `steps` control periods.");
  b.def(
      "experiment",
      [](const config::Config& cfg, int repeats) {
        py::gil_scoped_release release;
        return seconds_per_call(
            [&](int) { run_kinematic(cfg); },
            1, repeats);
      },
      py::arg("config"), py::arg("repeats") = 3, "The whole experiment on the kinematic simulator, without logging.");
}
