#pragma once
// The bindings that both models share, written once over the model (as the C++ loop is): the controller's output,
// the step record, the loop, the engine base with its Python trampoline, the kinematic engine and the runner.
// bind_control.cpp instantiates them for the planar model, bind_spatial.cpp for the 3D one.
#include <pybind11/functional.h>

#include <Python.h>

#include "common.hpp"
#include "snakecpp/control/experiment.hpp"
#include "snakecpp/control/kinematic_engine.hpp"
#include "snakecpp/control/setup.hpp"

namespace snakecpp::python {

/// ControlInput (planar) or SpatialControlInput (3D) as a read-only class.
template <int Dim>
void bind_control_input(py::module_& m, const char* name) {
  using In = ControlInputT<Dim>;
  py::class_<In>(m, name, "One evaluation of the controller: eq. (9) with the input constraint (20).")
      .def_property_readonly("u", [](const In& r) { return Eigen::VectorXd(r.u); },
                             "joint input to send [rad/s]: zero when stopped, never NaN")
      .def_property_readonly("u_raw", [](const In& r) { return Eigen::VectorXd(r.u_raw); },
                             "eq. (9) before the input constraint [rad/s]")
      .def_readonly("stopped", &In::stopped, "u was zeroed (by eq. 20, singularity or a non-finite value)")
      .def_property_readonly("status", [](const In& r) { return std::string(to_string(r.status)); },
                             "ok, input_limit, singular, non_finite, limited or scaled")
      .def_property_readonly("error", [](const In& r) { return Eigen::VectorXd(r.error); },
                             "w_d - w, angles wrapped (6 planar, 12 in 3D)")
      .def_readonly("V_u", &In::V_u, "subtask cost of eq. (12)")
      .def_readonly("V_m", &In::V_m, "mode cost of eq. (17) of the mode")
      .def_readonly("s_min_A", &In::s_min_A, "smallest singular value of At (NaN unless k_m1 > 0, planar)")
      .def_readonly("s_min_B", &In::s_min_B, "smallest singular value of Bt")
      .def_readonly("active_limits", &In::active_limits, "redundancy = clamped: joint bounds active in the QP")
      .def_readonly("scale", &In::scale, "u = scale * u_raw: 1, < 1 when scaled to u_lim, 0 when stopped")
      .def("__repr__", [name](const In& r) {
        return std::string(name) + "(status=" + to_string(r.status) + ", stopped=" + (r.stopped ? "True" : "False") +
               ", |u|=" + std::to_string(r.u.norm()) + ")";
      });
}

/// StepRecordT<Dim> as a class: one row of log.csv.
template <int Dim>
void bind_step_record(py::module_& m, const char* name) {
  using R = StepRecordT<Dim>;
  py::class_<R>(m, name, "One control step: one row of log.csv (docs/logs.md).")
      .def_readonly("step", &R::step, "step index k")
      .def_readonly("t", &R::t, "time k dt [s]")
      .def_readonly("t_ref", &R::t_ref, "the time the target was read at: t, or behind it under constraint = 'scale' [s]")
      .def_property_readonly("w", [](const R& r) { return Eigen::VectorXd(r.w); },
                             "measured regulated variables (head, second point), angles wrapped")
      .def_property_readonly("w_d", [](const R& r) { return Eigen::VectorXd(r.w_d); }, "target, angles wrapped")
      .def_property_readonly("error", [](const R& r) { return Eigen::VectorXd(r.error); }, "w_d - w, angles wrapped")
      .def_property_readonly("phi", [](const R& r) { return Eigen::VectorXd(r.phi); },
                             "measured joint angles [rad] (3D: phi_bar)")
      .def_property_readonly("u", [](const R& r) { return Eigen::VectorXd(r.u); }, "joint input sent [rad/s]")
      .def_readonly("mode", &R::mode, "index of the mode in the candidate list")
      .def_property_readonly("grounded", [](const R& r) { return from_grounded(r.grounded, r.wheels); },
                             "the mode's grounded wheels: bool (n,), true = grounded, head to tail")
      .def_readonly("V_m", &R::V_m, "eq. (17) of the mode now")
      .def_readonly("V_u", &R::V_u, "eq. (12)")
      .def_readonly("J", &R::J, "eq. (19) of the mode when it was selected")
      .def_readonly("stopped", &R::stopped, "u was zeroed")
      .def_property_readonly("status", [](const R& r) { return std::string(to_string(r.status)); }, "why")
      .def_readonly("selected", &R::selected, "a mode selection ran at this step")
      .def_readonly("slip", &R::slip, "largest grounded-wheel side slip over the step [m/s] (set by the engine)")
      .def_readonly("candidates_ok", &R::candidates_ok, "candidates that passed the mode filter at the last selection");
}

/// The Python-side engine: a subclass of Engine that overrides measure(), apply(u, grounded, dt) and, if it logs
/// more, extra_columns() and extras() (control/engine.hpp).
template <class Model>
class PyEngine : public Engine<Model> {
 public:
  using Base = Engine<Model>;
  using typename Base::Head;
  using typename Base::Joints;
  using typename Base::Point;

