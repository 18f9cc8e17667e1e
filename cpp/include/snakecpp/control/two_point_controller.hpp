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
/// Structure: the controller is its constant part (model, wheel, gains) and a workspace, TwoPointControllerData
/// (two_point_data.hpp), sized once at construction; after it, `input()` and `mode_cost()` do not allocate. The
/// steps are free functions over the two in namespace two_point: evaluate_fast / evaluate_svd (the two paths
/// above; `evaluate` picks one), fast_input / svd_input (eq. 9 on each path), clamp_to_joint_limits (the
/// clamped redundancy) and mode_cost (eq. 17). A controller object is not safe to share between threads.
///
/// \warning The returned u is never NaN: a non-finite intermediate result, or a rank-deficient Bt (exact
/// singular configuration II), gives u = 0 with `stopped = true` and a status saying why.
/// \warning `s_min_A` is computed only when k_{m,1} > 0 (it costs an eigen-solve); otherwise it is NaN.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "snakecpp/control/best_candidate.hpp"
#include "snakecpp/control/settings.hpp"
#include "snakecpp/control/input.hpp"
#include "snakecpp/control/redundancy.hpp"
#include "snakecpp/control/subtask_cost.hpp"
#include "snakecpp/control/two_point_data.hpp"
#include "snakecpp/math/angles.hpp"
#include "snakecpp/math/min_eigenvalue.hpp"
#include "snakecpp/planar/model.hpp"

