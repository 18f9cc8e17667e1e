#pragma once
/// \file control/redundancy.hpp
/// Hard joint limits for the redundant input: a small exact QP solver and the clamped resolution of eq. (9).
///
/// Why
/// ---
/// Eq. (9) keeps the joints in range only through the gradient of V_{u,1} (eq. 13), a soft cost that acts in the
/// n - n_sigma - 3 dimensional null space of Bt. In the Section V experiment that is not enough: the main input
/// Bt^+ At (w_d_dot + K_p e) itself drives the joints near the tail past pi/2 (docs/joint_limits.md). The clamped
/// resolution keeps the tracking input and chooses the null-space coordinates z by a QP instead:
///
///     u = u_0 + N z,   u_0 = Bt^+ At (w_d_dot + K_p e),   N = orthonormal basis of null(Bt)
///     min_z |z - z_d|^2   s.t.   lo <= u_0 + N z <= hi,      z_d = k_v N^T eta  (the paper's redundant input)
///     hi_i = k_lim (phi_lim - margin - phi_i),   lo_i = -k_lim (phi_lim - margin + phi_i)
///
/// so that a joint approaches phi_lim - margin at most exponentially (rate k_lim) and never passes it while the
/// tracking stays exact. When no z satisfies the bounds (the task itself needs a joint to pass the limit), the
/// joint limits take priority over the tracking: u = argmin |Bt u - At r|^2 + eps |u - u_pref|^2 over the box
/// lo <= u <= hi, a bounded least squares in all n joints, and the status says `limited`.
///
/// The QP solver is the dual active-set method of Goldfarb and Idnani (Math. Programming 27, 1983, pp. 1-33):
/// it starts at the unconstrained minimum and adds violated constraints one at a time, so it is exact, finite,
/// and it proves infeasibility. Sizes are tiny (dimension <= n, at most 2n constraints) and the factorisations are
/// recomputed from scratch at each active-set change; everything lives in fixed-capacity storage, no allocation.
///
/// Tutorial
/// --------
///     snakecpp::SmallQP qp;
///     qp.reset(2);                              // dimension 2, G = I
///     qp.set_identity_hessian(); qp.linear() << -1, -1;   // min 1/2 |x|^2 - x_0 - x_1
///     qp.add_constraint(Eigen::Vector2d(1, 1), 1.0);    // x_0 + x_1 <= 1
///     bool ok = qp.solve();                      // qp.solution() = (0.5, 0.5)
///
/// \warning G must be symmetric positive definite (checked: solve() returns false with status not_convex).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>
#include <cmath>
#include <limits>

#include "snakecpp/math/types.hpp"

namespace snakecpp {

/// Result of SmallQP::solve.
enum class QPStatus {
  optimal = 0,   ///< the minimiser satisfies every constraint
  infeasible,    ///< no point satisfies the constraints
  not_convex,    ///< G is not positive definite
  max_iterations ///< the active-set iteration did not finish (should not happen; a guard)
};

/// min 1/2 x^T G x + g^T x  subject to  c_j^T x <= d_j,  j = 0..m-1; x of dimension <= kMaxWheels,
/// m <= 2 kMaxWheels + 4. Goldfarb-Idnani dual active set.
class SmallQP {
 public:
  static constexpr int kMaxDim = kMaxWheels;              ///< largest dimension
  static constexpr int kMaxConstraints = 2 * kMaxWheels + 4;  ///< most constraints
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxDim, 1>;
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxDim, kMaxDim>;
  using ConsMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxDim, kMaxConstraints>;
  using ConsVec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxConstraints, 1>;

  SmallQP() : llt_(kMaxDim), qr_(kMaxDim, kMaxDim) {}

  /// Starts a new problem of dimension `dim` with no constraints (G and g must then be set).
  void reset(int dim) {
    dim_ = dim;
    G_.setZero(dim, dim);
    g_.setZero(dim);
    C_.resize(dim, 0);
    d_.resize(0);
    m_ = 0;
  }
  /// The Hessian G (dim x dim), to be filled by the caller.
  Mat& hessian() { return G_; }
  /// Sets G = I.
  void set_identity_hessian() { G_.setIdentity(dim_, dim_); }
  /// The linear term g, to be filled by the caller.
  Vec& linear() { return g_; }
  /// Adds the constraint c^T x <= d. Returns false (and adds nothing) when the capacity is exhausted.
  template <typename V>
  bool add_constraint(const V& c, double d) {
    if (m_ >= kMaxConstraints) return false;
    C_.conservativeResize(dim_, m_ + 1);
    C_.col(m_) = c;
    d_.conservativeResize(m_ + 1);
    d_(m_) = d;
    ++m_;
    return true;
  }
  /// Number of constraints.
  int constraints() const { return m_; }

