#pragma once
/// \file control/two_point_controller.hpp
/// The two-point controller of Section IV: the joint input of eq. (9) with the redundant input of eqs. (12)-(16),
/// the input constraint of eq. (20) and the mode cost V_m of eq. (17).
///
/// Tutorial
/// --------
///     snakecpp::PlanarModeld model(9, 0.0685);
///     snakecpp::ControllerGains gains;                       // the paper's gains (Section V)
///     snakecpp::TwoPointController ctrl(model, 8, gains);    // second control point: the tail wheel
///     auto in = ctrl.input(head, phi, grounded, w_d, w_d_dot);
///     // in.u: the yaw joint velocities to send; in.stopped: the input constraint zeroed them.
///
/// eq. (9):  u = Bt^+ At (w_d_dot + K_p (w_d - w)) + (I - Bt^+ Bt) k_v eta,   eta = dV_u/dphi
/// eq. (20): u = 0 if |u| > u_lim.
///
/// Beyond the paper (all off by default, so the defaults reproduce Section V):
///   - `redundancy = clamped`: the null-space coordinates of the redundant input come from a small QP that keeps
///     every joint inside phi_lim - margin (redundancy.hpp); when the task itself needs a joint past the limit,
///     the limits take priority and the status is `limited`.
///   - `scale_redundant`: the redundant input is scaled into the headroom the task input leaves under u_lim,
///     so that a strong joint-centring cost cannot trip eq. (20) by itself.
///   See docs/joint_limits.md for why the paper's gains let the joints wind up in ideal kinematics.
///
/// How it is computed (fast path, k_{u,3} = 0 or k_v = 0): with G = Bt Bt^T (n_sigma + 3 square),
/// Bt^+ = Bt^T G^-1 and I - Bt^+ Bt = I - Bt^T G^-1 Bt (one Cholesky factorisation); min s(Bt) = sqrt(min eig G)
/// (only the smallest eigenvalue, by tridiagonalisation and Laguerre's iteration: min_eigenvalue.hpp);
/// V_{u,2} = det(At^T At) = det(A_sigma^T A_sigma) (a 3 x 3 Schur complement) and its gradient from
/// 2 A_sigma adj(A_sigma^T A_sigma) contracted with the sparse dA_sigma/dphi_m, built from prefix sums of cos/sin
/// of the headings (no matrix derivatives).
/// When G is numerically singular (lambda_min(G) <= 1e-14 trace G), one SVD of Bt gives the pseudo-inverse and
/// min s(Bt) (the At terms as above); with k_{u,3} > 0 and eta, an SVD of At and the model's derivative matrices
/// too, as the first version did. Both paths agree to rounding (cpp/tests/test_redundancy.cpp).
///
/// The controller owns its workspace: after construction, `input()` and `mode_cost()` do not allocate.
/// A controller object is therefore not safe to share between threads.
///
/// \warning The returned u is never NaN: a non-finite intermediate result, or a rank-deficient Bt (exact
/// singular configuration II), gives u = 0 with `stopped = true` and a status saying why.
/// \warning `s_min_A` is computed only when k_{m,1} > 0 (it costs an eigen-solve); otherwise it is NaN.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "snakecpp/control/best_candidate.hpp"
#include "snakecpp/control/settings.hpp"
#include "snakecpp/control/input.hpp"
#include "snakecpp/control/redundancy.hpp"
#include "snakecpp/control/subtask_cost.hpp"
#include "snakecpp/math/angles.hpp"
#include "snakecpp/math/min_eigenvalue.hpp"
#include "snakecpp/planar/model.hpp"

