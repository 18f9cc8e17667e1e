#pragma once
/// \file planar/support_margin.hpp
/// Static stability of a mode: the signed distance from the robot's centre of mass to the edge of the support
/// polygon of its grounded tyres.
///
/// Tutorial
/// --------
///     snakecpp::MassModel mass;                                    // [robot] link_mass, wheel_mass, wheel_track
///     double m = snakecpp::support_margin(model, phi, grounded, mass);   // [m]; < 0: the body tips
///
/// Why: the paper's conditions (i), (ii') and (iii) admit modes that cannot stand. In the caging shape of
/// Section VI-A, 14 of the 80 candidates have their centre of mass outside the hull of their grounded tyres, so
/// the body tips onto a lifted wheel whatever the pitch joints do (docs/mujoco.md). The margin is a property of the
/// shape only (phi and the mode), not of where the robot is, so it is computed with the head at the origin.
///
/// Geometry of the planar model with the pitch joints at zero: the 2n links are uniform rods of `link_mass` each,
/// every wheel pair is two point masses of `wheel_mass` at its axle centre, and the tyres of a pair touch the floor
/// `wheel_track` to either side of the axle centre. Where fewer than three distinct grounded tyre points remain,
/// the margin is minus the distance from the centre of mass to the nearest tyre.
///
/// \warning No allocation (fixed arrays of 2 kMaxWheels points): it runs in the control step.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "snakecpp/planar/model.hpp"

namespace snakecpp {

/// The mass model of the robot: what the support margin needs. Defaults: the paper's robot as we estimate it
/// (XH430 servo 82 g + frame per link; the paper gives no masses), and the tyre track of its wheel pairs.
struct MassModel {
  double link_mass = 0.1;     ///< mass of each of the 2n links [kg]
  double wheel_mass = 0.01;   ///< mass of each tyre [kg]
  double wheel_track = 0.026; ///< lateral offset of each tyre from its axle centre [m]

  /// \throws std::invalid_argument naming the field out of range.
  void validate() const {
    if (!(link_mass > 0) || !std::isfinite(link_mass)) throw std::invalid_argument("link_mass must be finite and > 0");
    if (!(wheel_mass >= 0) || !std::isfinite(wheel_mass))
      throw std::invalid_argument("wheel_mass must be finite and >= 0");
    if (!(wheel_track > 0) || !std::isfinite(wheel_track))
      throw std::invalid_argument("wheel_track must be finite and > 0");
  }
};

namespace detail {
/// z of (a - o) x (b - o).
inline double cross(const Vector2<double>& o, const Vector2<double>& a, const Vector2<double>& b) {
  return (a(0) - o(0)) * (b(1) - o(1)) - (a(1) - o(1)) * (b(0) - o(0));
}
}  // namespace detail

/// The signed distance [m] from `com` to the edge of the convex hull of the `count` points `pts` (positive
/// inside), or NaN when fewer than three of them span a hull. `pts` is sorted in place; at most 2 kMaxWheels points.
/// The MuJoCo bench uses it too, on the measured floor contacts (snakecpp._core.hull_margin).
inline double hull_margin(Vector2<double>* pts, int count, const Vector2<double>& com) {
  using P = Vector2<double>;
  if (count > 2 * kMaxWheels) throw std::invalid_argument("hull_margin: at most 2 kMaxWheels points");
  std::array<P, 2 * kMaxWheels + 1> hull;
  // Counter-clockwise hull (Andrew's monotone chain) of the distinct points.
  auto less = [](const P& a, const P& b) { return a(0) < b(0) || (a(0) == b(0) && a(1) < b(1)); };
  std::sort(pts, pts + count, less);
  count = static_cast<int>(std::unique(pts, pts + count) - pts);
  if (count < 3) return std::numeric_limits<double>::quiet_NaN();
  int h = 0;
  for (int i = 0; i < count; ++i) {  // lower hull
    while (h >= 2 && detail::cross(hull[h - 2], hull[h - 1], pts[i]) <= 0) --h;
    hull[h++] = pts[i];
  }
  const int lower = h + 1;
  for (int i = count - 2; i >= 0; --i) {  // upper hull
    while (h >= lower && detail::cross(hull[h - 2], hull[h - 1], pts[i]) <= 0) --h;
    hull[h++] = pts[i];
  }
  --h;  // the last point repeats the first
  if (h < 3) return std::numeric_limits<double>::quiet_NaN();
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < h; ++i) {
    const P& a = hull[i];
    const P& b = hull[(i + 1) % h];
    const P edge = b - a;
    const P normal = P(edge(1), -edge(0)) / edge.norm();  // outward for a counter-clockwise hull
    best = std::min(best, -(com - a).dot(normal));
  }
  return best;
}

namespace detail {
/// Walks the model at `phi` (head tip at the origin heading +x): `tyre(r, point)` for the 2n tyre floor points (row
/// 2i the left tyre of pair i, 2i+1 the right) and returns the centre of mass of the mass model (see the file comment).
template <class TyreFn>
Vector2<double> walk_mass(const PlanarModeld& model, const VectorN<double>& phi, const MassModel& mass, TyreFn&& tyre) {
  const int n = model.n();
  const double l = model.link_length();
  using P = Vector2<double>;
  P link_sum = P::Zero(), wheel_sum = P::Zero();
  const P tip = P::Zero();
  const Vector3<double> head(0, 0, 0);
  // Link midpoints as in PlanarModel::centre_of_mass: the head link, then joint_i -> wheel_i and wheel_i ->
  // joint_{i+1} of every unit but the last.
  model.walk(head, phi, [&](int i, const P& joint, const P& wheel, double theta) {
    const P e(std::cos(theta), std::sin(theta));
    const P left(-e(1), e(0));
    if (i == 0) link_sum += (tip + joint) / 2.0;
    link_sum += joint - 0.5 * l * e;
    if (i + 1 < n) link_sum += wheel - 0.5 * l * e;
    wheel_sum += wheel;
    tyre(2 * i, P(wheel + mass.wheel_track * left));
    tyre(2 * i + 1, P(wheel - mass.wheel_track * left));
  });
  return (mass.link_mass * link_sum + 2.0 * mass.wheel_mass * wheel_sum) /
         (mass.link_mass * (2 * n) + 2.0 * mass.wheel_mass * n);
}
}  // namespace detail

/// The centre of mass [m] of the mass model at yaw angles `phi`, with the head tip at the origin heading +x.
inline Vector2<double> centre_of_mass(const PlanarModeld& model, const VectorN<double>& phi, const MassModel& mass) {
  return detail::walk_mass(model, phi, mass, [](int, const Vector2<double>&) {});
}

/// The support margin [m] of mode `grounded` at yaw angles `phi` (see the file comment).
inline double support_margin(const PlanarModeld& model, const VectorN<double>& phi, const Grounded& grounded,
                             const MassModel& mass) {
  const int n = model.n();
  using P = Vector2<double>;
  std::array<P, 2 * kMaxWheels> pts, tyres;
  int count = 0;
  const P com = detail::walk_mass(model, phi, mass, [&](int r, const P& q) {
    tyres[r] = q;
    if (grounded.test(static_cast<std::size_t>(r / 2))) pts[count++] = q;
  });
  const double m = hull_margin(pts.data(), count, com);
  if (!std::isnan(m)) return m;
  double nearest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 2 * n; ++i) nearest = std::min(nearest, (tyres[i] - com).norm());
  return -nearest;
}

}  // namespace snakecpp
