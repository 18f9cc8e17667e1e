// Bindings of the 3D head-and-tail model (cpp/include/snakecpp/spatial/): submodule snakecpp._core.spatial.
#include "loop_bindings.hpp"
#include "snakecpp/control/spatial_controller.hpp"
#include "snakecpp/math/rpy.hpp"
#include "snakecpp/spatial/modes.hpp"
#include "snakecpp/spatial/model.hpp"
#include "snakecpp/spatial/simulator.hpp"

namespace snakecpp::python {

namespace {
using namespace snakecpp::spatial;

Vector6<double> v6(py::handle h, const char* name) { return to_vector<Vector6<double>>(h, name, 6); }
Vector12<double> v12(py::handle h, const char* name) { return to_vector<Vector12<double>>(h, name, 12); }
JointVector<double> vj(py::handle h, const char* name, int n_j) { return to_vector<JointVector<double>>(h, name, n_j); }

}  // namespace

void bind_spatial(py::module_& parent) {
  py::module_ m = parent.attr("spatial");  // created in module.cpp

  py::class_<SpatialModeld>(m, "SpatialModel",
                            "3D model: n wheels, link length l, n_h pitch joints raising the head, n_t the tail.")
      .def(py::init<int, double, int, int>(), py::arg("n"), py::arg("link_length"), py::arg("n_h"), py::arg("n_t"),
           "The 3D model of the appendix (eqs. 22-25): n wheels (4..MAX_WHEELS), link length l [m] (> 0), n_h pitch "
           "joints raising the head and n_t raising the tail (the paper's n - n_s); the grounded middle must keep "
           "at least 3 wheels. phi_bar has n_j = n + n_h + n_t entries: yaw 0..n-1, head pitch, tail pitch "
           "(docs/spatial_model.md). Raises ValueError naming the argument.")
      .def_property_readonly("n", &SpatialModeld::n, "number of wheels n")
      .def_property_readonly("link_length", &SpatialModeld::link_length, "link length l [m]")
      .def_property_readonly("n_h", &SpatialModeld::n_h, "pitch joints raising the head (the paper's n_h)")
      .def_property_readonly("n_t", &SpatialModeld::n_t, "pitch joints raising the tail (n - n_s)")
      .def_property_readonly("n_s", &SpatialModeld::n_s, "the paper's n_s (1-based first tail pitch joint): n - n_t")
      .def_property_readonly("n_j", &SpatialModeld::n_j, "entries of phi_bar: n + n_h + n_t")
      .def_property_readonly("first_ground_wheel", &SpatialModeld::first_ground_wheel,
                             "first wheel of the grounded middle g0 (0-based): max(n_h - 1, 0)")
      .def_property_readonly("last_ground_wheel", &SpatialModeld::last_ground_wheel,
                             "last wheel of the grounded middle g1 (0-based): n - 1 - n_t")
      .def("pitch_column", &SpatialModeld::pitch_column, py::arg("i"),
           "Column of pitch joint i (0-based) in phi_bar, -1 if held at 0.")
      .def(
          "tail_pose",
          [](const SpatialModeld& s, ArrayLike head, ArrayLike q) {
            return Eigen::VectorXd(s.tail_pose(v6(head, "head"), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("head"), py::arg("phi_bar"), "Tail pose (x, y, z, roll, pitch, yaw).")
      .def(
          "regulated",
          [](const SpatialModeld& s, ArrayLike head, ArrayLike q) {
            return Eigen::VectorXd(s.regulated(v6(head, "head"), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("head"), py::arg("phi_bar"), "w_bar = (head pose, tail pose), 12 values.")
      .def(
          "wheel_positions",
          [](const SpatialModeld& s, ArrayLike head, ArrayLike q) {
            return Eigen::MatrixX3d(s.wheel_positions(v6(head, "head"), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("head"), py::arg("phi_bar"), "(n, 3) axle centres.")
      .def(
          "body_points",
          [](const SpatialModeld& s, ArrayLike head, ArrayLike q) {
            return Eigen::MatrixX3d(s.body_points(v6(head, "head"), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("head"), py::arg("phi_bar"), "(2n + 1, 3) head tip, joints, tail end.")
      .def(
          "middle_pose",
          [](const SpatialModeld& s, ArrayLike head, ArrayLike q) {
            return Eigen::Vector3d(s.middle_pose(v6(head, "head"), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("head"), py::arg("phi_bar"), "(x, y, yaw) of wheel g0 and the middle.")
      .def(
          "floor_violation",
          [](const SpatialModeld& s, ArrayLike head, ArrayLike q) {
            return s.floor_violation(v6(head, "head"), vj(q, "phi_bar", s.n_j()));
          },
          py::arg("head"), py::arg("phi_bar"), "|z| of wheel g0 + |roll| + |pitch| of the middle.")
      .def(
          "place",
          [](const SpatialModeld& s, ArrayLike middle, ArrayLike q) {
            return Eigen::VectorXd(
                s.place(to_vector<Vector3<double>>(middle, "middle", 3), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("middle"), py::arg("phi_bar"), "Head pose with the middle flat at (x, y, yaw).")
      .def(
          "project",
          [](const SpatialModeld& s, ArrayLike head, ArrayLike q) {
            return Eigen::VectorXd(s.project(v6(head, "head"), vj(q, "phi_bar", s.n_j())));
          },
          py::arg("head"), py::arg("phi_bar"), "The nearest head pose with the middle on the floor.")
      .def(
          "head_constraints",
          [](const SpatialModeld& s, ArrayLike head, ArrayLike q, ArrayLike g) {
            MatrixAprime<double> A;
            MatrixBprime<double> B;
            s.head_constraints(v6(head, "head"), vj(q, "phi_bar", s.n_j()), to_grounded(g, s.n()), A, B);
            return py::make_tuple(Eigen::MatrixXd(A), Eigen::MatrixXd(B));
          },
          py::arg("head"), py::arg("phi_bar"), py::arg("grounded"), "(A', B') of eq. (22).")
      .def(
          "tail_jacobians",
          [](const SpatialModeld& s, ArrayLike head, ArrayLike q) {
            Matrix6<double> J1;
            Matrix6J<double> J2;
            s.tail_jacobians(v6(head, "head"), vj(q, "phi_bar", s.n_j()), J1, J2);
            return py::make_tuple(Eigen::MatrixXd(J1), Eigen::MatrixXd(J2));
          },
          py::arg("head"), py::arg("phi_bar"), "(J1', J2') of eq. (23).")
      .def(
          "two_point_matrices",
          [](const SpatialModeld& s, ArrayLike head, ArrayLike q, ArrayLike g) {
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

  // SpatialGains is bound with the config's sections (bind_config.cpp), which hold it; ControlInput before the
  // controller that returns it, so that both signatures name Python types (the generated stubs need that).
  bind_control_input<12>(m, "ControlInput");

  py::class_<SpatialController>(m, "SpatialController", "The controller of eq. (9) on the 3D model.")
      .def(py::init<const SpatialModeld&, const SpatialGains&>(), py::arg("model"), py::arg("gains"),
           "The controller of `model` with `gains` (a spatial.SpatialGains: K_p of 12 values [1/s], k_v, k_u of "
           "eq. (12), k_m of eq. (17), c_phi of eq. (13) [rad], u_lim of eq. (20) [rad/s]). Raises ValueError on a "
           "gain out of range.")
      .def(
          "input",
          [](SpatialController& c, ArrayLike head, ArrayLike q, ArrayLike g, ArrayLike w_d, ArrayLike w_d_dot) {
            const int nj = c.model().n_j();
            return c.input(v6(head, "head"), vj(q, "phi_bar", nj), to_grounded(g, c.model().n()), v12(w_d, "w_d"),
                           v12(w_d_dot, "w_d_dot"));
          },
          py::arg("head"), py::arg("phi_bar"), py::arg("grounded"), py::arg("w_d"), py::arg("w_d_dot"),
          py::return_value_policy::copy,
          "Eq. (9) with (20) on the 3D model: head (x, y, z, roll, pitch, yaw) [m, rad], phi_bar (n_j,) [rad], "
          "grounded bool (n,), w_d and w_d_dot the 12 values of eq. (24). Returns a spatial.ControlInput.")
      .def(
          "subtask_cost",
          [](SpatialController& c, ArrayLike head, ArrayLike q, ArrayLike g) {
            JointVector<double> eta;
            const double v = c.subtask_cost(v6(head, "head"), vj(q, "phi_bar", c.model().n_j()),
                                            to_grounded(g, c.model().n()), &eta);
            return py::make_tuple(v, Eigen::VectorXd(eta));
          },
          py::arg("head"), py::arg("phi_bar"), py::arg("grounded"), "(V_u, eta) of eq. (12).")
      .def(
          "mode_cost",
          [](SpatialController& c, ArrayLike head, ArrayLike q, ArrayLike g) {
            return c.mode_cost(v6(head, "head"), vj(q, "phi_bar", c.model().n_j()), to_grounded(g, c.model().n()));
          },
          py::arg("head"), py::arg("phi_bar"), py::arg("grounded"), "V_m of eq. (17).")
      .def(
          "select_mode",
          [](SpatialController& c, ArrayLike head, ArrayLike q, ArrayLike modes) {
            const auto ms = to_modes(modes, c.model().n());
            const auto r = c.select_mode(v6(head, "head"), vj(q, "phi_bar", c.model().n_j()), ms);
            return py::make_tuple(r.first, r.second);
          },
          py::arg("head"), py::arg("phi_bar"), py::arg("modes"), "(index, V_m) of the best mode.");

  py::class_<SpatialSimulator>(m, "SpatialSimulator", "RK4 kinematic simulator of the 3D model.")
      .def(py::init<const SpatialModeld&, int, bool>(), py::arg("model"), py::arg("substeps") = 4,
           py::arg("project") = true,
           "RK4 of eq. (22) with `substeps` (1..1000) steps per call of step(); the head rate is the least-squares "
           "solution of the constraints. project: after each substep put the middle back on the floor (the "
           "largest correction is max_drift).")
      .def(
          "step",
          [](SpatialSimulator& s, ArrayLike head, ArrayLike q, ArrayLike u, ArrayLike g, double dt) {
            const int nj = s.model().n_j();
            SpatialState st{v6(head, "head"), vj(q, "phi_bar", nj)};
            const double slip = s.step(st, vj(u, "u", nj), to_grounded(g, s.model().n()), dt);
            return py::make_tuple(Eigen::VectorXd(st.head), Eigen::VectorXd(st.phi_bar), slip);
          },
          py::arg("head"), py::arg("phi_bar"), py::arg("u"), py::arg("grounded"), py::arg("dt"),
          "(head, phi_bar, slip) after dt with u held.")
      .def_property_readonly("max_drift", &SpatialSimulator::max_drift,
                             "the largest projection correction so far (the integration's drift off the floor) "
                             "[m or rad]");

  py::class_<SpatialTarget>(m, "Target", "The 3D target of eq. (25): twelve entries, angles along the shorter way.")
      .def(
          "at",
          [](const SpatialTarget& self, double t) {
            Vector12<double> w, wd;
            self.at(t, w, wd);
            return py::make_tuple(Eigen::VectorXd(w), Eigen::VectorXd(wd));
          },
          py::arg("t"), "(w_bar_d, w_bar_d_dot) at time t [s].")
      .def_property_readonly("end_time", &SpatialTarget::end_time, "the last knot's time [s]");

  m.def(
      "rotation",
      [](ArrayLike rpy) { return Eigen::Matrix3d(rpy_to_rotation(to_vector<Vector3<double>>(rpy, "rpy", 3))); },
      py::arg("rpy"), "R = Rz(yaw) Ry(pitch) Rx(roll) of (roll, pitch, yaw) [rad] (math/rpy.hpp).");
  m.def(
      "rpy",
      [](const Eigen::Matrix3d& R) { return Eigen::Vector3d(rotation_to_rpy(Matrix3<double>(R))); },
      py::arg("R"), "(roll, pitch, yaw) of a rotation matrix (math/rpy.hpp).");

  bind_step_record<12>(m, "StepRecord");
  bind_loop<SpatialModeld>(m, "3D");
}

}  // namespace snakecpp::python
