#pragma once
/// \file calib/calibration.hpp
/// The Ceres fit of link length, yaw joint zero offsets and the two rigid bodies' poses on the robot.
///
/// Tutorial
/// --------
///     auto cfg = snakecpp::config::load_file("robot.toml");
///     auto result = snakecpp::calib::run_calibration(cfg, "take.csv", "joints.csv");
///     std::ofstream out("calib.toml");
///     snakecpp::calib::write_calibration_toml(out, result);      // [calibration] table; a config can include it
///
/// The residual (docs/calibration.md has the derivation)
/// -----------------------------------------------------
/// The mocap sees two rigid bodies; the head tip pose p_h is never measured. Both bodies hang off the same head
/// link frame, so p_h cancels from the pose of the tail body *in the head body's frame*:
///
///     rel = head_body^-1 ∘ tail_wheel(phi, l) ∘ tail_body,     phi = reading + yaw_offsets,
///
/// where tail_wheel(phi, l) = PlanarModel<T>::point_pose(0, phi, n - 1), the core's forward kinematics, evaluated
/// with ceres::Jet. One residual block per sample compares it with the measured relative pose, whitened by a per
/// sample 3 x 3 noise covariance (mocap position and yaw noise of both bodies, the head body's yaw noise times
/// the lever arm, encoder quantisation through the kinematics, interpolation), under a robust loss.
/// No per-frame unknowns: the problem has n + 7 parameters whatever the length of the take.
///
/// Gauge
/// -----
/// rel depends on the head body and yaw offset 0 only through the head body's pose relative to yaw joint 0,
/// rotated by -(reading_0 + offset_0); rotating the head body about yaw joint 0 by delta and adding delta to
/// offset_0 changes nothing. Likewise rotating the tail body about the last yaw joint by -delta while adding delta
/// to the last offset. These are the two directions the data cannot separate (`identifiability()` finds them
/// numerically); the config's head_gauge / tail_gauge hold one parameter of each pair at its configured value.
///
/// Rotations: the two rigid bodies' yaws are unit complex numbers (cos, sin) with a 1-D ceres::AutoDiffManifold
/// (SO(2)); held components of the other blocks use ceres::SubsetManifold. The yaw offset block has a fixed size
/// (12 for n <= 12, else kMaxWheels) so that AutoDiffCostFunction has compile-time sizes; entries >= n are held at
/// zero. (12 rather than 32 for the paper's n = 9 makes the Jets half as long and the fit about twice as fast.)
///
/// \warning sigma is honest only if the noise model ([calibration] sigma_position, sigma_yaw, encoder_resolution)
/// is; with sigma_scale = "chi2" (default) sigma is inflated by sqrt(reduced chi^2) when that exceeds 1.
#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/angles.hpp"
#include "snakecpp/calib/alignment.hpp"
#include "snakecpp/calib/calib_config.hpp"
#include "snakecpp/calib/error.hpp"
#include "snakecpp/calib/joint_log.hpp"
#include "snakecpp/calib/manifold.hpp"
#include "snakecpp/calib/motive_csv.hpp"
#include "snakecpp/calib/noise_model.hpp"
#include "snakecpp/calib/parameters.hpp"
#include "snakecpp/calib/planar_pose.hpp"
#include "snakecpp/calib/residual.hpp"
#include "snakecpp/calib/sample.hpp"
#include "snakecpp/planar_model.hpp"
#include "snakecpp/types.hpp"

