// Bindings of planar_model.hpp and modes.hpp.
#include "common.hpp"
#include "snakecpp/modes.hpp"
#include "snakecpp/planar_model.hpp"

namespace snakecpp::python {

void bind_model(py::module_& m) {
  m.attr("MAX_WHEELS") = kMaxWheels;

  py::class_<PlanarModeld>(m, "PlanarModel", "Planar kinematic model (Section III): n wheels, 2n links of length l.")
      .def(py::init<int, double>(), py::arg("n"), py::arg("link_length"))
      .def_property_readonly("n", &PlanarModeld::n)
      .def_property_readonly("link_length", &PlanarModeld::link_length)
      .def(
          "wheel_poses",
          [](const PlanarModeld& self, py::handle head, py::handle phi) {
            return Eigen::MatrixX3d(self.wheel_poses(to_vector<Vector3<double>>(head, "head", 3),
                                                     to_vector<VectorN<double>>(phi, "phi", self.n())));
          },
          py::arg("head"), py::arg("phi"), "(n, 3) array of [x, y, theta] of every wheel axle, head to tail.")
      .def(
          "point_pose",
          [](const PlanarModeld& self, py::handle head, py::handle phi, int wheel) {
            return Eigen::Vector3d(self.point_pose(to_vector<Vector3<double>>(head, "head", 3),
                                                   to_vector<VectorN<double>>(phi, "phi", self.n()), wheel));
          },
          py::arg("head"), py::arg("phi"), py::arg("wheel"), "[x, y, theta] of wheel `wheel` (the point p_k).")
      .def(
          "joint_positions",
          [](const PlanarModeld& self, py::handle head, py::handle phi) {
            return Eigen::MatrixX2d(self.joint_positions(to_vector<Vector3<double>>(head, "head", 3),
                                                         to_vector<VectorN<double>>(phi, "phi", self.n())));
          },
          py::arg("head"), py::arg("phi"), "(n, 2) positions of the yaw joints.")
      .def(
          "centre_of_mass",
          [](const PlanarModeld& self, py::handle head, py::handle phi) {
            return Eigen::Vector2d(self.centre_of_mass(to_vector<Vector3<double>>(head, "head", 3),
                                                       to_vector<VectorN<double>>(phi, "phi", self.n())));
          },
          py::arg("head"), py::arg("phi"), "Centre of mass of the 2n links (uniform, equal mass).")
      .def(
          "head_constraints",
          [](const PlanarModeld& self, py::handle head, py::handle phi) {
            MatrixN3<double> A;
            MatrixNN<double> B;
            self.head_constraints(to_vector<Vector3<double>>(head, "head", 3),
                                  to_vector<VectorN<double>>(phi, "phi", self.n()), A, B);
            return py::make_tuple(Eigen::MatrixX3d(A), Eigen::MatrixXd(B));
          },
          py::arg("head"), py::arg("phi"), "(A, B) of eq. (2): A p_h_dot = B phi_dot, shapes (n, 3) and (n, n).")
      .def(
          "point_jacobians",
          [](const PlanarModeld& self, py::handle head, py::handle phi, int wheel) {
            Matrix3<double> J1;
            Matrix3N<double> J2;
            self.point_jacobians(to_vector<Vector3<double>>(head, "head", 3),
                                 to_vector<VectorN<double>>(phi, "phi", self.n()), wheel, J1, J2);
            return py::make_tuple(Eigen::Matrix3d(J1), Eigen::MatrixXd(J2));
          },
          py::arg("head"), py::arg("phi"), py::arg("wheel"), "(J1, J2) of eq. (6), shapes (3, 3) and (3, n).")
      .def(
          "two_point_matrices",
          [](const PlanarModeld& self, py::handle head, py::handle phi, py::handle grounded, int wheel) {
            MatrixA6<double> At;
            MatrixBn<double> Bt;
            self.two_point_matrices(to_vector<Vector3<double>>(head, "head", 3),
                                    to_vector<VectorN<double>>(phi, "phi", self.n()),
                                    to_grounded(grounded, self.n()), wheel, At, Bt);
            return py::make_tuple(Eigen::MatrixXd(At), Eigen::MatrixXd(Bt));
          },
          py::arg("head"), py::arg("phi"), py::arg("grounded"), py::arg("wheel"),
          "(At, Bt) of eq. (8) for a mode (grounded: bool (n,), true = grounded).");

  m.def(
      "candidate_modes",
      [](int n, int wheel, int n_g, int n_l, int n_c, bool head_link_in_run) {
        return from_modes(candidate_modes(n, wheel, ModeRules{n_g, n_l, n_c, head_link_in_run}), n);
      },
      py::arg("n"), py::arg("wheel"), py::arg("n_g") = 4, py::arg("n_l") = 4, py::arg("n_c") = 2,
      py::arg("head_link_in_run") = false,
      "Mode candidates under (i), (ii') and (iii): bool (count, n), true = grounded. With head_link_in_run, (iii) "
      "counts the wheel-less head link in a lifted run at the head end (the reading that gives the paper's 66).");
}

}  // namespace snakecpp::python
