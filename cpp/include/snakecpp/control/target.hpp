#pragma once
/// \file control/target.hpp
/// Target trajectories w_d(t): piecewise linear in time through knots, with angles unwrapped along the shorter way.
///
/// Tutorial
/// --------
///     PiecewiseLinearTarget target(w0, {120.0}, {w_e});   // eq. (21): the six planar regulated variables
///     Vector6<double> w_d, w_d_dot;
///     target.at(t, w_d, w_d_dot);
///
/// Both kinds of target in the config are piecewise linear from the initial w_0: the linear target of eq. (21)
/// is one segment to w_e at t_end, the waypoint target one segment per waypoint. After the last time the target
/// holds still. Each angle moves along the shorter way from the previous knot (docs/conventions.md), so the knots' angles
/// are unwrapped as the target is built; `at()` returns them unwrapped, and errors are wrapped where they are used.
///
/// The same path serves the planar model (`PiecewiseLinearTarget`, w = (x_h, y_h, theta_h, x_k, y_k, theta_k),
/// angles at 2 and 5) and the 3D model of the appendix (`spatial::SpatialTarget`, twelve
/// entries with roll, pitch and yaw at 3..5 and 9..11): only the dimension and which entries are angles differ.
///
/// \warning A segment whose angle changes by more than pi between two knots is taken the other (shorter) way
/// round. To turn by more than pi, put intermediate knots in.
#include <bitset>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/math/angles.hpp"
#include "snakecpp/math/types.hpp"

namespace snakecpp {

/// A piecewise-linear path in R^Dim from w0 at t = 0 through knots, at rest before 0 and after the last knot.
/// Entries flagged in `angles` are unwrapped along the shorter way from the previous knot.
template <int Dim>
class PiecewiseLinearPath {
 public:
  using Vector = Eigen::Matrix<double, Dim, 1>;  ///< a point of the path

  /// A path from `w0` at t = 0 through `points[i]` at `times[i]` (strictly increasing, > 0).
  /// \throws std::invalid_argument on empty, mismatched or non-increasing knots, or non-finite values.
  PiecewiseLinearPath(const Vector& w0, const std::vector<double>& times, const std::vector<Vector>& points,
                      const std::bitset<Dim>& angles) {
    if (times.empty() || times.size() != points.size())
      throw std::invalid_argument("target: need one point per time, and at least one");
    if (!w0.allFinite()) throw std::invalid_argument("target: w0 must be finite");
    times_.push_back(0.0);
    knots_.push_back(w0);
    for (size_t i = 0; i < times.size(); ++i) {
      if (!std::isfinite(times[i]) || !(times[i] > times_.back()))
        throw std::invalid_argument("target: times must be finite, strictly increasing and > 0");
      if (!points[i].allFinite()) throw std::invalid_argument("target: points[" + std::to_string(i) + "] must be finite");
      Vector w = points[i];
      const Vector& prev = knots_.back();
      for (int a = 0; a < Dim; ++a)
        if (angles[a]) w(a) = prev(a) + wrap_angle(points[i](a) - prev(a));
      times_.push_back(times[i]);
      knots_.push_back(w);
    }
  }

  /// w_d(t) and its time derivative. Before 0 and after the last time the path is at rest.
  void at(double t, Vector& w_d, Vector& w_d_dot) const {
    if (t <= 0) {
      w_d = knots_.front();
      w_d_dot.setZero();
      return;
    }
    for (size_t i = 1; i < times_.size(); ++i) {
      if (t <= times_[i]) {
        const double h = times_[i] - times_[i - 1];
        w_d_dot = (knots_[i] - knots_[i - 1]) / h;
        w_d = knots_[i - 1] + w_d_dot * (t - times_[i - 1]);
        return;
      }
    }
    w_d = knots_.back();
    w_d_dot.setZero();
  }

  /// The last knot time.
  double end_time() const { return times_.back(); }

 private:
  std::vector<double> times_;
  std::vector<Vector> knots_;
};

/// The planar target of the six regulated variables (x_h, y_h, theta_h, x_k, y_k, theta_k); angles at 2 and 5.
class PiecewiseLinearTarget : public PiecewiseLinearPath<6> {
 public:
  /// A target from `w0` at t = 0 through `points[i]` at `times[i]` (strictly increasing, > 0).
  PiecewiseLinearTarget(const Vector6<double>& w0, const std::vector<double>& times,
                        const std::vector<Vector6<double>>& points)
      : PiecewiseLinearPath<6>(w0, times, points, std::bitset<6>("100100")) {}
};

namespace spatial {

/// The 3D head-and-tail target of eq. (25): twelve entries, roll, pitch and yaw of each pose (3..5, 9..11) are angles.
class SpatialTarget : public PiecewiseLinearPath<12> {
 public:
  /// A target from `w0` at t = 0 through `points[i]` at `times[i]` (strictly increasing, > 0).
  SpatialTarget(const Vector12<double>& w0, const std::vector<double>& times,
                const std::vector<Vector12<double>>& points)
      : PiecewiseLinearPath<12>(w0, times, points, std::bitset<12>("111000111000")) {}
};

}  // namespace spatial
}  // namespace snakecpp