namespace snakecpp::calib {

/// Directions of parameter space that the data cannot separate.
struct Identifiability {
  std::vector<std::string> names;              ///< parameter names, in column order
  std::vector<double> singular_values;         ///< of the column-normalised whitened Jacobian, largest first
  std::vector<std::vector<double>> null_space; ///< unit vectors (in normalised columns) with relative sv < tol
};

/// What a calibration found.
struct CalibrationResult {
  int n = 0;                                   ///< number of yaw joints
  Parameters initial;                          ///< the initial guess
  Parameters estimate;                         ///< the fit
  double link_length_sigma = 0;                ///< 1-sigma of l [m]
  std::vector<double> yaw_offsets_sigma;       ///< 1-sigma of each yaw offset [rad] (0 where held)
  Vector3<double> head_body_sigma = Vector3<double>::Zero();  ///< 1-sigma of head_body (0 where held)
  Vector3<double> tail_body_sigma = Vector3<double>::Zero();  ///< 1-sigma of tail_body (0 where held)
  std::vector<std::string> names;              ///< parameter names of `covariance` (n + 7)
  Eigen::MatrixXd covariance;                  ///< full covariance in `names` order (after sigma scaling)
  double reduced_chi2 = 0;                     ///< 2 cost / (residuals - free parameters), without the loss
  double sigma_scale = 1;                      ///< factor applied to the covariance's sqrt
  double rms_position_initial = 0;             ///< RMS of the relative position error at the initial guess [m]
  double rms_yaw_initial = 0;                  ///< RMS of the relative yaw error at the initial guess [rad]
  double rms_position = 0;                     ///< RMS of the relative position error at the fit [m]
  double rms_yaw = 0;                          ///< RMS of the relative yaw error at the fit [rad]
  int frames_used = 0;                         ///< samples in the fit
  int frames_dropped = 0;                      ///< candidates not used (occluded, pitch, outside the overlap)
  Alignment alignment;                         ///< counts (samples moved to `samples`)
  std::vector<Sample> samples;                 ///< the samples of the fit
  std::vector<double> t;                       ///< sample times, for plots
  Eigen::MatrixXd residual_initial;            ///< raw residuals (N x 3) at the initial guess
  Eigen::MatrixXd residual_final;              ///< raw residuals (N x 3) at the fit
  std::vector<std::string> held;               ///< the held parameters, gauge included
  std::string head_gauge;                      ///< [calibration] head_gauge used
  std::string tail_gauge;                      ///< [calibration] tail_gauge used
  int iterations = 0;                          ///< solver iterations (both passes)
  double solve_seconds = 0;                    ///< wall time of the solves and the covariance
  std::string solver_report;                   ///< Ceres' brief report of the last pass
  std::vector<std::string> warnings;           ///< e.g. a parameter stopped at its bound (a wrong gauge value?)
};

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

inline void rms(const std::vector<Sample>& samples, const Parameters& p, Eigen::MatrixXd& res, double& pos,
                double& yaw) {
  res.resize(static_cast<int>(samples.size()), 3);
  double sp = 0, sy = 0;
  for (size_t k = 0; k < samples.size(); ++k) {
    const Vector3<double> e = raw_residual(samples[k], p);
    res.row(static_cast<int>(k)) = e.transpose();
    sp += e(0) * e(0) + e(1) * e(1);
    sy += e(2) * e(2);
  }
  const double N = std::max<double>(1, static_cast<double>(samples.size()));
  pos = std::sqrt(sp / N);
  yaw = std::sqrt(sy / N);
}

}  // namespace detail

/// The singular values of the whitened Jacobian at p with every parameter free but those in `held` (default: none,
/// so no gauge either), and the directions it cannot see (relative singular value below `tol`). Columns are
/// normalised first, so a direction is a combination of parameters in units of their column norms.
inline Identifiability identifiability(std::vector<Sample> samples, const Parameters& p, const CalibrationConfig& cfg,
                                       double tol = 1e-7, const std::vector<std::string>& held = {}) {
  const int n = static_cast<int>(p.yaw_offsets.size());
  update_whitening(samples, p, cfg);
  detail::Blocks blocks;
  blocks.set(p, n);
  ceres::Problem problem;
  detail::build_problem(problem, blocks, samples, n, cfg, {}, /*free_all=*/true);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks.all();
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs);
  // Tangent columns: l, offsets 0..n-1, head x, y, yaw, tail x, y, yaw (n + 7), minus the held ones.
  const std::vector<std::string> all = parameter_names(n);
  std::vector<int> keep(all.size(), -1);
  Identifiability id;
  for (size_t c = 0; c < all.size(); ++c)
    if (std::find(held.begin(), held.end(), all[c]) == held.end()) {
      keep[c] = static_cast<int>(id.names.size());
      id.names.push_back(all[c]);
    }
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, static_cast<int>(id.names.size()));
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k)
      if (keep[crs.cols[k]] >= 0) J(r, keep[crs.cols[k]]) = crs.values[k];
  for (int c = 0; c < J.cols(); ++c) {
    const double nrm = J.col(c).norm();
    if (nrm > 0) J.col(c) /= nrm;
  }
  // QR first, then the SVD of the small R: the singular values of J to full precision.
  const Eigen::MatrixXd R = Eigen::HouseholderQR<Eigen::MatrixXd>(J).matrixQR().topRows(J.cols())
                                .triangularView<Eigen::Upper>();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(R, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  for (int i = 0; i < sv.size(); ++i) id.singular_values.push_back(sv(i) / sv(0));
  for (int i = 0; i < sv.size(); ++i)
    if (sv(i) / sv(0) < tol) {
      std::vector<double> v(svd.matrixV().rows());
      for (int r = 0; r < svd.matrixV().rows(); ++r) v[r] = svd.matrixV()(r, i);
      id.null_space.push_back(v);
    }
  return id;
}

