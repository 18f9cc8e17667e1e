#pragma once
/// \file calib/problem.hpp
/// The Ceres problem of the calibration: the parameter blocks in the solver's coordinates, one residual block per
/// sample, and the holds, bounds, manifolds and robust loss of a config.
///
/// Tutorial
/// --------
///     snakecpp::calib::detail::Blocks blocks;
///     blocks.set(p, n);                                   // Parameters -> blocks (yaws as (cos, sin))
///     ceres::Problem problem;
///     snakecpp::calib::detail::build_problem(problem, blocks, samples, n, cal, held, /*free_all=*/false);
///     ceres::Solve(options, &problem, &summary);
///     snakecpp::calib::Parameters fitted = blocks.get(n);
///
/// One builder serves the fit (fit.hpp) and the identifiability check (identifiability.hpp, free_all = true: no
/// holds, bounds or loss), so the Jacobian that the check analyses is that of the problem the fit solves. The six
/// blocks keep their layout whatever is held: a held component is a ceres::SubsetManifold or a constant block,
/// not a different block structure, so that two instantiations of the cost functor (offset_block_size) cover
/// every config. The offset block's padding entries (>= n) are always held, at zero.
///
/// Bounds (link_length_bounds, yaw_offset_bound, body_position_bound) keep the solver among physically possible
/// values; the rigid bodies' yaws have none (manifold.hpp). calibrate() warns of a parameter that ends at its bound.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "snakecpp/calib/calib_config.hpp"
#include "snakecpp/calib/manifold.hpp"
#include "snakecpp/calib/parameters.hpp"
#include "snakecpp/calib/residual.hpp"
#include "snakecpp/calib/sample.hpp"
#include "snakecpp/math/types.hpp"

namespace snakecpp::calib {

namespace detail {

/// The parameter blocks of the problem, in ambient coordinates.
struct Blocks {
  double l[1];
  double offsets[kMaxWheels];
  double head_xy[2], head_rot[2], tail_xy[2], tail_rot[2];

  void set(const Parameters& p, int n) {
    l[0] = p.link_length;
    std::fill(offsets, offsets + kMaxWheels, 0.0);
    for (int i = 0; i < n; ++i) offsets[i] = p.yaw_offsets[i];
    head_xy[0] = p.head_body(0);
    head_xy[1] = p.head_body(1);
    head_rot[0] = std::cos(p.head_body(2));
    head_rot[1] = std::sin(p.head_body(2));
    tail_xy[0] = p.tail_body(0);
    tail_xy[1] = p.tail_body(1);
    tail_rot[0] = std::cos(p.tail_body(2));
    tail_rot[1] = std::sin(p.tail_body(2));
  }
  Parameters get(int n) const {
    Parameters p;
    p.link_length = l[0];
    p.yaw_offsets.assign(offsets, offsets + n);
    p.head_body << head_xy[0], head_xy[1], std::atan2(head_rot[1], head_rot[0]);
    p.tail_body << tail_xy[0], tail_xy[1], std::atan2(tail_rot[1], tail_rot[0]);
    return p;
  }
  std::vector<double*> all() { return {l, offsets, head_xy, head_rot, tail_xy, tail_rot}; }
};

/// Builds the problem over `blocks`; `free_all` (for identifiability) ignores holds, bounds and the loss.
inline void build_problem(ceres::Problem& problem, Blocks& blocks, const std::vector<Sample>& samples, int n,
                          const CalibrationConfig& cfg, const std::vector<std::string>& held, bool free_all) {
  ceres::LossFunction* loss = nullptr;
  if (!free_all) {
    if (cfg.loss == "huber") loss = new ceres::HuberLoss(cfg.loss_scale);
    else if (cfg.loss == "cauchy") loss = new ceres::CauchyLoss(cfg.loss_scale);
  }
  const int block = offset_block_size(n);
  for (const auto& s : samples) {
    ceres::CostFunction* cost = nullptr;
    if (block == 12)
      cost = new ceres::AutoDiffCostFunction<RelativePoseResidual, 3, 1, 12, 2, 2, 2, 2>(new RelativePoseResidual{&s});
    else
      cost = new ceres::AutoDiffCostFunction<RelativePoseResidual, 3, 1, kMaxWheels, 2, 2, 2, 2>(
          new RelativePoseResidual{&s});
    problem.AddResidualBlock(cost, loss, blocks.l, blocks.offsets, blocks.head_xy, blocks.head_rot, blocks.tail_xy,
                             blocks.tail_rot);
  }
  auto held_name = [&](const std::string& name) {
    return !free_all && std::find(held.begin(), held.end(), name) != held.end();
  };
  // l
  if (held_name("link_length")) problem.SetParameterBlockConstant(blocks.l);
  else if (!free_all) {
    problem.SetParameterLowerBound(blocks.l, 0, cfg.link_length_bounds[0]);
    problem.SetParameterUpperBound(blocks.l, 0, cfg.link_length_bounds[1]);
  }
  // Yaw offsets: entries >= n are padding, always held.
  std::vector<int> const_offsets;
  for (int i = 0; i < block; ++i)
    if (i >= n || held_name("yaw_offsets[" + std::to_string(i) + "]")) const_offsets.push_back(i);
  if (static_cast<int>(const_offsets.size()) == block) problem.SetParameterBlockConstant(blocks.offsets);
  else problem.SetManifold(blocks.offsets, new ceres::SubsetManifold(block, const_offsets));
  if (!free_all)
    for (int i = 0; i < n; ++i) {
      problem.SetParameterLowerBound(blocks.offsets, i, -cfg.yaw_offset_bound);
      problem.SetParameterUpperBound(blocks.offsets, i, cfg.yaw_offset_bound);
    }
  // Rigid bodies.
  for (int b = 0; b < 2; ++b) {
    const std::string base = b == 0 ? "head_body" : "tail_body";
    double* xy = b == 0 ? blocks.head_xy : blocks.tail_xy;
    double* rot = b == 0 ? blocks.head_rot : blocks.tail_rot;
    std::vector<int> c;
    for (int i = 0; i < 2; ++i)
      if (held_name(base + "[" + std::to_string(i) + "]")) c.push_back(i);
    if (c.size() == 2) problem.SetParameterBlockConstant(xy);
    else if (c.size() == 1) problem.SetManifold(xy, new ceres::SubsetManifold(2, c));
    if (!free_all)
      for (int i = 0; i < 2; ++i) {
        problem.SetParameterLowerBound(xy, i, -cfg.body_position_bound);
        problem.SetParameterUpperBound(xy, i, cfg.body_position_bound);
      }
    problem.SetManifold(rot, new ceres::AutoDiffManifold<SO2Plus, 2, 1>);
    if (held_name(base + "[2]")) problem.SetParameterBlockConstant(rot);
  }
}

}  // namespace detail

}  // namespace snakecpp::calib
