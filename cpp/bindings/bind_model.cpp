// Bindings of the planar model (planar/model.hpp), its mode candidates (planar/modes.hpp) and the support margin.
#include "common.hpp"
#include "snakecpp/math/angles.hpp"
#include "snakecpp/planar/model.hpp"
#include "snakecpp/planar/modes.hpp"
#include "snakecpp/planar/lift_clearance.hpp"
#include "snakecpp/planar/lift_shape.hpp"
#include "snakecpp/planar/support_margin.hpp"

namespace snakecpp::python {

void bind_model(py::module_& m) {
  m.attr("MAX_WHEELS") = kMaxWheels;
  m.def("wrap_angles", py::vectorize([](double a) { return wrap_angle(a); }), py::arg("angles"),
        "Angles wrapped to (-pi, pi] (math/angles.hpp), element-wise.");

  py::class_<PlanarModeld>(m, "PlanarModel", "Planar kinematic model (Section III): n wheels, 2n links of length l.")
      .def(py::init<int, double>(), py::arg("n"), py::arg("link_length"),
           "The model of n wheels (4 <= n <= MAX_WHEELS) and 2n links of length link_length l [m] (> 0, finite); "
           "raises ValueError otherwise.")
      .def_property_readonly("n", &PlanarModeld::n, "number of wheels n")
      .def_property_readonly("link_length", &PlanarModeld::link_length, "link length l [m]")
      .def(
          "wheel_poses",
          [](const PlanarModeld& self, ArrayLike head, ArrayLike phi) {
            return Eigen::MatrixX3d(self.wheel_poses(to_vector<Vector3<double>>(head, "head", 3),
                                                     to_vector<VectorN<double>>(phi, "phi", self.n())));
          },
          py::arg("head"), py::arg("phi"), "(n, 3) array of [x, y, theta] of every wheel axle, head to tail.")
      .def(
          "point_pose",
          [](const PlanarModeld& self, ArrayLike head, ArrayLike phi, int wheel) {
            return Eigen::Vector3d(self.point_pose(to_vector<Vector3<double>>(head, "head", 3),
                                                   to_vector<VectorN<double>>(phi, "phi", self.n()), wheel));
          },
          py::arg("head"), py::arg("phi"), py::arg("wheel"), "[x, y, theta] of wheel `wheel` (the point p_k).")
      .def(
          "joint_positions",
          [](const PlanarModeld& self, ArrayLike head, ArrayLike phi) {
            return Eigen::MatrixX2d(self.joint_positions(to_vector<Vector3<double>>(head, "head", 3),
                                                         to_vector<VectorN<double>>(phi, "phi", self.n())));
          },
          py::arg("head"), py::arg("phi"), "(n, 2) positions of the yaw joints.")
      .def(
          "body_lines",
          [](const PlanarModeld& self, ArrayLike heads, ArrayLike phis) {
            auto h = Array::ensure(heads);
            auto q = Array::ensure(phis);
            const int n = self.n();
            if (!h || h.ndim() != 2 || h.shape(1) != 3) throw std::invalid_argument("heads must have shape (K, 3)");
            if (!q || q.ndim() != 2 || q.shape(1) != n || q.shape(0) != h.shape(0))
              throw std::invalid_argument("phis must have shape (K, " + std::to_string(n) + ") with K = len(heads)");
            const py::ssize_t K = h.shape(0);
            py::array_t<double> out({K, static_cast<py::ssize_t>(n + 2), static_cast<py::ssize_t>(2)});
            auto o = out.mutable_unchecked<3>();
            auto hh = h.unchecked<2>();
            auto qq = q.unchecked<2>();
            VectorN<double> phi(n);
            for (py::ssize_t k = 0; k < K; ++k) {
              const Vector3<double> head(hh(k, 0), hh(k, 1), hh(k, 2));
              for (int i = 0; i < n; ++i) phi(i) = qq(k, i);
              for (int i = 0; i < 3; ++i) check_entry(head(i), "heads[" + std::to_string(k) + "]", i);
              for (int i = 0; i < n; ++i) check_entry(phi(i), "phis[" + std::to_string(k) + "]", i);
              o(k, 0, 0) = head(0);
              o(k, 0, 1) = head(1);
              self.walk(head, phi, [&](int i, const Vector2<double>& joint, const Vector2<double>& wheel, double) {
                o(k, i + 1, 0) = joint(0);
                o(k, i + 1, 1) = joint(1);
                if (i == n - 1) {
                  o(k, n + 1, 0) = wheel(0);
                  o(k, n + 1, 1) = wheel(1);
                }
              });
            }
            return out;
          },
          py::arg("heads"), py::arg("phis"),
          "The body's centre line at every row: (K, n + 2, 2), head tip, yaw joints 0..n-1, tail wheel, from heads "
          "(K, 3) and phis (K, n) (a whole log at once).")
      .def(
          "centre_of_mass",
          [](const PlanarModeld& self, ArrayLike head, ArrayLike phi) {
            return Eigen::Vector2d(self.centre_of_mass(to_vector<Vector3<double>>(head, "head", 3),
                                                       to_vector<VectorN<double>>(phi, "phi", self.n())));
          },
          py::arg("head"), py::arg("phi"), "Centre of mass of the 2n links (uniform, equal mass).")
      .def(
          "head_constraints",
          [](const PlanarModeld& self, ArrayLike head, ArrayLike phi) {
            MatrixN3<double> A;
            MatrixNN<double> B;
            self.head_constraints(to_vector<Vector3<double>>(head, "head", 3),
                                  to_vector<VectorN<double>>(phi, "phi", self.n()), A, B);
            return py::make_tuple(Eigen::MatrixX3d(A), Eigen::MatrixXd(B));
          },
          py::arg("head"), py::arg("phi"), "(A, B) of eq. (2): A p_h_dot = B phi_dot, shapes (n, 3) and (n, n).")
      .def(
          "point_jacobians",
          [](const PlanarModeld& self, ArrayLike head, ArrayLike phi, int wheel) {
            Matrix3<double> J1;
            Matrix3N<double> J2;
            self.point_jacobians(to_vector<Vector3<double>>(head, "head", 3),
                                 to_vector<VectorN<double>>(phi, "phi", self.n()), wheel, J1, J2);
            return py::make_tuple(Eigen::Matrix3d(J1), Eigen::MatrixXd(J2));
          },
          py::arg("head"), py::arg("phi"), py::arg("wheel"), "(J1, J2) of eq. (6), shapes (3, 3) and (3, n).")
      .def(
          "two_point_matrices",
          [](const PlanarModeld& self, ArrayLike head, ArrayLike phi, ArrayLike grounded, int wheel) {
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

  const MassModel mass;
  m.def(
      "support_margin",
      [](const PlanarModeld& model, ArrayLike phi, ArrayLike grounded, double link_mass, double wheel_mass,
         double wheel_track) {
        MassModel mm{link_mass, wheel_mass, wheel_track};
        mm.validate();
        return support_margin(model, to_vector<VectorN<double>>(phi, "phi", model.n()), to_grounded(grounded, model.n()),
                              mm);
      },
      py::arg("model"), py::arg("phi"), py::arg("grounded"), py::arg("link_mass") = mass.link_mass,
      py::arg("wheel_mass") = mass.wheel_mass, py::arg("wheel_track") = mass.wheel_track,
      "Signed distance [m] from the centre of mass to the edge of the grounded tyres' support polygon at yaw angles "
      "phi (planar/support_margin.hpp): < 0, the mode tips onto a lifted wheel. Masses [kg], track [m].");
  m.def(
      "tyre_height_matrix",
      [](const PlanarModeld& model, ArrayLike phi, double track) {
        if (!(track >= 0 && track < 1)) throw std::invalid_argument("track must be 0 <= track < 1 m");
        TyreHeightMatrix M;
        tyre_height_matrix(model, to_vector<VectorN<double>>(phi, "phi", model.n()), track, M);
        return Eigen::MatrixXd(M);
      },
      py::arg("model"), py::arg("phi"), py::arg("track"),
      "(2n, n+2) first-order map from (z_0, w_x, w_y, a_0..a_{n-2}) to the heights of the 2n tyre bottoms, head tip "
      "at the origin heading +x; row 2j the left tyre of pair j, 2j+1 the right (planar/lift_shape.hpp).");
  m.def(
      "lift_shape",
      [](const PlanarModeld& model, ArrayLike phi, ArrayLike grounded, double lift_height, double track,
         double limit, double ground_weight, double min_lift_fraction, int iterations) {
        LiftShapeSettings s{lift_height, track, limit, ground_weight, min_lift_fraction, iterations};
        LiftShape shape;
        solve_lift_shape(model, to_vector<VectorN<double>>(phi, "phi", model.n()), to_grounded(grounded, model.n()),
                         s, shape);
        Eigen::MatrixXd tyres = Eigen::Map<const Eigen::MatrixXd>(shape.tyre_heights.data(), 2, model.n()).transpose();
        return py::make_tuple(Eigen::VectorXd(shape.pitch), tyres);
      },
      py::arg("model"), py::arg("phi"), py::arg("grounded"), py::arg("lift_height"), py::arg("track"),
      py::arg("limit") = 0.5, py::arg("ground_weight") = 30.0, py::arg("min_lift_fraction") = 0.8,
      py::arg("iterations") = 6,
      "Pitch angles (n-1,) that lift mode `grounded`'s wheels by lift_height [m] on a bent body, and the designed "
      "tyre heights (n, 2): weighted least squares over both tyres of every pair (planar/lift_shape.hpp).");
  m.def(
      "rest_clearance",
      [](const PlanarModeld& model, ArrayLike phi, ArrayLike grounded, double lift_height, double limit,
         double link_mass, double wheel_mass, double wheel_track) {
        MassModel mm{link_mass, wheel_mass, wheel_track};
        mm.validate();
        const auto p = to_vector<VectorN<double>>(phi, "phi", model.n());
        const Grounded g = to_grounded(grounded, model.n());
        LiftShapeSettings s;
        s.lift_height = lift_height;
        s.track = wheel_track;
        s.limit = limit;
        LiftShape shape;
        solve_lift_shape(model, p, g, s, shape);
        return rest_clearance(model, p, g, mm, shape);
      },
      py::arg("model"), py::arg("phi"), py::arg("grounded"), py::arg("lift_height"), py::arg("limit") = 0.5,
      py::arg("link_mass") = mass.link_mass, py::arg("wheel_mass") = mass.wheel_mass,
      py::arg("wheel_track") = mass.wheel_track,
      "Rest clearance [m] of mode `grounded` at yaw angles phi: the lowest lifted tyre above the floor when the body, "
      "in the solved lift shape of lift_height [m] within +-limit [rad], rests under its weight; < 0: it rests on a "
      "lifted tyre; -inf: the centre of mass is outside the grounded tyres (planar/lift_clearance.hpp).");
  m.def(
      "hull_margin",
      [](ArrayLike points, ArrayLike com) {
        auto p = Array::ensure(points);
        if (!p || p.ndim() != 2 || p.shape(1) != 2 || p.shape(0) > 2 * kMaxWheels)
          throw std::invalid_argument("points must have shape (k, 2), k <= 2 MAX_WHEELS");
        std::vector<Vector2<double>> pts(p.shape(0));
        for (py::ssize_t i = 0; i < p.shape(0); ++i) {
          for (int j = 0; j < 2; ++j) check_entry(p.at(i, j), "points[" + std::to_string(i) + "]", j);
          pts[i] = Vector2<double>(p.at(i, 0), p.at(i, 1));
        }
        return hull_margin(pts.data(), static_cast<int>(pts.size()), to_vector<Vector2<double>>(com, "com", 2));
      },
      py::arg("points"), py::arg("com"),
      "Signed distance [m] from com to the edge of the convex hull of points (k, 2), positive inside; NaN when "
      "fewer than three points span a hull.");
}

}  // namespace snakecpp::python