  /// Solves the problem; the minimiser is in solution(). Returns true iff status() is optimal.
  bool solve() {
    const double inf = std::numeric_limits<double>::infinity();
    llt_.compute(G_);
    if (llt_.info() != Eigen::Success) return finish(QPStatus::not_convex);
    // Unconstrained minimum x = -G^-1 g.
    x_ = -g_;
    llt_.solveInPlace(x_);
    q_ = 0;
    const double scale = 1.0 + G_.cwiseAbs().maxCoeff();
    for (int outer = 0; outer < 4 * kMaxConstraints; ++outer) {
      // Most violated constraint among the inactive ones (violation relative to |c_j|).
      int p = -1;
      double worst = 0;
      for (int j = 0; j < m_; ++j) {
        if (is_active(j)) continue;
        const double norm = C_.col(j).norm();
        if (norm == 0) {
          if (d_(j) < -tolerance_) return finish(QPStatus::infeasible);
          continue;
        }
        const double v = (C_.col(j).dot(x_) - d_(j)) / norm;
        if (v > worst + tolerance_) {
          worst = v;
          p = j;
        }
      }
      if (p < 0) return finish(QPStatus::optimal);
      u_(q_) = 0;  // multiplier of the candidate p
      for (int inner = 0; inner < 4 * kMaxConstraints; ++inner) {
        factorise();
        // Constraint p in the form n_p^T x >= b_p: n_p = -c_p, b_p = -d_p.
        np_ = -C_.col(p);
        dvec_.noalias() = J_.transpose() * np_;
        // Primal step direction z = J2 d2, dual step direction r = R^-1 d1.
        z_.noalias() = J_.rightCols(dim_ - q_) * dvec_.tail(dim_ - q_);
        r_.resize(q_);
        if (q_ > 0) r_ = R_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>().solve(dvec_.head(q_));
        double t1 = inf;
        int k = -1;
        for (int i = 0; i < q_; ++i) {
          if (r_(i) > 1e-14 * scale) {
            const double t = u_(i) / r_(i);
            if (t < t1) {
              t1 = t;
              k = i;
            }
          }
        }
        const double zn = z_.dot(np_);
        const double s = np_.dot(x_) + d_(p);  // n_p^T x - b_p (< 0 while violated)
        const double t2 = (z_.norm() > 1e-13 * (1.0 + np_.norm()) && zn > 0) ? -s / zn : inf;
        const double t = std::min(t1, t2);
        if (t == inf) return finish(QPStatus::infeasible);
        if (t2 < inf) x_ += t * z_;
        for (int i = 0; i < q_; ++i) u_(i) -= t * r_(i);
        u_(q_) += t;
        if (t2 <= t1) {
          active_[q_++] = p;
          break;
        }
        drop(k);
      }
    }
    return finish(QPStatus::max_iterations);
  }

  /// The minimiser (valid when solve() returned true; otherwise the last iterate).
  const Vec& solution() const { return x_; }
  /// Status of the last solve.
  QPStatus status() const { return status_; }
  /// Number of active constraints at the solution.
  int active_count() const { return q_; }
  /// Index of the i-th active constraint.
  int active(int i) const { return active_[i]; }
  /// Feasibility tolerance (constraint violation relative to |c_j|).
  void set_tolerance(double t) { tolerance_ = t; }

 private:
  bool is_active(int j) const {
    for (int i = 0; i < q_; ++i)
      if (active_[i] == j) return true;
    return false;
  }
  bool finish(QPStatus s) {
    status_ = s;
    return s == QPStatus::optimal;
  }
  /// Drops active constraint number k (and its multiplier); the candidate's multiplier u_(q_) moves down.
  void drop(int k) {
    for (int i = k; i + 1 < q_; ++i) active_[i] = active_[i + 1];
    for (int i = k; i < q_; ++i) u_(i) = u_(i + 1);
    --q_;
  }
  /// J and R for the active set: with G = L L^T and M = L^-1 N_A = Q [R; 0], J = L^-T Q, so that
  /// J J^T = G^-1 and J^T N_A = [R; 0].
  void factorise() {
    Q_.setIdentity(dim_, dim_);
    if (q_ > 0) {
      M_.resize(dim_, q_);
      for (int i = 0; i < q_; ++i) M_.col(i) = -C_.col(active_[i]);
      llt_.matrixL().solveInPlace(M_);
      qr_.compute(M_);
      Q_ = qr_.householderQ();
      R_ = qr_.matrixQR().topLeftCorner(q_, q_).triangularView<Eigen::Upper>();
    }
    J_ = Q_;
    llt_.matrixU().solveInPlace(J_);
  }

  int dim_ = 0, m_ = 0, q_ = 0;
  QPStatus status_ = QPStatus::optimal;
  double tolerance_ = 1e-12;
  Mat G_, Q_, J_, R_;
  Mat M_;
  Vec g_, x_, z_, dvec_, np_, r_;
  ConsMat C_;
  ConsVec d_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxDim + 1, 1> u_ =
      Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxDim + 1, 1>::Zero(kMaxDim + 1);
  int active_[kMaxDim + 1] = {};
  Eigen::LLT<Mat> llt_;
  Eigen::HouseholderQR<Mat> qr_;
};

}  // namespace snakecpp
