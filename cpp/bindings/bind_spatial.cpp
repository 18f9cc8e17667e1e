// Bindings of the 3D head-and-tail model (cpp/include/snakecpp/spatial/): submodule snakecpp._core.spatial.
#include "common.hpp"
#include "snakecpp/spatial/spatial_config.hpp"
#include "snakecpp/spatial/spatial_controller.hpp"
#include "snakecpp/spatial/spatial_loop.hpp"
#include "snakecpp/spatial/spatial_modes.hpp"
#include "snakecpp/spatial/spatial_model.hpp"
#include "snakecpp/spatial/spatial_simulator.hpp"

namespace snakecpp::python {

namespace {
using namespace snakecpp::spatial;

Vector6<double> v6(py::handle h, const char* name) { return to_vector<Vector6<double>>(h, name, 6); }
Vector12<double> v12(py::handle h, const char* name) { return to_vector<Vector12<double>>(h, name, 12); }
JointVector<double> vj(py::handle h, const char* name, int n_j) { return to_vector<JointVector<double>>(h, name, n_j); }

}  // namespace

void bind_spatial(py::module_& parent) {
  py::module_ m = parent.def_submodule("spatial", "The 3D head-and-tail model of the appendix (eqs. 22-25).");

  py::class_<SpatialModeld>(m, "SpatialModel",
                            "3D model: n wheels, link length l, n_h pitch joints raising the head, n_t the tail.")
      .def(py::init<int, double, int, int>(), py::arg("n"), py::arg("link_length"), py::arg("n_h"), py::arg("n_t"))
      .def_property_readonly("n", &SpatialModeld::n)
      .def_property_readonly("link_length", &SpatialModeld::link_length)
      .def_property_readonly("n_h", &SpatialModeld::n_h)
      .def_property_readonly("n_t", &SpatialModeld::n_t)
      .def_property_readonly("n_s", &SpatialModeld::n_s)
      .def_property_readonly("n_j", &SpatialModeld::n_j)
      .def_property_readonly("first_ground_wheel", &SpatialModeld::first_ground_wheel)
      .def_property_readonly("last_ground_wheel", &SpatialModeld::last_ground_wheel)
      .def("pitch_column", &SpatialModeld::pitch_column, py::arg("i"),
           "Column of pitch joint i (0-based) in phi_bar, -1 if held at 0.")
      .def(
          "tail_pose",
          [](const SpatialModeld& s, py::handle head, py::handle q) {
            return Eigen::VectorXd(s.tail_pose(v6(head, "head"), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("head"), py::arg("phi_bar"), "Tail pose (x, y, z, roll, pitch, yaw).")
      .def(
          "regulated",
          [](const SpatialModeld& s, py::handle head, py::handle q) {
            return Eigen::VectorXd(s.regulated(v6(head, "head"), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("head"), py::arg("phi_bar"), "w_bar = (head pose, tail pose), 12 values.")
      .def(
          "wheel_positions",
          [](const SpatialModeld& s, py::handle head, py::handle q) {
            return Eigen::MatrixX3d(s.wheel_positions(v6(head, "head"), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("head"), py::arg("phi_bar"), "(n, 3) axle centres.")
      .def(
          "body_points",
          [](const SpatialModeld& s, py::handle head, py::handle q) {
            return Eigen::MatrixX3d(s.body_points(v6(head, "head"), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("head"), py::arg("phi_bar"), "(2n + 1, 3) head tip, joints, tail end.")
      .def(
          "middle_pose",
          [](const SpatialModeld& s, py::handle head, py::handle q) {
            return Eigen::Vector3d(s.middle_pose(v6(head, "head"), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("head"), py::arg("phi_bar"), "(x, y, yaw) of wheel g0 and the middle.")
      .def(
          "floor_violation",
          [](const SpatialModeld& s, py::handle head, py::handle q) {
            return s.floor_violation(v6(head, "head"), vj(q, "phi_bar", s.n_j()));
          },
          py::arg("head"), py::arg("phi_bar"), "|z| of wheel g0 + |roll| + |pitch| of the middle.")
      .def(
          "place",
          [](const SpatialModeld& s, py::handle middle, py::handle q) {
            return Eigen::VectorXd(
                s.place(to_vector<Vector3<double>>(middle, "middle", 3), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("middle"), py::arg("phi_bar"), "Head pose with the middle flat at (x, y, yaw).")
      .def(
          "project",
          [](const SpatialModeld& s, py::handle head, py::handle q) {
            return Eigen::VectorXd(s.project(v6(head, "head"), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("head"), py::arg("phi_bar"), "The nearest head pose with the middle on the floor.")
      .def(
          "head_constraints",
          [](const SpatialModeld& s, py::handle head, py::handle q, py::handle g) {
            MatrixAprime<double> A;
            MatrixBprime<double> B;
            s.head_constraints(v6(head, "head"), vj(q, "phi_bar", s.n_j()), to_grounded(g, s.n()), A, B);
            return py::make_tuple(Eigen::MatrixXd(A), Eigen::MatrixXd(B));
          },
          py::arg("head"), py::arg("phi_bar"), py::arg("grounded"), "(A', B') of eq. (22).")
      .def(
          "tail_jacobians",
          [](const SpatialModeld& s, py::handle head, py::handle q) {
            Matrix6<double> J1;
            Matrix6J<double> J2;
            s.tail_jacobians(v6(head, "head"), vj(q, "phi_bar", s.n_j()), J1, J2);
            return py::make_tuple(Eigen::MatrixXd(J1), Eigen::MatrixXd(J2));
          },
          py::arg("head"), py::arg("phi_bar"), "(J1', J2') of eq. (23).")
      .def(
          "two_point_matrices",
          [](const SpatialModeld& s, py::handle head, py::handle q, py::handle g) {
            MatrixAbar<double> A;
            MatrixBbar<double> B;
            s.two_point_matrices(v6(head, "head"), vj(q, "phi_bar", s.n_j()), to_grounded(g, s.n()), A, B);
            return py::make_tuple(Eigen::MatrixXd(A), Eigen::MatrixXd(B));
          },
          py::arg("head"), py::arg("phi_bar"), py::arg("grounded"), "(A_bar, B_bar) of eq. (25).");

  m.def(
      "candidate_modes",
      [](const SpatialModeld& model, int n_g, int n_l, int n_c, bool pin_ends) {
        return from_modes(spatial_candidate_modes(model, SpatialModeRules{n_g, n_l, n_c, pin_ends}), model.n());
      },
      py::arg("model"), py::arg("n_g") = 4, py::arg("n_l") = 4, py::arg("n_c") = 2, py::arg("pin_ends") = true,
      "Candidate modes over the grounded middle: bool (count, n), true = grounded.");

  py::class_<SpatialGains>(m, "SpatialGains", "Gains of eq. (9)-(20) for the 3D model.")
      .def(py::init<>())
      .def_property(
          "Kp", [](const SpatialGains& g) { return Eigen::VectorXd(g.Kp); },
          [](SpatialGains& g, py::handle v) { g.Kp = v12(v, "Kp"); })
      .def_readwrite("kv", &SpatialGains::kv)
      .def_property(
          "ku", [](const SpatialGains& g) { return Eigen::Vector3d(g.ku); },
          [](SpatialGains& g, py::handle v) { g.ku = to_vector<Vector3<double>>(v, "ku", 3); })
      .def_property(
          "km", [](const SpatialGains& g) { return Eigen::Vector2d(g.km); },
          [](SpatialGains& g, py::handle v) { g.km = to_vector<Vector2<double>>(v, "km", 2); })
      .def_readwrite("c_phi", &SpatialGains::c_phi)
      .def_readwrite("u_lim", &SpatialGains::u_lim)
      .def_readwrite("fd_step", &SpatialGains::fd_step)
      .def("validate", &SpatialGains::validate);

  py::class_<SpatialController>(m, "SpatialController", "The controller of eq. (9) on the 3D model.")
      .def(py::init<const SpatialModeld&, const SpatialGains&>(), py::arg("model"), py::arg("gains"))
      .def(
          "input",
          [](SpatialController& c, py::handle head, py::handle q, py::handle g, py::handle w_d, py::handle w_d_dot) {
            const int nj = c.model().n_j();
            return input_dict(c.input(v6(head, "head"), vj(q, "phi_bar", nj), to_grounded(g, c.model().n()),
                                      v12(w_d, "w_d"), v12(w_d_dot, "w_d_dot")));
          },
          py::arg("head"), py::arg("phi_bar"), py::arg("grounded"), py::arg("w_d"), py::arg("w_d_dot"),
          "dict: u, u_raw, stopped, status, error, V_u, V_m, s_min_A, s_min_B.")
      .def(
          "subtask_cost",
          [](SpatialController& c, py::handle head, py::handle q, py::handle g) {
            JointVector<double> eta;
            const double v = c.subtask_cost(v6(head, "head"), vj(q, "phi_bar", c.model().n_j()),
                                            to_grounded(g, c.model().n()), &eta);
            return py::make_tuple(v, Eigen::VectorXd(eta));
          },
          py::arg("head"), py::arg("phi_bar"), py::arg("grounded"), "(V_u, eta) of eq. (12).")
      .def(
          "mode_cost",
          [](SpatialController& c, py::handle head, py::handle q, py::handle g) {
            return c.mode_cost(v6(head, "head"), vj(q, "phi_bar", c.model().n_j()), to_grounded(g, c.model().n()));
          },
          py::arg("head"), py::arg("phi_bar"), py::arg("grounded"), "V_m of eq. (17).")
      .def(
          "select_mode",
          [](SpatialController& c, py::handle head, py::handle q, py::handle modes) {
            const auto ms = to_modes(modes, c.model().n());
            const auto r = c.select_mode(v6(head, "head"), vj(q, "phi_bar", c.model().n_j()), ms);
            return py::make_tuple(r.first, r.second);
          },
          py::arg("head"), py::arg("phi_bar"), py::arg("modes"), "(index, V_m) of the best mode.");

  py::class_<SpatialSimulator>(m, "SpatialSimulator", "RK4 kinematic simulator of the 3D model.")
      .def(py::init<const SpatialModeld&, int, bool>(), py::arg("model"), py::arg("substeps") = 4,
           py::arg("project") = true)
      .def(
          "step",
          [](SpatialSimulator& s, py::handle head, py::handle q, py::handle u, py::handle g, double dt) {
            const int nj = s.model().n_j();
            SpatialState st{v6(head, "head"), vj(q, "phi_bar", nj)};
            const double slip = s.step(st, vj(u, "u", nj), to_grounded(g, s.model().n()), dt);
            return py::make_tuple(Eigen::VectorXd(st.head), Eigen::VectorXd(st.phi_bar), slip);
          },
          py::arg("head"), py::arg("phi_bar"), py::arg("u"), py::arg("grounded"), py::arg("dt"),
          "(head, phi_bar, slip) after dt with u held.")
      .def_property_readonly("max_drift", &SpatialSimulator::max_drift);

  py::class_<SpatialConfig>(m, "SpatialConfig", "A config with a [spatial] section (spatial_config.hpp).")
      .def_readonly("n_h", &SpatialConfig::n_h)
      .def_readonly("n_t", &SpatialConfig::n_t)
      .def_readonly("pitch", &SpatialConfig::pitch)
      .def_property_readonly("middle", [](const SpatialConfig& c) { return Eigen::Vector3d(c.middle); })
      .def_readonly("target_type", &SpatialConfig::target_type)
      .def_readonly("handle_height", &SpatialConfig::handle_height)
      .def_readonly("grip_time", &SpatialConfig::grip_time)
      .def_readonly("distance", &SpatialConfig::distance)
      .def_readonly("reselect_on_stop", &SpatialConfig::reselect_on_stop)
      .def_property_readonly("n", [](const SpatialConfig& c) { return c.core.robot.n; })
      .def_property_readonly("link_length", [](const SpatialConfig& c) { return c.core.robot.link_length; })
      .def_property_readonly("joint_limit", [](const SpatialConfig& c) { return c.core.robot.joint_limit; })
      .def_property_readonly("dt", [](const SpatialConfig& c) { return c.core.control.dt; })
      .def_property_readonly("t_sigma", [](const SpatialConfig& c) { return c.core.control.t_sigma; })
      .def_property_readonly("duration", &SpatialConfig::duration)
      .def_property_readonly("steps", &SpatialConfig::steps)
      .def("model", &SpatialConfig::model)
      .def("gains", &SpatialConfig::gains)
      .def("modes", [](const SpatialConfig& c) { return from_modes(c.modes(c.model()), c.core.robot.n); })
      .def("initial_state", [](const SpatialConfig& c) {
        const SpatialState s = c.initial_state(c.model());
        return py::make_tuple(Eigen::VectorXd(s.head), Eigen::VectorXd(s.phi_bar));
      });

  m.def("load_config", &load_spatial_file, py::arg("path"), "Reads a TOML config with a [spatial] section.");
  m.def("parse_config", &parse_spatial_text, py::arg("text"), py::arg("source") = "",
        "Parses TOML text with a [spatial] section.");

  py::class_<SpatialLoop>(m, "SpatialLoop", "The closed loop in ideal kinematics, one control period per step().")
      .def(py::init([](const SpatialConfig& c) {
             const SpatialModeld model = c.model();
             return new SpatialLoop(model, c.gains(), c.modes(model), c.target(model), c.initial_state(model),
                                    c.loop());
           }),
           py::arg("config"))
      .def(
          "step",
          [](SpatialLoop& loop) {
            const SpatialStepRecord& r = loop.step();
            const int n = loop.controller().model().n();
            py::dict d;
            d["t"] = r.t;
            d["head"] = Eigen::VectorXd(r.head);
            d["tail"] = Eigen::VectorXd(r.tail);
            d["w_d"] = Eigen::VectorXd(r.w_d);
            d["error"] = Eigen::VectorXd(r.error);
            d["phi_bar"] = Eigen::VectorXd(r.phi_bar);
            d["u"] = Eigen::VectorXd(r.u);
            d["mode"] = r.mode;
            d["grounded"] = from_grounded(r.grounded, n);
            d["V_m"] = r.V_m;
            d["V_u"] = r.V_u;
            d["stopped"] = r.stopped;
            d["status"] = std::string(to_string(r.status));
            d["slip"] = r.slip;
            return d;
          },
          "Advances one period; returns the record of what the controller saw and did.")
      .def_property_readonly("time", &SpatialLoop::time)
      .def_property_readonly("max_drift", [](const SpatialLoop& l) { return l.simulator().max_drift(); })
      .def_property_readonly("candidates", [](const SpatialLoop& l) { return static_cast<int>(l.modes().size()); })
      .def_property_readonly("end_time", [](const SpatialLoop& l) { return l.target().end_time(); });
}

}  // namespace snakecpp::python
