// Bindings of the planar controller (control/two_point_controller.hpp), the target, the predictive selection, the
// kinematic simulator, the set-down at a mode switch and the planar loop, engine and runner (loop_bindings.hpp).
#include "loop_bindings.hpp"
#include "snakecpp/control/mode_selection.hpp"
#include "snakecpp/control/set_down.hpp"
#include "snakecpp/control/two_point_controller.hpp"
#include "snakecpp/planar/simulator.hpp"

namespace snakecpp::python {

namespace {

Redundancy redundancy_of(const std::string& r) {
  if (r != "gradient" && r != "clamped")
    throw std::invalid_argument("redundancy = \"" + r + "\" is not allowed: need \"gradient\" or \"clamped\"");
  return r == "clamped" ? Redundancy::clamped : Redundancy::gradient;
}

/// ControllerGains from the keyword arguments (each default is ControllerGains{}'s, see gains_args).
ControllerGains make_gains(ArrayLike Kp, double kv, ArrayLike ku, ArrayLike km, double c_phi, double u_lim,
                           const std::string& redundancy, bool scale_redundant, double joint_limit,
                           double limit_margin, double limit_gain) {
  ControllerGains g;
  Array kp = Array::ensure(Kp);
  if (kp && kp.ndim() == 0) g.Kp.setConstant(kp.at());
  else g.Kp = to_vector<Vector6<double>>(Kp, "Kp", 6);
  g.kv = kv;
  g.ku = to_vector<Vector3<double>>(ku, "ku", 3);
  g.km = to_vector<Vector2<double>>(km, "km", 2);
  g.c_phi = c_phi;
  g.u_lim = u_lim;
  g.redundancy = redundancy_of(redundancy);
  g.scale_redundant = scale_redundant;
  g.joint_limit = joint_limit;
  g.limit_margin = limit_margin;
  g.limit_gain = limit_gain;
  g.validate();
  return g;
}

/// The gain keyword arguments with the defaults of ControllerGains (the one place they are written).
#define SNAKECPP_GAIN_ARGS(d)                                                                                    \
  py::arg("Kp") = (d).Kp(0), py::arg("kv") = (d).kv, py::arg("ku") = Eigen::Vector3d((d).ku),                  \
  py::arg("km") = Eigen::Vector2d((d).km), py::arg("c_phi") = (d).c_phi, py::arg("u_lim") = (d).u_lim,         \
  py::arg("redundancy") = std::string(to_string((d).redundancy)), py::arg("scale_redundant") = (d).scale_redundant, \
  py::arg("joint_limit") = (d).joint_limit, py::arg("limit_margin") = (d).limit_margin,                          \
  py::arg("limit_gain") = (d).limit_gain

const char* kGainsDoc =
    "Gains (defaults: the paper's, Section V): Kp = diagonal of K_p [1/s], one number or 6; kv = k_v; ku = "
    "k_{u,1..3} of eq. (12); km = k_{m,1..2} of eq. (17); c_phi of eq. (13) [rad]; u_lim of eq. (20) [rad/s], 0 = "
    "off; redundancy = \"gradient\" (eq. 9) or \"clamped\" (hard joint limits, with joint_limit [rad], "
    "limit_margin [rad], limit_gain [1/s]); scale_redundant: scale the redundant input into the headroom under u_lim.";

/// SetDown (control/set_down.hpp) for masks of n wheels.
struct PySetDown {
  int n;
  SetDown sd;
};

/// A selection of PredictiveModeSelector with the state and candidates taken from Python objects.
template <std::pair<int, double> (PredictiveModeSelector<PlanarModeld>::*Select)(
    double, const RobotState&, const std::vector<Grounded>&, const PiecewiseLinearTarget&)>
std::pair<int, double> selection_from_python(PredictiveModeSelector<PlanarModeld>& self, double t, ArrayLike head,
                                             ArrayLike phi, ArrayLike modes, const PiecewiseLinearTarget& target,
                                             int n) {
  RobotState s{to_vector<Vector3<double>>(head, "head", 3), to_vector<VectorN<double>>(phi, "phi", n)};
  return (self.*Select)(t, s, to_modes(modes, n), target);
}

}  // namespace

void bind_control(py::module_& m) {
  const ControllerGains d;
  bind_control_input<6>(m, "ControlInput");

  py::class_<TwoPointController>(
      m, "TwoPointController",
      (std::string("The controller of eq. (9) with the redundant input (12)-(16) and the input constraint (20), ") +
       "for the second control point at wheel `wheel` (0-based). " + kGainsDoc)
          .c_str())
      .def(py::init([](const PlanarModeld& model, int wheel, ArrayLike Kp, double kv, ArrayLike ku, ArrayLike km,
                       double c_phi, double u_lim, const std::string& redundancy, bool scale_redundant,
                       double joint_limit, double limit_margin, double limit_gain) {
             return TwoPointController(model, wheel,
                                       make_gains(Kp, kv, ku, km, c_phi, u_lim, redundancy, scale_redundant,
                                                  joint_limit, limit_margin, limit_gain));
           }),
           py::arg("model"), py::arg("wheel"), SNAKECPP_GAIN_ARGS(d),
           (std::string("The controller of `model` (a PlanarModel) with the second control point p_k at wheel "
                        "`wheel`, 0 <= wheel <= n - 1. ") +
            kGainsDoc + " Raises ValueError for a wheel or a gain out of range.")
               .c_str())
      .def_property_readonly("wheel", &TwoPointController::wheel, "wheel of the second control point")
      .def(
          "input",
          [](TwoPointController& self, ArrayLike head, ArrayLike phi, ArrayLike grounded, ArrayLike w_d,
             ArrayLike w_d_dot) {
            const int n = self.model().n();
            return self.input(to_vector<Vector3<double>>(head, "head", 3), to_vector<VectorN<double>>(phi, "phi", n),
                              to_grounded(grounded, n), to_vector<Vector6<double>>(w_d, "w_d", 6),
                              to_vector<Vector6<double>>(w_d_dot, "w_d_dot", 6));
          },
          py::arg("head"), py::arg("phi"), py::arg("grounded"), py::arg("w_d"), py::arg("w_d_dot"),
          "Eq. (9) with the input constraint (20) for mode `grounded`. head: p_h = (x_h, y_h, theta_h) [m, m, rad]; "
          "phi: (n,) yaw angles [rad]; grounded: bool (n,), true = grounded; w_d, w_d_dot: the target w = (p_h, p_k) "
          "of eq. (7) and its rate, 6 values each. Returns a ControlInput (u, stopped, status, error, V_m, V_u, ...).")
      .def(
          "subtask_cost",
          [](TwoPointController& self, ArrayLike head, ArrayLike phi, ArrayLike grounded) {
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
          [](TwoPointController& self, ArrayLike head, ArrayLike phi, ArrayLike grounded) {
            const int n = self.model().n();
            return self.mode_cost(to_vector<Vector3<double>>(head, "head", 3),
                                  to_vector<VectorN<double>>(phi, "phi", n), to_grounded(grounded, n));
          },
          py::arg("head"), py::arg("phi"), py::arg("grounded"), "V_m of eq. (17) for mode `grounded`.")
      .def(
          "select_mode",
          [](TwoPointController& self, ArrayLike head, ArrayLike phi, ArrayLike modes) {
            const int n = self.model().n();
            return self.select_mode(to_vector<Vector3<double>>(head, "head", 3),
                                    to_vector<VectorN<double>>(phi, "phi", n), to_modes(modes, n));
          },
          py::arg("head"), py::arg("phi"), py::arg("modes"),
          "(index, V_m): the candidate of largest V_m, eq. (18) with t_p = t_k. modes: bool (count, n).")
      .def(
          "regulated",
          [](const TwoPointController& self, ArrayLike head, ArrayLike phi) {
            return Eigen::VectorXd(self.regulated(to_vector<Vector3<double>>(head, "head", 3),
                                                  to_vector<VectorN<double>>(phi, "phi", self.model().n())));
          },
          py::arg("head"), py::arg("phi"), "w = (p_h, p_k) of eq. (7), angles not wrapped.");

  py::class_<PiecewiseLinearTarget>(m, "Target",
                                    "A piecewise linear target from w0 through waypoints (eq. 21 is one segment); "
                                    "angles move along the shorter way.")
      .def(py::init([](ArrayLike w0, const std::vector<double>& times, ArrayLike points) {
             auto p = Array::ensure(points);
             if (!p || p.ndim() != 2 || p.shape(1) != 6) throw std::invalid_argument("points must have shape (k, 6)");
             std::vector<Vector6<double>> pts;
             for (py::ssize_t i = 0; i < p.shape(0); ++i) {
               Vector6<double> v;
               for (int j = 0; j < 6; ++j) check_entry(v(j) = p.at(i, j), "points[" + std::to_string(i) + "]", j);
               pts.push_back(v);
             }
             return PiecewiseLinearTarget(to_vector<Vector6<double>>(w0, "w0", 6), times, pts);
           }),
           py::arg("w0"), py::arg("times"), py::arg("points"),
           "A target from w0 (6,) = (x_h, y_h, theta_h, x_k, y_k, theta_k) [m, m, rad, m, m, rad] at t = 0 through "
           "points[i] (k, 6) at times[i] [s] (k values, strictly increasing, > 0); constant after the last knot.")
      .def(
          "at",
          [](const PiecewiseLinearTarget& self, double t) {
            Vector6<double> w, wd;
            self.at(t, w, wd);
            return py::make_tuple(Eigen::VectorXd(w), Eigen::VectorXd(wd));
          },
          py::arg("t"), "(w_d, w_d_dot) at time t [s].")
      .def_property_readonly("end_time", &PiecewiseLinearTarget::end_time, "the last knot's time [s]");

  using Selector = PredictiveModeSelector<PlanarModeld>;
  const PredictionSettings p;
  py::class_<Selector>(m, "PredictiveModeSelector",
                       "Mode selection of eqs. (18)-(19) over a horizon of `steps` control periods of `dt` [s], "
                       "with the optional penalties joint_weight, stop_weight, centre_weight, error_weight [1/m], "
                       "speed_weight [s/rad] beyond speed_free [rad/s], vm_weight below vm_floor; "
                       "the gains as TwoPointController's.")
      .def(py::init([](const PlanarModeld& model, int wheel, int steps, double dt, int substeps, double joint_weight,
                       double stop_weight, double centre_weight, double error_weight, double speed_weight,
                       double speed_free, double vm_floor, double vm_weight, ArrayLike Kp, double kv,
                       ArrayLike ku, ArrayLike km, double c_phi, double u_lim, const std::string& redundancy,
                       bool scale_redundant, double joint_limit, double limit_margin, double limit_gain) {
             return Selector(model, wheel,
                             make_gains(Kp, kv, ku, km, c_phi, u_lim, redundancy, scale_redundant, joint_limit,
                                        limit_margin, limit_gain),
                             PredictionSettings{steps, dt, substeps, joint_weight, stop_weight, centre_weight,
                                                error_weight, speed_weight, speed_free, vm_floor, vm_weight});
           }),
           py::arg("model"), py::arg("wheel"), py::arg("steps") = p.steps, py::arg("dt") = p.dt,
           py::arg("substeps") = p.substeps, py::arg("joint_weight") = p.joint_weight,
           py::arg("stop_weight") = p.stop_weight, py::arg("centre_weight") = p.centre_weight,
           py::arg("error_weight") = p.error_weight, py::arg("speed_weight") = p.speed_weight,
           py::arg("speed_free") = p.speed_free, py::arg("vm_floor") = p.vm_floor,
           py::arg("vm_weight") = p.vm_weight, SNAKECPP_GAIN_ARGS(d),
           (std::string("A selector for `model` and the second control point at `wheel` that predicts each candidate "
                        "with its own controller and simulator: steps = the horizon t_p - t_k of eq. (19) in control "
                        "periods (0 = the paper's t_p = t_k, at most 10^4), dt the control period [s] (> 0), substeps "
                        "RK4 steps per period; joint_weight: the worst predicted excursion beyond c_phi; stop_weight: "
                        "the fraction of stopped steps; centre_weight: sum phi_k^2 at the horizon's end; "
                        "error_weight [1/m]: the largest predicted position error; speed_weight [s/rad]: the mean "
                        "joint speed beyond speed_free [rad/s]; vm_weight: the fraction of steps with V_m (eq. 17) "
                        "below vm_floor. All weights 0 (the defaults) is the paper's selection. ") +
            kGainsDoc)
               .c_str())
      .def("select", selection_from_python<&Selector::select>, py::arg("t"), py::arg("head"), py::arg("phi"),
           py::arg("modes"), py::arg("target"), py::arg("n"), "(index, J): the candidate of largest predicted J.")
      .def("select_unstopped", selection_from_python<&Selector::select_unstopped>, py::arg("t"), py::arg("head"),
           py::arg("phi"), py::arg("modes"), py::arg("target"), py::arg("n"),
           "(index, J): the candidate of largest J among those eq. (20) does not stop now; (-1, -inf) if none.");

  py::class_<KinematicSimulator>(m, "KinematicSimulator", "RK4 integration of the switched model of eq. (4).")
      .def(py::init<const PlanarModeld&, int>(), py::arg("model"), py::arg("substeps") = 4,
           "RK4 of eq. (4) for `model` with `substeps` (1..1000) steps per call of step(); the head rate is the "
           "least-squares solution of the grounded wheels' constraints, eq. (2).")
      .def(
          "step",
          [](KinematicSimulator& self, ArrayLike head, ArrayLike phi, ArrayLike u, ArrayLike grounded, double dt) {
            const int n = self.model().n();
            if (!(dt > 0) || !std::isfinite(dt) || dt > 10) throw std::invalid_argument("dt must be in (0, 10] s");
            RobotState s{to_vector<Vector3<double>>(head, "head", 3), to_vector<VectorN<double>>(phi, "phi", n)};
            const double slip = self.step(s, to_vector<VectorN<double>>(u, "u", n), to_grounded(grounded, n), dt);
            return py::make_tuple(Eigen::Vector3d(s.head), Eigen::VectorXd(s.phi), slip);
          },
          py::arg("head"), py::arg("phi"), py::arg("u"), py::arg("grounded"), py::arg("dt"),
          "(head, phi, slip) after dt [s] with u [rad/s] held; slip = largest grounded-wheel side velocity [m/s].")
      .def(
          "head_velocity",
          [](KinematicSimulator& self, ArrayLike head, ArrayLike phi, ArrayLike grounded, ArrayLike u) {
            const int n = self.model().n();
            double slip = 0;
            const auto v = self.head_velocity(to_vector<Vector3<double>>(head, "head", 3),
                                              to_vector<VectorN<double>>(phi, "phi", n), to_grounded(grounded, n),
                                              to_vector<VectorN<double>>(u, "u", n), &slip);
            return py::make_tuple(Eigen::Vector3d(v), slip);
          },
          py::arg("head"), py::arg("phi"), py::arg("grounded"), py::arg("u"),
          "(p_h_dot, slip): the least-squares head velocity of the grounded constraints and their residual.");

  py::class_<PySetDown>(m, "SetDown",
                        "The set-down at a mode switch ([modes] set_down, control/set_down.hpp): for set_down seconds "
                        "after a switch the wheels grounded in the old or the new mode are commanded down, then the "
                        "new mode's; a switch during a set-down keeps every wheel down at that moment. For models "
                        "of n wheels (the 3D model's too).")
      .def(py::init([](int n, double set_down) {
             if (n < 1 || n > kMaxWheels)
               throw std::invalid_argument("SetDown: n = " + std::to_string(n) + " must be 1..32");
             return PySetDown{n, SetDown(set_down)};
           }),
           py::arg("n"), py::arg("set_down"), "A set-down of set_down [s] (0: the switch at once) for n wheels.")
      .def(
          "reset", [](PySetDown& self, ArrayLike grounded) { self.sd.reset(to_grounded(grounded, self.n)); },
          py::arg("grounded"), "The wheels stand as `grounded` (bool, n); no set-down under way.")
      .def(
          "command",
          [](PySetDown& self, double t, ArrayLike grounded) {
            return from_grounded(self.sd.command(t, to_grounded(grounded, self.n)), self.n);
          },
          py::arg("t"), py::arg("grounded"),
          "The controller runs mode `grounded` from time t [s] on (a new mode starts a set-down at t); returns the "
          "wheels commanded down at t (bool, n).")
      .def(
          "down", [](const PySetDown& self, double t) { return from_grounded(self.sd.down(t), self.n); },
          py::arg("t"), "The wheels commanded down at time t [s] (not before the last command), bool (n,).")
      .def(
          "setting_down", [](const PySetDown& self, double t) { return self.sd.setting_down(t); }, py::arg("t"),
          "True while a set-down is under way at time t [s].")
      .def_property_readonly(
          "mode", [](const PySetDown& self) { return from_grounded(self.sd.mode(), self.n); },
          "The mode of the last command (bool, n).")
      .def_property_readonly(
          "set_down", [](const PySetDown& self) { return self.sd.set_down(); }, "The set-down [s].");

  bind_step_record<6>(m, "StepRecord");
  bind_loop<PlanarModeld>(m, "planar");
}

}  // namespace snakecpp::python