/// "+0.71 yaw_offsets[3] -0.70 yaw_offsets[4]; ...": the first three null directions, for messages.
inline std::string describe_weak_directions(const Identifiability& id) {
  std::ostringstream s;
  s.precision(2);
  auto one = [&](const std::vector<double>& v) {
    std::ostringstream d;
    d.precision(2);
    d << std::showpos;
    for (size_t i = 0; i < v.size(); ++i)
      if (std::abs(v[i]) > 0.1) d << (d.tellp() > 0 ? " " : "") << v[i] << " " << id.names[i];
    return d.str();
  };
  // Listing a dozen mixed directions helps nobody: the first three, then how many more.
  const size_t shown = std::min<size_t>(3, id.null_space.size());
  for (size_t k = 0; k < shown; ++k) s << (k ? "; " : "") << one(id.null_space[k]);
  if (id.null_space.size() > shown) s << "; and " << id.null_space.size() - shown << " more";
  return s.str();
}

/// Fits the parameters to aligned samples (two passes: the noise model's encoder term is re-evaluated at the
/// first pass's solution) and computes the covariance.
/// \throws CalibrationError for too few samples, a failed solve or a rank-deficient problem.
inline CalibrationResult calibrate(Alignment alignment, int n, const CalibrationConfig& cfg) {
  CalibrationResult res;
  res.n = n;
  res.head_gauge = cfg.head_gauge;
  res.tail_gauge = cfg.tail_gauge;
  res.samples = std::move(alignment.samples);
  alignment.samples.clear();
  res.alignment = alignment;
  res.frames_used = static_cast<int>(res.samples.size());
  res.frames_dropped = alignment.candidates - res.frames_used;
  if (res.frames_used < cfg.min_frames)
    throw CalibrationError(
        "too few usable frames: " + std::to_string(res.frames_used) + " (need at least [calibration] min_frames = " +
        std::to_string(cfg.min_frames) + "); of " + std::to_string(alignment.candidates) + " candidates " +
        std::to_string(alignment.outside) + " lie outside the overlap t = " + detail::fmt(alignment.overlap_begin) +
        " .. " + detail::fmt(alignment.overlap_end) + " s, " + std::to_string(alignment.dropped_occluded) +
        " are occluded, " + std::to_string(alignment.dropped_pitch) + " exceed max_pitch");
  res.initial.link_length = cfg.link_length;
  res.initial.yaw_offsets = cfg.yaw_offsets;
  res.initial.head_body << cfg.head_body[0], cfg.head_body[1], cfg.head_body[2];
  res.initial.tail_body << cfg.tail_body[0], cfg.tail_body[1], cfg.tail_body[2];
  res.held = held_parameters(cfg, n);
  for (const auto& s : res.samples) res.t.push_back(s.t);

  const auto t0 = std::chrono::steady_clock::now();
  detail::Blocks blocks;
  blocks.set(res.initial, n);
  Parameters current = res.initial;
  ceres::Solver::Summary summary;
  for (int pass = 0; pass < 2; ++pass) {
    update_whitening(res.samples, current, cfg);
    ceres::Problem problem;
    detail::build_problem(problem, blocks, res.samples, n, cfg, res.held, false);
    ceres::Solver::Options opt;
    opt.linear_solver_type = ceres::DENSE_QR;
    opt.max_num_iterations = cfg.max_iterations;
    opt.num_threads = 1;
    opt.function_tolerance = 1e-12;
    opt.parameter_tolerance = 1e-12;
    opt.gradient_tolerance = 1e-14;
    ceres::Solve(opt, &problem, &summary);
    res.iterations += static_cast<int>(summary.iterations.size());
    if (!summary.IsSolutionUsable())
      throw CalibrationError("the solver failed: " + summary.message);
    current = blocks.get(n);
    if (pass == 1) {
      // Covariance of the final pass.
      ceres::Covariance::Options co;
      co.algorithm_type = ceres::DENSE_SVD;
      co.null_space_rank = 0;
      co.num_threads = 1;
      ceres::Covariance cov(co);
      std::vector<double*> free_blocks;
      for (double* b : blocks.all())
        if (!problem.IsParameterBlockConstant(b)) free_blocks.push_back(b);
      std::vector<std::pair<const double*, const double*>> pairs;
      for (size_t i = 0; i < free_blocks.size(); ++i)
        for (size_t j = i; j < free_blocks.size(); ++j) pairs.emplace_back(free_blocks[i], free_blocks[j]);
      if (!cov.Compute(pairs, &problem)) {
        const auto id = identifiability(res.samples, current, cfg, 1e-7, res.held);
        throw CalibrationError(
            "the covariance is rank deficient: the data cannot separate " +
            std::to_string(id.null_space.size()) + " combination(s) of parameters (in units of their effect): " +
            describe_weak_directions(id) +
            ". Did the joints move enough during the take? Hold one parameter of each combination "
            "([calibration] hold) or record more varied motion (docs/calibration.md, \"Gauge\")");
      }
      // Assemble the ambient covariance, then map (cos, sin) blocks to their angle: d angle = (-s, c) . d(c, s).
      const std::vector<double*> all = blocks.all();
      const int sizes[6] = {1, offset_block_size(n), 2, 2, 2, 2};
      int offset[7] = {0};
      for (int b = 0; b < 6; ++b) offset[b + 1] = offset[b] + sizes[b];
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(offset[6], offset[6]);
      for (int bi = 0; bi < 6; ++bi)
        for (int bj = bi; bj < 6; ++bj) {
          if (problem.IsParameterBlockConstant(all[bi]) || problem.IsParameterBlockConstant(all[bj])) continue;
          Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> blk(sizes[bi], sizes[bj]);
          cov.GetCovarianceBlock(all[bi], all[bj], blk.data());
          A.block(offset[bi], offset[bj], sizes[bi], sizes[bj]) = blk;
          A.block(offset[bj], offset[bi], sizes[bj], sizes[bi]) = blk.transpose();
        }
      // Map ambient (41) -> named (n + 7).
      Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 7, offset[6]);
      M(0, 0) = 1;
      for (int i = 0; i < n; ++i) M(1 + i, offset[1] + i) = 1;
      M(n + 1, offset[2]) = 1;
      M(n + 2, offset[2] + 1) = 1;
      M(n + 3, offset[3]) = -blocks.head_rot[1];
      M(n + 3, offset[3] + 1) = blocks.head_rot[0];
      M(n + 4, offset[4]) = 1;
      M(n + 5, offset[4] + 1) = 1;
      M(n + 6, offset[5]) = -blocks.tail_rot[1];
      M(n + 6, offset[5] + 1) = blocks.tail_rot[0];
      res.covariance = M * A * M.transpose();
      // Reduced chi^2 of the whitened residuals (without the robust loss).
      double chi2 = 0;
      for (const auto& s : res.samples) {
        const Vector3<double> e = s.sqrt_information * raw_residual(s, current);
        chi2 += e.squaredNorm();
      }
      const int free_params = n + 7 - static_cast<int>(res.held.size());
      res.reduced_chi2 = chi2 / std::max(1, 3 * res.frames_used - free_params);
      res.sigma_scale = cfg.sigma_scale == "chi2" ? std::sqrt(std::max(1.0, res.reduced_chi2)) : 1.0;
      res.covariance *= res.sigma_scale * res.sigma_scale;
    }
  }
  res.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.solver_report = summary.BriefReport();
  res.estimate = current;
  res.names = parameter_names(n);
  auto sd = [&](int i) { return std::sqrt(std::max(0.0, res.covariance(i, i))); };
  res.link_length_sigma = sd(0);
  for (int i = 0; i < n; ++i) res.yaw_offsets_sigma.push_back(sd(1 + i));
  for (int i = 0; i < 3; ++i) {
    res.head_body_sigma(i) = sd(n + 1 + i);
    res.tail_body_sigma(i) = sd(n + 4 + i);
  }
  // A parameter that stopped at its bound is not a fit: most often the gauge value (a rigid body's yaw) is wrong
  // by more than the bound, or the initial guess is far off.
  auto at = [&](const std::string& name, double v, double lo, double hi) {
    if (std::find(res.held.begin(), res.held.end(), name) != res.held.end()) return;
    const double tol = 1e-9 * std::max(1.0, std::abs(hi - lo));
    if (v <= lo + tol || v >= hi - tol)
      res.warnings.push_back(name + " = " + detail::fmt(v) + " stopped at its bound [" + detail::fmt(lo) + ", " +
                             detail::fmt(hi) + "]: widen the bound, or check the initial guess and the gauge values "
                             "(head_body[2] / tail_body[2] or the held offsets)");
  };
  at("link_length", current.link_length, cfg.link_length_bounds[0], cfg.link_length_bounds[1]);
  for (int i = 0; i < n; ++i)
    at("yaw_offsets[" + std::to_string(i) + "]", current.yaw_offsets[i], -cfg.yaw_offset_bound, cfg.yaw_offset_bound);
  for (int i = 0; i < 2; ++i) {
    at("head_body[" + std::to_string(i) + "]", current.head_body(i), -cfg.body_position_bound, cfg.body_position_bound);
    at("tail_body[" + std::to_string(i) + "]", current.tail_body(i), -cfg.body_position_bound, cfg.body_position_bound);
  }
  detail::rms(res.samples, res.initial, res.residual_initial, res.rms_position_initial, res.rms_yaw_initial);
  detail::rms(res.samples, res.estimate, res.residual_final, res.rms_position, res.rms_yaw);
  return res;
}

