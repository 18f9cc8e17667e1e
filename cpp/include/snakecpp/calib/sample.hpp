#pragma once
/// \file calib/sample.hpp
/// One aligned sample: the joint readings and the measured relative pose at one instant, and its noise weights.
///
/// Tutorial
/// --------
///     snakecpp::calib::Sample s;
///     s.reading = readings;                                   // n raw yaw readings [rad] (offsets not applied)
///     s.measured = snakecpp::calib::relative(head, tail);     // tail body in the head body's frame
///     // align_samples() (alignment.hpp) makes these from a take; update_whitening() (noise_model.hpp) sets
///     // s.sqrt_information; RelativePoseResidual (residual.hpp) reads it.
///
/// A sample is all that one residual block needs: no unknown belongs to a single frame, so the problem keeps its
/// n + 7 parameters however long the take. The variance scales record how the sample was interpolated, so that
/// the noise model can weight it without knowing which stream the alignment interpolated.
#include <Eigen/Dense>

#include "snakecpp/math/types.hpp"

namespace snakecpp::calib {

/// One aligned sample: the joint readings and the measured relative pose at one instant.
struct Sample {
  double t = 0;                          ///< time [s]
  VectorN<double> reading;               ///< n yaw readings [rad]
  Vector3<double> measured;              ///< tail body in the head body frame (x, y [m], yaw [rad])
  double mocap_variance_scale = 1;       ///< factor on the mocap variances (interpolation: (1-a)^2 + a^2)
  double joint_variance_scale = 1;       ///< factor on the encoder variances
  Eigen::Matrix3d sqrt_information = Eigen::Matrix3d::Identity();  ///< whitening W with W^T W = Sigma^-1
};

}  // namespace snakecpp::calib
