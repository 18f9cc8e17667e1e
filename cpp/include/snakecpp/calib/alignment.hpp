#pragma once
/// \file calib/alignment.hpp
/// Time alignment of the joint log with the mocap frames: the samples of a take, and what was dropped and why.
///
/// Tutorial
/// --------
///     const auto take = snakecpp::calib::read_motive_csv("take.csv", mocap);    // 120 Hz, bodies may be occluded
///     const auto log = snakecpp::calib::read_joint_log("joints.csv", n);        // 50 Hz, same clock
///     auto al = snakecpp::calib::align_samples(take, log, cal, n);  // [calibration] align, time_offset, max_pitch
///     // al.samples go to calibrate() (fit.hpp); al.outside / dropped_occluded / dropped_pitch say what was lost.
///
/// The two streams sample different instants, so one is interpolated at the other's. The default
/// (align = "joints") interpolates the mocap at each joint-log row: every sample then has its own two mocap
/// frames and its own reading, so the residuals are independent, as the covariance assumes. align = "mocap"
/// interpolates the readings at each tracked frame; consecutive samples then share quantisation errors that the
/// per-sample covariance does not express (docs/calibration.md, "Time alignment", measures both).
///
/// A sample is dropped rather than patched when a body is occluded in a frame it needs, or when a pitch joint is
/// bent beyond max_pitch: the residual's kinematics are planar. The counts are kept so that "too few frames" can
/// say which cause dominated.
#include <algorithm>
#include <string>
#include <vector>

#include "snakecpp/math/angles.hpp"
#include "snakecpp/calib/calib_config.hpp"
#include "snakecpp/calib/error.hpp"
#include "snakecpp/calib/joint_log.hpp"
#include "snakecpp/calib/motive_csv.hpp"
#include "snakecpp/calib/planar_pose.hpp"
#include "snakecpp/calib/sample.hpp"
#include "snakecpp/math/types.hpp"

namespace snakecpp::calib {

/// The samples of a take and how many candidates were dropped, and why.
struct Alignment {
  std::vector<Sample> samples;  ///< usable samples
  int mocap_frames = 0;         ///< frames in the take
  int mocap_occluded = 0;       ///< frames in which the head or the tail body was occluded
  int candidates = 0;           ///< joint samples ("joints") or mocap frames ("mocap") considered
  int outside = 0;              ///< candidates outside the time overlap of take and joint log
  int dropped_occluded = 0;     ///< candidates without tracked bracketing frames / joint samples
  int dropped_pitch = 0;        ///< candidates with |pitch| > max_pitch
  double overlap_begin = 0;     ///< start of the time overlap [s]
  double overlap_end = 0;       ///< end of the time overlap [s]

