#pragma once
/// \file planar/model.hpp
/// The planar kinematic model of a wheeled snake robot (Section III of the paper).
///
/// Tutorial
/// --------
///     snakecpp::PlanarModeld model(9, 0.0685);            // n = 9 wheels, link length 68.5 mm
///     snakecpp::Vector3<double> head(0, 0, M_PI);          // (x_h, y_h, theta_h) of the head tip
///     snakecpp::VectorN<double> phi = ...;                 // n yaw angles, head to tail
///     auto wheels = model.wheel_poses(head, phi);          // n x 3: axle centre and heading of every wheel
///     snakecpp::MatrixN3<double> A; snakecpp::MatrixNN<double> B;
///     model.head_constraints(head, phi, A, B);             // eq. (2): A p_h_dot = B phi_dot
///     snakecpp::MatrixA6<double> At; snakecpp::MatrixBn<double> Bt;
///     model.two_point_matrices(head, phi, grounded, n - 1, At, Bt);   // eq. (8)
///
/// Geometry (pitch joints at zero, docs/conventions.md): the head link runs from the head tip back to yaw joint 0;
/// wheel i sits a link length `l` behind yaw joint i, and yaw joint i+1 is `2 l` behind yaw joint i. Unit i,
/// which carries wheel i, has the heading theta_i = theta_h + sum_{j <= i} phi_j. The tail wheel n-1 is the
/// rear end of the last link.
///
/// Sign convention: row i of eq. (2) is the no-side-slip constraint of eq. (1),
/// x_dot_i sin(theta_i) - y_dot_i cos(theta_i) = 0, written as A_i p_h_dot = B_i phi_dot.
///
/// The class is templated on the scalar so that the calibration can differentiate the forward kinematics
/// with `ceres::Jet`; `PlanarModeld` is the double version used by the controller.
///
/// \warning Indices are 0-based: wheel 0 is the paper's wheel 1, phi[0] the paper's phi_1.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "snakecpp/math/types.hpp"
#include "snakecpp/math/chain_dimensions.hpp"

namespace snakecpp {

/// Derivatives of A-tilde and B-tilde with respect to every yaw angle: d_At[m] = dAt/dphi_m.
/// Held by the caller (about 0.35 MB for the largest model) so that the control step allocates nothing.
template <typename Scalar>
struct TwoPointDerivatives {
  MatrixA6<Scalar> d_At[kMaxWheels];  ///< dAt/dphi_m, m = 0..n-1
  MatrixBn<Scalar> d_Bt[kMaxWheels];  ///< dBt/dphi_m, m = 0..n-1
};

template <typename Scalar>
class PlanarModel {
 public:
  /// A robot with `n` wheels (4 <= n <= kMaxWheels) and 2n links of length `link_length` (> 0).
  /// \throws std::invalid_argument naming the argument and its allowed range.
  PlanarModel(int n, Scalar link_length) : n_(n), l_(link_length) {
    check_chain_dimensions(n, link_length);
  }

  /// Converts a model to another scalar type (e.g. double -> ceres::Jet).
  template <typename Other>
  PlanarModel<Other> cast() const {
    return PlanarModel<Other>(n_, Other(l_));
  }

  /// Number of wheels n (= number of yaw joints).
  int n() const { return n_; }
  /// Link length l.
  const Scalar& link_length() const { return l_; }

  /// Headings theta_i = theta_h + sum_{j<=i} phi_j of every unit (absolute, not wrapped).
  VectorN<Scalar> headings(const Vector3<Scalar>& head, const VectorN<Scalar>& phi) const {
    check_phi(phi);
    VectorN<Scalar> theta(n_);
    Scalar t = head(2);
    for (int i = 0; i < n_; ++i) {
      t += phi(i);
      theta(i) = t;
    }
    return theta;
  }

  /// Poses (x_i, y_i, theta_i) of every wheel axle, head to tail (n x 3). theta_i is not wrapped.
  MatrixN3<Scalar> wheel_poses(const Vector3<Scalar>& head, const VectorN<Scalar>& phi) const {
    MatrixN3<Scalar> out(n_, 3);
    walk(head, phi, [&](int i, const Vector2<Scalar>&, const Vector2<Scalar>& wheel, const Scalar& theta) {
      out(i, 0) = wheel(0);
      out(i, 1) = wheel(1);
      out(i, 2) = theta;
    });
    return out;
  }

  /// Pose (x_k, y_k, theta_k) of wheel `wheel`: the second control point p_k.
  Vector3<Scalar> point_pose(const Vector3<Scalar>& head, const VectorN<Scalar>& phi, int wheel) const {
    check_wheel(wheel);
    Vector3<Scalar> out;
    walk(head, phi, [&](int i, const Vector2<Scalar>&, const Vector2<Scalar>& w, const Scalar& theta) {
      if (i == wheel) out << w(0), w(1), theta;
    });
    return out;
  }