namespace snakecpp {

class TwoPointController {
 public:
  /// A controller for `model` with the second control point at wheel `wheel`.
  TwoPointController(const PlanarModeld& model, int wheel, const ControllerGains& gains)
      : model_(model),
        wheel_(wheel),
        gains_(gains),
        derivatives_(std::make_unique<TwoPointDerivatives<double>>()),
        qp_(std::make_unique<SmallQP>()) {
    if (wheel < 0 || wheel >= model.n())
      throw std::invalid_argument("wheel = " + std::to_string(wheel) + " is out of range: need 0 <= wheel <= " +
                                  std::to_string(model.n() - 1));
    gains_.validate();
    const int n = model.n();
    // Size the decompositions once for the largest matrices they will see.
    const int rows = std::min(n + 3, kMaxTwoPointRows);
    svd_B_ = Eigen::JacobiSVD<MatrixBn<double>>(rows, n, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd_A_ = Eigen::JacobiSVD<MatrixAd>(n + 3, 6, Eigen::ComputeThinU | Eigen::ComputeThinV);
    llt_G_ = Eigen::LLT<MatrixG>(rows);
    qr_BT_ = Eigen::HouseholderQR<MatrixBT>(n, rows);
  }

  /// The model.
  const PlanarModeld& model() const { return model_; }
  /// The wheel of the second control point.
  int wheel() const { return wheel_; }
  /// The gains.
  const ControllerGains& gains() const { return gains_; }

  /// The regulated variable w = (p_h, p_k), angles as the model gives them (not wrapped).
  Vector6<double> regulated(const Vector3<double>& head, const VectorN<double>& phi) const {
    Vector6<double> w;
    w.head<3>() = head;
    w.tail<3>() = model_.point_pose(head, phi, wheel_);
    return w;
  }

  /// The joint input of eq. (9) with the input constraint (20), for mode `grounded`.
  ControlInput input(const Vector3<double>& head, const VectorN<double>& phi, const Grounded& grounded,
                     const Vector6<double>& w_d, const Vector6<double>& w_d_dot) {
    const int n = model_.n();
    ControlInput out;
    out.u.setZero(n);
    out.u_raw.setZero(n);
    if (!head.allFinite() || !phi.allFinite() || !w_d.allFinite() || !w_d_dot.allFinite()) {
      out.stopped = true;
      out.status = InputStatus::non_finite;
      return out;
    }
    const bool want_eta = gains_.kv > 0;
    bool full_row_rank = false;
    bool fast = !(want_eta && gains_.ku(2) > 0) && evaluate_fast(head, phi, grounded, want_eta, gains_.km(0) > 0);
    if (!fast) evaluate_svd(head, phi, grounded, want_eta);
    out.s_min_A = s_min_A_;
    out.s_min_B = s_min_B_;
    out.V_m = v_m();
    out.V_u = V_u_;

    // Regulation error, angles wrapped.
    const Vector6<double> w = regulated(head, phi);
    out.error = wrapped_w(w_d - w);
    const Vector6<double> r = w_d_dot + gains_.Kp.cwiseProduct(out.error);
    rhs_.noalias() = At_ * r;

    if (fast) {
      // Main input Bt^T G^-1 At r; redundant input (I - Bt^T G^-1 Bt) eta.
      full_row_rank = true;
      y_ = llt_G_.solve(rhs_);
      u0_.noalias() = Bt_.transpose() * y_;
      if (want_eta) {
        proj_.noalias() = Bt_ * eta_;
        llt_G_.solveInPlace(proj_);
        null_ = eta_;
        null_.noalias() -= Bt_.transpose() * proj_;
      }
    } else {
      // Bt^+ At r = V S^-1 U^T At r; Bt^+ Bt = V_r V_r^T over the non-zero singular values.
      const auto& sB = svd_B_.singularValues();
      const double tol = gains_.rank_tolerance * (sB.size() ? sB(0) : 0.0);
      int rank = 0;
      for (int i = 0; i < sB.size(); ++i) rank += sB(i) > tol;
      // Bt has n_sigma + 3 rows; it has full row rank only if that many singular values are non-zero.
      full_row_rank = rank == Bt_.rows();
      coeff_.noalias() = svd_B_.matrixU().transpose() * rhs_;
      for (int i = 0; i < sB.size(); ++i) coeff_(i) = sB(i) > tol ? coeff_(i) / sB(i) : 0.0;
      u0_.noalias() = svd_B_.matrixV() * coeff_;
      if (want_eta) {
        proj_.noalias() = svd_B_.matrixV().leftCols(rank).transpose() * eta_;
        null_.noalias() = eta_ - svd_B_.matrixV().leftCols(rank) * proj_;
      }
    }
    // The paper's u (u_pref), optionally with the redundant part scaled into the headroom under u_lim.
    out.u_raw = u0_;
    if (want_eta) {
      double alpha = gains_.kv;
      if (gains_.scale_redundant && gains_.u_lim > 0) {
        // u0 lies in the row space of Bt and null_ in its null space: |u0 + a null|^2 = |u0|^2 + a^2 |null|^2.
        const double n0 = u0_.squaredNorm(), nn = null_.squaredNorm(), lim = gains_.u_lim * gains_.u_lim;
        if (nn > 0 && n0 + alpha * alpha * nn > lim) alpha = n0 < lim ? 0.999 * std::sqrt((lim - n0) / nn) : 0.0;
      }
      out.u_raw += alpha * null_;
    }
    bool limited = false;
    if (gains_.redundancy == Redundancy::clamped && full_row_rank && out.u_raw.allFinite()) {
      const double pref_norm = out.u_raw.norm();
      limited = clamp_to_joint_limits(phi, out.u_raw, out.active_limits);
      // The paper's input was within u_lim and only the clamping pushed it past: slow the whole input down
      // to u_lim (the box is convex and holds 0, so the scaled input still respects the joint limits) rather than
      // stopping; eq. (20) keeps its role for the paper's input near singular configuration II.
      const double norm = out.u_raw.norm();
      if (gains_.u_lim > 0 && pref_norm <= gains_.u_lim && norm > gains_.u_lim) {
        out.u_raw *= gains_.u_lim / norm;
        limited = true;
      }
    }

    apply_input_constraint(out, full_row_rank, gains_.u_lim, limited);
    return out;
  }

  /// V_u of eq. (12) and, if `eta` is non-null, eta = dV_u/dphi (analytic), for mode `grounded`.
  double subtask_cost(const Vector3<double>& head, const VectorN<double>& phi, const Grounded& grounded,
                      VectorN<double>* eta = nullptr) {
    const bool want_eta = eta != nullptr;
    if (!(want_eta && gains_.ku(2) > 0) && evaluate_fast(head, phi, grounded, want_eta, false)) {
    } else {
      evaluate_svd(head, phi, grounded, want_eta);
    }
    if (eta) *eta = eta_;
    return V_u_;
  }

  /// V_m of eq. (17) for mode `grounded`: k_{m,1} min s(At) + k_{m,2} min s(Bt).
  double mode_cost(const Vector3<double>& head, const VectorN<double>& phi, const Grounded& grounded) {
    model_.two_point_matrices(head, phi, grounded, wheel_, At_, Bt_);
    double v = 0;
    if (gains_.km(0) != 0) v += gains_.km(0) * s_min_At();
    if (gains_.km(1) != 0) {
      // A Bt with more rows than columns is rank deficient in its rows: its (n_sigma+3)-th singular value is 0.
      if (Bt_.rows() > Bt_.cols()) return v;
      gram_of_Bt();
      if (lmin_G_.compute(G_) && lmin_G_.value() > kGramRankRatio * G_.trace()) {
        v += gains_.km(1) * std::sqrt(lmin_G_.value());
      } else {
        // Too close to rank loss for the Gram matrix to resolve: the SVD of Bt itself.
        svd_B_values_.compute(Bt_);
        const auto& s = svd_B_values_.singularValues();
        v += gains_.km(1) * s(s.size() - 1);
      }
    }
    return v;
  }

  /// The mode of largest V_m among `modes` (eq. 18 with t_p = t_k, as the paper ran it): (index, V_m).
  /// Ties go to the first. \throws std::invalid_argument on an empty candidate set.
  std::pair<int, double> select_mode(const Vector3<double>& head, const VectorN<double>& phi,
                                     const std::vector<Grounded>& modes) {
    return best_candidate(modes, [&](const Grounded& g) { return mode_cost(head, phi, g); });
  }

 private:
  /// Below this ratio of the smallest eigenvalue of G = Bt Bt^T to its trace (s_min / s_max < 1e-7 or a little
  /// more: trace G lies between lambda_max and m lambda_max) the Gram matrix no longer resolves the smallest
  /// singular value and the SVD path is taken.
  static constexpr double kGramRankRatio = 1e-14;

  /// G_ = Bt_ Bt_^T, as a coefficient-wise product (for these sizes faster than Eigen's blocked product).
  void gram_of_Bt() { G_.noalias() = Bt_.lazyProduct(Bt_.transpose()); }

  double v_m() const {
    double v = 0;
    if (gains_.km(0) != 0) v += gains_.km(0) * s_min_A_;
    if (gains_.km(1) != 0) v += gains_.km(1) * s_min_B_;
    return v;
  }

  /// Smallest singular value of At_ from the eigenvalues of At^T At (6 x 6).
  double s_min_At() {
    M6_.noalias() = At_.transpose().lazyProduct(At_);
    eig6_.compute(M6_, Eigen::EigenvaluesOnly);
    return std::sqrt(std::max(0.0, eig6_.eigenvalues()(0)));
  }

  /// The fast evaluation (see the file comment): At_, Bt_, the Cholesky factor of G, s_min_B_, V_u_ and, if
  /// `want_eta`, eta_. Requires k_{u,3} = 0 when `want_eta`. Returns false (nothing usable) when Bt has more rows
  /// than columns or G is too close to singular; the caller then takes the SVD path.
  bool evaluate_fast(const Vector3<double>& head, const VectorN<double>& phi, const Grounded& grounded,
                     bool want_eta, bool want_sA) {
    const int n = model_.n();
    trig_ = model_.heading_trig(head, phi);
    model_.two_point_matrices(trig_, grounded, wheel_, At_, Bt_);
    const int rows = static_cast<int>(Bt_.rows());
    if (rows > n) return false;
    gram_of_Bt();
    if (!lmin_G_.compute(G_) || !(lmin_G_.value() > kGramRankRatio * G_.trace())) return false;
    llt_G_.compute(G_);
    if (llt_G_.info() != Eigen::Success) return false;
    s_min_B_ = std::sqrt(lmin_G_.value());
    s_min_A_ = want_sA ? s_min_At() : std::numeric_limits<double>::quiet_NaN();

    // V_{u,1} + V_{u,2} (and their gradient), then V_{u,3} = det(Bt Bt^T) = det(G) from the Cholesky factor.
    V_u_ = subtask_cost_of_At(phi, grounded, want_eta);
    if (gains_.ku(2) != 0) V_u_ += gains_.ku(2) * llt_G_.matrixLLT().diagonal().array().square().prod();
    return true;
  }

  /// V_{u,1} + V_{u,2} of eq. (12) for the At_ and trig_ in the workspace and, if `want_eta`, their gradient into
  /// eta_ (analytic: the joint-limit term, and d det(At^T At) / dphi, add_det_gram_gradient). Needs no SVD and no
  /// factorisation, whatever the rank of Bt or At.
  ///
  /// V_{u,2} = det(At^T At) = det(S) with S = A_sigma^T A_sigma (3 x 3): At = [A_sigma 0; -J1 I], so
  /// At^T At = [S + J1^T J1, -J1^T; -J1, I], whose Schur complement of the identity block is S. Then
  /// d det(S) = <2 A_sigma adj(S), dA_sigma>, with the adjugate from cofactors (exact also where S is singular,
  /// singular configuration I; J1 drops out).
  double subtask_cost_of_At(const VectorN<double>& phi, const Grounded& grounded, bool want_eta) {
    const auto& k = gains_.ku;
    double v = k(0) * joint_limit_cost<double>(phi, gains_.c_phi, want_eta ? &eta_ : nullptr);
    if (want_eta) eta_ *= k(0);
    if (k(1) != 0) {
      const int ns = static_cast<int>(At_.rows()) - 3;
      const auto A_sigma = At_.topLeftCorner(ns, 3);
      S_.noalias() = A_sigma.transpose().lazyProduct(A_sigma);
      adjS_(0, 0) = S_(1, 1) * S_(2, 2) - S_(1, 2) * S_(2, 1);
      adjS_(0, 1) = S_(0, 2) * S_(2, 1) - S_(0, 1) * S_(2, 2);
      adjS_(0, 2) = S_(0, 1) * S_(1, 2) - S_(0, 2) * S_(1, 1);
      adjS_(1, 1) = S_(0, 0) * S_(2, 2) - S_(0, 2) * S_(2, 0);
      adjS_(1, 2) = S_(0, 2) * S_(1, 0) - S_(0, 0) * S_(1, 2);
      adjS_(2, 2) = S_(0, 0) * S_(1, 1) - S_(0, 1) * S_(1, 0);
      adjS_(1, 0) = adjS_(0, 1);
      adjS_(2, 0) = adjS_(0, 2);
      adjS_(2, 1) = adjS_(1, 2);
      const double det = S_.row(0).dot(adjS_.col(0));
      v += k(1) * det;
      if (want_eta) add_det_gram_gradient(grounded, k(1));
    }
    return v;
  }

  /// eta += weight * d det(At^T At) / dphi = weight <W, dA_sigma/dphi_m> with W = 2 A_sigma adj(S) (S_, adjS_ of
  /// subtask_cost_of_At), contracted with the (sparse) derivatives of the grounded rows of eq. (2) (as in
  /// planar/model.hpp, fill_two_point_derivatives), in O(n_sigma n). The cosines and sines are trig_'s, the ones
  /// the model built At_ from.
  void add_det_gram_gradient(const Grounded& grounded, double weight) {
    const int n = model_.n();
    const double l = model_.link_length();
    const int ns = static_cast<int>(At_.rows()) - 3;
    W_.noalias() = At_.topLeftCorner(ns, 3).lazyProduct(adjS_);
    W_ *= 2.0;
    // Prefix sums PC[m] = sum_{j<m} cos th_j, PS[m] = sum_{j<m} sin th_j.
    const auto &c = trig_.c, &s = trig_.s;
    PC_.resize(n + 1);
    PS_.resize(n + 1);
    PC_(0) = PS_(0) = 0;
    for (int i = 0; i < n; ++i) {
      PC_(i + 1) = PC_(i) + c(i);
      PS_(i + 1) = PS_(i) + s(i);
    }
    // Per grounded row r (wheel i): a_r = W(r,0) cos th_i + W(r,1) sin th_i - l W(r,2) sin(th_i - th_h) is the
    // part of <dAt/dphi_m, W> that does not depend on m (for m <= i); the m-dependent part is
    // -2 l W(r,2) (sin th_i PC[m] - cos th_i PS[m]).
    const double ch = trig_.ch, sh = trig_.sh;  // sin(th_i - th_h) = s_i ch - c_i sh
    int r = 0;
    for (int i = 0; i < n; ++i) {
      if (!grounded.test(i)) continue;
      wheel_of_row_[r] = i;
      a_row_(r) = W_(r, 0) * c(i) + W_(r, 1) * s(i) - l * W_(r, 2) * (s(i) * ch - c(i) * sh);
      ++r;
    }
    for (int m = 0; m < n; ++m) {
      double e = 0;
      for (int q = 0; q < ns; ++q) {
        const int i = wheel_of_row_[q];
        if (i < m) continue;
        e += a_row_(q) - 2.0 * l * W_(q, 2) * (s(i) * PC_(m) - c(i) * PS_(m));
      }
      eta_(m) += weight * e;
    }
  }

  /// The SVD evaluation, for a Bt of any rank: one SVD of Bt gives the pseudo-inverse of eq. (9) and min s(Bt).
  /// V_{u,1} and V_{u,2} come from subtask_cost_of_At as on the fast path; only the gradient of V_{u,3}
  /// (k_{u,3} > 0 with `with_derivatives`) takes the first version's way: an SVD of At too and the model's
  /// derivative matrices. Fills At_, Bt_, svd_B_, s_min_B_, s_min_A_ (NaN unless k_{m,1} > 0 or that way), V_u_
  /// and (if `with_derivatives`) eta_.
  void evaluate_svd(const Vector3<double>& head, const VectorN<double>& phi, const Grounded& grounded,
                    bool with_derivatives) {
    const int n = model_.n();
    const auto& k = gains_.ku;
    const bool first_version = with_derivatives && k(2) > 0;
    trig_ = model_.heading_trig(head, phi);
    model_.two_point_matrices(trig_, grounded, wheel_, At_, Bt_, first_version ? derivatives_.get() : nullptr);
    svd_B_.compute(Bt_, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const auto& sB = svd_B_.singularValues();
    s_min_B_ = Bt_.rows() > Bt_.cols() ? 0.0 : sB(sB.size() - 1);
    const bool B_has_full_size = Bt_.rows() <= Bt_.cols();
    if (!first_version) {
      s_min_A_ = gains_.km(0) > 0 ? s_min_At() : std::numeric_limits<double>::quiet_NaN();
      V_u_ = subtask_cost_of_At(phi, grounded, with_derivatives);
      if (k(2) != 0 && B_has_full_size) V_u_ += k(2) * det_gram(sB);
      return;
    }
    At_dyn_ = At_;
    svd_A_.compute(At_dyn_, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const auto& sA = svd_A_.singularValues();
    s_min_A_ = sA(sA.size() - 1);
    double v = k(0) * joint_limit_cost<double>(phi, gains_.c_phi, &eta_);
    eta_ *= k(0);
    v += k(1) * det_gram(sA) + k(2) * (B_has_full_size ? det_gram(sB) : 0.0);
    V_u_ = v;
    if (k(1) > 0) {
      det_gram_coefficients(sA, c6_);
      const auto& U = svd_A_.matrixU();
      const auto& V = svd_A_.matrixV();
      for (int m = 0; m < n; ++m) {
        double d = 0;
        for (int i = 0; i < 6; ++i) d += c6_(i) * U.col(i).dot(derivatives_->d_At[m] * V.col(i));
        eta_(m) += k(1) * d;
      }
    }
    if (k(2) > 0 && B_has_full_size) {
      cm_.resize(sB.size());
      det_gram_coefficients(sB, cm_);
      const auto& U = svd_B_.matrixU();
      const auto& V = svd_B_.matrixV();
      for (int m = 0; m < n; ++m) {
        double d = 0;
        for (int i = 0; i < sB.size(); ++i) d += cm_(i) * U.col(i).dot(derivatives_->d_Bt[m] * V.col(i));
        eta_(m) += k(2) * d;
      }
    }
  }

  /// The clamped resolution (redundancy.hpp): replaces `u` (the paper's input, u0_ + redundant part) by the
  /// nearest input u0_ + N z within the joint-velocity bounds; if there is none, by the bounded least-squares
  /// input. Returns true in the second case. Requires Bt_ of full row rank and u0_ set.
  bool clamp_to_joint_limits(const VectorN<double>& phi, VectorN<double>& u, int& active) {
    const int n = model_.n();
    const double reach = gains_.joint_limit - gains_.limit_margin;
    lo_.resize(n);
    hi_.resize(n);
    bool inside = true;
    for (int i = 0; i < n; ++i) {
      hi_(i) = gains_.limit_gain * (reach - phi(i));
      lo_(i) = -gains_.limit_gain * (reach + phi(i));
      inside = inside && u(i) <= hi_(i) && u(i) >= lo_(i);
    }
    active = 0;
    if (inside) return false;
    // Orthonormal basis N of null(Bt): the last n - rows columns of Q in Bt^T = Q [R; 0].
    const int rows = static_cast<int>(Bt_.rows());
    const int dim = n - rows;
    SmallQP& qp = *qp_;
    if (dim > 0) {
      BT_ = Bt_.transpose();
      qr_BT_.compute(BT_);
      Q_ = qr_BT_.householderQ();
      // min 1/2 |z|^2 - z_d^T z with z_d = N^T (u - u0): the point of the affine set nearest the paper's u.
      qp.reset(dim);
      qp.set_identity_hessian();
      dz_ = u - u0_;
      qp.linear().noalias() = -(Q_.rightCols(dim).transpose() * dz_);
      for (int i = 0; i < n; ++i) {
        qp.add_constraint(Q_.row(i).tail(dim).transpose(), hi_(i) - u0_(i));
        qp.add_constraint(-Q_.row(i).tail(dim).transpose(), u0_(i) - lo_(i));
      }
      if (qp.solve()) {
        u = u0_;
        u.noalias() += Q_.rightCols(dim) * qp.solution();
        active = qp.active_count();
        return false;
      }
    }
    // No null-space input keeps the joints in range: the limits first, then the task in the least-squares sense,
    // then the paper's input (weight eps): min |Bt u - At r|^2 + eps |u - u_pref|^2 over lo <= u <= hi.
    const double eps = 1e-6;
    qp.reset(n);
    qp.hessian().noalias() = Bt_.transpose() * Bt_;
    qp.hessian().diagonal().array() += eps;
    qp.linear().noalias() = -(Bt_.transpose() * rhs_);
    qp.linear() -= eps * u;
    for (int i = 0; i < n; ++i) {
      unit_.setZero(n);
      unit_(i) = 1;
      qp.add_constraint(unit_, hi_(i));
      qp.add_constraint(-unit_, -lo_(i));
    }
    if (qp.solve()) {
      u = qp.solution();
      active = qp.active_count();
    } else {
      // Cannot happen for lo <= 0 <= hi; keep the joints still rather than send anything unchecked.
      u.setZero(n);
      active = n;
    }
    return true;
  }

  PlanarModeld model_;
  int wheel_;
  ControllerGains gains_;
  // Workspace (sized once; no allocation per step).
  MatrixA6<double> At_;
  MatrixBn<double> Bt_;
  std::unique_ptr<TwoPointDerivatives<double>> derivatives_;
  std::unique_ptr<SmallQP> qp_;
  Eigen::JacobiSVD<MatrixBn<double>> svd_B_;
  // Thin U/V need a dynamic column count, so At is copied into a matrix with at most 6 columns.
  using MatrixAd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxTwoPointRows, 6>;
  using MatrixG = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxTwoPointRows,
                                kMaxTwoPointRows>;
  using MatrixBT = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxWheels,
                                 kMaxTwoPointRows>;
  MatrixAd At_dyn_;
  Eigen::JacobiSVD<MatrixAd> svd_A_;
  Eigen::JacobiSVD<MatrixBn<double>> svd_B_values_;
  MatrixG G_;
  Eigen::LLT<MatrixG> llt_G_;
  SymmetricMinEigenvalue<double, kMaxTwoPointRows> lmin_G_;
  Matrix6<double> M6_;
  Eigen::SelfAdjointEigenSolver<Matrix6<double>> eig6_;
  Matrix3<double> S_, adjS_;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::ColMajor, kMaxTwoPointRows, 3> W_;
  MatrixBT BT_;
  Eigen::HouseholderQR<MatrixBT> qr_BT_;
  MatrixNN<double> Q_;
  VectorM<double> rhs_, coeff_, proj_, cm_, y_, a_row_ = VectorM<double>::Zero(kMaxTwoPointRows);
  Vector6<double> c6_;
  VectorN<double> eta_, null_, u0_, lo_, hi_, dz_, unit_;
  PlanarModeld::HeadingTrig trig_;  ///< headings, cos and sin of the pose of the last evaluation
  Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxWheels + 1, 1> PC_, PS_;
  int wheel_of_row_[kMaxTwoPointRows] = {};
  double s_min_A_ = 0, s_min_B_ = 0, V_u_ = 0;
};

}  // namespace snakecpp
