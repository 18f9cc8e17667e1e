#pragma once
/// \file control/spatial_controller.hpp
/// The controller of eq. (9) on the 3D head-and-tail model (eqs. 24-25): twelve regulated variables, the subtasks
/// V_u of eqs. (12)-(16), the mode cost V_m of eq. (17) over the grounded middle and the input constraint (20).
///
/// Tutorial
/// --------
///     snakecpp::spatial::SpatialModeld model(15, 0.0685, 3, 3);
///     snakecpp::spatial::SpatialGains gains;                      // K_p = 4 I_12, k_v = 2, ... (see below)
///     snakecpp::spatial::SpatialController ctrl(model, gains);
///     auto [index, V_m] = ctrl.select_mode(head, phi_bar, modes);  // eq. (17)-(18) with t_p = t_k
///     const SpatialControlInput& in = ctrl.input(head, phi_bar, modes[index], w_d, w_d_dot);
///     // in.u: the joint velocities of phi_bar (yaw joints, then raised pitch joints); in.stopped: zeroed.
///
/// eq. (9):  u = B_bar^+ A_bar (w_bar_d_dot + K_p (w_bar_d - w_bar)) + (I - B_bar^+ B_bar) k_v eta,
///           eta = dV_u / dphi_bar
/// eq. (20): u = 0 if |u| > u_lim.
/// The errors of the six angles (roll, pitch, yaw of head and tail) are wrapped to (-pi, pi].
///
/// How it is computed: one thin SVD of B_bar (pseudo-inverse, rank, null-space projector, min s for V_m, V_{u,3})
/// and one of A_bar (V_{u,2}, min s), as the planar controller's SVD path. The determinant gradients use the planar
/// helpers (subtask_cost.hpp): d det = sum_i c_i u_i^T dX v_i with c_i = det_gram_coefficients(s). The matrix
/// derivatives dX/dphi_m come from central differences of the model matrices (step `fd_step`), not from an
/// analytic second derivative of the 3D kinematics: 2 n_j model evaluations per step, no allocation, and accurate
/// to about 1e-9 relative (tested against a finite difference of V_u itself). V_{u,1} (eq. 13) sums over every
/// joint of phi_bar, the raised pitch joints included, with the same c_phi.
///
/// The controller owns its workspace: after construction, `input()`, `mode_cost()` and `select_mode()` do not
/// allocate. It is not safe to share between threads.
///
/// \warning The returned u is never NaN: a non-finite input or intermediate, or a B_bar without full row rank
/// (singular configuration II, or more rows than joints), gives u = 0 with `stopped = true` and the status why.
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "snakecpp/control/best_candidate.hpp"
#include "snakecpp/control/settings.hpp"
#include "snakecpp/control/input.hpp"
#include "snakecpp/math/angles.hpp"
#include "snakecpp/spatial/model.hpp"
#include "snakecpp/control/subtask_cost.hpp"