  /// Positions of the yaw joints 0..n-1 (n x 2), for drawing the body.
  Eigen::Matrix<Scalar, Eigen::Dynamic, 2, Eigen::ColMajor, kMaxWheels, 2> joint_positions(
      const Vector3<Scalar>& head, const VectorN<Scalar>& phi) const {
    Eigen::Matrix<Scalar, Eigen::Dynamic, 2, Eigen::ColMajor, kMaxWheels, 2> out(n_, 2);
    walk(head, phi, [&](int i, const Vector2<Scalar>& joint, const Vector2<Scalar>&, const Scalar&) {
      out.row(i) = joint.transpose();
    });
    return out;
  }

  /// Centre of mass of the 2n links, taken as uniform rods of equal mass.
  Vector2<Scalar> centre_of_mass(const Vector3<Scalar>& head, const VectorN<Scalar>& phi) const {
    using std::cos;
    using std::sin;
    const Vector2<Scalar> tip(head(0), head(1));
    Vector2<Scalar> sum = Vector2<Scalar>::Zero();
    // Link midpoints: the head link (tip -> joint 0); unit i carries joint_i -> wheel_i (midpoint
    // joint_i - l/2 e_i) and, but for the last unit, wheel_i -> joint_{i+1} (midpoint joint_i - 3l/2 e_i).
    walk(head, phi, [&](int i, const Vector2<Scalar>& joint, const Vector2<Scalar>&, const Scalar& theta) {
      const Vector2<Scalar> e(cos(theta), sin(theta));
      if (i == 0) sum += (tip + joint) / Scalar(2);
      sum += joint - l_ / Scalar(2) * e;
      if (i + 1 < n_) sum += joint - Scalar(3) * l_ / Scalar(2) * e;
    });
    return sum / Scalar(2 * n_);
  }

  /// The head constraints of eq. (2): A (n x 3) and B (n x n) with A p_h_dot = B phi_dot.
  ///
  /// Row i: A_i = [sin th_i, -cos th_i, l + l cos(th_i - th_h) + 2 l sum_{j<i} cos(th_i - th_j)],
  ///        B_im = -(l + 2 l sum_{m<=j<i} cos(th_i - th_j)) for m <= i, 0 for m > i.
  /// B is lower triangular with -l on the diagonal, so it always has full rank (the paper, Section IV-A).
  void head_constraints(const Vector3<Scalar>& head, const VectorN<Scalar>& phi, MatrixN3<Scalar>& A,
                        MatrixNN<Scalar>& B) const {
    const HeadingTrig h = heading_trig(head, phi);
    A.resize(n_, 3);
    B.setZero(n_, n_);
    for (int i = 0; i < n_; ++i) fill_constraint_row(h, i, A.row(i), B.row(i));
  }

  /// The Jacobians of eq. (6) for the second control point at wheel `wheel`: p_k_dot = J1 p_h_dot + J2 phi_dot.
  void point_jacobians(const Vector3<Scalar>& head, const VectorN<Scalar>& phi, int wheel, Matrix3<Scalar>& J1,
                       Matrix3N<Scalar>& J2) const {
    check_wheel(wheel);
    fill_point_jacobians(heading_trig(head, phi), wheel, J1, J2);
  }

  /// The headings of a pose and their cosines and sines, each computed once (the rows of eq. (2) and J_2 need them
  /// for every pair of units; the differences come from the angle-sum formulas, not from more calls of cos).
  struct HeadingTrig {
    VectorN<Scalar> theta, c, s;  ///< theta_i, cos theta_i, sin theta_i
    Scalar theta_h, ch, sh;       ///< theta_h, cos theta_h, sin theta_h
  };
  /// HeadingTrig of the pose (head, phi).
  HeadingTrig heading_trig(const Vector3<Scalar>& head, const VectorN<Scalar>& phi) const {
    using std::cos;
    using std::sin;
    HeadingTrig h{headings(head, phi), VectorN<Scalar>(n_), VectorN<Scalar>(n_), head(2), cos(head(2)),
                  sin(head(2))};
    for (int i = 0; i < n_; ++i) {
      h.c(i) = cos(h.theta(i));
      h.s(i) = sin(h.theta(i));
    }
    return h;
  }

