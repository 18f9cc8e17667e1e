#pragma once
/// \file math/angles.hpp
/// Angle wrapping. Targets and errors in snakecpp are wrapped to (-pi, pi].
///
///     const double e = snakecpp::wrap_angle(theta_d - theta);          // one angle
///     const snakecpp::Vector6<double> err = snakecpp::wrapped_w(w_d - w);  // both headings of w (planar)
#include <Eigen/Core>
#include <cmath>

namespace snakecpp {

/// pi, for floating-point types (use `Scalar(kPi<double>)` for ceres::Jet, which is not a literal type).
template <typename Scalar> constexpr Scalar kPi = Scalar(3.14159265358979323846264338327950288);

/// Wraps an angle to (-pi, pi]. Works for any Scalar with floor (double, ceres::Jet).
template <typename Scalar>
Scalar wrap_angle(const Scalar& a) {
  using std::floor;
  const Scalar pi(kPi<double>);
  const Scalar two_pi(2 * kPi<double>);
  // a + 2 pi * floor((pi - a) / (2 pi)) lies in (-pi, pi].
  const Scalar k = floor((pi - a) / two_pi);
  return a + two_pi * k;
}

/// A planar regulated variable w = (x_h, y_h, theta_h, x_k, y_k, theta_k), or a difference of two, with both
/// headings (entries 2 and 5) wrapped to (-pi, pi]; the positions are unchanged. Takes any 6-vector expression.
template <typename Derived>
typename Derived::PlainObject wrapped_w(const Eigen::MatrixBase<Derived>& w) {
  typename Derived::PlainObject r = w;
  r(2) = wrap_angle(r(2));
  r(5) = wrap_angle(r(5));
  return r;
}

/// A 3D regulated variable w_bar = (p_bar_h, p_bar_t), each (x, y, z, roll, pitch, yaw), or a difference of two,
/// with the six angles (entries 3-5 and 9-11) wrapped to (-pi, pi]. Takes any 12-vector expression.
template <typename Derived>
typename Derived::PlainObject wrapped_w_bar(const Eigen::MatrixBase<Derived>& w) {
  typename Derived::PlainObject r = w;
  for (int a = 0; a < 12; ++a)
    if (a % 6 >= 3) r(a) = wrap_angle(r(a));
  return r;
}

}  // namespace snakecpp
