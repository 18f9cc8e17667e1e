#pragma once
/// \file math/min_eigenvalue.hpp
/// The smallest eigenvalue of a small symmetric positive definite matrix, without computing the others.
///
/// Tutorial
/// --------
///     snakecpp::SymmetricMinEigenvalue<double, 35> lmin;     // workspace for matrices up to 35 x 35
///     G.noalias() = Bt * Bt.transpose();
///     if (lmin.compute(G)) s_min = std::sqrt(lmin.value()); // G positive definite: lambda_min(G) > 0
///     else ...                                               // G is not positive definite (rank loss)
///
/// Why: the mode cost V_m of eq. (17) needs min s(Bt) = sqrt(lambda_min(Bt Bt^T)) in every control step and for
/// every candidate of the mode selection. A general eigen-solver (Eigen's SelfAdjointEigenSolver, values only)
/// finds all m eigenvalues by implicit QR steps, and for the paper's 7 x 7 Gram matrix it took about 40 % of the
/// controller step (docs/speed.md). Only the smallest is needed.
///
/// How: (1) Householder reduction to a tridiagonal T = Q^T G Q (the same eigenvalues; about 4/3 m^3 flops,
/// backward stable). (2) The LDL^T pivots of T - x I, q_0 = d_0 - x, q_i = d_i - x - e_{i-1}^2 / q_{i-1}, count the
/// eigenvalues below x (Sturm, Sylvester's law of inertia): all q_i > 0 exactly when x < lambda_min. Their
/// derivatives in x give p'/p and p''/p of the characteristic polynomial p(x) = det(T - x I) = prod q_i.
/// (3) Laguerre's iteration from x = 0: for a polynomial with real roots, started left of all of them, it climbs
/// monotonically to the smallest root, cubically for a simple root (Wilkinson, The Algebraic Eigenvalue Problem,
/// 1965, ch. 7). Every iterate at which all pivots are positive is a proven lower bound of lambda_min; an iterate
/// past it (only by rounding) is caught by the same pivots and stepped or bisected back. The iteration stops when
/// its step, or the step extrapolated by the last contraction ratio, falls below eps max(x, ||T||), the rounding
/// level of the pivots. For the paper's Gram matrices that is 3.2 sweeps of O(m) on average, 2 to 7 (24 000 of
/// them: random shapes, all 80 modes). An exactly multiple smallest eigenvalue converges only linearly and can take
/// up to kMaxIterations.
///
/// Accuracy: like any backward-stable method, about machine epsilon times lambda_max in absolute terms
/// (cpp/tests/test_min_eigenvalue.cpp checks 1e-14 lambda_max against Eigen's solver, with clustered spectra).
///
/// \warning Only the lower triangle of G is read, and G must be symmetric. A G that is not positive definite
/// (a pivot <= 0 at x = 0) gives `compute() == false` and no value: decide rank loss before trusting it.
/// \warning For a floating-point Scalar (double, long double); the iteration branches on values, so it is not
/// meant for autodiff types.
#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace snakecpp {

/// lambda_min of a symmetric positive definite matrix of size at most MaxSize (workspace on the stack, no
/// allocation).
template <typename Scalar, int MaxSize>
class SymmetricMinEigenvalue {
 public:
  /// Upper bound on the Laguerre iterations (an exactly multiple smallest eigenvalue converges only linearly).
  static constexpr int kMaxIterations = 64;

  /// Computes lambda_min of the symmetric `G` (m x m, 1 <= m <= MaxSize; lower triangle read). Returns false,
  /// leaving value() undefined, when G is not positive definite in floating point.
  template <typename Derived>
  bool compute(const Eigen::MatrixBase<Derived>& G) {
    m_ = static_cast<int>(G.rows());
    if (m_ < 1 || m_ > MaxSize || G.cols() != m_) return false;
    tridiagonalize(G);
    return laguerre_from_zero();
  }

  /// The smallest eigenvalue found by the last successful compute().
  Scalar value() const { return value_; }
  /// Laguerre iterations (pivot sweeps) the last compute() used.
  int iterations() const { return iterations_; }
  /// Diagonal d_0..d_{m-1} of the tridiagonal matrix of the last compute().
  const Scalar* tridiagonal_diagonal() const { return d_; }
  /// Off-diagonal e_0..e_{m-2} of the tridiagonal matrix of the last compute().
  const Scalar* tridiagonal_offdiagonal() const { return e_; }

 private:
  /// Householder reduction of G's lower triangle to (d_, e_), on a packed m x m copy.
  template <typename Derived>
  void tridiagonalize(const Eigen::MatrixBase<Derived>& G) {
    using std::sqrt;
    const int m = m_;
    for (int j = 0; j < m; ++j)
      for (int i = j; i < m; ++i) a(i, j) = G(i, j);
    for (int k = 0; k + 2 < m; ++k) {
      // Reflect a(k+1.., k) onto alpha e_1: H = I - beta v v^T.
      const Scalar x0 = a(k + 1, k);
      Scalar below = 0;
      for (int i = k + 2; i < m; ++i) below += a(i, k) * a(i, k);
      d_[k] = a(k, k);
      if (below == Scalar(0)) {  // already tridiagonal in this column
        e_[k] = x0;
        continue;
      }
      const Scalar norm = sqrt(below + x0 * x0);
      const Scalar alpha = x0 > 0 ? -norm : norm;  // the sign that avoids cancellation in v_0 = x0 - alpha
      v_[k + 1] = x0 - alpha;
      for (int i = k + 2; i < m; ++i) v_[i] = a(i, k);
      const Scalar beta = Scalar(2) / (below + v_[k + 1] * v_[k + 1]);
      // A22 <- H A22 H = A22 - v w^T - w v^T with p = beta A22 v, w = p - (beta/2)(v^T p) v.
      for (int i = k + 1; i < m; ++i) p_[i] = 0;
      for (int j = k + 1; j < m; ++j) {
        const Scalar vj = v_[j];
        Scalar pj = a(j, j) * vj;
        for (int i = j + 1; i < m; ++i) {
          p_[i] += a(i, j) * vj;
          pj += a(i, j) * v_[i];
        }
        p_[j] += pj;
      }
      Scalar vp = 0;
      for (int i = k + 1; i < m; ++i) {
        p_[i] *= beta;
        vp += v_[i] * p_[i];
      }
      const Scalar K = Scalar(0.5) * beta * vp;
      for (int i = k + 1; i < m; ++i) p_[i] -= K * v_[i];
      for (int j = k + 1; j < m; ++j)
        for (int i = j; i < m; ++i) a(i, j) -= v_[i] * p_[j] + p_[i] * v_[j];
      e_[k] = alpha;
    }
    if (m >= 2) {
      d_[m - 2] = a(m - 2, m - 2);
      e_[m - 2] = a(m - 1, m - 2);
    }
    d_[m - 1] = a(m - 1, m - 1);
  }

