#pragma once
/// \file planar/simulator.hpp
/// The kinematic simulator: the switched model of eq. (4) integrated with RK4.
///
/// Tutorial
/// --------
///     snakecpp::KinematicSimulator sim(model, 4);              // 4 RK4 substeps per control period
///     snakecpp::RobotState s{head, phi};
///     double slip = sim.step(s, u, grounded, 0.05);           // u held over dt (zero-order hold)
///
/// The joints follow u exactly (phi_dot = u). The head velocity is the least-squares solution of the grounded
/// wheels' no-side-slip constraints A_sigma p_h_dot = B_sigma u: exact when they are consistent (as the controller's
/// input makes them at the start of a period), otherwise the residual is a lateral wheel velocity, the slip that a
/// real robot would show. `step` returns its largest magnitude over the RK4 stages [m/s].
///
/// \warning With fewer than 3 grounded wheels, or in singular configuration I, the head velocity is not
/// determined by the constraints; the minimum-norm solution is taken.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "snakecpp/math/held_input_rk4.hpp"
#include "snakecpp/planar/model.hpp"

namespace snakecpp {

/// The configuration q = (p_h, phi) of the planar robot.
struct RobotState {
  Vector3<double> head;  ///< p_h = (x_h, y_h, theta_h)
  VectorN<double> phi;   ///< yaw joint angles
};

class KinematicSimulator {
 public:
  /// A simulator of `model` with `substeps` RK4 steps per call of `step`.
  KinematicSimulator(const PlanarModeld& model, int substeps = 4) : model_(model), substeps_(substeps) {
    if (substeps < 1 || substeps > 1000) throw std::invalid_argument("substeps must be in 1..1000");
  }

  /// The model.
  const PlanarModeld& model() const { return model_; }

  /// The head velocity from the grounded constraints (least squares) for joint velocities u; the largest
  /// constraint residual |A_sigma p_h_dot - B_sigma u| goes to `slip` if non-null.
  ///
  /// Rows of eq. (2) in O(n) from prefix sums (no n x n matrix): with th_i the headings, c_i = cos th_i,
  /// s_i = sin th_i, U_j = sum_{m<=j} u_m, and sum_{j<i} cos(th_i - th_j) x_j = c_i sum_{j<i} c_j x_j +
  /// s_i sum_{j<i} s_j x_j,
  ///   A_i = [s_i, -c_i, l + l cos(th_i - th_h) + 2 l sum_{j<i} cos(th_i - th_j)],
  ///   (B u)_i = -l U_i - 2 l sum_{j<i} cos(th_i - th_j) U_j.
  Vector3<double> head_velocity(const Vector3<double>& head, const VectorN<double>& phi, const Grounded& grounded,
                                const VectorN<double>& u, double* slip = nullptr) {
    const int n = model_.n();
    const double l = model_.link_length();
    if (phi.size() != n || u.size() != n)
      throw std::invalid_argument("head_velocity: phi and u need n = " + std::to_string(n) + " entries");
    Matrix3<double> AtA = Matrix3<double>::Zero();
    Vector3<double> Atb = Vector3<double>::Zero();
    double th = head(2), U = 0, pc = 0, ps = 0, pcu = 0, psu = 0;
    const double ch = std::cos(head(2)), sh = std::sin(head(2));
    int rows = 0;
    for (int i = 0; i < n; ++i) {
      th += phi(i);
      U += u(i);
      const double c = std::cos(th), s = std::sin(th);
      if (grounded.test(i)) {
        Vector3<double> a(s, -c, l + l * (c * ch + s * sh) + 2.0 * l * (c * pc + s * ps));
        const double b = -l * U - 2.0 * l * (c * pcu + s * psu);
        AtA.noalias() += a * a.transpose();
        Atb += a * b;
        rows_a_.row(rows) = a.transpose();
        rows_b_(rows) = b;
        ++rows;
      }
      pc += c;
      ps += s;
      pcu += c * U;
      psu += s * U;
    }
    // Pseudo-inverse solve of the 3 x 3 normal equations (robust to a rank-deficient A_sigma).
    eig_.computeDirect(AtA);
    const Vector3<double>& lam = eig_.eigenvalues();
    const double tol = 1e-12 * std::max(1.0, lam.cwiseAbs().maxCoeff());
    Vector3<double> cf = eig_.eigenvectors().transpose() * Atb;
    for (int i = 0; i < 3; ++i) cf(i) = lam(i) > tol ? cf(i) / lam(i) : 0.0;
    const Vector3<double> v = eig_.eigenvectors() * cf;
    if (slip) {
      double worst = 0;
      for (int r = 0; r < rows; ++r) worst = std::max(worst, std::abs(rows_a_.row(r).dot(v) - rows_b_(r)));
      *slip = worst;
    }
    return v;
  }

  /// Advances `state` by dt with u held constant in mode `grounded`; returns the largest slip [m/s].
  double step(RobotState& state, const VectorN<double>& u, const Grounded& grounded, double dt) {
    const double h = dt / substeps_;
    double worst = 0;
    auto rate = [&](const Vector3<double>& head, const VectorN<double>& phi, double* slip) {
      return head_velocity(head, phi, grounded, u, slip);
    };
    for (int k = 0; k < substeps_; ++k) held_input_rk4_step(state.head, state.phi, u, h, phi_tmp_, rate, worst);
    return worst;
  }

 private:
  PlanarModeld model_;
  int substeps_;
  MatrixN3<double> rows_a_ = MatrixN3<double>::Zero(kMaxWheels, 3);  ///< A_sigma of the last call
  VectorN<double> rows_b_ = VectorN<double>::Zero(kMaxWheels);       ///< B_sigma u of the last call
  VectorN<double> phi_tmp_;
  Eigen::SelfAdjointEigenSolver<Matrix3<double>> eig_;
};

}  // namespace snakecpp
