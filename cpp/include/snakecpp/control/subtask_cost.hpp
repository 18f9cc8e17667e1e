#pragma once
/// \file control/subtask_cost.hpp
/// The subtask cost V_u of eqs. (12)-(16) and its gradient eta = dV_u/dphi, analytically.
///
/// V_u = k_{u,1} V_{u,1} + k_{u,2} V_{u,2} + k_{u,3} V_{u,3}, with
///   V_{u,1} = -sum_k f(c_phi, |phi_k|), f(x, y) = (y - x)^2 if x < y else 0   (joint limits, eq. 13, 16)
///   V_{u,2} = det(At^T At)                                                    (singular configuration I, eq. 14)
///   V_{u,3} = det(Bt Bt^T)                                                    (singular configuration II, eq. 15)
///
/// The determinant gradients come from the singular value decompositions the controller computes anyway:
/// with M = X^T X (or X X^T) and X = U S V^T, det M = prod s_i^2 and
///   d det M = sum_i 2 s_i prod_{j != i} s_j^2 * (u_i^T dX v_i),
/// which, unlike det(M) tr(M^-1 dM), stays finite when X loses rank.
///
/// \warning V_{u,2} is a product of six squared singular values and V_{u,3} of n_sigma + 3: their scales differ
/// by orders of magnitude with the link length. The paper tunes k_u so the terms are of one order (Section IV-B).
#include <cmath>

#include "snakecpp/math/types.hpp"

namespace snakecpp {

/// The joint-limit term of eq. (13): V_{u,1} and, if `grad` is non-null, dV_{u,1}/dphi written into it.
template <typename Scalar>
Scalar joint_limit_cost(const VectorN<Scalar>& phi, const Scalar& c_phi, VectorN<Scalar>* grad = nullptr) {
  using std::abs;
  Scalar v(0);
  if (grad) grad->setZero(phi.size());
  for (int k = 0; k < phi.size(); ++k) {
    const Scalar excess = abs(phi(k)) - c_phi;
    if (excess > Scalar(0)) {
      v -= excess * excess;
      if (grad) (*grad)(k) = Scalar(-2) * excess * (phi(k) > Scalar(0) ? Scalar(1) : Scalar(-1));
    }
  }
  return v;
}

/// The coefficients c_i = d(prod s_j^2)/d s_i = 2 s_i prod_{j != i} s_j^2 of a vector of singular values.
template <typename VecIn, typename VecOut>
void det_gram_coefficients(const VecIn& s, VecOut& c) {
  c.resize(s.size());
  for (int i = 0; i < s.size(); ++i) {
    typename VecIn::Scalar p = 2 * s(i);
    for (int j = 0; j < s.size(); ++j)
      if (j != i) p *= s(j) * s(j);
    c(i) = p;
  }
}

/// prod s_i^2: the determinant of the Gram matrix of a matrix with singular values s.
template <typename Vec>
typename Vec::Scalar det_gram(const Vec& s) {
  typename Vec::Scalar p = 1;
  for (int i = 0; i < s.size(); ++i) p *= s(i) * s(i);
  return p;
}

}  // namespace snakecpp