  /// One sweep of the pivots of T - x I. Returns false if a pivot is <= 0 (x >= lambda_min); otherwise sets
  /// g = sum_j 1/(lambda_j - x) = -p'/p and h = sum_j 1/(lambda_j - x)^2 = (p'/p)^2 - p''/p.
  bool pivots(Scalar x, Scalar& g, Scalar& h) const {
    Scalar q = d_[0] - x, dq = -1, ddq = 0;
    if (!(q > 0)) return false;
    Scalar r = Scalar(1) / q;
    Scalar s1 = dq * r;            // sum q_i' / q_i = p'/p
    Scalar s2 = -s1 * s1;          // sum (q_i''/q_i - (q_i'/q_i)^2) = p''/p - (p'/p)^2
    for (int i = 1; i < m_; ++i) {
      const Scalar e2 = e_[i - 1] * e_[i - 1], r2 = r * r;
      const Scalar nq = d_[i] - x - e2 * r;
      const Scalar ndq = -1 + e2 * dq * r2;
      const Scalar nddq = e2 * r2 * (ddq - 2 * dq * dq * r);
      if (!(nq > 0)) return false;
      q = nq;
      dq = ndq;
      ddq = nddq;
      r = Scalar(1) / q;
      const Scalar t = dq * r;
      s1 += t;
      s2 += ddq * r - t * t;
    }
    g = -s1;
    h = -s2;
    return true;
  }

  /// Laguerre's iteration from 0, kept inside the bracket (lo, hi) that the pivots prove.
  bool laguerre_from_zero() {
    using std::sqrt;
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    const Scalar m = static_cast<Scalar>(m_);
    // The pivots decide x < lambda_min only up to rounding of order eps ||T||, whatever the size of lambda_min
    // (Gershgorin's bound for ||T||): no step or bracket finer than that means anything.
    Scalar norm = 0;
    for (int i = 0; i < m_; ++i) {
      using std::abs;
      const Scalar r = abs(d_[i]) + (i > 0 ? abs(e_[i - 1]) : Scalar(0)) + (i + 1 < m_ ? abs(e_[i]) : Scalar(0));
      norm = r > norm ? r : norm;
    }
    const Scalar resolution = 4 * eps * norm;
    Scalar lo = 0, hi = std::numeric_limits<Scalar>::infinity(), x = 0, last_step = 0;
    iterations_ = 0;
    for (int it = 0; it < kMaxIterations; ++it) {
      Scalar g, h;
      ++iterations_;
      if (!pivots(x, g, h)) {
        if (it == 0) return false;  // not positive definite
        // Past lambda_min, by rounding in the step: usually within rounding of it. Step back by the resolution;
        // if that is below lambda_min we are done, otherwise bisect between the proven bounds.
        hi = x;
        if (hi - lo <= resolution) break;
        const Scalar back = hi - resolution;
        Scalar g2, h2;
        ++iterations_;
        if (pivots(back, g2, h2)) {
          lo = back;
          break;
        }
        hi = back;
        x = Scalar(0.5) * (lo + hi);
        last_step = 0;
        continue;
      }
      lo = x;
      if (m_ == 1) break;  // a 1 x 1 matrix is its own eigenvalue
      const Scalar disc = (m - 1) * (m * h - g * g);
      const Scalar step = m / (g + sqrt(disc > 0 ? disc : Scalar(0)));
      Scalar next = x + step;
      if (!(next < hi)) next = Scalar(0.5) * (x + hi);
      const Scalar taken = next - x;
      // Stop when the step, or the step extrapolated by the last contraction ratio, is below rounding.
      const Scalar ratio = last_step > 0 ? taken / last_step : Scalar(1);
      x = next;
      last_step = taken;
      // Laguerre does not overshoot in exact arithmetic, so x is a lower bound up to rounding.
      const Scalar tol = eps * x > resolution ? eps * x : resolution;
      if (taken <= tol || taken * ratio * ratio <= tol) break;
    }
    value_ = m_ == 1 ? d_[0] : (x < hi ? x : lo);
    return true;
  }

  Scalar& a(int i, int j) { return a_[i + m_ * j]; }

  int m_ = 0;
  int iterations_ = 0;
  Scalar value_ = 0;
  Scalar a_[MaxSize * MaxSize] = {};
  Scalar d_[MaxSize] = {}, e_[MaxSize] = {}, v_[MaxSize] = {}, p_[MaxSize] = {};
};

}  // namespace snakecpp
