#pragma once
/// \file spatial/types.hpp
/// Fixed-capacity Eigen types of the 3D head-and-tail model (the paper's appendix, eqs. 22-25).
///
/// Tutorial
/// --------
///     snakecpp::spatial::JointVector<double> phi_bar(model.n_j());   // yaw joints, then raised pitch joints
///     snakecpp::spatial::MatrixAbar<double> Abar;                    // (n_sigma + 9) x 12, eq. (25)
///     snakecpp::spatial::MatrixBbar<double> Bbar;                    // (n_sigma + 9) x n_j, eq. (25)
///
/// As in the planar core (types.hpp), every size that depends on the robot is dynamic with a fixed maximum, so the
/// control step lives on inline storage and never touches the heap.
///
/// \warning A model with more than `kMaxSpatialJoints` joints in phi_bar is rejected at construction.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "snakecpp/math/types.hpp"

namespace snakecpp::spatial {

/// Largest number of joints in phi_bar, n + n_h + n_t. It equals kMaxWheels so that a joint vector is the planar
/// core's VectorN and its helpers (subtask_cost.hpp) apply unchanged; the handcart robot (n = 15, n_h = n_t = 3)
/// needs 21.
inline constexpr int kMaxSpatialJoints = kMaxWheels;
/// Largest number of rows of A' and B' of eq. (22): n_sigma + 3.
inline constexpr int kMaxHeadRows = kMaxWheels + 3;
/// Largest number of rows of A_bar and B_bar of eq. (25): n_sigma + 9.
inline constexpr int kMaxBarRows = kMaxWheels + 9;

template <typename Scalar> using Matrix4 = Eigen::Matrix<Scalar, 4, 4>;

/// A vector with one entry per joint of phi_bar (phi_bar, u, eta): the planar core's VectorN.
template <typename Scalar>
using JointVector = VectorN<Scalar>;
/// A' of eq. (22): (n_sigma + 3) x 6.
template <typename Scalar>
using MatrixAprime = Eigen::Matrix<Scalar, Eigen::Dynamic, 6, Eigen::ColMajor, kMaxHeadRows, 6>;
/// B' of eq. (22): (n_sigma + 3) x n_j.
template <typename Scalar>
using MatrixBprime =
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxHeadRows, kMaxSpatialJoints>;
/// J2' of eq. (23): 6 x n_j.
template <typename Scalar>
using Matrix6J = Eigen::Matrix<Scalar, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxSpatialJoints>;
/// 3 x n_j: the velocity Jacobian of one point with respect to phi_bar.
template <typename Scalar>
using Matrix3J = Eigen::Matrix<Scalar, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxSpatialJoints>;
/// A_bar of eq. (25): (n_sigma + 9) x 12. Dynamic column count (at most 12) so that a thin SVD is possible.
template <typename Scalar>
using MatrixAbar = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxBarRows, 12>;
/// B_bar of eq. (25): (n_sigma + 9) x n_j.
template <typename Scalar>
using MatrixBbar =
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxBarRows, kMaxSpatialJoints>;
/// n_j x n_j: the null-space projector of B_bar.
template <typename Scalar>
using MatrixJJ =
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxSpatialJoints, kMaxSpatialJoints>;
/// One entry per row of the stacked model (n_sigma + 9).
template <typename Scalar>
using BarVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxBarRows, 1>;
/// n x 3: positions of the n wheel axles.
template <typename Scalar>
using WheelPositions = Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::ColMajor, kMaxWheels, 3>;
/// (2n - 1) x 3: positions of the joints, in chain order (yaw 0, pitch 0, yaw 1, ..., yaw n-1).
template <typename Scalar>
using ChainPositions = Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::ColMajor, 2 * kMaxWheels, 3>;

}  // namespace snakecpp::spatial