namespace snakecpp::spatial {

class SpatialController {
 public:
  /// A controller for `model`. \throws std::invalid_argument on a gain out of range.
  SpatialController(const SpatialModeld& model, const SpatialGains& gains) : model_(model), gains_(gains) {
    gains_.validate();
    const int rows = std::min(kMaxWheels, model.n()) + 9;
    svd_B_ = Eigen::JacobiSVD<MatrixBbar<double>>(rows, model.n_j(), Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd_A_ = Eigen::JacobiSVD<MatrixAbar<double>>(rows, 12, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd_values_ = Eigen::JacobiSVD<MatrixBbar<double>>(rows, model.n_j());
    svd_A_values_ = Eigen::JacobiSVD<MatrixAbar<double>>(rows, 12);
  }

  /// The model.
  const SpatialModeld& model() const { return model_; }
  /// The gains.
  const SpatialGains& gains() const { return gains_; }

  /// The regulated variable w_bar = (p_bar_h, p_bar_t).
  Vector12<double> regulated(const Vector6<double>& head, const JointVector<double>& phi_bar) const {
    return model_.regulated(head, phi_bar);
  }

  /// The joint input of eq. (9) with the input constraint (20), for mode `grounded`. The reference stays valid
  /// until the next call.
  const SpatialControlInput& input(const Vector6<double>& head, const JointVector<double>& phi_bar,
                                   const Grounded& grounded, const Vector12<double>& w_d,
                                   const Vector12<double>& w_d_dot) {
    const int nj = model_.n_j();
    SpatialControlInput& out = out_;
    out.u.setZero(nj);
    out.u_raw.setZero(nj);
    out.stopped = false;
    out.status = InputStatus::ok;
    out.error.setZero();
    out.V_u = out.V_m = out.s_min_A = out.s_min_B = 0;
    if (phi_bar.size() != nj)
      throw std::invalid_argument("phi_bar has " + std::to_string(phi_bar.size()) + " entries, expected n_j = " +
                                  std::to_string(nj));
    if (!head.allFinite() || !phi_bar.allFinite() || !w_d.allFinite() || !w_d_dot.allFinite()) {
      out.stopped = true;
      out.status = InputStatus::non_finite;
      out.scale = 0;
      return out;
    }
    evaluate(head, phi_bar, grounded, gains_.kv > 0);
    out.s_min_A = s_min_A_;
    out.s_min_B = s_min_B_;
    out.V_m = gains_.km(0) * s_min_A_ + gains_.km(1) * s_min_B_;
    out.V_u = V_u_;

    const Vector12<double> w = model_.regulated(head, phi_bar);
    out.error = wrapped_w_bar(w_d - w);
    const Vector12<double> r = w_d_dot + gains_.Kp.cwiseProduct(out.error);
    rhs_.noalias() = Abar_ * r;

    // B_bar^+ A_bar r = V S^-1 U^T (A_bar r); B_bar^+ B_bar = V_r V_r^T over the non-zero singular values.
    const auto& sB = svd_B_.singularValues();
    const double tol = gains_.rank_tolerance * (sB.size() ? sB(0) : 0.0);
    int rank = 0;
    for (int i = 0; i < sB.size(); ++i) rank += sB(i) > tol;
    const bool full_row_rank = rank == Bbar_.rows();
    coeff_.noalias() = svd_B_.matrixU().transpose() * rhs_;
    for (int i = 0; i < sB.size(); ++i) coeff_(i) = sB(i) > tol ? coeff_(i) / sB(i) : 0.0;
    out.u_raw.noalias() = svd_B_.matrixV() * coeff_;
    if (gains_.kv > 0) {
      proj_.noalias() = svd_B_.matrixV().leftCols(rank).transpose() * eta_;
      null_ = eta_;
      null_.noalias() -= svd_B_.matrixV().leftCols(rank) * proj_;
      out.u_raw += gains_.kv * null_;
    }
    apply_input_constraint(out, full_row_rank, gains_.u_lim, false, gains_.constraint);
    return out;
  }

  /// V_u of eq. (12) and, if `eta` is non-null, eta = dV_u/dphi_bar, for mode `grounded`.
  double subtask_cost(const Vector6<double>& head, const JointVector<double>& phi_bar, const Grounded& grounded,
                      JointVector<double>* eta = nullptr) {
    evaluate(head, phi_bar, grounded, eta != nullptr);
    if (eta) *eta = eta_;
    return V_u_;
  }

  /// V_m of eq. (17) for mode `grounded`: k_{m,1} min s(A_bar) + k_{m,2} min s(B_bar).
  double mode_cost(const Vector6<double>& head, const JointVector<double>& phi_bar, const Grounded& grounded) {
    model_.two_point_matrices(head, phi_bar, grounded, Abar_, Bbar_);
    double v = 0;
    if (gains_.km(0) != 0) {
      svd_A_values_.compute(Abar_);
      const auto& s = svd_A_values_.singularValues();
      v += gains_.km(0) * (Abar_.rows() < Abar_.cols() ? 0.0 : s(s.size() - 1));
    }
    if (gains_.km(1) != 0 && Bbar_.rows() <= Bbar_.cols()) {
      svd_values_.compute(Bbar_);
      const auto& s = svd_values_.singularValues();
      v += gains_.km(1) * s(s.size() - 1);
    }
    return std::isfinite(v) ? v : -1.0;
  }

  /// The mode of largest V_m among `modes` (eq. 18 with t_p = t_k): (index, V_m). Ties go to the first.
  /// \throws std::invalid_argument on an empty candidate set.
  std::pair<int, double> select_mode(const Vector6<double>& head, const JointVector<double>& phi_bar,
                                     const std::vector<Grounded>& modes) {
    return best_candidate(modes, [&](const Grounded& g) { return mode_cost(head, phi_bar, g); });
  }

 private:
  /// A_bar_, B_bar_, their SVDs, s_min_*, V_u_ and (if `want_eta`) eta_.
  void evaluate(const Vector6<double>& head, const JointVector<double>& phi_bar, const Grounded& grounded,
                bool want_eta) {
    const int nj = model_.n_j();
    const auto& k = gains_.ku;
    model_.two_point_matrices(head, phi_bar, grounded, Abar_, Bbar_);
    svd_B_.compute(Bbar_, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd_A_.compute(Abar_, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const auto& sA = svd_A_.singularValues();
    const auto& sB = svd_B_.singularValues();
    const bool B_wide = Bbar_.rows() <= Bbar_.cols();
    s_min_A_ = Abar_.rows() >= Abar_.cols() ? sA(sA.size() - 1) : 0.0;
    s_min_B_ = B_wide ? sB(sB.size() - 1) : 0.0;
    V_u_ = k(0) * joint_limit_cost<double>(phi_bar, gains_.c_phi, want_eta ? &eta_ : nullptr);
    if (want_eta) eta_ *= k(0);
    V_u_ += k(1) * det_gram(sA) + k(2) * (B_wide ? det_gram(sB) : 0.0);
    if (!want_eta || (k(1) == 0 && !(k(2) != 0 && B_wide))) return;
    // d det / dphi_m = sum_i c_i u_i^T (dX/dphi_m) v_i, dX/dphi_m by central differences of the model matrices.
    if (k(1) != 0) det_gram_coefficients(sA, cA_);
    if (k(2) != 0 && B_wide) det_gram_coefficients(sB, cB_);
    const double h = gains_.fd_step;
    q_ = phi_bar;
    for (int m = 0; m < nj; ++m) {
      q_(m) = phi_bar(m) + h;
      model_.two_point_matrices(head, q_, grounded, Ap_, Bp_);
      q_(m) = phi_bar(m) - h;
      model_.two_point_matrices(head, q_, grounded, Am_, Bm_);
      q_(m) = phi_bar(m);
      double d = 0;
      if (k(1) != 0) {
        Ap_ -= Am_;
        for (int i = 0; i < sA.size(); ++i)
          d += k(1) * cA_(i) * svd_A_.matrixU().col(i).dot(Ap_ * svd_A_.matrixV().col(i)) / (2 * h);
      }
      if (k(2) != 0 && B_wide) {
        Bp_ -= Bm_;
        for (int i = 0; i < sB.size(); ++i)
          d += k(2) * cB_(i) * svd_B_.matrixU().col(i).dot(Bp_ * svd_B_.matrixV().col(i)) / (2 * h);
      }
      eta_(m) += d;
    }
  }

  SpatialModeld model_;
  SpatialGains gains_;
  SpatialControlInput out_;
  // Workspace (sized once; no allocation per step).
  MatrixAbar<double> Abar_, Ap_, Am_;
  MatrixBbar<double> Bbar_, Bp_, Bm_;
  Eigen::JacobiSVD<MatrixBbar<double>> svd_B_, svd_values_;
  Eigen::JacobiSVD<MatrixAbar<double>> svd_A_, svd_A_values_;
  BarVector<double> rhs_, coeff_, cB_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 12, 1> cA_;
  JointVector<double> eta_, null_, proj_, q_;
  double s_min_A_ = 0, s_min_B_ = 0, V_u_ = 0;
};

}  // namespace snakecpp::spatial
