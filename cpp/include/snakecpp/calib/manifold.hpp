#pragma once
/// \file calib/manifold.hpp
/// SO(2) for the rigid bodies' yaws: a unit complex number (cos, sin) with a 1-D tangent.
///
/// Tutorial
/// --------
///     double rot[2] = {std::cos(yaw), std::sin(yaw)};
///     problem.SetManifold(rot, new ceres::AutoDiffManifold<snakecpp::calib::SO2Plus, 2, 1>);
///     // after the solve: yaw = std::atan2(rot[1], rot[0])
///
/// The yaws are not bounded (docs/calibration.md, "Configuration"): they live on the circle, and (cos, sin) is each
/// yaw without a value that wraps. The manifold keeps it on the unit circle while the solver sees one tangent
/// direction, so the Jacobian has one column per yaw and the covariance one variance (fit.hpp maps the (cos, sin)
/// block to the angle).
/// Templated on T for ceres::AutoDiffManifold (which differentiates Plus and Minus with Jets).
#include <cmath>

namespace snakecpp::calib {

/// SO(2) as a unit complex number (cos, sin) with a 1-D tangent: x ⊞ delta = x * exp(i delta).
struct SO2Plus {
  /// Plus of the manifold.
  template <typename T>
  bool Plus(const T* x, const T* delta, T* out) const {
    using std::cos;
    using std::sin;
    const T c = cos(delta[0]), s = sin(delta[0]);
    out[0] = x[0] * c - x[1] * s;
    out[1] = x[1] * c + x[0] * s;
    return true;
  }
  /// Minus of the manifold: the angle from x to y.
  template <typename T>
  bool Minus(const T* y, const T* x, T* delta) const {
    using std::atan2;
    delta[0] = atan2(y[1] * x[0] - y[0] * x[1], y[0] * x[0] + y[1] * x[1]);
    return true;
  }
};

}  // namespace snakecpp::calib
