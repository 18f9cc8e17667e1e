#pragma once
/// \file math/rpy.hpp
/// Roll-pitch-yaw angles of the 3D model: the convention, the rotation, its inverse and the rate matrix.
///
/// Tutorial
/// --------
///     using namespace snakecpp::spatial;
///     Matrix3<double> R = rpy_to_rotation<double>(roll, pitch, yaw);   // R = Rz(yaw) Ry(pitch) Rx(roll)
///     Vector3<double> rpy = rotation_to_rpy(R);                        // back, yaw and roll in (-pi, pi]
///     Matrix3<double> E = rpy_rate_matrix(rpy);                        // omega = E rpy_dot (world frame)
///
/// Convention: Z-Y-X (yaw about the world z axis, then pitch about the new y, then roll about the newest x), the
/// aerospace / ROS convention. The columns of R are the body axes in world coordinates. The body x axis of a link
/// points forward along the chain (toward the head), z up when the link lies flat. A positive pitch tilts the x axis
/// *down* (R e_x = (cos p cos y, cos p sin y, -sin p)): a raised head whose link points up has a negative pitch.
///
/// \warning The rate matrix E is singular at pitch = +-pi/2 (gimbal lock): a link pointing straight up or down
/// has no well-defined roll and yaw, and the models built on E (eqs. 22-25) lose rank there.
#include <cmath>

#include "snakecpp/math/types.hpp"

namespace snakecpp::spatial {

/// Rotation about the x axis by a.
template <typename Scalar>
Matrix3<Scalar> rot_x(const Scalar& a) {
  using std::cos;
  using std::sin;
  Matrix3<Scalar> R;
  R << Scalar(1), Scalar(0), Scalar(0), Scalar(0), cos(a), -sin(a), Scalar(0), sin(a), cos(a);
  return R;
}
/// Rotation about the y axis by a.
template <typename Scalar>
Matrix3<Scalar> rot_y(const Scalar& a) {
  using std::cos;
  using std::sin;
  Matrix3<Scalar> R;
  R << cos(a), Scalar(0), sin(a), Scalar(0), Scalar(1), Scalar(0), -sin(a), Scalar(0), cos(a);
  return R;
}
/// Rotation about the z axis by a.
template <typename Scalar>
Matrix3<Scalar> rot_z(const Scalar& a) {
  using std::cos;
  using std::sin;
  Matrix3<Scalar> R;
  R << cos(a), -sin(a), Scalar(0), sin(a), cos(a), Scalar(0), Scalar(0), Scalar(0), Scalar(1);
  return R;
}

/// R = Rz(yaw) Ry(pitch) Rx(roll).
template <typename Scalar>
Matrix3<Scalar> rpy_to_rotation(const Scalar& roll, const Scalar& pitch, const Scalar& yaw) {
  return rot_z(yaw) * rot_y(pitch) * rot_x(roll);
}
/// R from a vector (roll, pitch, yaw).
template <typename Scalar>
Matrix3<Scalar> rpy_to_rotation(const Vector3<Scalar>& rpy) {
  return rpy_to_rotation(rpy(0), rpy(1), rpy(2));
}

/// (roll, pitch, yaw) of R with pitch in [-pi/2, pi/2] and roll, yaw in (-pi, pi] (atan2's range).
template <typename Scalar>
Vector3<Scalar> rotation_to_rpy(const Matrix3<Scalar>& R) {
  using std::atan2;
  using std::sqrt;
  Vector3<Scalar> rpy;
  rpy(0) = atan2(R(2, 1), R(2, 2));
  rpy(1) = atan2(-R(2, 0), sqrt(R(0, 0) * R(0, 0) + R(1, 0) * R(1, 0)));
  rpy(2) = atan2(R(1, 0), R(0, 0));
  return rpy;
}

/// E(rpy) with omega = E rpy_dot, omega the angular velocity in world coordinates:
/// omega = yaw_dot e_z + pitch_dot Rz(yaw) e_y + roll_dot Rz(yaw) Ry(pitch) e_x.
template <typename Scalar>
Matrix3<Scalar> rpy_rate_matrix(const Vector3<Scalar>& rpy) {
  using std::cos;
  using std::sin;
  const Scalar cp = cos(rpy(1)), sp = sin(rpy(1)), cy = cos(rpy(2)), sy = sin(rpy(2));
  Matrix3<Scalar> E;
  E << cp * cy, -sy, Scalar(0), cp * sy, cy, Scalar(0), -sp, Scalar(0), Scalar(1);
  return E;
}

/// E(rpy)^-1, closed form (det E = cos pitch; see the gimbal-lock warning above).
template <typename Scalar>
Matrix3<Scalar> rpy_rate_matrix_inverse(const Vector3<Scalar>& rpy) {
  using std::cos;
  using std::sin;
  const Scalar cp = cos(rpy(1)), sp = sin(rpy(1)), cy = cos(rpy(2)), sy = sin(rpy(2));
  Matrix3<Scalar> Ei;
  Ei << cy / cp, sy / cp, Scalar(0), -sy, cy, Scalar(0), sp * cy / cp, sp * sy / cp, Scalar(1);
  return Ei;
}

/// The skew matrix [v]_x with [v]_x w = v x w.
template <typename Scalar>
Matrix3<Scalar> skew(const Vector3<Scalar>& v) {
  Matrix3<Scalar> S;
  S << Scalar(0), -v(2), v(1), v(2), Scalar(0), -v(0), -v(1), v(0), Scalar(0);
  return S;
}

}  // namespace snakecpp::spatial
