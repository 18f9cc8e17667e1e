#pragma once
/// \file spatial/spatial_target.hpp
/// Target trajectories w_bar_d(t) of the twelve regulated variables of eq. (25): (head x y z roll pitch yaw, tail
/// x y z roll pitch yaw).
///
/// Tutorial
/// --------
///     SpatialTarget target(w0, {5.0, 65.0}, {w_grip, w_end});   // piecewise linear through two knots
///     Vector12<double> w_d, w_d_dot;
///     target.at(t, w_d, w_d_dot);
///
/// The planar target's path (target.hpp, PiecewiseLinearPath) in twelve dimensions: piecewise linear from w_0 at
/// t = 0, at rest before 0 and after the last knot; every angle (entries 3, 4, 5, 9, 10, 11) moves along the
/// shorter way from the previous knot, so the knots are unwrapped as the target is built and errors are wrapped
/// where they are used.
#include <bitset>
#include <vector>

#include "snakecpp/spatial/spatial_types.hpp"
#include "snakecpp/target.hpp"

namespace snakecpp::spatial {

/// Whether entry a of w_bar is an angle.
inline bool is_angle_entry(int a) { return (a % 6) >= 3; }

/// The 3D head-and-tail target of eq. (25); roll, pitch, yaw of each pose are angles.
class SpatialTarget : public PiecewiseLinearPath<12> {
 public:
  /// A target from `w0` at t = 0 through `points[i]` at `times[i]` (strictly increasing, > 0).
  /// \throws std::invalid_argument on empty, mismatched or non-increasing knots, or non-finite values.
  SpatialTarget(const Vector12<double>& w0, const std::vector<double>& times,
                const std::vector<Vector12<double>>& points)
      : PiecewiseLinearPath<12>(w0, times, points, angle_entries()) {}

 private:
  static std::bitset<12> angle_entries() {
    std::bitset<12> a;
    for (int i = 0; i < 12; ++i) a[i] = is_angle_entry(i);
    return a;
  }
};

}  // namespace snakecpp::spatial
