#pragma once
/// \file planar/lift_clearance.hpp
/// The rest clearance of a mode: how far its lifted tyres stay off the floor when the body, held in the lift shape
/// commanded for the mode (planar/lift_shape.hpp), rests on the floor under its own weight.
///
/// Tutorial
/// --------
///     snakecpp::LiftShape shape;                                     // the lift shape's workspace
///     snakecpp::solve_lift_shape(model, phi, grounded, settings, shape);   // the pitch angles the mode commands
///     double q = snakecpp::rest_clearance(model, phi, grounded, mass, shape);   // [m]; < 0: it rests on a lifted tyre
///
/// Why: the lift shape is a least-squares compromise. On a bent body its grounded tyres come out up to about 1 mm
/// above or below the floor (the shape cannot put every tyre of a pair exactly where it wants), so the body does not
/// rest where the design placed it. With the joints held by their servos the body is one rigid piece, and a rigid
/// piece on a flat floor rests on the face of the lower convex hull of its tyre bottoms that lies under its centre
/// of mass. When that face holds a lifted tyre, the body sits on a wheel the model takes as lifted and lifts a
/// grounded one instead: the support margin (planar/support_margin.hpp, which puts every grounded tyre on the floor)
/// cannot see it. On the MuJoCo bench (seed 14 of bench/campaigns/robust_mujoco.toml, docs/robustness.md) the mode
/// 101010100 held from 8 s had a support margin of 20 mm and a designed lift of 4.6 mm at the tail wheel, yet rested
/// on that tail wheel (0 mm) with wheels 2 and 4 up to 3.5 mm in the air; this computation gives 0.0 mm for that
/// tail tyre at the same joint angles, where the servos held the designed pitch to 0.03 deg.
///
/// The computation, with the head tip at the origin heading +x:
///   - the heights z of the 2n tyre bottoms from the shape's (clipped) pitch angles, by the first-order map of
///     lift_shape.hpp without its rigid placement (a rest plane absorbs any rigid tilt and height);
///   - the centre of mass c of the [robot] mass model at phi, as the support margin has it;
///   - the rest plane P: of the planes below every grounded tyre bottom, the one highest at c (a face of their lower
///     convex hull over c). It rests on three grounded tyres whose triangle holds c;
///   - the clearance: the smallest z - P over the lifted tyres.
/// When it is >= 0, P is the plane the whole body rests on, and the clearance is its lifted tyres' lowest height.
/// When it is < 0, the body rests on a lifted tyre instead. Where c lies outside the hull of the grounded tyres
/// (the support margin < 0) no rest plane of grounded tyres exists, and the clearance is -infinity.
///
/// \warning First order in the pitch angles, like the shape (about l a^2: 0.1 mm at 2 deg), and planar in the centre
/// of mass (the lift raises the links by millimetres). No allocation: it runs in the mode selection. The face search
/// tries triangles of the t grounded tyres in turn and tests each against all of them: O(t^4) at worst, with an exit
/// at the first face. At n = 9 (t <= 18) the predictive selection with it stays within its period (docs/speed.md);
/// a larger planar n would want the lower hull built once (O(t log t)) and the face over c found in it.
#include <array>
#include <cmath>
#include <limits>

#include "snakecpp/planar/lift_shape.hpp"
#include "snakecpp/planar/support_margin.hpp"

namespace snakecpp {

/// The rest clearance [m] of mode `grounded` at yaw angles `phi` in the lift shape `shape` (see the file comment).
/// `shape` is the workspace of the solve_lift_shape() call for this mode and phi, whose settings' `track` is the mass
/// model's wheel_track: its pitch and tyre-height map are read. +infinity when no wheel is lifted.
inline double rest_clearance(const PlanarModeld& model, const VectorN<double>& phi, const Grounded& grounded,
                             const MassModel& mass, const LiftShape& shape) {
  using P = Vector2<double>;
  const int n = model.n();
  std::array<P, 2 * kMaxWheels> xy;
  std::array<double, 2 * kMaxWheels> z;
  std::array<int, 2 * kMaxWheels> ground;
  int count = 0;
  // The tyre floor points and the centre of mass as the support margin has them.
  const P c = detail::walk_mass(model, phi, mass, [&](int r, const P& q) {
    xy[r] = q;
    z[r] = shape.M.row(r).tail(n - 1).dot(shape.pitch.head(n - 1));
    if (grounded.test(static_cast<std::size_t>(r / 2))) ground[count++] = r;
  });
  if (count == 2 * n) return std::numeric_limits<double>::infinity();
  // The rest plane z = p0 + p1 x + p2 y: any triangle of grounded tyres that holds c and whose plane passes below
  // every grounded tyre is a face of their lower hull over c (all such faces give one plane value at c, the LP's
  // optimum), so the first one found is it. Tolerances: 1e-12 m^2 in the area test, 1e-9 m in heights.
  constexpr double kBelow = 1e-9;
  for (int a = 0; a < count; ++a)
    for (int b = a + 1; b < count; ++b)
      for (int d = b + 1; d < count; ++d) {
        const P& A = xy[ground[a]];
        const P& B = xy[ground[b]];
        const P& D = xy[ground[d]];
        const double area = detail::cross(A, B, D);
        if (std::abs(area) < 1e-12) continue;
        const double la = detail::cross(c, B, D) / area, lb = detail::cross(A, c, D) / area,
                     ld = detail::cross(A, B, c) / area;
        if (la < -1e-12 || lb < -1e-12 || ld < -1e-12) continue;
        // The plane through the three, as a function of a point q: barycentric weights of q times the heights.
        auto plane = [&](const P& q) {
          const double qa = detail::cross(q, B, D) / area, qb = detail::cross(A, q, D) / area,
                       qd = detail::cross(A, B, q) / area;
          return qa * z[ground[a]] + qb * z[ground[b]] + qd * z[ground[d]];
        };
        bool below = true;
        for (int e = 0; e < count && below; ++e) below = z[ground[e]] - plane(xy[ground[e]]) >= -kBelow;
        if (!below) continue;
        double clearance = std::numeric_limits<double>::infinity();
        for (int j = 0; j < n; ++j) {
          if (grounded.test(static_cast<std::size_t>(j))) continue;
          for (int s = 0; s < 2; ++s) clearance = std::min(clearance, z[2 * j + s] - plane(xy[2 * j + s]));
        }
        return clearance;
      }
  return -std::numeric_limits<double>::infinity();
}

}  // namespace snakecpp
