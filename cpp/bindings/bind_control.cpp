// Bindings of the controller, the mode selection, the target, the simulator, the config, the control loop and
// the log: everything `snakecpp simulate` and the Python engines need.
#include <pybind11/functional.h>

#include "common.hpp"
#include "snakecpp/config/config.hpp"
#include "snakecpp/control_loop.hpp"
#include "snakecpp/controller.hpp"
#include "snakecpp/kinematic_experiment.hpp"
#include "snakecpp/kinematic_simulator.hpp"
#include "snakecpp/log.hpp"
#include "snakecpp/mode_selection.hpp"
#include "snakecpp/target.hpp"

namespace snakecpp::python {

namespace {

ControllerGains make_gains(py::handle Kp, double kv, py::handle ku, py::handle km, double c_phi, double u_lim,
                           const std::string& redundancy, bool scale_redundant, double joint_limit,
                           double limit_margin, double limit_gain) {
  ControllerGains g;
  if (redundancy != "gradient" && redundancy != "clamped")
    throw std::invalid_argument("redundancy = \"" + redundancy + "\" is not allowed: need \"gradient\" or \"clamped\"");
  g.redundancy = redundancy == "clamped" ? Redundancy::clamped : Redundancy::gradient;
  g.scale_redundant = scale_redundant;
  if (!(joint_limit > 0) || !std::isfinite(joint_limit)) throw std::invalid_argument("joint_limit must be finite and > 0");
  if (!(limit_margin >= 0) || !(limit_margin < joint_limit))
    throw std::invalid_argument("limit_margin must be in [0, joint_limit)");
  if (!(limit_gain > 0) || !std::isfinite(limit_gain)) throw std::invalid_argument("limit_gain must be finite and > 0");
  g.joint_limit = joint_limit;
  g.limit_margin = limit_margin;
  g.limit_gain = limit_gain;
  Array kp = Array::ensure(Kp);
  if (kp && kp.ndim() == 0) g.Kp.setConstant(kp.at());
  else g.Kp = to_vector<Vector6<double>>(Kp, "Kp", 6);
  g.kv = kv;
  g.ku = to_vector<Vector3<double>>(ku, "ku", 3);
  g.km = to_vector<Vector2<double>>(km, "km", 2);
  g.c_phi = c_phi;
  g.u_lim = u_lim;
  g.validate();
  return g;
}

#define SNAKECPP_GAIN_ARGS                                                                                        \
  py::arg("Kp") = 4.0, py::arg("kv") = 2.0, py::arg("ku") = std::vector<double>{0.6, 0.8, 0.0},                   \
  py::arg("km") = std::vector<double>{0.0, 1.0}, py::arg("c_phi") = kPi<double> / 4, py::arg("u_lim") = 4.0,      \
  py::arg("redundancy") = std::string("gradient"), py::arg("scale_redundant") = false,                          \
  py::arg("joint_limit") = kPi<double> / 2, py::arg("limit_margin") = 0.05, py::arg("limit_gain") = 5.0

/// A selection method of PredictiveModeSelector (select, select_unstopped) with the state and candidates taken
/// from Python objects (checked: head has 3 entries, phi and every mode n).
template <std::pair<int, double> (PredictiveModeSelector::*Select)(double, const RobotState&,
                                                                    const std::vector<Grounded>&,
                                                                    const PiecewiseLinearTarget&)>
std::pair<int, double> selection_from_python(PredictiveModeSelector& self, double t, py::handle head, py::handle phi,
                                             py::handle modes, const PiecewiseLinearTarget& target, int n) {
  RobotState s{to_vector<Vector3<double>>(head, "head", 3), to_vector<VectorN<double>>(phi, "phi", n)};
  return (self.*Select)(t, s, to_modes(modes, n), target);
}
}  // namespace

void bind_control(py::module_& m) {
  py::class_<TwoPointController>(m, "TwoPointController",
                                 "The controller of eq. (9) with the redundant input (12)-(16) and the input "
                                 "constraint (20). Defaults are the paper's gains (Section V).")
      .def(py::init([](const PlanarModeld& model, int wheel, py::handle Kp, double kv, py::handle ku, py::handle km,
                       double c_phi, double u_lim, const std::string& redundancy, bool scale_redundant,
                       double joint_limit, double limit_margin, double limit_gain) {
             return TwoPointController(model, wheel,
                                       make_gains(Kp, kv, ku, km, c_phi, u_lim, redundancy, scale_redundant,
                                                  joint_limit, limit_margin, limit_gain));
           }),
           py::arg("model"), py::arg("wheel"), SNAKECPP_GAIN_ARGS)
      .def_property_readonly("wheel", &TwoPointController::wheel)
      .def(
          "input",
          [](TwoPointController& self, py::handle head, py::handle phi, py::handle grounded, py::handle w_d,
             py::handle w_d_dot) {
            const int n = self.model().n();
            const auto in = self.input(to_vector<Vector3<double>>(head, "head", 3),
                                       to_vector<VectorN<double>>(phi, "phi", n), to_grounded(grounded, n),
                                       to_vector<Vector6<double>>(w_d, "w_d", 6),
                                       to_vector<Vector6<double>>(w_d_dot, "w_d_dot", 6));
            return py::make_tuple(Eigen::VectorXd(in.u), in.stopped);
          },
          py::arg("head"), py::arg("phi"), py::arg("grounded"), py::arg("w_d"), py::arg("w_d_dot"),
          "(u, stopped): eq. (9) with the input constraint (20).")
      .def(
          "evaluate",
          [](TwoPointController& self, py::handle head, py::handle phi, py::handle grounded, py::handle w_d,
             py::handle w_d_dot) {
            const int n = self.model().n();
            return input_dict(self.input(to_vector<Vector3<double>>(head, "head", 3),
                                         to_vector<VectorN<double>>(phi, "phi", n), to_grounded(grounded, n),
                                         to_vector<Vector6<double>>(w_d, "w_d", 6),
                                         to_vector<Vector6<double>>(w_d_dot, "w_d_dot", 6)));
          },
          py::arg("head"), py::arg("phi"), py::arg("grounded"), py::arg("w_d"), py::arg("w_d_dot"),
          "Like input(), with everything computed: u, u_raw, stopped, status, error, V_u, V_m, s_min_A, s_min_B.")
      .def(
          "subtask_cost",
          [](TwoPointController& self, py::handle head, py::handle phi, py::handle grounded) {
            const int n = self.model().n();
            VectorN<double> eta;
            const double v = self.subtask_cost(to_vector<Vector3<double>>(head, "head", 3),
                                               to_vector<VectorN<double>>(phi, "phi", n), to_grounded(grounded, n),
                                               &eta);
            return py::make_tuple(v, Eigen::VectorXd(eta));
          },
          py::arg("head"), py::arg("phi"), py::arg("grounded"), "(V_u, eta = dV_u/dphi) of eqs. (12)-(16).")
      .def(
          "mode_cost",
          [](TwoPointController& self, py::handle head, py::handle phi, py::handle grounded) {
            const int n = self.model().n();
            return self.mode_cost(to_vector<Vector3<double>>(head, "head", 3),
                                  to_vector<VectorN<double>>(phi, "phi", n), to_grounded(grounded, n));
          },
          py::arg("head"), py::arg("phi"), py::arg("grounded"), "V_m of eq. (17).")
      .def(
          "select_mode",
          [](TwoPointController& self, py::handle head, py::handle phi, py::handle modes) {
            const int n = self.model().n();
            return self.select_mode(to_vector<Vector3<double>>(head, "head", 3),
                                    to_vector<VectorN<double>>(phi, "phi", n), to_modes(modes, n));
          },
          py::arg("head"), py::arg("phi"), py::arg("modes"), "(index, V_m): the candidate of largest V_m.")
      .def(
          "regulated",
          [](const TwoPointController& self, py::handle head, py::handle phi) {
            return Eigen::VectorXd(self.regulated(to_vector<Vector3<double>>(head, "head", 3),
                                                  to_vector<VectorN<double>>(phi, "phi", self.model().n())));
          },
          py::arg("head"), py::arg("phi"), "w = (p_h, p_k).");

  py::class_<PiecewiseLinearTarget>(m, "Target", "Piecewise linear target from w0 through waypoints (eq. 21).")
      .def(py::init([](py::handle w0, const std::vector<double>& times, py::handle points) {
             auto p = Array::ensure(points);
             if (!p || p.ndim() != 2 || p.shape(1) != 6) throw std::invalid_argument("points must have shape (k, 6)");
             std::vector<Vector6<double>> pts;
             for (py::ssize_t i = 0; i < p.shape(0); ++i) {
               Vector6<double> v;
               for (int j = 0; j < 6; ++j) v(j) = p.at(i, j);
               if (!v.allFinite()) throw std::invalid_argument("points[" + std::to_string(i) + "] is not finite");
               pts.push_back(v);
             }
             return PiecewiseLinearTarget(to_vector<Vector6<double>>(w0, "w0", 6), times, pts);
           }),
           py::arg("w0"), py::arg("times"), py::arg("points"))
      .def(
          "at",
          [](const PiecewiseLinearTarget& self, double t) {
            Vector6<double> w, wd;
            self.at(t, w, wd);
            return py::make_tuple(Eigen::VectorXd(w), Eigen::VectorXd(wd));
          },
          py::arg("t"), "(w_d, w_d_dot) at time t.");

  py::class_<PredictiveModeSelector>(m, "PredictiveModeSelector",
                                     "Mode selection of eqs. (18)-(19) over a horizon of `steps` control periods.")
      .def(py::init([](const PlanarModeld& model, int wheel, int steps, double dt, int substeps, double joint_weight,
                       double stop_weight, double centre_weight, double error_weight, py::handle Kp, double kv,
                       py::handle ku, py::handle km, double c_phi, double u_lim, const std::string& redundancy,
                       bool scale_redundant, double joint_limit, double limit_margin, double limit_gain) {
             return PredictiveModeSelector(model, wheel,
                                           make_gains(Kp, kv, ku, km, c_phi, u_lim, redundancy, scale_redundant,
                                                      joint_limit, limit_margin, limit_gain),
                                           PredictionSettings{steps, dt, substeps, joint_weight, stop_weight,
                                                              centre_weight, error_weight});
           }),
           py::arg("model"), py::arg("wheel"), py::arg("steps") = 40, py::arg("dt") = 0.05, py::arg("substeps") = 1,
           py::arg("joint_weight") = 0.0, py::arg("stop_weight") = 0.0, py::arg("centre_weight") = 0.0,
           py::arg("error_weight") = 0.0, SNAKECPP_GAIN_ARGS)
      .def("select", selection_from_python<&PredictiveModeSelector::select>, py::arg("t"), py::arg("head"),
           py::arg("phi"), py::arg("modes"), py::arg("target"), py::arg("n"),
           "(index, J): the candidate of largest predicted J.")
      .def("select_unstopped", selection_from_python<&PredictiveModeSelector::select_unstopped>, py::arg("t"),
           py::arg("head"), py::arg("phi"), py::arg("modes"), py::arg("target"), py::arg("n"),
           "(index, J): the candidate of largest J among those eq. (20) does not stop now; (-1, -inf) if none.");

  py::class_<KinematicSimulator>(m, "KinematicSimulator", "RK4 integration of the switched model of eq. (4).")
      .def(py::init<const PlanarModeld&, int>(), py::arg("model"), py::arg("substeps") = 4)
      .def(
          "step",
          [](KinematicSimulator& self, py::handle head, py::handle phi, py::handle u, py::handle grounded, double dt) {
            const int n = self.model().n();
            if (!(dt > 0) || !std::isfinite(dt)) throw std::invalid_argument("dt must be finite and > 0");
            RobotState s{to_vector<Vector3<double>>(head, "head", 3), to_vector<VectorN<double>>(phi, "phi", n)};
            const double slip = self.step(s, to_vector<VectorN<double>>(u, "u", n), to_grounded(grounded, n), dt);
            return py::make_tuple(Eigen::Vector3d(s.head), Eigen::VectorXd(s.phi), slip);
          },
          py::arg("head"), py::arg("phi"), py::arg("u"), py::arg("grounded"), py::arg("dt"),
          "(head, phi, slip) after dt with u held; slip = largest grounded-wheel side velocity [m/s].")
      .def(
          "head_velocity",
          [](KinematicSimulator& self, py::handle head, py::handle phi, py::handle grounded, py::handle u) {
            const int n = self.model().n();
            double slip = 0;
            const auto v = self.head_velocity(to_vector<Vector3<double>>(head, "head", 3),
                                              to_vector<VectorN<double>>(phi, "phi", n), to_grounded(grounded, n),
                                              to_vector<VectorN<double>>(u, "u", n), &slip);
            return py::make_tuple(Eigen::Vector3d(v), slip);
          },
          py::arg("head"), py::arg("phi"), py::arg("grounded"), py::arg("u"));

  // --- configuration ---
  py::class_<config::Config>(m, "Config", "A parsed configuration (see the README, 'Configuration').")
      .def_property_readonly("n", [](const config::Config& c) { return c.robot.n; })
      .def_property_readonly("link_length", [](const config::Config& c) { return c.robot.link_length; })
      .def_property_readonly("joint_limit", [](const config::Config& c) { return c.robot.joint_limit; })
      .def_property_readonly("wheel", &config::Config::wheel)
      .def_property_readonly("dt", [](const config::Config& c) { return c.control.dt; })
      .def_property_readonly("t_sigma", [](const config::Config& c) { return c.control.t_sigma; })
      .def_property_readonly("horizon", [](const config::Config& c) { return c.control.horizon; })
      .def_property_readonly("duration", &config::Config::duration)
      .def_property_readonly("steps", &config::Config::steps)
      .def_property_readonly("source", [](const config::Config& c) { return c.source; })
      .def_property_readonly("initial_head", [](const config::Config& c) { return c.initial.head; })
      .def_property_readonly("initial_phi", [](const config::Config& c) { return c.initial.phi; })
      .def_property_readonly("modes_rules", [](const config::Config& c) {
        return py::make_tuple(c.modes.n_g, c.modes.n_l, c.modes.n_c);
      })
      .def_property_readonly("substeps", [](const config::Config& c) { return c.sim.substeps; })
      .def("section", [](const config::Config& c, const std::string& name) {
        // An extension section as a TOML string, for the Python parts that own it (tomllib parses it).
        std::ostringstream s;
        if (const toml::node* node = c.document.get(name))
          if (const toml::table* t = node->as_table()) s << *t;
        return s.str();
      }, py::arg("name"), "An extension section ([object], [engine], [mocap], ...) as TOML text ('' if absent).");
  m.def("load_config", &config::load_file, py::arg("path"), "Reads a config file; ValueError names a bad key.");
  m.def("parse_config", &config::parse, py::arg("text"), py::arg("source") = "", "Parses config TOML text.");

  // --- the control loop and its record ---
  py::class_<StepRecord>(m, "StepRecord", "One control step: one row of log.csv.")
      .def_readonly("step", &StepRecord::step)
      .def_readonly("t", &StepRecord::t)
      .def_property_readonly("w", [](const StepRecord& r) { return Eigen::VectorXd(r.w); })
      .def_property_readonly("w_d", [](const StepRecord& r) { return Eigen::VectorXd(r.w_d); })
      .def_property_readonly("error", [](const StepRecord& r) { return Eigen::VectorXd(r.error); })
      .def_property_readonly("phi", [](const StepRecord& r) { return Eigen::VectorXd(r.phi); })
      .def_property_readonly("u", [](const StepRecord& r) { return Eigen::VectorXd(r.u); })
      .def_readonly("mode", &StepRecord::mode)
      .def_property_readonly("grounded",
                             [](const StepRecord& r) { return from_grounded(r.grounded, static_cast<int>(r.phi.size())); })
      .def_readonly("V_m", &StepRecord::V_m)
      .def_readonly("V_u", &StepRecord::V_u)
      .def_readonly("J", &StepRecord::J)
      .def_readonly("stopped", &StepRecord::stopped)
      .def_property_readonly("status", [](const StepRecord& r) { return std::string(to_string(r.status)); })
      .def_readonly("selected", &StepRecord::selected)
      .def_readwrite("slip", &StepRecord::slip, "largest side slip over the step [m/s]; set by the engine");

  py::class_<ControlLoop>(m, "ControlLoop", "Mode selection every t_sigma and the controller every dt.")
      .def(py::init<const config::Config&>(), py::arg("config"))
      .def_property_readonly("model", &ControlLoop::model)
      .def_property_readonly("modes", [](const ControlLoop& self) {
        const int n = self.model().n();
        py::array_t<bool> out({static_cast<py::ssize_t>(self.modes().size()), static_cast<py::ssize_t>(n)});
        auto r = out.mutable_unchecked<2>();
        for (size_t c = 0; c < self.modes().size(); ++c)
          for (int i = 0; i < n; ++i) r(c, i) = self.modes()[c].test(i);
        return out;
      })
      .def_property_readonly("steps_per_mode", &ControlLoop::steps_per_mode)
      .def_property_readonly("target", &ControlLoop::target, py::return_value_policy::reference_internal)
      .def("initial_state", [](const ControlLoop& self) {
        const auto s = self.initial_state();
        return py::make_tuple(Eigen::Vector3d(s.head), Eigen::VectorXd(s.phi));
      })
      .def("reset", &ControlLoop::reset)
      .def(
          "step",
          [](ControlLoop& self, py::handle head, py::handle phi) {
            return self.step(to_vector<Vector3<double>>(head, "head", 3),
                             to_vector<VectorN<double>>(phi, "phi", self.model().n()));
          },
          py::arg("head"), py::arg("phi"), "One control step from the measured state; returns a StepRecord.");

  py::class_<LogWriter>(m, "LogWriter", "Writes log.csv, one flushed row per step.")
      .def(py::init<const std::string&, int, std::vector<std::string>>(), py::arg("path"), py::arg("n"),
           py::arg("extra") = std::vector<std::string>{})
      .def("write", &LogWriter::write, py::arg("record"), py::arg("extra") = std::vector<double>{})
      .def("close", &LogWriter::close);
  m.def("log_columns", &log_columns, py::arg("n"), py::arg("extra") = std::vector<std::string>{});

  m.def(
      "run_kinematic",
      [](const config::Config& cfg, const std::string& log_path, const std::function<void(int, int)>& progress,
         int every) {
        KinematicExperiment exp(cfg);
        LogWriter log(log_path, cfg.robot.n, {"x_com", "y_com"});
        py::gil_scoped_release release;
        while (exp.running()) {
          const StepRecord& rec = exp.step();
          // The centre of mass at the measured state of this row (before the step's motion).
          const auto com = exp.loop().model().centre_of_mass(
              Eigen::Map<const Vector3<double>>(rec.w.data()), rec.phi);
          log.write(rec, {com(0), com(1)});
          if (progress && every > 0 && (exp.done() % every == 0 || !exp.running())) {
            py::gil_scoped_acquire acquire;
            progress(exp.done(), exp.steps());
          }
        }
        return static_cast<int>(exp.loop().modes().size());
      },
      py::arg("config"), py::arg("log_path"), py::arg("progress") = nullptr, py::arg("every") = 20,
      "Runs the experiment on the kinematic simulator, writing log.csv; returns the candidate count.");
}

}  // namespace snakecpp::python
