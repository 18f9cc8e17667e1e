#pragma once
/// \file calib/identifiability.hpp
/// The gauge: which combinations of parameters the data cannot separate, found numerically from the Jacobian.
///
/// Tutorial
/// --------
///     auto id = snakecpp::calib::identifiability(al.samples, p, cal);   // every parameter free: no holds
///     // a good take: id.null_space.size() == 2, the head and the tail gauge
///     auto id2 = snakecpp::calib::identifiability(al.samples, p, cal, 1e-7, held_parameters(cal, n));
///     std::cerr << snakecpp::calib::describe_weak_directions(id2);      // "+0.71 yaw_offsets[3] -0.70 ..."
///
/// rel (residual.hpp) depends on the head body and yaw offset 0 only through the head body's pose relative to
/// yaw joint 0, rotated by -(reading_0 + offset_0); rotating the head body about yaw joint 0 by delta and adding
/// delta to offset_0 changes nothing. Likewise rotating the tail body about the last yaw joint by -delta while
/// adding delta to the last offset. These are the two directions no take can separate; the config's head_gauge /
/// tail_gauge hold one parameter of each pair at its configured value (parameters.hpp).
///
/// Beyond the gauge, a take whose joints hardly move leaves more directions unseen. calibrate() (fit.hpp) calls
/// identifiability() with the config's holds when the covariance is rank deficient, so that its error names
/// those combinations instead of only saying that the covariance failed. Columns are normalised first, so that
/// "small" compares effects, not units (metres against radians).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include <Eigen/Dense>

#include "snakecpp/calib/calib_config.hpp"
#include "snakecpp/calib/noise_model.hpp"
#include "snakecpp/calib/parameters.hpp"
#include "snakecpp/calib/problem.hpp"
#include "snakecpp/calib/sample.hpp"

namespace snakecpp::calib {

/// Directions of parameter space that the data cannot separate.
struct Identifiability {
  std::vector<std::string> names;              ///< parameter names, in column order
  std::vector<double> singular_values;         ///< of the column-normalised whitened Jacobian, largest first
  std::vector<std::vector<double>> null_space; ///< unit vectors (in normalised columns) with relative sv < tol
};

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

}  // namespace snakecpp::calib