  /// The two-point model of eq. (8) for mode `grounded` and the second control point at wheel `wheel`:
  /// At = [A_sigma, 0; -J1, I3] ((n_sigma + 3) x 6), Bt = [B_sigma; J2] ((n_sigma + 3) x n).
  /// Rows of A_sigma / B_sigma follow the grounded wheels from head to tail.
  ///
  /// With `derivatives` non-null, also writes dAt/dphi_m and dBt/dphi_m for m = 0..n-1 (analytic).
  /// \throws std::invalid_argument if no wheel is grounded or `wheel` is out of range.
  void two_point_matrices(const Vector3<Scalar>& head, const VectorN<Scalar>& phi, const Grounded& grounded,
                          int wheel, MatrixA6<Scalar>& At, MatrixBn<Scalar>& Bt,
                          TwoPointDerivatives<Scalar>* derivatives = nullptr) const {
    two_point_matrices(heading_trig(head, phi), grounded, wheel, At, Bt, derivatives);
  }

  /// two_point_matrices for the pose whose HeadingTrig `h` the caller already holds (the controller reuses its
  /// cosines and sines for the gradient of V_{u,2}).
  void two_point_matrices(const HeadingTrig& h, const Grounded& grounded, int wheel, MatrixA6<Scalar>& At,
                          MatrixBn<Scalar>& Bt, TwoPointDerivatives<Scalar>* derivatives = nullptr) const {
    check_wheel(wheel);
    const int n_sigma = count_grounded(grounded);
    const int rows = n_sigma + 3;
    At.setZero(rows, 6);
    Bt.setZero(rows, n_);
    int r = 0;
    for (int i = 0; i < n_; ++i) {
      if (!grounded.test(i)) continue;
      fill_constraint_row(h, i, At.row(r).template head<3>(), Bt.row(r));
      ++r;
    }
    Matrix3<Scalar> J1;
    Matrix3N<Scalar> J2;
    fill_point_jacobians(h, wheel, J1, J2);
    At.block(n_sigma, 0, 3, 3) = -J1;
    At.block(n_sigma, 3, 3, 3).setIdentity();
    Bt.block(n_sigma, 0, 3, n_) = J2;
    if (derivatives) fill_two_point_derivatives(h.theta, h.theta_h, grounded, n_sigma, wheel, *derivatives);
  }

  /// Number of grounded wheels n_sigma of a mode, checked against this model.
  int count_grounded(const Grounded& grounded) const {
    if ((grounded >> n_).any())
      throw std::invalid_argument("grounded has bits set beyond wheel n-1 = " + std::to_string(n_ - 1));
    const int c = static_cast<int>(grounded.count());
    if (c == 0) throw std::invalid_argument("grounded: a mode must ground at least one wheel");
    return c;
  }

  /// Walks the chain from the head tip, calling f(i, yaw joint i, wheel i, theta_i): the forward kinematics that
  /// every pose above is read from (support_margin.hpp uses it too).
  template <typename F>
  void walk(const Vector3<Scalar>& head, const VectorN<Scalar>& phi, F&& f) const {
    check_phi(phi);
    using std::cos;
    using std::sin;
    Vector2<Scalar> joint(head(0) - l_ * cos(head(2)), head(1) - l_ * sin(head(2)));
    Scalar theta = head(2);
    for (int i = 0; i < n_; ++i) {
      theta += phi(i);
      const Vector2<Scalar> e(cos(theta), sin(theta));
      const Vector2<Scalar> wheel = joint - l_ * e;
      f(i, joint, wheel, theta);
      joint -= Scalar(2) * l_ * e;
    }
  }

 private:
  void check_phi(const VectorN<Scalar>& phi) const {
    if (phi.size() != n_)
      throw std::invalid_argument("phi has " + std::to_string(phi.size()) + " entries, expected n = " +
                                  std::to_string(n_));
  }
  void check_wheel(int wheel) const {
    if (wheel < 0 || wheel >= n_)
      throw std::invalid_argument("wheel = " + std::to_string(wheel) + " is out of range: need 0 <= wheel <= " +
                                  std::to_string(n_ - 1));
  }

  /// Row i of eq. (2) into a (1 x 3) block of A and a (1 x n) block of B (B must be zeroed by the caller).
  template <typename RowA, typename RowB>
  void fill_constraint_row(const HeadingTrig& h, int i, RowA&& a, RowB&& b) const {
    const Scalar &ci = h.c(i), &si = h.s(i);
    // Running sum s = l + 2 l sum_{m<=j<i} cos(th_i - th_j), built from m = i downwards;
    // cos(th_i - th_j) = c_i c_j + s_i s_j.
    Scalar s = l_;
    b(i) = -s;
    for (int m = i - 1; m >= 0; --m) {
      s += Scalar(2) * l_ * (ci * h.c(m) + si * h.s(m));
      b(m) = -s;
    }
    a(0) = si;
    a(1) = -ci;
    a(2) = s + l_ * (ci * h.ch + si * h.sh);
  }