  /// Candidates not used, for whatever reason.
  int dropped() const { return candidates - static_cast<int>(samples.size()); }
};

namespace detail {

/// Index k with t[k] <= x <= t[k+1] (t increasing, size >= 2), or -1 if x is outside [t.front(), t.back()].
inline int bracket(const std::vector<double>& t, double x) {
  if (t.size() < 2 || x < t.front() || x > t.back()) return -1;
  auto it = std::upper_bound(t.begin(), t.end(), x);
  int k = static_cast<int>(it - t.begin()) - 1;
  if (k >= static_cast<int>(t.size()) - 1) k = static_cast<int>(t.size()) - 2;
  return k;
}

/// The pose a fraction a of the way from frame k to k + 1; the yaw the short way round, so that a body turning
/// through +-pi is not swung back through 0.
inline Vector3<double> lerp_pose(const PlanarTrack& tr, int k, double a) {
  return Vector3<double>(tr.x[k] + a * (tr.x[k + 1] - tr.x[k]), tr.y[k] + a * (tr.y[k + 1] - tr.y[k]),
                         tr.yaw[k] + a * wrap_angle(tr.yaw[k + 1] - tr.yaw[k]));
}

}  // namespace detail

/// Pairs joint readings with relative poses. align = "joints": one sample per joint sample, the mocap poses
/// interpolated from the two bracketing frames (both must be tracked); align = "mocap": one sample per tracked
/// frame, the readings interpolated from the bracketing joint samples (at most max_joint_gap apart).
/// \throws CalibrationError if take and joint log do not overlap in time.
inline Alignment align_samples(const MotiveTake& take, const JointLog& log_in, const CalibrationConfig& cfg, int n) {
  JointLog log = log_in;
  for (double& t : log.t) t += cfg.time_offset;  // onto the mocap clock
  Alignment al;
  al.mocap_frames = static_cast<int>(take.time.size());
  for (size_t k = 0; k < take.time.size(); ++k)
    if (!take.head.valid[k] || !take.tail.valid[k]) ++al.mocap_occluded;
  al.overlap_begin = std::max(take.time.front(), log.t.front());
  al.overlap_end = std::min(take.time.back(), log.t.back());
  if (!(al.overlap_end > al.overlap_begin))
    throw CalibrationError("the joint log (t + time_offset = " + detail::fmt(log.t.front()) + " .. " +
                           detail::fmt(log.t.back()) + " s) does not overlap the mocap take (t = " +
                           detail::fmt(take.time.front()) + " .. " + detail::fmt(take.time.back()) +
                           " s) in time: are both on the same clock? ([calibration] time_offset shifts the log)");
  auto both_valid = [&](int k) { return take.head.valid[k] && take.tail.valid[k]; };
  if (cfg.align == "joints") {
    al.candidates = static_cast<int>(log.t.size());
    for (size_t j = 0; j < log.t.size(); ++j) {
      const int k = detail::bracket(take.time, log.t[j]);
      if (k < 0) {
        ++al.outside;
        continue;
      }
      if (!both_valid(k) || !both_valid(k + 1)) {
        ++al.dropped_occluded;
        continue;
      }
      if (log.max_abs_pitch[j] > cfg.max_pitch) {
        ++al.dropped_pitch;
        continue;
      }
      const double a = (log.t[j] - take.time[k]) / (take.time[k + 1] - take.time[k]);
      Sample s;
      s.t = log.t[j];
      s.reading.resize(n);
      for (int i = 0; i < n; ++i) s.reading(i) = log.yaw[j][i];
      s.measured = relative(detail::lerp_pose(take.head, k, a), detail::lerp_pose(take.tail, k, a));
      s.mocap_variance_scale = (1 - a) * (1 - a) + a * a;
      s.joint_variance_scale = 1;
      al.samples.push_back(s);
    }
  } else {
    al.candidates = static_cast<int>(take.time.size());
    for (size_t k = 0; k < take.time.size(); ++k) {
      const int j = detail::bracket(log.t, take.time[k]);
      if (j < 0) {
        ++al.outside;
        continue;
      }
      if (!both_valid(static_cast<int>(k)) || log.t[j + 1] - log.t[j] > cfg.max_joint_gap) {
        ++al.dropped_occluded;
        continue;
      }
      if (std::max(log.max_abs_pitch[j], log.max_abs_pitch[j + 1]) > cfg.max_pitch) {
        ++al.dropped_pitch;
        continue;
      }
      const double a = (take.time[k] - log.t[j]) / (log.t[j + 1] - log.t[j]);
      Sample s;
      s.t = take.time[k];
      s.reading.resize(n);
      for (int i = 0; i < n; ++i) s.reading(i) = log.yaw[j][i] + a * (log.yaw[j + 1][i] - log.yaw[j][i]);
      const Vector3<double> h(take.head.x[k], take.head.y[k], take.head.yaw[k]);
      const Vector3<double> t(take.tail.x[k], take.tail.y[k], take.tail.yaw[k]);
      s.measured = relative(h, t);
      s.mocap_variance_scale = 1;
      s.joint_variance_scale = (1 - a) * (1 - a) + a * a;
      al.samples.push_back(s);
    }
  }
  return al;
}

}  // namespace snakecpp::calib
