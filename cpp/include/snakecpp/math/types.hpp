#pragma once
/// \file math/types.hpp
/// Fixed-capacity Eigen types shared by the whole library.
///
/// The number of wheels `n` is a run-time value (the paper's robot has n = 9, the handcart robot n = 15),
/// but the control step must not touch the heap. Every vector and matrix whose size depends on `n` is
/// therefore an Eigen matrix with a *dynamic size and a fixed maximum* (`MaxRows`, `MaxCols`): it lives
/// inline, resizing within the maximum is free, and Eigen's decompositions of such types allocate nothing.
///
/// \warning A model with more than `kMaxWheels` wheels is rejected at construction.
#include <Eigen/Core>
#include <bitset>
#include <cstdint>

namespace snakecpp {

/// Largest number of wheels (= yaw joints) a model may have.
inline constexpr int kMaxWheels = 32;
/// Largest number of rows of the stacked two-point matrices (n_sigma + 3 <= kMaxWheels + 3).
inline constexpr int kMaxTwoPointRows = kMaxWheels + 3;

template <typename Scalar> using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
template <typename Scalar> using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
template <typename Scalar> using Vector6 = Eigen::Matrix<Scalar, 6, 1>;
template <typename Scalar> using Vector12 = Eigen::Matrix<Scalar, 12, 1>;
template <typename Scalar> using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
template <typename Scalar> using Matrix6 = Eigen::Matrix<Scalar, 6, 6>;

/// A vector with one entry per wheel / yaw joint (phi, u, eta, theta).
template <typename Scalar>
using VectorN = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxWheels, 1>;
/// n x 3 matrices: the head-constraint matrix A of eq. (2), the wheel poses.
template <typename Scalar>
using MatrixN3 = Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::ColMajor, kMaxWheels, 3>;
/// n x n matrices: B of eq. (2), the null-space projector.
template <typename Scalar>
using MatrixNN = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxWheels, kMaxWheels>;
/// 3 x n matrices: J2 of eq. (6).
template <typename Scalar>
using Matrix3N = Eigen::Matrix<Scalar, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxWheels>;
/// (n_sigma + 3) x 6: A-tilde of eq. (8).
template <typename Scalar>
using MatrixA6 = Eigen::Matrix<Scalar, Eigen::Dynamic, 6, Eigen::ColMajor, kMaxTwoPointRows, 6>;
/// (n_sigma + 3) x n: B-tilde of eq. (8).
template <typename Scalar>
using MatrixBn = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxTwoPointRows, kMaxWheels>;
/// A vector with one entry per row of the two-point model.
template <typename Scalar>
using VectorM = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxTwoPointRows, 1>;

/// The mode sigma: which wheels touch the ground. Bit i set = wheel i (0 = head end) is grounded.
using Grounded = std::bitset<kMaxWheels>;

}  // namespace snakecpp