  explicit PyEngine(int wheels) : wheels_(wheels) {
    if (wheels < 1 || wheels > kMaxWheels)
      throw std::invalid_argument("Engine(wheels = " + std::to_string(wheels) + "): need 1 <= wheels <= " +
                                  std::to_string(kMaxWheels));
  }
  int wheels() const { return wheels_; }

  void measure(Head& head, Joints& q) override {
    py::gil_scoped_acquire gil;
    const py::tuple r = call("measure");
    if (r.size() != 2) throw std::runtime_error("Engine.measure() must return (head, joints)");
    head = to_vector<Head>(r[0], "Engine.measure() head", Head::RowsAtCompileTime);
    q = to_vector<Joints>(r[1], "Engine.measure() joints", -1);
  }
  bool measures_point() const override {
    py::gil_scoped_acquire gil;
    py::function f = py::get_override(static_cast<const Base*>(this), "measures_point");
    return f ? f().template cast<bool>() : false;
  }
  void measure_point(Point& p) override {
    py::gil_scoped_acquire gil;
    p = to_vector<Point>(call("measure_point"), "Engine.measure_point()", Point::RowsAtCompileTime);
  }
  double apply(const Joints& u, const Grounded& grounded, double dt) override {
    py::gil_scoped_acquire gil;
    return call("apply", Eigen::VectorXd(u), from_grounded(grounded, wheels_), dt).template cast<double>();
  }
  std::vector<std::string> extra_columns() const override {
    py::gil_scoped_acquire gil;
    py::function f = py::get_override(static_cast<const Base*>(this), "extra_columns");
    return f ? f().template cast<std::vector<std::string>>() : std::vector<std::string>{};
  }
  void extras(double* out) override {
    py::gil_scoped_acquire gil;
    const std::size_t count = extra_columns().size();
    if (!count) return;
    const auto v = call("extras").template cast<std::vector<double>>();
    if (v.size() != count)
      throw std::runtime_error("Engine.extras() gave " + std::to_string(v.size()) + " values for " +
                               std::to_string(count) + " extra_columns()");
    std::copy(v.begin(), v.end(), out);
  }

 private:
  template <typename... Args>
  py::object call(const char* name, Args&&... args) const {
    py::function f = py::get_override(static_cast<const Base*>(this), name);
    if (!f) throw std::runtime_error(std::string("Engine.") + name + "() is not implemented by this engine");
    return f(std::forward<Args>(args)...);
  }
  int wheels_;
};

/// A progress callback that lets Ctrl-C through: the C++ loop never runs Python between two calls.
inline ProgressFn progress_fn(const py::object& progress) {
  if (progress.is_none()) return nullptr;
  return [progress](int done, int total) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    progress(done, total);
  };
}

