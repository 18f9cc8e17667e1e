#pragma once
/// \file firmware/lift_pattern.hpp
/// The pitch joint angles that lift the wheels of a mode: "the wheel is lifted by adjacent pitch joints"
/// (the paper, Fig. 2).
///
/// Tutorial
/// --------
///     snakecpp::VectorN<double> pitch;
///     snakecpp::firmware::lift_pattern(9, rec.grounded, 0.05, pitch);   // 8 pitch angles [rad]
///
/// Geometry (Section III, docs/conventions.md): pitch joint i carries wheel i (i = 0..n-2), the tail wheel n-1 sits at the
/// rear end of the last link, consecutive wheels are 2l apart along the body and the head tip is 2l in front of
/// wheel 0. Sign: a positive pitch angle turns the part *behind* the joint upward (rear part up).
///
/// The pattern of one lifted wheel i, with lift angle a (each term only where the joint exists):
///
/// | lifted wheel        | pitch joint i-1 | pitch joint i | pitch joint i+1 | shape                            |
/// | ---                 | ---             | ---           | ---             | ---                              |
/// | 1 <= i <= n-2       | +a              | -2a           | +a              | a tent: wheel i at 2l sin a      |
/// | i = 0 (front wheel) |                 | -a            | +a              | wheel 0 and the head level at 2l sin a |
/// | i = n-1 (tail)      | +a (joint n-2)  |               |                 | the tail link tilts up: 2l sin a |
///
/// The patterns of several lifted wheels add up (wheels i and i+1: +a, -a, -a, +a on joints i-1..i+2, both at
/// 2l sin a). Every term sums to a zero net rotation and zero net height change outside the bump, so the body in
/// front of and behind a bump stays on one line: grounded wheels stay on the floor, and a mode with every wheel
/// grounded has every pitch joint at 0. A grounded wheel's own joint is the hinge of a neighbour's bump (+a).
///
/// \warning Exact only for a straight body: where a yaw joint is bent, the span behind it rises by cos(phi) of
/// the height (the MuJoCo harness solves for the heights instead, python/snakecpp/mujoco/lifting.py). At the
/// paper's lift (a few degrees) the error is a fraction of a millimetre of lift; the wheels stay clear.
#include <algorithm>
#include <stdexcept>
#include <string>

#include "snakecpp/math/types.hpp"

namespace snakecpp::firmware {

/// Pitch angles (n-1 values, joint i = pitch joint of wheel i) that lift every wheel not in `grounded` by
/// bending the neighbouring pitch joints by `lift_angle` [rad]. \throws std::invalid_argument for n < 2.
template <typename Scalar>
void lift_pattern(int n, const Grounded& grounded, Scalar lift_angle, VectorN<Scalar>& pitch) {
  if (n < 2 || n > kMaxWheels) throw std::invalid_argument("lift_pattern: n = " + std::to_string(n) + " must be 2..32");
  const int m = n - 1;  // pitch joints
  pitch.setZero(m);
  auto add = [&](int joint, Scalar v) {
    if (joint >= 0 && joint < m) pitch(joint) += v;
  };
  for (int i = 0; i < n; ++i) {
    if (grounded.test(static_cast<std::size_t>(i))) continue;
    if (i == 0) {
      add(0, -lift_angle);
      add(1, lift_angle);
    } else {
      add(i - 1, lift_angle);
      add(i, -2 * lift_angle);  // absent for the tail wheel i = n-1
      add(i + 1, lift_angle);
    }
  }
}

/// Height of every wheel axle above the floor line for pitch angles `pitch` on a straight body with link length
/// `l`, to first order (z_j = z_head + sum_{k<j} pitch_k * d_kj, d_kj = 2l (j-k)), placed so that the lowest
/// wheel is at 0. For checking patterns (tests) — the loop does not need it.
template <typename Scalar>
VectorN<Scalar> straight_wheel_heights(int n, const VectorN<Scalar>& pitch, Scalar l) {
  VectorN<Scalar> z = VectorN<Scalar>::Zero(n);
  // Exact for a straight body: walk from wheel 0 backwards with the running slope of each 2l span.
  Scalar slope_angle = 0;
  for (int j = 1; j < n; ++j) {
    slope_angle += pitch(j - 1);                      // rear part up by pitch_{j-1}
    z(j) = z(j - 1) + 2 * l * std::sin(slope_angle);  // span from wheel j-1 to wheel j
  }
  const Scalar lowest = z.minCoeff();
  z.array() -= lowest;
  return z;
}

}  // namespace snakecpp::firmware
