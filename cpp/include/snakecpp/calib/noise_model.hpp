#pragma once
/// \file calib/noise_model.hpp
/// The noise model: each sample's 3 x 3 residual covariance, and the whitening that makes the fit's sigma honest.
///
/// Tutorial
/// --------
///     snakecpp::calib::update_whitening(samples, p, cal);   // every s.sqrt_information W, W^T W = Sigma^-1 at p
///     Eigen::Matrix3d S = snakecpp::calib::sample_covariance(s, p, cal);   // one sample's Sigma
///
/// Per sample rather than one weight for all, because the terms depend on where the robot is:
///   * mocap: sigma_position per axis on both bodies (2 sigma_p^2 I on the relative position), sigma_yaw on both
///     yaws (2 sigma_yaw^2 on the relative yaw), and the head body's yaw error swinging the tail body around it
///     (sigma_yaw^2 (J m)(J m)^T with m the measured relative position, plus the cross terms): at a metre of lever
///     arm 0.1 deg is 1.7 mm, more than the position noise;
///   * encoder quantisation: encoder_resolution^2 / 12 per yaw joint (uniform rounding) through the kinematics'
///     Jacobian, by finite differences of the same prediction the residual uses;
///   * interpolation: the alignment's variance scales, (1 - a)^2 + a^2 on whichever stream it interpolated.
/// The encoder term depends on the parameters, so calibrate() (fit.hpp) whitens twice: at the initial guess,
/// then at the first solution.
///
/// \warning sigma is honest only if this model ([calibration] sigma_position, sigma_yaw, encoder_resolution) is;
/// correlated errors (a mocap calibration bias, drift) are not in it.
#include <vector>

#include <Eigen/Dense>

#include "snakecpp/math/angles.hpp"
#include "snakecpp/calib/calib_config.hpp"
#include "snakecpp/calib/parameters.hpp"
#include "snakecpp/calib/residual.hpp"
#include "snakecpp/calib/sample.hpp"
#include "snakecpp/math/types.hpp"

namespace snakecpp::calib {

/// The 3 x 3 noise covariance of one sample's residual at parameters p (see the file comment).
inline Eigen::Matrix3d sample_covariance(const Sample& s, const Parameters& p, const CalibrationConfig& cfg) {
  const double sp2 = cfg.sigma_position * cfg.sigma_position, sy2 = cfg.sigma_yaw * cfg.sigma_yaw;
  // Measured rel = R(-th_h)(p_t - p_h), th_t - th_h: the head body's yaw error swings the tail body around it.
  const Eigen::Vector2d m(s.measured(0), s.measured(1));
  const Eigen::Vector2d jm(-m(1), m(0));
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  S.topLeftCorner<2, 2>() = 2 * sp2 * Eigen::Matrix2d::Identity() + sy2 * jm * jm.transpose();
  S.topRightCorner<2, 1>() = sy2 * jm;
  S.bottomLeftCorner<1, 2>() = sy2 * jm.transpose();
  S(2, 2) = 2 * sy2;
  S *= s.mocap_variance_scale;
  // Encoder quantisation: uniform over one step, variance q^2 / 12 per joint, through the kinematics.
  const double q2 = cfg.encoder_resolution * cfg.encoder_resolution / 12 * s.joint_variance_scale;
  if (q2 > 0) {
    const int n = static_cast<int>(s.reading.size());
    const Vector3<double> base = predict_sample(s, p);
    const double h = 1e-6;
    Sample sh = s;
    for (int i = 0; i < n; ++i) {
      sh.reading(i) += h;
      Vector3<double> d = predict_sample(sh, p) - base;
      d(2) = wrap_angle(d(2));
      d /= h;
      sh.reading(i) = s.reading(i);
      S += q2 * d * d.transpose();
    }
  }
  return S;
}

/// Sets every sample's whitening from its covariance at parameters p.
inline void update_whitening(std::vector<Sample>& samples, const Parameters& p, const CalibrationConfig& cfg) {
  for (auto& s : samples) {
    const Eigen::Matrix3d S = sample_covariance(s, p, cfg);
    // W = L^-1 with S = L L^T, so that W^T W = S^-1.
    const Eigen::Matrix3d L = S.llt().matrixL();
    s.sqrt_information = L.triangularView<Eigen::Lower>().solve(Eigen::Matrix3d::Identity());
  }
}

}  // namespace snakecpp::calib