/// The whole pipeline: read the take and the joint log named by the arguments, align, fit.
inline CalibrationResult run_calibration(const config::Config& cfg, const std::string& mocap_path,
                                         const std::string& joints_path) {
  const MocapConfig mocap = read_mocap_config(cfg);
  const CalibrationConfig cal = read_calibration_config(cfg);
  const MotiveTake take = read_motive_csv(mocap_path, mocap);
  const JointLog log = read_joint_log(joints_path, cfg.robot.n);
  return calibrate(align_samples(take, log, cal, cfg.robot.n), cfg.robot.n, cal);
}

/// Writes the result as a TOML [calibration] table (a config can `include` it).
inline void write_calibration_toml(std::ostream& out, const CalibrationResult& r, const std::string& comment = "") {
  out << std::setprecision(12);
  auto arr = [&](const auto& v, int size) {
    std::ostringstream s;
    s << std::setprecision(12) << "[";
    for (int i = 0; i < size; ++i) s << (i ? ", " : "") << v[i];
    s << "]";
    return s.str();
  };
  out << "# snakecpp calibration" << (comment.empty() ? "" : ": " + comment) << "\n";
  out << "# Gauge: head_gauge = \"" << r.head_gauge << "\", tail_gauge = \"" << r.tail_gauge
      << "\"; held at their initial values:";
  for (const auto& h : r.held) out << " " << h;
  out << "\n# sigma is 1-sigma from Ceres' covariance (held: 0), scaled by " << r.sigma_scale
      << " = sqrt(max(1, reduced chi^2)) where sigma_scale = \"chi2\".\n";
  out << "# Frames: " << r.alignment.candidates << " candidates, " << r.frames_used << " used, "
      << r.alignment.outside << " outside the overlap, " << r.alignment.dropped_occluded << " occluded, "
      << r.alignment.dropped_pitch << " over max_pitch; mocap " << r.alignment.mocap_frames << " frames, "
      << r.alignment.mocap_occluded << " with a body occluded.\n";
  for (const auto& w : r.warnings) out << "# WARNING: " << w << "\n";
  out << "[calibration]\n";
  out << "link_length = " << r.estimate.link_length << "\n";
  out << "yaw_offsets = " << arr(r.estimate.yaw_offsets, r.n) << "\n";
  out << "head_body = " << arr(r.estimate.head_body, 3) << "\n";
  out << "tail_body = " << arr(r.estimate.tail_body, 3) << "\n";
  out << "head_gauge = \"" << r.head_gauge << "\"\n";
  out << "tail_gauge = \"" << r.tail_gauge << "\"\n";
  out << "link_length_sigma = " << r.link_length_sigma << "\n";
  out << "yaw_offsets_sigma = " << arr(r.yaw_offsets_sigma, r.n) << "\n";
  out << "head_body_sigma = " << arr(r.head_body_sigma, 3) << "\n";
  out << "tail_body_sigma = " << arr(r.tail_body_sigma, 3) << "\n";
  out << "residual_rms_position = " << r.rms_position << "  # m, tail body in the head body frame\n";
  out << "residual_rms_yaw = " << r.rms_yaw << "  # rad\n";
  out << "residual_rms_position_initial = " << r.rms_position_initial << "\n";
  out << "residual_rms_yaw_initial = " << r.rms_yaw_initial << "\n";
  out << "reduced_chi2 = " << r.reduced_chi2 << "\n";
  out << "frames_used = " << r.frames_used << "\n";
  out << "frames_dropped = " << r.frames_dropped << "\n";
  out.flush();
}

}  // namespace snakecpp::calib
