#pragma once
/// \file calib/residual.hpp
/// The residual: the predicted pose of the tail body in the head body's frame minus the measured one, in double
/// and as the Ceres cost functor (templated on the scalar, so ceres::Jet runs through the core's kinematics).
///
/// Tutorial
/// --------
///     Vector3<double> e = snakecpp::calib::raw_residual(sample, p);     // predicted - measured, yaw wrapped
///     auto* cost = new ceres::AutoDiffCostFunction<snakecpp::calib::RelativePoseResidual, 3, 1, 12, 2, 2, 2, 2>(
///         new snakecpp::calib::RelativePoseResidual{&sample});           // whitened; n <= 12 (offset_block_size)
///
/// Why this residual (docs/calibration.md has the derivation): the mocap sees two rigid bodies; the head tip pose
/// p_h is never measured. Both bodies hang off the same head link frame, so p_h cancels from the pose of the tail
/// body *in the head body's frame*:
///
///     rel = head_body^-1 ∘ tail_wheel(phi, l) ∘ tail_body,     phi = reading + yaw_offsets,
///
/// where tail_wheel(phi, l) = PlanarModel<T>::point_pose(0, phi, n - 1), the core's forward kinematics. No
/// per-frame unknowns: the problem has n + 7 parameters whatever the length of the take.
///
/// predict_relative is templated on the scalar so that the double evaluation (raw_residual, the noise model's
/// finite differences, the RMS of the report) and the Jet evaluation inside Ceres are one piece of code: the fit
/// minimises what the report prints. The cost functor whitens with the sample's sqrt_information (noise_model.hpp);
/// the robust loss is added by the problem (problem.hpp).
///
/// The yaw offset block has a fixed size (12 for n <= 12, else kMaxWheels) so that AutoDiffCostFunction has
/// compile-time sizes; entries >= n are held at zero. (12 rather than 32 for the paper's n = 9 makes the Jets half
/// as long and the fit about twice as fast.)
#include <cmath>

#include <Eigen/Dense>

#include "snakecpp/calib/parameters.hpp"
#include "snakecpp/calib/planar_pose.hpp"
#include "snakecpp/calib/sample.hpp"
#include "snakecpp/planar/model.hpp"
#include "snakecpp/math/types.hpp"

namespace snakecpp::calib {

/// The predicted pose of the tail body in the head body's frame (yaw wrapped), through the core's kinematics.
template <typename T>
Vector3<T> predict_relative(const PlanarModel<T>& model, const VectorN<T>& phi, const Vector3<T>& head_body,
                            const Vector3<T>& tail_body) {
  const Vector3<T> zero(T(0), T(0), T(0));
  const Vector3<T> tail_wheel = model.point_pose(zero, phi, model.n() - 1);  // in the head link frame
  return relative(head_body, compose(tail_wheel, tail_body));
}

/// Predicted relative pose of one sample at parameters p (double).
inline Vector3<double> predict_sample(const Sample& s, const Parameters& p) {
  const int n = static_cast<int>(s.reading.size());
  PlanarModel<double> model(n, p.link_length);
  VectorN<double> phi(n);
  for (int i = 0; i < n; ++i) phi(i) = s.reading(i) + p.yaw_offsets[i];
  return predict_relative(model, phi, p.head_body, p.tail_body);
}

/// The raw (unwhitened) residual predicted - measured of one sample, yaw wrapped.
inline Vector3<double> raw_residual(const Sample& s, const Parameters& p) {
  Vector3<double> e = predict_sample(s, p) - s.measured;
  e(2) = wrap(e(2));
  return e;
}

/// Size of the yaw offset parameter block for n wheels: 12 or kMaxWheels (two instantiations of the cost).
inline int offset_block_size(int n) { return n <= 12 ? 12 : kMaxWheels; }

/// The residual block of one sample, for ceres::AutoDiffCostFunction.
/// Parameter blocks: l (1), yaw offsets (offset_block_size(n)), head body xy (2), head body yaw as (cos, sin) (2),
/// tail body xy (2), tail body yaw as (cos, sin) (2).
struct RelativePoseResidual {
  const Sample* sample;  ///< the sample (owned by the caller, outlives the problem)

  /// Whitened residual W (predicted - measured).
  template <typename T>
  bool operator()(const T* l, const T* offsets, const T* head_xy, const T* head_rot, const T* tail_xy,
                  const T* tail_rot, T* residual) const {
    using std::atan2;
    const int n = static_cast<int>(sample->reading.size());
    if (!(l[0] > T(0))) return false;
    PlanarModel<T> model(n, l[0]);
    VectorN<T> phi(n);
    for (int i = 0; i < n; ++i) phi(i) = T(sample->reading(i)) + offsets[i];
    const Vector3<T> hb(head_xy[0], head_xy[1], atan2(head_rot[1], head_rot[0]));
    const Vector3<T> tb(tail_xy[0], tail_xy[1], atan2(tail_rot[1], tail_rot[0]));
    Vector3<T> e = predict_relative(model, phi, hb, tb);
    for (int r = 0; r < 3; ++r) e(r) -= T(sample->measured(r));
    e(2) = wrap(e(2));
    const Eigen::Matrix3d& W = sample->sqrt_information;
    for (int r = 0; r < 3; ++r) residual[r] = T(W(r, 0)) * e(0) + T(W(r, 1)) * e(1) + T(W(r, 2)) * e(2);
    return true;
  }
};

}  // namespace snakecpp::calib
