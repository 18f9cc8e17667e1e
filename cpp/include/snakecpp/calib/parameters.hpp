#pragma once
/// \file calib/parameters.hpp
/// The unknowns of the calibration: their values (Parameters), the names of the n + 7 scalars, and which of them
/// a config holds.
///
/// Tutorial
/// --------
///     snakecpp::calib::Parameters p;                              // l, n yaw offsets, head and tail body poses
///     auto names = snakecpp::calib::parameter_names(9);           // "link_length", "yaw_offsets[0]", ...
///     auto held = snakecpp::calib::held_parameters(cal, 9);       // the gauge plus [calibration] hold
///
/// Parameters holds the values as the config writes them (angles as angles); the solver's own parameterisation
/// (yaws as unit complex numbers, a padded offset block) is problem.hpp's business, so nothing outside the solve
/// sees it. The scalars are named rather than numbered because the names are what a user writes in
/// [calibration] hold and reads in the error messages and the covariance; parameter_names is the one place that
/// fixes their order, so that all of these agree.
///
/// held_parameters always holds one parameter of each gauge pair (identifiability.hpp): the data cannot separate
/// the head body's yaw from yaw_offsets[0], nor the tail body's yaw from the last offset, and a free gauge would
/// leave the covariance rank deficient.
#include <string>
#include <vector>

#include "snakecpp/calib/calib_config.hpp"
#include "snakecpp/math/types.hpp"

namespace snakecpp::calib {

/// The unknowns, in the units of the config.
struct Parameters {
  double link_length = 0.0685;   ///< l [m]
  std::vector<double> yaw_offsets;  ///< n values [rad]; true angle = reading + offset
  Vector3<double> head_body = Vector3<double>::Zero();  ///< head body pose in the head link frame (tip origin)
  Vector3<double> tail_body = Vector3<double>::Zero();  ///< tail body pose in the tail wheel frame (axle origin)
};

/// Names of the n + 7 scalar parameters: link_length, yaw_offsets[i], head_body[0..2], tail_body[0..2].
inline std::vector<std::string> parameter_names(int n) {
  std::vector<std::string> v{"link_length"};
  for (int i = 0; i < n; ++i) v.push_back("yaw_offsets[" + std::to_string(i) + "]");
  for (int i = 0; i < 3; ++i) v.push_back("head_body[" + std::to_string(i) + "]");
  for (int i = 0; i < 3; ++i) v.push_back("tail_body[" + std::to_string(i) + "]");
  return v;
}

/// The held parameters (names as in parameter_names) for a config: the gauge plus `hold`.
inline std::vector<std::string> held_parameters(const CalibrationConfig& cfg, int n) {
  std::vector<std::string> all = parameter_names(n), held;
  auto is_held = [&](const std::string& name) {
    if (name == "head_body[2]" && cfg.head_gauge == "head_body_yaw") return true;
    if (name == "yaw_offsets[0]" && cfg.head_gauge == "first_offset") return true;
    if (name == "tail_body[2]" && cfg.tail_gauge == "tail_body_yaw") return true;
    if (name == "yaw_offsets[" + std::to_string(n - 1) + "]" && cfg.tail_gauge == "last_offset") return true;
    for (const auto& h : cfg.hold) {
      if (h == name) return true;
      if (name.rfind(h + "[", 0) == 0) return true;  // a whole block
    }
    return false;
  };
  for (const auto& name : all)
    if (is_held(name)) held.push_back(name);
  return held;
}

}  // namespace snakecpp::calib
