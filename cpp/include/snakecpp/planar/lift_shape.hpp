#pragma once
/// \file planar/lift_shape.hpp
/// The pitch angles that lift a mode's wheels on a *bent* body: the shape that `snake-controller` commands to the
/// pitch servos, and that the MuJoCo bench's pitch servos hold (python/snakecpp/mujoco/lifting.py).
///
/// Tutorial
/// --------
///     const snakecpp::PlanarModeld model(9, 0.0685);
///     snakecpp::LiftShapeSettings s;        // lift_height 6.8 mm, tyre track, limit, weights
///     s.lift_height = 0.0068;  s.track = 0.048;
///     snakecpp::LiftShape shape;            // the workspace: fixed-size, so a solve never allocates
///     const auto& pitch = solve_lift_shape(model, phi, grounded, s, shape);   // n-1 pitch angles [rad]
///     shape.tyre_heights;                   // (2n) the designed height of every tyre bottom
///
/// Why not the fixed pattern (firmware/lift_pattern.hpp: +a, -2a, +a on the joints around a lifted wheel): it is
/// exact only for a straight body. Where a yaw joint is bent, the half span behind it rises by cos(phi) of the
/// height, so on the paper's Section V shapes (|phi| up to 1 rad) a grounded neighbour comes off the floor by up to
/// 9 mm and a lifted wheel stays down, and the robot slips (measured on the MuJoCo plant, docs/hil.md).
///
/// The model (first order in the pitch angles a_k): a rotation a_k about the lateral axis of pitch joint k (at
/// wheel k) raises a point T behind it by a_k (T - P_k) . (-e(theta_k)), with P_k the axle and e(theta_k) the unit's
/// heading. With the rigid placement of the body free (the head tip's height z_0 and a small tilt (w_x, w_y) about
/// it), the height of tyre bottom T of pair j is
///
///     z(T) = z_0 + w_x T_y - w_y T_x + sum_{k<j} a_k (T - P_k) . (-e(theta_k))      (the head tip at the origin)
///
/// Rows: both tyres (at +-track along the axle) of every grounded pair at 0 with weight `ground_weight`, of every
/// lifted pair at `lift_height` with weight 1, and a light ridge on the angles (1 mm of height per rad) that picks
/// the smallest shape in any null space. The minimum-norm least-squares solution is the shape; lifted tyres designed
/// below `min_lift_fraction` of the lift get their weight raised 4x and the fit is redone, at most `iterations`
/// times. Because the tilt is free, the body rests on all of its grounded tyres at once, not on the inner tyres of
/// a curved body only (which tips the body onto a lifted wheel when the centre of mass is outside them).
///
/// \warning First order: the error is about l a^2 (0.1 mm for a = 2 deg). Angles are clipped to +-limit after the
/// fit. Positive = the rear part up (docs/conventions.md).
#include <Eigen/QR>
#include <cmath>
#include <stdexcept>
#include <string>

#include "snakecpp/math/types.hpp"
#include "snakecpp/planar/model.hpp"

namespace snakecpp {

/// Rows (2n tyres + n-1 ridge rows) and columns (z_0, w_x, w_y, n-1 angles) of the largest lift-shape problem.
inline constexpr int kMaxLiftRows = 3 * kMaxWheels - 1;
inline constexpr int kMaxLiftCols = kMaxWheels + 2;

/// How a lift shape is designed (see the file comment).
struct LiftShapeSettings {
  double lift_height = 0.005;     ///< height of a lifted tyre bottom above the floor [m]
  double track = 0.0;             ///< lateral offset of each tyre of a pair from the axle centre [m]
  double limit = 0.5;             ///< largest |pitch angle| [rad]
  double ground_weight = 30.0;    ///< weight of a grounded tyre's row against a lifted one's
  double min_lift_fraction = 0.8; ///< lifted tyres designed below this fraction of the lift are re-weighted
  int iterations = 6;             ///< re-weighting rounds at most
};

/// The first-order map from x = (z_0, w_x, w_y, a_0..a_{n-2}) to the heights of the 2n tyre bottoms, with the head tip
/// at the origin heading +x: row 2j is the left tyre of pair j, row 2j+1 the right one (2n x (n+2)).
using TyreHeightMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 2 * kMaxWheels, kMaxLiftCols>;

/// Fills `M` (see TyreHeightMatrix) for yaw angles `phi`. \throws std::invalid_argument for a wrong phi size.
inline void tyre_height_matrix(const PlanarModeld& model, const VectorN<double>& phi, double track,
                               TyreHeightMatrix& M) {
  const int n = model.n();
  const MatrixN3<double> w = model.wheel_poses(Vector3<double>::Zero(), phi);
  M.setZero(2 * n, n + 2);
  for (int j = 0; j < n; ++j)
    for (int s = 0; s < 2; ++s) {
      const double side = s == 0 ? 1.0 : -1.0;
      const double th = w(j, 2);
      const double tx = w(j, 0) - side * track * std::sin(th), ty = w(j, 1) + side * track * std::cos(th);
      const int r = 2 * j + s;
      M(r, 0) = 1.0;
      M(r, 1) = ty;  // dz = w_x y - w_y x
      M(r, 2) = -tx;
      for (int k = 0; k < j; ++k)
        M(r, 3 + k) = -(tx - w(k, 0)) * std::cos(w(k, 2)) - (ty - w(k, 1)) * std::sin(w(k, 2));
    }
}

/// The workspace and result of solve_lift_shape(): fixed maximum sizes, so a solve allocates nothing.
struct LiftShape {
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxLiftRows, kMaxLiftCols>;
  using RowVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxLiftRows, 1>;
  using Unknowns = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxLiftCols, 1>;
  using Tyres = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 2 * kMaxWheels, 1>;

