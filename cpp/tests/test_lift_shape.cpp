// solve_lift_shape (planar/lift_shape.hpp): the pitch angles that lift a mode's wheels on a bent body. On a straight
// body it is the paper's +a, -2a, +a pattern; on Section V's bent start shape every candidate mode keeps its grounded
// tyres on the floor and lifts the others, where the fixed pattern does not; and a solve allocates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "allocation_counter.hpp"
#include "snakecpp/firmware/lift_pattern.hpp"
#include "snakecpp/planar/lift_shape.hpp"
#include "snakecpp/planar/modes.hpp"

using namespace snakecpp;

namespace {
constexpr double kL = 0.0685, kTrack = 0.026;  // [robot] wheel_track: each tyre 26 mm from the axle centre

Grounded all_but(int n, std::initializer_list<int> lifted) {
  Grounded g;
  for (int i = 0; i < n; ++i) g.set(static_cast<std::size_t>(i));
  for (int i : lifted) g.reset(static_cast<std::size_t>(i));
  return g;
}

VectorN<double> section_v_start() {
  VectorN<double> phi(9);
  phi << 0.5236, -0.5236, -0.5236, 0, 0, 0.5236, 0.5236, 0, 0;
  return phi;
}
}  // namespace

TEST(SolveLiftShape, StraightBodyIsThePaperPattern) {
  const PlanarModeld model(9, kL);
  const VectorN<double> phi = VectorN<double>::Zero(9);
  LiftShapeSettings s;
  s.track = kTrack;
  const double a = 0.03;
  s.lift_height = 2 * kL * a;  // first order: a lifted wheel rises by 2 l a
  LiftShape shape;
  for (const Grounded g : {all_but(9, {4}), all_but(9, {2, 6}), all_but(9, {3, 4})}) {
    VectorN<double> pattern;
    firmware::lift_pattern(9, g, a, pattern);
    solve_lift_shape(model, phi, g, s, shape);
    for (int k = 0; k < 8; ++k) EXPECT_NEAR(shape.pitch(k), pattern(k), 2e-5) << "joint " << k;
  }
}

TEST(SolveLiftShape, BentBodyKeepsGroundedTyresDownAndLiftsTheRest) {
  const PlanarModeld model(9, kL);
  const VectorN<double> phi = section_v_start();
  LiftShapeSettings s;
  s.track = kTrack;
  s.lift_height = 2 * kL * std::sin(0.05);
  LiftShape shape;
  TyreHeightMatrix M;
  tyre_height_matrix(model, phi, kTrack, M);
  const auto modes = candidate_modes(9, 8, ModeRules{4, 4, 2});
  ASSERT_EQ(modes.size(), 80u);
  double worst_pattern = 0;
  for (const Grounded& g : modes) {
    solve_lift_shape(model, phi, g, s, shape);
    for (int j = 0; j < 9; ++j)
      for (int t = 0; t < 2; ++t) {
        const double z = shape.tyre_heights(2 * j + t);
        // A grounded pair under a rolled unit rests within a millimetre of both tyres (the fit trades the two).
        if (g.test(static_cast<std::size_t>(j)))
          EXPECT_NEAR(z, 0.0, 1e-3) << "grounded wheel " << j;
        else
          EXPECT_GE(z, 0.8 * s.lift_height - 1e-9) << "lifted wheel " << j;
      }
    // The designed heights are the first-order model's for the angles found (before clipping, none here).
    const LiftShape::Tyres z = M * shape.x;
    EXPECT_LT((z - shape.tyre_heights).cwiseAbs().maxCoeff(), 1e-12);
    // The fixed pattern on the same body, placed as well as the body can be (least squares over the grounded
    // tyres): how far a grounded tyre comes off the floor.
    VectorN<double> pattern;
    firmware::lift_pattern(9, g, 0.05, pattern);
    Eigen::Matrix<double, Eigen::Dynamic, 3, 0, 64, 3> P(0, 3);
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 64, 1> rhs(0);
    for (int r = 0; r < 18; ++r)
      if (g.test(static_cast<std::size_t>(r / 2))) {
        P.conservativeResize(P.rows() + 1, 3);
        rhs.conservativeResize(rhs.rows() + 1);
        P.row(P.rows() - 1) = M.row(r).head(3);
        rhs(rhs.rows() - 1) = -M.row(r).tail(8).dot(pattern);
      }
    const Eigen::Vector3d place = P.colPivHouseholderQr().solve(rhs);
    for (int r = 0; r < 18; ++r)
      if (g.test(static_cast<std::size_t>(r / 2)))
        worst_pattern = std::max(worst_pattern, std::abs(M.row(r).head(3).dot(place) + M.row(r).tail(8).dot(pattern)));
  }
  // Why the solve: on this shape the best-placed fixed pattern leaves some grounded tyre millimetres off the floor.
  EXPECT_GT(worst_pattern, 2e-3);
  std::printf("best-placed fixed pattern: a grounded tyre %.1f mm off the floor at worst\n", 1e3 * worst_pattern);
}

TEST(SolveLiftShape, RefusesAModeWithNothingGroundedAndAllocatesNothing) {
  const PlanarModeld model(9, kL);
  const VectorN<double> phi = section_v_start();
  LiftShapeSettings s;
  s.track = kTrack;
  s.lift_height = 0.006;
  LiftShape shape;
  EXPECT_THROW(solve_lift_shape(model, phi, Grounded{}, s, shape), std::invalid_argument);
  s.lift_height = -1;
  EXPECT_THROW(solve_lift_shape(model, phi, all_but(9, {4}), s, shape), std::invalid_argument);
  s.lift_height = 0.006;
  solve_lift_shape(model, phi, all_but(9, {1, 4}), s, shape);  // warm
  const long before = test::allocations();
  for (const Grounded g : {all_but(9, {4}), all_but(9, {0, 3, 5, 7, 8}), all_but(9, {1, 3, 5, 7, 8})})
    solve_lift_shape(model, phi, g, s, shape);
  EXPECT_EQ(test::allocations() - before, 0);
  const long live = test::allocations();
  void* volatile probe = ::operator new(16);  // the counter is live in this executable
  ::operator delete(probe);
  EXPECT_EQ(test::allocations() - live, 1);
}

