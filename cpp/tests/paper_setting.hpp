#pragma once
/// \file paper_setting.hpp
/// The robot of the paper's experiments (Section V), shared by the C++ tests that start from it.
///
///     #include "paper_setting.hpp"
///     using snakecpp::test::kL;
///     snakecpp::PlanarModeld m(9, kL);                         // n = 9 wheels, l = 0.0685 m
///     const snakecpp::VectorN<double> phi = snakecpp::test::paper_phi();
///
/// \warning The paper prints phi(0) with seven entries for a robot with n = 9 wheels (9 joints); the tests, as the
/// examples (examples/tracking_paper.toml), pad it with two zeros at the tail.
#include "snakecpp/math/angles.hpp"
#include "snakecpp/math/types.hpp"

namespace snakecpp::test {

/// Link length l of the paper's robot [m] (Section V).
inline constexpr double kL = 0.0685;

/// The initial joint angles phi(0) of Section V: (pi/6, -pi/6, -pi/6, 0, 0, pi/6, pi/6, 0, 0) [rad].
inline VectorN<double> paper_phi() {
  const double a = kPi<double> / 6;
  VectorN<double> phi(9);
  phi << a, -a, -a, 0, 0, a, a, 0, 0;
  return phi;
}

}  // namespace snakecpp::test