  void fill_point_jacobians(const HeadingTrig& h, int k, Matrix3<Scalar>& J1, Matrix3N<Scalar>& J2) const {
    // Wheel k = p_h - l e(th_h) - 2 l sum_{j<k} e(th_j) - l e(th_k); d e(th)/d th = e_perp(th) = (-sin, cos).
    // c_m = -(2 l sum_{m<=j<k} e_perp(th_j) + l e_perp(th_k)) is the velocity of wheel k per unit theta_dot
    // of the units m..k; the head heading term adds -l e_perp(th_h).
    J2.setZero(3, n_);
    Vector2<Scalar> c(l_ * h.s(k), -l_ * h.c(k));  // -l e_perp(th_k)
    J2(0, k) = c(0);
    J2(1, k) = c(1);
    J2(2, k) = Scalar(1);
    for (int m = k - 1; m >= 0; --m) {
      c(0) += Scalar(2) * l_ * h.s(m);
      c(1) -= Scalar(2) * l_ * h.c(m);
      J2(0, m) = c(0);
      J2(1, m) = c(1);
      J2(2, m) = Scalar(1);
    }
    J1.setIdentity();
    J1(0, 2) = c(0) + l_ * h.sh;
    J1(1, 2) = c(1) - l_ * h.ch;
  }

  void fill_two_point_derivatives(const VectorN<Scalar>& theta, const Scalar& theta_h, const Grounded& grounded,
                                  int n_sigma, int k, TwoPointDerivatives<Scalar>& d) const {
    using std::cos;
    using std::sin;
    const int rows = n_sigma + 3;
    for (int m = 0; m < n_; ++m) {
      d.d_At[m].setZero(rows, 6);
      d.d_Bt[m].setZero(rows, n_);
    }
    // theta_i depends on phi_m iff m <= i, with d theta_i / d phi_m = 1.
    int r = 0;
    for (int i = 0; i < n_; ++i) {
      if (!grounded.test(i)) continue;
      const Scalar& ti = theta(i);
      for (int m = 0; m <= i; ++m) {
        // A_i = [sin ti, -cos ti, l + l cos(ti - th_h) + 2 l sum_{j<i} cos(ti - tj)]
        Scalar dA2 = -l_ * sin(ti - theta_h);
        // d/dphi_m cos(ti - tj) = -sin(ti - tj) * ([m<=i] - [m<=j]) = -sin(ti - tj) for j < m.
        for (int j = 0; j < m; ++j) dA2 -= Scalar(2) * l_ * sin(ti - theta(j));
        d.d_At[m](r, 0) = cos(ti);
        d.d_At[m](r, 1) = sin(ti);
        d.d_At[m](r, 2) = dA2;
        // B_iq = -(l + 2 l sum_{q<=j<i} cos(ti - tj)) for q <= i.
        // d B_iq / d phi_m = 2 l sum_{q<=j<i} sin(ti - tj) ([m<=i] - [m<=j]) = 2 l sum_{q<=j<min(i,m)} sin(ti - tj).
        for (int q = 0; q < m; ++q) {
          Scalar s = Scalar(0);
          for (int j = q; j < m; ++j) s += Scalar(2) * l_ * sin(ti - theta(j));
          d.d_Bt[m](r, q) = s;
        }
      }
      ++r;
    }
    // J1(0..1, 2) = -(l e_perp(th_h) + 2 l sum_{j<k} e_perp(th_j) + l e_perp(th_k)); d e_perp / d th = -e.
    // J2(0..1, q) = -(2 l sum_{q<=j<k} e_perp(th_j) + l e_perp(th_k)) for q <= k.
    for (int m = 0; m <= k; ++m) {
      // d/dphi_m of -l e_perp(th_k) = l e(th_k); of -2 l e_perp(th_j) = 2 l e(th_j) for m <= j.
      Vector2<Scalar> tail_part(l_ * cos(theta(k)), l_ * sin(theta(k)));
      for (int q = k; q >= 0; --q) {
        // dJ2(:, q)/dphi_m = l e(th_k) + 2 l sum_{max(q,m)<=j<k} e(th_j)
        Vector2<Scalar> v = tail_part;
        for (int j = std::max(q, m); j < k; ++j) v += Scalar(2) * l_ * Vector2<Scalar>(cos(theta(j)), sin(theta(j)));
        d.d_Bt[m](n_sigma + 0, q) = v(0);
        d.d_Bt[m](n_sigma + 1, q) = v(1);
      }
      Vector2<Scalar> v = tail_part;
      for (int j = m; j < k; ++j) v += Scalar(2) * l_ * Vector2<Scalar>(cos(theta(j)), sin(theta(j)));
      // -J1 enters At; the head term -l e_perp(th_h) does not depend on phi.
      d.d_At[m](n_sigma + 0, 2) = -v(0);
      d.d_At[m](n_sigma + 1, 2) = -v(1);
    }
  }

  int n_;
  Scalar l_;
};

/// The model in double precision, as the controller uses it.
using PlanarModeld = PlanarModel<double>;

}  // namespace snakecpp
