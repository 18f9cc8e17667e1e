#pragma once
/// \file control/two_point_data.hpp
/// The workspace of the two-point controller: every matrix, decomposition and vector that one evaluation of
/// eq. (9) writes, in one plain struct beside the controller's constant part (the model, the wheel of the second
/// control point, the gains), as Pinocchio keeps a Data workspace beside its const Model.
///
/// Tutorial
/// --------
///     #include "snakecpp/control/two_point_controller.hpp"   // the steps (namespace two_point); includes this file
///     snakecpp::PlanarModeld model(9, 0.0685);
///     snakecpp::ControllerGains gains;
///     snakecpp::TwoPointControllerData data(model);          // sized here, once: the steps allocate nothing
///     bool fast = snakecpp::two_point::evaluate(model, 8, gains, data, head, phi, grounded, true, false);
///     // data.At, data.Bt, data.V_u, data.eta, data.s_min_B: the evaluation (two_point_controller.hpp)
///
/// Most users never see it: TwoPointController owns one and runs the steps over it.
///
/// Every Eigen member has a fixed maximum size (math/types.hpp), so resizing within it is free; the two large
/// members (the matrix derivatives, about 0.35 MB, and the QP solver) live on the heap, allocated here.
/// \warning One workspace per thread: the steps overwrite it. Its contents are valid only until the next step.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <memory>

#include "snakecpp/control/redundancy.hpp"
#include "snakecpp/math/min_eigenvalue.hpp"
#include "snakecpp/math/types.hpp"
#include "snakecpp/planar/model.hpp"

namespace snakecpp {

/// The scratch space of TwoPointController (the paper's symbols where there is one; see
/// two_point_controller.hpp for which step writes what).
struct TwoPointControllerData {
  /// At with a dynamic column count (at most 6): thin U and V of its SVD need one.
  using MatrixAd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxTwoPointRows, 6>;
  /// G = Bt Bt^T, (n_sigma + 3) square.
  using MatrixG = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxTwoPointRows,
                                kMaxTwoPointRows>;
  /// Bt^T, n x (n_sigma + 3).
  using MatrixBT = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxWheels,
                                 kMaxTwoPointRows>;

  /// A workspace for `model`: the decompositions sized once for the largest matrices they will see.
  explicit TwoPointControllerData(const PlanarModeld& model)
      : derivatives(std::make_unique<TwoPointDerivatives<double>>()), qp(std::make_unique<SmallQP>()) {
    const int n = model.n();
    const int rows = std::min(n + 3, kMaxTwoPointRows);
    svd_B = Eigen::JacobiSVD<MatrixBn<double>>(rows, n, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd_A = Eigen::JacobiSVD<MatrixAd>(n + 3, 6, Eigen::ComputeThinU | Eigen::ComputeThinV);
    llt_G = Eigen::LLT<MatrixG>(rows);
    qr_BT = Eigen::HouseholderQR<MatrixBT>(n, rows);
  }

  // The members keep the order they had as members of TwoPointController, so each keeps its old address modulo
  // the SIMD width within the object: several are only 8- or 16-byte aligned (35 rows do not fill whole packets)
  // and Eigen's vectorised kernels split their loops by address, so another order changes the last bits of the
  // results in AVX builds (seen with -march=native; not in the default SSE2 build). Each comment names the step.
  MatrixA6<double> At;                                       ///< A-tilde of eq. (8) at the evaluated pose
  MatrixBn<double> Bt;                                       ///< B-tilde of eq. (8)
  std::unique_ptr<TwoPointDerivatives<double>> derivatives;  ///< dAt/dphi, dBt/dphi (SVD path with k_{u,3} > 0)
  std::unique_ptr<SmallQP> qp;                               ///< joint-limit clamp: the QP solver
  Eigen::JacobiSVD<MatrixBn<double>> svd_B;                  ///< SVD path: thin SVD of Bt (pseudo-inverse of eq. 9)
  MatrixAd At_dyn;                                           ///< SVD path: copy of At for svd_A
  Eigen::JacobiSVD<MatrixAd> svd_A;                 ///< SVD path: thin SVD of At (gradient of V_{u,3}, first version)
  Eigen::JacobiSVD<MatrixBn<double>> svd_B_values;  ///< mode_cost: singular values only, when G cannot resolve them
  MatrixG G;                                                ///< fast path: G = Bt Bt^T
  Eigen::LLT<MatrixG> llt_G;                                ///< fast path: its Cholesky factor
  SymmetricMinEigenvalue<double, kMaxTwoPointRows> lmin_G;  ///< fast path: its smallest eigenvalue
  Matrix6<double> M6;                                       ///< min s(At): At^T At
  Eigen::SelfAdjointEigenSolver<Matrix6<double>> eig6;     ///< min s(At): its eigenvalues
  Matrix3<double> S, adjS;  ///< V_{u,2}: S = A_sigma^T A_sigma and its adjugate
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::ColMajor, kMaxTwoPointRows, 3> W;  ///< grad V_{u,2}: 2 A_sigma adj(S)
  MatrixBT BT;                           ///< joint-limit clamp: Bt^T
  Eigen::HouseholderQR<MatrixBT> qr_BT;  ///< joint-limit clamp: Bt^T = Q [R; 0]
  MatrixNN<double> Q;                    ///< joint-limit clamp: its Q (the last n - rows columns span null(Bt))
  VectorM<double> rhs;    ///< eq. (9): At (w_d_dot + K_p e)
  VectorM<double> coeff;  ///< eq. (9), SVD path: S^-1 U^T rhs
  VectorM<double> proj;   ///< eq. (9): Bt eta, projected (fast: G^-1 Bt eta; SVD: V_r^T eta)
  VectorM<double> cm;     ///< SVD path: det_gram_coefficients of Bt's singular values
  VectorM<double> y;      ///< eq. (9), fast path: G^-1 rhs
  VectorM<double> a_row = VectorM<double>::Zero(kMaxTwoPointRows);  ///< grad V_{u,2}, per grounded row: m-free part
  Vector6<double> c6;     ///< SVD path: det_gram_coefficients of At's singular values
  VectorN<double> eta;    ///< eta = dV_u/dphi (eq. 12)
  VectorN<double> null;   ///< eq. (9): the redundant direction (I - Bt^+ Bt) eta
  VectorN<double> u0;     ///< eq. (9): the main input Bt^+ At (w_d_dot + K_p e)
  VectorN<double> lo, hi;  ///< joint-limit clamp: joint-velocity bounds
  VectorN<double> dz;      ///< joint-limit clamp: u - u0
  VectorN<double> unit;    ///< joint-limit clamp: a unit vector (the box constraints)
  PlanarModeld::HeadingTrig trig;  ///< headings, cos and sin of the pose of the last evaluation
  Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxWheels + 1, 1> PC, PS;  ///< grad V_{u,2}: prefix sums
  int wheel_of_row[kMaxTwoPointRows] = {};  ///< grad V_{u,2}, per grounded row: its wheel

  // The results of the last evaluation.
  double s_min_A = 0;  ///< min s(At) (NaN unless computed)
  double s_min_B = 0;  ///< min s(Bt)
  double V_u = 0;      ///< V_u of eq. (12)
};

}  // namespace snakecpp