namespace snakecpp {

/// The steps of TwoPointController as free functions over its constant part (the model, the wheel of the second
/// control point, the gains) and its workspace (TwoPointControllerData), which each step reads and writes. The
/// class runs them in order; they are here on their own so that each path can be read (and tested) by itself.
namespace two_point {

/// Below this ratio of the smallest eigenvalue of G = Bt Bt^T to its trace (s_min / s_max < 1e-7 or a little
/// more: trace G lies between lambda_max and m lambda_max) the Gram matrix no longer resolves the smallest
/// singular value and the SVD path is taken.
inline constexpr double kGramRankRatio = 1e-14;

/// d.G = Bt Bt^T, as a coefficient-wise product (for these sizes faster than Eigen's blocked product).
inline void gram_of_Bt(TwoPointControllerData& d) { d.G.noalias() = d.Bt.lazyProduct(d.Bt.transpose()); }

/// Smallest singular value of d.At from the eigenvalues of At^T At (6 x 6): cheaper than an SVD of At.
inline double s_min_At(TwoPointControllerData& d) {
  d.M6.noalias() = d.At.transpose().lazyProduct(d.At);
  d.eig6.compute(d.M6, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, d.eig6.eigenvalues()(0)));
}

/// d.eta += weight * d det(At^T At) / dphi = weight <W, dA_sigma/dphi_m> with W = 2 A_sigma adj(S) (d.S, d.adjS of
/// subtask_cost_of_At), contracted with the (sparse) derivatives of the grounded rows of eq. (2) (as in
/// planar/model.hpp, fill_two_point_derivatives), in O(n_sigma n): no matrix derivatives are built. The cosines
/// and sines are d.trig's, the ones the model built d.At from.
inline void add_det_gram_gradient(const PlanarModeld& model, TwoPointControllerData& d, const Grounded& grounded,
                                  double weight) {
  const int n = model.n();
  const double l = model.link_length();
  const int ns = static_cast<int>(d.At.rows()) - 3;
  d.W.noalias() = d.At.topLeftCorner(ns, 3).lazyProduct(d.adjS);
  d.W *= 2.0;
  // Prefix sums PC[m] = sum_{j<m} cos th_j, PS[m] = sum_{j<m} sin th_j.
  const auto &c = d.trig.c, &s = d.trig.s;
  d.PC.resize(n + 1);
  d.PS.resize(n + 1);
  d.PC(0) = d.PS(0) = 0;
  for (int i = 0; i < n; ++i) {
    d.PC(i + 1) = d.PC(i) + c(i);
    d.PS(i + 1) = d.PS(i) + s(i);
  }
  // Per grounded row r (wheel i): a_r = W(r,0) cos th_i + W(r,1) sin th_i - l W(r,2) sin(th_i - th_h) is the
  // part of <dAt/dphi_m, W> that does not depend on m (for m <= i); the m-dependent part is
  // -2 l W(r,2) (sin th_i PC[m] - cos th_i PS[m]).
  const double ch = d.trig.ch, sh = d.trig.sh;  // sin(th_i - th_h) = s_i ch - c_i sh
  int r = 0;
  for (int i = 0; i < n; ++i) {
    if (!grounded.test(i)) continue;
    d.wheel_of_row[r] = i;
    d.a_row(r) = d.W(r, 0) * c(i) + d.W(r, 1) * s(i) - l * d.W(r, 2) * (s(i) * ch - c(i) * sh);
    ++r;
  }
  for (int m = 0; m < n; ++m) {
    double e = 0;
    for (int q = 0; q < ns; ++q) {
      const int i = d.wheel_of_row[q];
      if (i < m) continue;
      e += d.a_row(q) - 2.0 * l * d.W(q, 2) * (s(i) * d.PC(m) - c(i) * d.PS(m));
    }
    d.eta(m) += weight * e;
  }
}

/// V_{u,1} + V_{u,2} of eq. (12) for the d.At and d.trig in the workspace and, if `want_eta`, their gradient into
/// d.eta (analytic: the joint-limit term, and d det(At^T At) / dphi, add_det_gram_gradient). Needs no SVD and no
/// factorisation, whatever the rank of Bt or At, so both paths use it.
///
/// V_{u,2} = det(At^T At) = det(S) with S = A_sigma^T A_sigma (3 x 3): At = [A_sigma 0; -J1 I], so
/// At^T At = [S + J1^T J1, -J1^T; -J1, I], whose Schur complement of the identity block is S. Then
/// d det(S) = <2 A_sigma adj(S), dA_sigma>, with the adjugate from cofactors (exact also where S is singular,
/// singular configuration I; J1 drops out).
inline double subtask_cost_of_At(const PlanarModeld& model, const ControllerGains& gains, TwoPointControllerData& d,
                                 const VectorN<double>& phi, const Grounded& grounded, bool want_eta) {
  const auto& k = gains.ku;
  double v = k(0) * joint_limit_cost<double>(phi, gains.c_phi, want_eta ? &d.eta : nullptr);
  if (want_eta) d.eta *= k(0);
  if (k(1) != 0) {
    const int ns = static_cast<int>(d.At.rows()) - 3;
    const auto A_sigma = d.At.topLeftCorner(ns, 3);
    auto& S = d.S;
    auto& adjS = d.adjS;
    S.noalias() = A_sigma.transpose().lazyProduct(A_sigma);
    adjS(0, 0) = S(1, 1) * S(2, 2) - S(1, 2) * S(2, 1);
    adjS(0, 1) = S(0, 2) * S(2, 1) - S(0, 1) * S(2, 2);
    adjS(0, 2) = S(0, 1) * S(1, 2) - S(0, 2) * S(1, 1);
    adjS(1, 1) = S(0, 0) * S(2, 2) - S(0, 2) * S(2, 0);
    adjS(1, 2) = S(0, 2) * S(1, 0) - S(0, 0) * S(1, 2);
    adjS(2, 2) = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
    adjS(1, 0) = adjS(0, 1);
    adjS(2, 0) = adjS(0, 2);
    adjS(2, 1) = adjS(1, 2);
    const double det = S.row(0).dot(adjS.col(0));
    v += k(1) * det;
    if (want_eta) add_det_gram_gradient(model, d, grounded, k(1));
  }
  return v;
}

/// The fast evaluation (see the file comment), because one Cholesky factorisation of the small G = Bt Bt^T and
/// one eigenvalue of it cost far less than an SVD of Bt: fills d.At, d.Bt, d.trig, d.G, d.llt_G, d.s_min_B,
/// d.s_min_A (NaN unless `want_sA`), d.V_u and, if `want_eta`, d.eta. Requires k_{u,3} = 0 when `want_eta` (its
/// gradient needs the SVD). Returns false (nothing usable) when Bt has more rows than columns or G is too close
/// to singular; the caller then takes the SVD path.
inline bool evaluate_fast(const PlanarModeld& model, int wheel, const ControllerGains& gains,
                          TwoPointControllerData& d, const Vector3<double>& head, const VectorN<double>& phi,
                          const Grounded& grounded, bool want_eta, bool want_sA) {
  const int n = model.n();
  d.trig = model.heading_trig(head, phi);
  model.two_point_matrices(d.trig, grounded, wheel, d.At, d.Bt);
  const int rows = static_cast<int>(d.Bt.rows());
  if (rows > n) return false;
  gram_of_Bt(d);
  if (!d.lmin_G.compute(d.G) || !(d.lmin_G.value() > kGramRankRatio * d.G.trace())) return false;
  d.llt_G.compute(d.G);
  if (d.llt_G.info() != Eigen::Success) return false;
  d.s_min_B = std::sqrt(d.lmin_G.value());
  d.s_min_A = want_sA ? s_min_At(d) : std::numeric_limits<double>::quiet_NaN();

  // V_{u,1} + V_{u,2} (and their gradient), then V_{u,3} = det(Bt Bt^T) = det(G) from the Cholesky factor.
  d.V_u = subtask_cost_of_At(model, gains, d, phi, grounded, want_eta);
  if (gains.ku(2) != 0) d.V_u += gains.ku(2) * d.llt_G.matrixLLT().diagonal().array().square().prod();
  return true;
}

/// The SVD evaluation, because it holds for a Bt of any rank (near or at singular configuration II, or with more
/// rows than joints) where G cannot be factorised: one SVD of Bt gives the pseudo-inverse of eq. (9) and min s(Bt).
/// V_{u,1} and V_{u,2} come from subtask_cost_of_At as on the fast path; only the gradient of V_{u,3}
/// (k_{u,3} > 0 with `with_derivatives`) takes the first version's way: an SVD of At too and the model's
/// derivative matrices. Fills d.At, d.Bt, d.trig, d.svd_B, d.s_min_B, d.s_min_A (NaN unless k_{m,1} > 0 or that
/// way), d.V_u and (if `with_derivatives`) d.eta.
inline void evaluate_svd(const PlanarModeld& model, int wheel, const ControllerGains& gains,
                         TwoPointControllerData& d, const Vector3<double>& head, const VectorN<double>& phi,
                         const Grounded& grounded, bool with_derivatives) {
  const int n = model.n();
  const auto& k = gains.ku;
  const bool first_version = with_derivatives && k(2) > 0;
  d.trig = model.heading_trig(head, phi);
  model.two_point_matrices(d.trig, grounded, wheel, d.At, d.Bt, first_version ? d.derivatives.get() : nullptr);
  d.svd_B.compute(d.Bt, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sB = d.svd_B.singularValues();
  d.s_min_B = d.Bt.rows() > d.Bt.cols() ? 0.0 : sB(sB.size() - 1);
  const bool B_has_full_size = d.Bt.rows() <= d.Bt.cols();
  if (!first_version) {
    d.s_min_A = gains.km(0) > 0 ? s_min_At(d) : std::numeric_limits<double>::quiet_NaN();
    d.V_u = subtask_cost_of_At(model, gains, d, phi, grounded, with_derivatives);
    if (k(2) != 0 && B_has_full_size) d.V_u += k(2) * det_gram(sB);
    return;
  }
  d.At_dyn = d.At;
  d.svd_A.compute(d.At_dyn, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sA = d.svd_A.singularValues();
  d.s_min_A = sA(sA.size() - 1);
  double v = k(0) * joint_limit_cost<double>(phi, gains.c_phi, &d.eta);
  d.eta *= k(0);
  v += k(1) * det_gram(sA) + k(2) * (B_has_full_size ? det_gram(sB) : 0.0);
  d.V_u = v;
  if (k(1) > 0) {
    det_gram_coefficients(sA, d.c6);
    const auto& U = d.svd_A.matrixU();
    const auto& V = d.svd_A.matrixV();
    for (int m = 0; m < n; ++m) {
      double e = 0;
      for (int i = 0; i < 6; ++i) e += d.c6(i) * U.col(i).dot(d.derivatives->d_At[m] * V.col(i));
      d.eta(m) += k(1) * e;
    }
  }
  if (k(2) > 0 && B_has_full_size) {
    d.cm.resize(sB.size());
    det_gram_coefficients(sB, d.cm);
    const auto& U = d.svd_B.matrixU();
    const auto& V = d.svd_B.matrixV();
    for (int m = 0; m < n; ++m) {
      double e = 0;
      for (int i = 0; i < sB.size(); ++i) e += d.cm(i) * U.col(i).dot(d.derivatives->d_Bt[m] * V.col(i));
      d.eta(m) += k(2) * e;
    }
  }
}

/// One evaluation for the pose: the fast path when it applies and G is well conditioned, otherwise the SVD path.
/// Returns true for the fast path (d.llt_G is then valid), false for the SVD path (d.svd_B is).
inline bool evaluate(const PlanarModeld& model, int wheel, const ControllerGains& gains, TwoPointControllerData& d,
                     const Vector3<double>& head, const VectorN<double>& phi, const Grounded& grounded,
                     bool want_eta, bool want_sA) {
  const bool fast = !(want_eta && gains.ku(2) > 0) &&
                    evaluate_fast(model, wheel, gains, d, head, phi, grounded, want_eta, want_sA);
  if (!fast) evaluate_svd(model, wheel, gains, d, head, phi, grounded, want_eta);
  return fast;
}

/// Eq. (9) after evaluate_fast, because Bt then has full row rank and Bt^+ = Bt^T G^-1 needs only the Cholesky
/// factor already at hand: the main input d.u0 = Bt^T G^-1 d.rhs and, if `want_eta`, the redundant direction
/// d.null = (I - Bt^T G^-1 Bt) d.eta. Needs d.rhs = At r.
inline void fast_input(TwoPointControllerData& d, bool want_eta) {
  d.y = d.llt_G.solve(d.rhs);
  d.u0.noalias() = d.Bt.transpose() * d.y;
  if (want_eta) {
    d.proj.noalias() = d.Bt * d.eta;
    d.llt_G.solveInPlace(d.proj);
    d.null = d.eta;
    d.null.noalias() -= d.Bt.transpose() * d.proj;
  }
}

/// Eq. (9) after evaluate_svd, because only the SVD resolves a Bt that has lost rank: Bt^+ At r = V S^-1 U^T At r
/// and Bt^+ Bt = V_r V_r^T over the singular values above rank_tolerance * s_max. Writes d.u0 and, if `want_eta`,
/// d.null. Needs d.rhs = At r. Returns whether Bt has full row rank (eq. 9 is then exact; otherwise the caller
/// stops, singular configuration II).
inline bool svd_input(const ControllerGains& gains, TwoPointControllerData& d, bool want_eta) {
  const auto& sB = d.svd_B.singularValues();
  const double tol = gains.rank_tolerance * (sB.size() ? sB(0) : 0.0);
  int rank = 0;
  for (int i = 0; i < sB.size(); ++i) rank += sB(i) > tol;
  d.coeff.noalias() = d.svd_B.matrixU().transpose() * d.rhs;
  for (int i = 0; i < sB.size(); ++i) d.coeff(i) = sB(i) > tol ? d.coeff(i) / sB(i) : 0.0;
  d.u0.noalias() = d.svd_B.matrixV() * d.coeff;
  if (want_eta) {
    d.proj.noalias() = d.svd_B.matrixV().leftCols(rank).transpose() * d.eta;
    d.null.noalias() = d.eta - d.svd_B.matrixV().leftCols(rank) * d.proj;
  }
  // Bt has n_sigma + 3 rows; it has full row rank only if that many singular values are non-zero.
  return rank == d.Bt.rows();
}

/// The clamped resolution (redundancy.hpp), because the soft joint-limit cost of eq. (13) does not keep the joints
/// in range: replaces `u` (the paper's input, d.u0 + redundant part) by the nearest input d.u0 + N z within the
/// joint-velocity bounds; if there is none, by the bounded least-squares input. `active` is the number of bounds
/// active at the QP's solution. Returns true in the second case (the limits won over the task). Requires d.Bt of
/// full row rank, d.u0 and d.rhs set.
inline bool clamp_to_joint_limits(const PlanarModeld& model, const ControllerGains& gains, TwoPointControllerData& d,
                                  const VectorN<double>& phi, VectorN<double>& u, int& active) {
  const int n = model.n();
  const double reach = gains.joint_limit - gains.limit_margin;
  d.lo.resize(n);
  d.hi.resize(n);
  bool inside = true;
  for (int i = 0; i < n; ++i) {
    d.hi(i) = gains.limit_gain * (reach - phi(i));
    d.lo(i) = -gains.limit_gain * (reach + phi(i));
    inside = inside && u(i) <= d.hi(i) && u(i) >= d.lo(i);
  }
  active = 0;
  if (inside) return false;
  // Orthonormal basis N of null(Bt): the last n - rows columns of Q in Bt^T = Q [R; 0].
  const int rows = static_cast<int>(d.Bt.rows());
  const int dim = n - rows;
  SmallQP& qp = *d.qp;
  if (dim > 0) {
    d.BT = d.Bt.transpose();
    d.qr_BT.compute(d.BT);
    d.Q = d.qr_BT.householderQ();
    // min 1/2 |z|^2 - z_d^T z with z_d = N^T (u - u0): the point of the affine set nearest the paper's u.
    qp.reset(dim);
    qp.set_identity_hessian();
    d.dz = u - d.u0;
    qp.linear().noalias() = -(d.Q.rightCols(dim).transpose() * d.dz);
    for (int i = 0; i < n; ++i) {
      qp.add_constraint(d.Q.row(i).tail(dim).transpose(), d.hi(i) - d.u0(i));
      qp.add_constraint(-d.Q.row(i).tail(dim).transpose(), d.u0(i) - d.lo(i));
    }
    if (qp.solve()) {
      u = d.u0;
      u.noalias() += d.Q.rightCols(dim) * qp.solution();
      active = qp.active_count();
      return false;
    }
  }
  // No null-space input keeps the joints in range: the limits first, then the task in the least-squares sense,
  // then the paper's input (weight eps): min |Bt u - At r|^2 + eps |u - u_pref|^2 over lo <= u <= hi.
  const double eps = 1e-6;
  qp.reset(n);
  qp.hessian().noalias() = d.Bt.transpose() * d.Bt;
  qp.hessian().diagonal().array() += eps;
  qp.linear().noalias() = -(d.Bt.transpose() * d.rhs);
  qp.linear() -= eps * u;
  for (int i = 0; i < n; ++i) {
    d.unit.setZero(n);
    d.unit(i) = 1;
    qp.add_constraint(d.unit, d.hi(i));
    qp.add_constraint(-d.unit, -d.lo(i));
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

/// V_m of eq. (17) for mode `grounded`: k_{m,1} min s(At) + k_{m,2} min s(Bt). Its own evaluation, because the
/// selection scores every candidate mode and needs neither V_u nor a factorisation that eq. (9) could reuse:
/// min s(Bt) from the smallest eigenvalue of G, or from an SVD of Bt when G cannot resolve it.
inline double mode_cost(const PlanarModeld& model, int wheel, const ControllerGains& gains, TwoPointControllerData& d,
                        const Vector3<double>& head, const VectorN<double>& phi, const Grounded& grounded) {
  model.two_point_matrices(head, phi, grounded, wheel, d.At, d.Bt);
  double v = 0;
  if (gains.km(0) != 0) v += gains.km(0) * s_min_At(d);
  if (gains.km(1) != 0) {
    // A Bt with more rows than columns is rank deficient in its rows: its (n_sigma+3)-th singular value is 0.
    if (d.Bt.rows() > d.Bt.cols()) return v;
    gram_of_Bt(d);
    if (d.lmin_G.compute(d.G) && d.lmin_G.value() > kGramRankRatio * d.G.trace()) {
      v += gains.km(1) * std::sqrt(d.lmin_G.value());
    } else {
      // Too close to rank loss for the Gram matrix to resolve: the SVD of Bt itself.
      d.svd_B_values.compute(d.Bt);
      const auto& s = d.svd_B_values.singularValues();
      v += gains.km(1) * s(s.size() - 1);
    }
  }
  return v;
}

}  // namespace two_point

/// The controller: the constant part (model, wheel, gains) and its workspace, with the steps of namespace
/// two_point run in order.
class TwoPointController {
 public:
  /// A controller for `model` with the second control point at wheel `wheel`.
  /// \throws std::invalid_argument on a wheel out of range or a gain out of range.
  TwoPointController(const PlanarModeld& model, int wheel, const ControllerGains& gains)
      : model_(model), wheel_(wheel), gains_(gains), data_(model) {
    if (wheel < 0 || wheel >= model.n())
      throw std::invalid_argument("wheel = " + std::to_string(wheel) + " is out of range: need 0 <= wheel <= " +
                                  std::to_string(model.n() - 1));
    gains_.validate();
  }

  /// The model.
  const PlanarModeld& model() const { return model_; }
  /// The wheel of the second control point.
  int wheel() const { return wheel_; }
  /// The gains.
  const ControllerGains& gains() const { return gains_; }
  /// The workspace of the last evaluation (At, Bt, eta, ...): valid until the next call.
  const TwoPointControllerData& data() const { return data_; }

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
    TwoPointControllerData& d = data_;
    ControlInput out;
    out.u.setZero(n);
    out.u_raw.setZero(n);
    if (!head.allFinite() || !phi.allFinite() || !w_d.allFinite() || !w_d_dot.allFinite()) {
      out.stopped = true;
      out.status = InputStatus::non_finite;
      out.scale = 0;
      return out;
    }
    const bool want_eta = gains_.kv > 0;
    const bool fast = two_point::evaluate(model_, wheel_, gains_, d, head, phi, grounded, want_eta, gains_.km(0) > 0);
    out.s_min_A = d.s_min_A;
    out.s_min_B = d.s_min_B;
    out.V_m = v_m();
    out.V_u = d.V_u;

    // Regulation error, angles wrapped.
    const Vector6<double> w = regulated(head, phi);
    out.error = wrapped_w(w_d - w);
    const Vector6<double> r = w_d_dot + gains_.Kp.cwiseProduct(out.error);
    d.rhs.noalias() = d.At * r;

    // Main input d.u0 and redundant direction d.null of eq. (9).
    bool full_row_rank = true;
    if (fast)
      two_point::fast_input(d, want_eta);
    else
      full_row_rank = two_point::svd_input(gains_, d, want_eta);

    // The paper's u (u_pref), optionally with the redundant part scaled into the headroom under u_lim.
    out.u_raw = d.u0;
    if (want_eta) {
      double alpha = gains_.kv;
      if (gains_.scale_redundant && gains_.u_lim > 0) {
        // u0 lies in the row space of Bt and null in its null space: |u0 + a null|^2 = |u0|^2 + a^2 |null|^2.
        const double n0 = d.u0.squaredNorm(), nn = d.null.squaredNorm(), lim = gains_.u_lim * gains_.u_lim;
        if (nn > 0 && n0 + alpha * alpha * nn > lim) alpha = n0 < lim ? 0.999 * std::sqrt((lim - n0) / nn) : 0.0;
      }
      out.u_raw += alpha * d.null;
    }
    bool limited = false;
    if (gains_.redundancy == Redundancy::clamped && full_row_rank && out.u_raw.allFinite()) {
      const double pref_norm = out.u_raw.norm();
      limited = two_point::clamp_to_joint_limits(model_, gains_, d, phi, out.u_raw, out.active_limits);
      // The paper's input was within u_lim and only the clamping pushed it past: slow the whole input down
      // to u_lim (the box is convex and holds 0, so the scaled input still respects the joint limits) rather than
      // stopping; eq. (20) keeps its role for the paper's input near singular configuration II.
      const double norm = out.u_raw.norm();
      if (gains_.u_lim > 0 && pref_norm <= gains_.u_lim && norm > gains_.u_lim) {
        out.u_raw *= gains_.u_lim / norm;
        limited = true;
      }
    }

    apply_input_constraint(out, full_row_rank, gains_.u_lim, limited, gains_.constraint);
    return out;
  }

  /// V_u of eq. (12) and, if `eta` is non-null, eta = dV_u/dphi (analytic), for mode `grounded`.
  double subtask_cost(const Vector3<double>& head, const VectorN<double>& phi, const Grounded& grounded,
                      VectorN<double>* eta = nullptr) {
    two_point::evaluate(model_, wheel_, gains_, data_, head, phi, grounded, eta != nullptr, false);
    if (eta) *eta = data_.eta;
    return data_.V_u;
  }

  /// V_m of eq. (17) for mode `grounded`: k_{m,1} min s(At) + k_{m,2} min s(Bt).
  double mode_cost(const Vector3<double>& head, const VectorN<double>& phi, const Grounded& grounded) {
    return two_point::mode_cost(model_, wheel_, gains_, data_, head, phi, grounded);
  }

  /// The mode of largest V_m among `modes` (eq. 18 with t_p = t_k, as the paper ran it): (index, V_m).
  /// Ties go to the first. \throws std::invalid_argument on an empty candidate set.
  std::pair<int, double> select_mode(const Vector3<double>& head, const VectorN<double>& phi,
                                     const std::vector<Grounded>& modes) {
    return best_candidate(modes, [&](const Grounded& g) { return mode_cost(head, phi, g); });
  }

 private:
  /// V_m of eq. (17) from the singular values of the last evaluation.
  double v_m() const {
    double v = 0;
    if (gains_.km(0) != 0) v += gains_.km(0) * data_.s_min_A;
    if (gains_.km(1) != 0) v += gains_.km(1) * data_.s_min_B;
    return v;
  }

  PlanarModeld model_;
  int wheel_;
  ControllerGains gains_;
  TwoPointControllerData data_;  ///< sized once here; no allocation per step
};

}  // namespace snakecpp