/// The loop, the engine base, the kinematic engine and the runner of `Model`, into module `m`.
template <class Model>
void bind_loop(py::module_& m, const char* doc_model) {
  using Traits = ModelTraits<Model>;
  using Loop = ControlLoop<Model>;
  using Eng = Engine<Model>;
  using Kin = KinematicEngine<Model>;
  const int W = Traits::kW;
  (void)W;
  // The shapes the docstrings name, per model (model_traits.hpp).
  const bool planar = std::is_same_v<Model, PlanarModeld>;
  const std::string head_doc = planar ? "head (3,) p_h = (x_h, y_h, theta_h) [m, m, rad]"
                                      : "head (6,) p_bar_h = (x, y, z, roll, pitch, yaw) [m, rad]";
  const std::string joints_doc = planar ? "joints (n,) yaw angles phi [rad]" : "joints (2n - 1,) phi_bar [rad]";

  py::class_<Loop>(m, "ControlLoop",
                   (std::string("The control loop of the ") + doc_model +
                    " model (control/loop.hpp): mode selection every t_sigma (eqs. 17-19) among the candidates the "
                    "mode filter allows, eq. (9) with (20) every dt, the rule on a stop, one StepRecord per step.")
                       .c_str())
      .def(py::init([](const config::Config& cfg) {
             if constexpr (std::is_same_v<Model, PlanarModeld>) return new Loop(planar_loop_spec(cfg));
             else return new Loop(spatial_loop_spec(cfg));
           }),
           py::arg("config"),
           (std::string("The loop of a ") + doc_model + " config (a Config from load_config): the model of [robot]" +
            (planar ? "" : " and [spatial]") + ", the gains and timing of [control], the candidates of [modes], "
            "the target of [target] from [initial]. Raises naming the key when a value is out of range or the "
            "config is of the other model.")
               .c_str())
      .def_property_readonly("model", &Loop::model, py::return_value_policy::reference_internal,
                             "the controller's model (a view into the loop)")
      .def_property_readonly("wheel", &Loop::wheel, "wheel of the second control point (0-based)")
      .def_property_readonly("modes", [](const Loop& l) { return from_modes(l.modes(), Traits::wheel_count(l.model())); },
                             "the candidates: bool (count, n), true = grounded")
      .def_property_readonly("steps_per_mode", &Loop::steps_per_mode, "round(t_sigma / dt)")
      .def_property_readonly("target", &Loop::target, py::return_value_policy::reference_internal,
                             "the target w_d(t) the loop tracks (a view into the loop)")
      .def_property_readonly("support_fallbacks", [](const Loop& l) { return l.filter().fallbacks(); },
                             "selections at which no candidate passed the support condition")
      .def_property_readonly("support_filtered_out", [](const Loop& l) { return l.filter().filtered_out(); },
                             "candidates left out by the support condition, summed over the selections")
      .def("initial_state",
           [](const Loop& l) {
             const auto& s = l.initial_state();
             return py::make_tuple(Eigen::VectorXd(s.head), Eigen::VectorXd(Traits::joints(s)));
           },
           "(head, joints): the state the target starts from")
      .def("reset", &Loop::reset, "restart at step 0 (the next step selects a mode)")
      .def(
          "step",
          [](Loop& l, ArrayLike head, ArrayLike q, py::handle point) -> const typename Loop::Record& {
            const auto h = to_vector<typename Traits::Head>(head, "head", Traits::Head::RowsAtCompileTime);
            const auto j = to_vector<typename Traits::Joints>(q, "joints", Traits::joint_count(l.model()));
            if (point.is_none()) return l.step(h, j);
            return l.step(h, j, to_vector<typename Traits::Point>(point, "point", Traits::Point::RowsAtCompileTime));
          },
          py::arg("head"), py::arg("joints"), py::arg("point") = py::none(), py::return_value_policy::copy,
          "One control step from the measured head pose and joint angles (and, optionally, the measured pose of the "
          "second control point); returns the StepRecord.");

  py::class_<Eng, PyEngine<Model>>(
      m, "Engine",
      "Base of an engine written in Python: override measure() -> (head, joints), apply(u, grounded, dt) -> slip "
      "[m/s], and optionally extra_columns() -> [names], extras() -> [values], measures_point(), measure_point().")
      .def(py::init<int>(), py::arg("wheels"), "wheels: the robot's wheel count (grounded masks have this size)")
      .def("extra_columns", &Eng::extra_columns,
           "Names of the engine's extra log columns, after the standard ones (docs/logs.md); the base has none. "
           "Override it together with extras(), which returns one value per name each step.");

  py::class_<Kin, Eng>(m, "KinematicEngine",
                       "The embedded default: the kinematic simulator with the [mocap] and [engine] imperfections of "
                       "the config ([mocap] noise_position, noise_yaw, latency, seed; [engine] link_length_error).")
      .def(py::init([](const Loop& loop, const config::Config& cfg) {
             return new Kin(loop.model(), loop.initial_state(), kinematic_engine_options(cfg), cfg.control.dt);
           }),
           py::arg("loop"), py::arg("config"),
           "The simulated robot of `loop`'s model at the loop's initial state, with the imperfections of `config` "
           "([mocap] noise_position [m], noise_yaw [rad], latency [s] <= [control] dt, seed; [engine] "
           "link_length_error [m]); [engine] friction_scale or mass_scale other than 1 is refused (MuJoCo only).")
      .def("measure",
           [](Kin& e) {
             typename Traits::Head h;
             typename Traits::Joints q;
             e.measure(h, q);
             return py::make_tuple(Eigen::VectorXd(h), Eigen::VectorXd(q));
           },
           ("(head, joints): what the controller sees now, " + head_doc + " with the [mocap] noise and latency, " +
            joints_doc + " (the encoders are exact).")
               .c_str())
      .def(
          "apply",
          [](Kin& e, ArrayLike u, ArrayLike grounded, double dt) {
            if (!(dt > 0) || !(dt <= 10)) throw std::invalid_argument("dt must be in (0, 10] s");
            return e.apply(to_vector<typename Traits::Joints>(u, "u", Traits::joint_count(e.simulator().model())),
                           to_grounded(grounded, Traits::wheel_count(e.simulator().model())), dt);
          },
          py::arg("u"), py::arg("grounded"), py::arg("dt"),
          "Moves the simulated robot for dt [s] with u [rad/s] held in mode `grounded`; returns the slip [m/s].")
      .def("extras",
           [](Kin& e) {
             std::vector<double> out(e.extra_columns().size());
             e.extras(out.data());
             return out;
           },
           "The extra columns' values of the last measured state (planar: x_com, y_com).")
      .def("state",
           [](const Kin& e) {
             return py::make_tuple(Eigen::VectorXd(e.state().head), Eigen::VectorXd(Traits::joints(e.state())));
           },
           "(head, joints) of the simulated robot (the truth, without the mocap's noise)")
      .def_property_readonly("max_drift", [](const Kin& e) {
        if constexpr (std::is_same_v<Model, PlanarModeld>) return 0.0;
        else return e.simulator().max_drift();
      }, "3D: the largest projection correction of the simulator (its drift) [m or rad]; planar: 0");

  m.def(
      "run_experiment",
      [](Loop& loop, Eng& engine, const std::string& log_path, int steps, py::object progress, int every) {
        if (steps < 1 || steps > config::kMaxSteps)
          throw std::invalid_argument("steps = " + std::to_string(steps) + " is out of range: need 1 <= steps <= 1e7");
        LogWriter log(log_path, experiment_log_layout(loop, engine));
        const ProgressFn fn = progress_fn(progress);
        int done = 0;
        {
          py::gil_scoped_release release;
          done = run_experiment(loop, engine, log, steps, fn, every);
          log.close();
        }
        return done;
      },
      py::arg("loop"), py::arg("engine"), py::arg("log_path"), py::arg("steps"), py::arg("progress") = py::none(),
      py::arg("every") = 20,
      "Runs `steps` control periods of `loop` on `engine`, writing log.csv (flushed per row) to log_path; "
      "progress(done, total) every `every` steps. Returns the steps done.");

  m.def(
      "log_columns",
      [](const Loop& loop, const Eng& engine) { return log_columns(experiment_log_layout(loop, engine)); },
      py::arg("loop"), py::arg("engine"), "The columns of the log that run_experiment writes.");
}

}  // namespace snakecpp::python