  VectorN<double> pitch;        ///< the n-1 pitch angles [rad], clipped to +-limit
  Tyres tyre_heights;           ///< the designed height of every tyre bottom (2n, before clipping) [m]
  double head_height = 0;       ///< z_0 of the fit [m]
  int rounds = 0;               ///< fits made (1 + re-weightings)

  TyreHeightMatrix M;           ///< workspace
  Rows A;
  RowVector b;
  Tyres target, weight;
  Unknowns x;
  Eigen::CompleteOrthogonalDecomposition<Rows> cod{kMaxLiftRows, kMaxLiftCols};
};

/// Designs the pitch angles of mode `grounded` for yaw angles `phi` (see the file comment); returns shape.pitch.
/// \throws std::invalid_argument when no wheel is grounded or a setting is out of range.
inline const VectorN<double>& solve_lift_shape(const PlanarModeld& model, const VectorN<double>& phi,
                                               const Grounded& grounded, const LiftShapeSettings& s, LiftShape& shape) {
  const int n = model.n();
  bool any = false;
  for (int i = 0; i < n; ++i) any = any || grounded.test(static_cast<std::size_t>(i));
  if (!any) throw std::invalid_argument("lift shape: a mode must ground at least one wheel");
  if (!(s.lift_height >= 0 && s.lift_height < 1) || !(s.track >= 0 && s.track < 1) || !(s.limit > 0) ||
      !(s.ground_weight > 0) || !(s.min_lift_fraction >= 0 && s.min_lift_fraction <= 1) || s.iterations < 1)
    throw std::invalid_argument("lift shape: need 0 <= lift_height < 1 m, 0 <= track < 1 m, limit > 0, "
                                "ground_weight > 0, 0 <= min_lift_fraction <= 1, iterations >= 1");
  tyre_height_matrix(model, phi, s.track, shape.M);
  const int rows = 2 * n, cols = n + 2;
  shape.target.resize(rows);
  shape.weight.resize(rows);
  for (int j = 0; j < n; ++j) {
    const bool g = grounded.test(static_cast<std::size_t>(j));
    for (int t = 0; t < 2; ++t) {
      shape.target(2 * j + t) = g ? 0.0 : s.lift_height;
      shape.weight(2 * j + t) = g ? s.ground_weight : 1.0;
    }
  }
  shape.A.setZero(rows + n - 1, cols);
  shape.b.setZero(rows + n - 1);
  for (int k = 0; k < n - 1; ++k) shape.A(rows + k, 3 + k) = 1e-3;  // the ridge
  for (shape.rounds = 1;; ++shape.rounds) {
    for (int r = 0; r < rows; ++r) {
      shape.A.row(r) = shape.M.row(r) * shape.weight(r);
      shape.b(r) = shape.target(r) * shape.weight(r);
    }
    shape.cod.compute(shape.A);
    shape.x = shape.cod.solve(shape.b);
    shape.tyre_heights.noalias() = shape.M * shape.x;
    bool low = false;
    for (int j = 0; j < n; ++j) {
      if (grounded.test(static_cast<std::size_t>(j))) continue;
      for (int t = 0; t < 2; ++t)
        if (shape.tyre_heights(2 * j + t) < s.min_lift_fraction * s.lift_height) {
          shape.weight(2 * j + t) *= 4.0;
          low = true;
        }
    }
    if (!low || shape.rounds >= s.iterations) break;
  }
  shape.head_height = shape.x(0);
  shape.pitch = shape.x.tail(n - 1).cwiseMax(-s.limit).cwiseMin(s.limit);
  return shape.pitch;
}

}  // namespace snakecpp
