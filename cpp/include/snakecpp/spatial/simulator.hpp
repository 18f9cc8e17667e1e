#pragma once
/// \file spatial/simulator.hpp
/// The 3D kinematic simulator: the head-and-tail model of eq. (22) integrated with RK4.
///
/// Tutorial
/// --------
///     snakecpp::spatial::SpatialSimulator sim(model, 4);            // 4 RK4 substeps per control period
///     snakecpp::spatial::SpatialState s{model.place(middle, phi_bar), phi_bar};
///     double slip = sim.step(s, u, grounded, 0.05);                // u held over dt (zero-order hold)
///
/// Every joint of phi_bar follows its command exactly (phi_bar_dot = u): the yaw joints and the raised pitch joints
/// alike, as position-controlled servos would. The head rate p_bar_h_dot is the least-squares solution of eq. (22),
/// A'_sigma p_bar_h_dot = B'_sigma u: the grounded wheels' no-side-slip rows and the three floor rows. It is exact
/// when the rows are consistent (as the controller's input makes them at the start of a period); otherwise the
/// residual of a wheel row is a lateral wheel velocity, the slip a real robot would show, and `step` returns its
/// largest magnitude over the RK4 stages [m/s].
///
/// The floor rows are velocity constraints of a holonomic condition (the middle lies flat); integrating them
/// drifts by the RK4 error. After each substep the state is projected back (SpatialModel::project: same middle
/// x, y, yaw, height / roll / pitch removed), and the largest correction is kept in `max_drift()`.
///
/// \warning With fewer than 3 grounded wheels, or in singular configuration I, the head rate is not determined by
/// the constraints; the minimum-norm solution is taken.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "snakecpp/math/held_input_rk4.hpp"
#include "snakecpp/spatial/model.hpp"

namespace snakecpp::spatial {

/// The configuration q = (p_bar_h, phi_bar) of the 3D model.
struct SpatialState {
  Vector6<double> head;         ///< p_bar_h = (x, y, z, roll, pitch, yaw) of the head tip and head link
  JointVector<double> phi_bar;  ///< yaw joints, then the raised pitch joints (spatial/model.hpp)
};

class SpatialSimulator {
 public:
  /// A simulator of `model` with `substeps` RK4 steps per call of `step`; `project` keeps the middle on the floor.
  SpatialSimulator(const SpatialModeld& model, int substeps = 4, bool project = true)
      : model_(model), substeps_(substeps), project_(project) {
    if (substeps < 1 || substeps > 1000) throw std::invalid_argument("substeps must be in 1..1000");
  }

  /// The model.
  const SpatialModeld& model() const { return model_; }

  /// The head rate from eq. (22) by least squares for joint velocities u; the largest wheel-row residual (slip)
  /// goes to `slip` if non-null.
  Vector6<double> head_rate(const Vector6<double>& head, const JointVector<double>& phi_bar, const Grounded& grounded,
                            const JointVector<double>& u, double* slip = nullptr) {
    model_.head_constraints(head, phi_bar, grounded, A_, B_);
    bu_.noalias() = B_ * u;
    const Matrix6<double> AtA = A_.transpose() * A_;
    const Vector6<double> Atb = A_.transpose() * bu_;
    eig_.compute(AtA);
    const Vector6<double>& lam = eig_.eigenvalues();
    const double tol = 1e-12 * std::max(1.0, lam.cwiseAbs().maxCoeff());
    Vector6<double> c = eig_.eigenvectors().transpose() * Atb;
    for (int i = 0; i < 6; ++i) c(i) = lam(i) > tol ? c(i) / lam(i) : 0.0;
    const Vector6<double> v = eig_.eigenvectors() * c;
    if (slip) {
      const int n_sigma = static_cast<int>(A_.rows()) - 3;
      double worst = 0;
      for (int r = 0; r < n_sigma; ++r) worst = std::max(worst, std::abs(A_.row(r).dot(v) - bu_(r)));
      *slip = worst;
    }
    return v;
  }

  /// Advances `state` by dt with u held constant in mode `grounded`; returns the largest slip [m/s].
  double step(SpatialState& state, const JointVector<double>& u, const Grounded& grounded, double dt) {
    if (u.size() != model_.n_j()) throw std::invalid_argument("u must have n_j entries");
    const double h = dt / substeps_;
    double worst = 0;
    auto rate = [&](const Vector6<double>& head, const JointVector<double>& phi_bar, double* slip) {
      return head_rate(head, phi_bar, grounded, u, slip);
    };
    for (int k = 0; k < substeps_; ++k) {
      held_input_rk4_step(state.head, state.phi_bar, u, h, q_, rate, worst);
      if (project_) {
        const Vector6<double> p = model_.project(state.head, state.phi_bar);
        max_drift_ = std::max(max_drift_, (p - state.head).cwiseAbs().maxCoeff());
        state.head = p;
      }
    }
    return worst;
  }

  /// The largest projection correction so far (max |entry| of p_bar_h, m or rad): the integration drift.
  double max_drift() const { return max_drift_; }

 private:
  SpatialModeld model_;
  int substeps_;
  bool project_;
  double max_drift_ = 0;
  MatrixAprime<double> A_;
  MatrixBprime<double> B_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxHeadRows, 1> bu_;
  JointVector<double> q_;
  Eigen::SelfAdjointEigenSolver<Matrix6<double>> eig_;
};

}  // namespace snakecpp::spatial
