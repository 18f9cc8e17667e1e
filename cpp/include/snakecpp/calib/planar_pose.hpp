#pragma once
/// \file calib/planar_pose.hpp
/// Planar rigid transforms (x, y, yaw) for the calibration and for whoever turns a rigid body pose into the
/// head tip pose.
///
/// Tutorial
/// --------
///     using snakecpp::calib::compose; using snakecpp::calib::inverse;
///     Vector3<double> head_body = ...;                    // [calibration] head_body: body in the head link frame
///     Vector3<double> body_world = ...;                   // the head rigid body's floor pose from the mocap
///     Vector3<double> tip = snakecpp::calib::head_tip_pose(body_world, head_body);   // p_h for the controller
///
/// A pose a = (x, y, yaw) maps a point p of its own frame to R(yaw) p + (x, y). compose(a, b) is "b expressed in
/// a's frame, then a": the pose of frame b in the frame in which a is given.
///
/// Templated on Scalar so that the calibration's residuals (ceres::Jet) use the same functions.
#include <cmath>

#include "snakecpp/math/angles.hpp"
#include "snakecpp/math/types.hpp"

namespace snakecpp::calib {

/// Wraps an angle to (-pi, pi] for any Scalar with floor, including ceres::Jet (snakecpp::wrap_angle uses the
/// constexpr kPi<Scalar>, which a Jet cannot be).
template <typename Scalar>
Scalar wrap(const Scalar& a) {
  using std::floor;
  constexpr double pi = 3.14159265358979323846264338327950288;
  return a + Scalar(2 * pi) * floor((Scalar(pi) - a) / Scalar(2 * pi));
}

/// a ∘ b: the pose b (given in a's frame) expressed in the frame in which a is given. The yaw is not wrapped.
template <typename Scalar>
Vector3<Scalar> compose(const Vector3<Scalar>& a, const Vector3<Scalar>& b) {
  using std::cos;
  using std::sin;
  const Scalar c = cos(a(2)), s = sin(a(2));
  return Vector3<Scalar>(a(0) + c * b(0) - s * b(1), a(1) + s * b(0) + c * b(1), a(2) + b(2));
}

/// a^-1, so that compose(inverse(a), a) is the identity.
template <typename Scalar>
Vector3<Scalar> inverse(const Vector3<Scalar>& a) {
  using std::cos;
  using std::sin;
  const Scalar c = cos(a(2)), s = sin(a(2));
  return Vector3<Scalar>(-c * a(0) - s * a(1), s * a(0) - c * a(1), -a(2));
}

/// a^-1 ∘ b: the pose b in the frame of a (both given in one frame); the yaw is wrapped to (-pi, pi].
template <typename Scalar>
Vector3<Scalar> relative(const Vector3<Scalar>& a, const Vector3<Scalar>& b) {
  Vector3<Scalar> r = compose(inverse(a), b);
  r(2) = wrap(r(2));
  return r;
}

/// The head tip pose p_h from the head rigid body's floor pose and its calibrated pose in the head link frame.
template <typename Scalar>
Vector3<Scalar> head_tip_pose(const Vector3<Scalar>& head_body_world, const Vector3<Scalar>& head_body) {
  Vector3<Scalar> p = compose(head_body_world, inverse(head_body));
  p(2) = wrap(p(2));
  return p;
}

}  // namespace snakecpp::calib
