#pragma once
/// \file spatial/model.hpp
/// The 3D head-and-tail kinematic model of the paper's appendix (eqs. 22-25), derived from the 3D forward
/// kinematics of the whole chain (derivation: docs/spatial_model.md).
///
/// Tutorial
/// --------
///     // n = 15 wheels, l = 68.5 mm, 3 pitch joints raise the head and 3 raise the tail.
///     snakecpp::spatial::SpatialModeld model(15, 0.0685, 3, 3);
///     JointVector<double> phi_bar(model.n_j());          // [yaw 0..n-1 | head pitch | tail pitch], see below
///     Vector6<double> head = model.place(Vector3<double>(0, 0, 0), phi_bar);   // a head pose with the middle flat
///     Vector6<double> tail = model.tail_pose(head, phi_bar);                   // (x, y, z, roll, pitch, yaw)
///     MatrixAbar<double> Abar; MatrixBbar<double> Bbar;
///     model.two_point_matrices(head, phi_bar, grounded, Abar, Bbar);         // eq. (25)
///
/// The chain (docs/conventions.md, extended to 3D)
/// ----------------------------------------------
/// 2n links of length l; from the head tip backwards: the head link, yaw joint 0, a link, pitch joint 0 (wheel 0),
/// a link, yaw joint 1, ..., yaw joint n-1, the last link, whose rear end carries the tail wheel n-1. Each link has a
/// frame whose x axis points forward along the chain (toward the head) and whose y axis is the pitch / wheel axle
/// direction; a yaw joint turns the link behind it by Rz(phi), a pitch joint by Ry(psi):
/// R_behind = R_ahead Rz(phi) or R_ahead Ry(psi). A positive pitch therefore bends the chain concave-up: it raises the
/// part ahead of the joint when the part behind lies flat, and the part behind when the part ahead lies flat.
/// Wheel axle centres sit on the pitch joints (wheel i on pitch joint i) and at the rear end (wheel n-1); world
/// z = 0 is the plane of the grounded axles (the floor raised by the wheel radius). Poses are
/// (x, y, z, roll, pitch, yaw) with the Z-Y-X convention of rpy.hpp.
///   - head pose p_bar_h: the front tip of the head link and the orientation of the head link;
///   - tail pose p_bar_t: the rear end of link 2n (tail wheel axle centre) and the orientation of link 2n. A tail
///     pointing backwards along the chain, away from the body, has yaw = (heading of its end) + pi.
///
/// The joint vector phi_bar (the paper's 1-based indices -> ours)
/// -------------------------------------------------------------
/// The paper raises the head with pitch joints 1..n_h and the tail with pitch joints n_s..n-1 (1-based). We count
/// the tail's pitch joints, n_t = n - n_s, so that n_s = n - n_t, and n_j = n + n_h + n_t (the paper's
/// "n + n_h + n_s" counts the tail joints, i.e. n - n_s of them). 0-based:
///   phi_bar[0 .. n-1]              = yaw joints 0..n-1 (the paper's phi_1..phi_n)
///   phi_bar[n .. n+n_h-1]          = pitch joints 0..n_h-1 (the paper's pitch joints 1..n_h)
///   phi_bar[n+n_h .. n_j-1]        = pitch joints n-1-n_t .. n-2 (the paper's n_s..n-1)
/// Every other pitch joint is held at 0. With n_h = n_t = 0, phi_bar is the planar phi.
///
/// Lifted and grounded wheels
/// --------------------------
/// The last head pitch joint (0-based n_h - 1) sits on wheel n_h - 1, which stays grounded and carries the raised
/// head; wheels 0..n_h-2 are lifted. The first tail pitch joint (0-based n-1-n_t) sits on wheel n-1-n_t, which
/// stays grounded; wheels n-n_t..n-1 are lifted. (The paper says wheels n_s..n-1 for the tail; with pitch joint i on
/// wheel i and the tail wheel raised, the lifted tail wheels are the paper's n_s+1..n. We read it that way.)
/// The grounded middle is wheels g0 = max(n_h - 1, 0) .. g1 = n - 1 - n_t; a mode grounds a subset of it.
///
/// The constraints of eq. (22)
/// ---------------------------
/// A'_sigma p_bar_h_dot = B'_sigma phi_bar_dot with n_sigma + 3 rows, in this order:
///   - one row per grounded wheel i (head to tail): no side slip, n_i . v_i = 0, n_i = axle direction, written as
///     A' = -n_i^T J_{v_i,h}, B' = n_i^T J_{v_i,phi} (the sign of the planar rows, eq. 1);
///   - the three planar rows that keep the middle on the floor: z_dot of wheel g0 = 0, and the world x and y
///     components of the angular velocity of the middle (the link behind pitch joint g0) = 0, with the same sign
///     rule (A' = -d^T J_h, B' = d^T J_phi).
/// J1', J2' of eq. (23) give the tail pose rate; A_bar, B_bar of eq. (25) stack them.
///
/// \warning The model holds only where the middle lies flat: start from `place()` (or `project()` a pose), or the
/// constraint rows describe a robot that is not on the floor.
/// \warning Roll-pitch-yaw rates are singular at pitch = +-pi/2 (rpy.hpp): neither the head nor the tail link
/// may point straight up or down.
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "snakecpp/math/chain_dimensions.hpp"
#include "snakecpp/math/angles.hpp"
#include "snakecpp/math/rpy.hpp"
#include "snakecpp/spatial/types.hpp"

namespace snakecpp::spatial {

/// The forward kinematics of the chain at one configuration: every joint, wheel, the head, the middle, the tail.
template <typename Scalar>
struct ChainKinematics {
  int joints = 0;                                         ///< number of chain joints, 2n - 1
  std::array<Vector3<Scalar>, 2 * kMaxWheels> joint_pos;  ///< joint c (yaw i: c = 2i, pitch i: c = 2i + 1), world
  std::array<Vector3<Scalar>, 2 * kMaxWheels> joint_axis; ///< its axis (unit, world)
  std::array<int, 2 * kMaxWheels> joint_col{};            ///< its column in phi_bar, -1 if held at 0
  std::array<Vector3<Scalar>, kMaxWheels> wheel_pos;      ///< axle centre of wheel i
  std::array<Vector3<Scalar>, kMaxWheels> wheel_axle;     ///< axle direction of wheel i (y axis of unit i)
  Vector3<Scalar> tip;                                    ///< head tip
  Matrix3<Scalar> R_head;                                 ///< head link frame
  Vector3<Scalar> rpy_head;                               ///< head roll, pitch, yaw (as given)
  Vector3<Scalar> tail;                                   ///< tail end (= wheel n-1)
  Matrix3<Scalar> R_tail;                                 ///< frame of link 2n
  Matrix3<Scalar> R_mid;                                  ///< frame of the link behind pitch joint g0 (the middle)
  Vector3<Scalar> mid_origin;                             ///< axle centre of wheel g0
};

template <typename Scalar>
class SpatialModel {
 public:
  /// A robot with n wheels (4..kMaxWheels), link length l (> 0), n_h pitch joints raising the head and n_t raising
  /// the tail; the grounded middle must keep at least 3 wheels. \throws std::invalid_argument naming the argument.
  SpatialModel(int n, Scalar link_length, int n_h, int n_t) : n_(n), l_(link_length), n_h_(n_h), n_t_(n_t) {
    check_chain_dimensions(n, link_length);
    if (n_h < 0 || n_h > n - 1) throw std::invalid_argument("n_h = " + std::to_string(n_h) + " is out of range: need 0 <= n_h <= n - 1");
    if (n_t < 0 || n_t > n - 1) throw std::invalid_argument("n_t = " + std::to_string(n_t) + " is out of range: need 0 <= n_t <= n - 1");
    g0_ = n_h > 0 ? n_h - 1 : 0;
    g1_ = n - 1 - n_t;
    if (g1_ - g0_ + 1 < 3)
      throw std::invalid_argument("n_h = " + std::to_string(n_h) + ", n_t = " + std::to_string(n_t) +
                                  " leave " + std::to_string(g1_ - g0_ + 1) +
                                  " wheels in the grounded middle: need n_h + n_t <= n - 2 (n_h = 0) or n - 1");
    n_j_ = n + n_h + n_t;
    if (n_j_ > kMaxSpatialJoints)
      throw std::invalid_argument("n + n_h + n_t = " + std::to_string(n_j_) + " joints: need at most " +
                                  std::to_string(kMaxSpatialJoints));
  }

  /// Converts the model to another scalar type.
  template <typename Other>
  SpatialModel<Other> cast() const {
    return SpatialModel<Other>(n_, Other(l_), n_h_, n_t_);
  }

  /// Number of wheels n.
  int n() const { return n_; }
  /// Link length l.
  const Scalar& link_length() const { return l_; }
  /// Number of pitch joints raising the head (the paper's n_h).
  int n_h() const { return n_h_; }
  /// Number of pitch joints raising the tail (n - n_s in the paper's terms).
  int n_t() const { return n_t_; }
  /// The paper's n_s (1-based first tail pitch joint): n - n_t.
  int n_s() const { return n_ - n_t_; }
  /// Number of joints in phi_bar, n + n_h + n_t.
  int n_j() const { return n_j_; }
  /// First wheel of the grounded middle (0-based), max(n_h - 1, 0).
  int first_ground_wheel() const { return g0_; }
  /// Last wheel of the grounded middle (0-based), n - 1 - n_t.
  int last_ground_wheel() const { return g1_; }
  /// Whether wheel i may touch the ground (lies in the middle).
  bool in_middle(int i) const { return i >= g0_ && i <= g1_; }

  /// Column of pitch joint i (0-based, 0..n-2) in phi_bar, or -1 if it is held at 0.
  int pitch_column(int i) const {
    if (i < n_h_) return n_ + i;
    const int first_tail = n_ - 1 - n_t_;
    if (n_t_ > 0 && i >= first_tail && i <= n_ - 2) return n_ + n_h_ + (i - first_tail);
    return -1;
  }
  /// Column of yaw joint i in phi_bar (= i).
  int yaw_column(int i) const { return i; }

  /// The forward kinematics at (head, phi_bar) into `k`.
  void forward(const Vector6<Scalar>& head, const JointVector<Scalar>& phi_bar, ChainKinematics<Scalar>& k) const {
    check_phi(phi_bar);
    k.joints = 2 * n_ - 1;
    k.tip = head.template head<3>();
    k.rpy_head = head.template tail<3>();
    k.R_head = rpy_to_rotation<Scalar>(k.rpy_head);
    Matrix3<Scalar> R = k.R_head;
    Vector3<Scalar> P = k.tip;
    for (int i = 0; i < n_; ++i) {
      P -= l_ * R.col(0);  // yaw joint i, l behind the previous pitch joint (or the tip)
      k.joint_pos[2 * i] = P;
      k.joint_axis[2 * i] = R.col(2);
      k.joint_col[2 * i] = i;
      R = R * rot_z<Scalar>(phi_bar(i));
      P -= l_ * R.col(0);  // pitch joint i / wheel i, or the tail end
      k.wheel_pos[i] = P;
      k.wheel_axle[i] = R.col(1);
      if (i <= n_ - 2) {
        const int col = pitch_column(i);
        k.joint_pos[2 * i + 1] = P;
        k.joint_axis[2 * i + 1] = R.col(1);
        k.joint_col[2 * i + 1] = col;
        if (col >= 0) R = R * rot_y<Scalar>(phi_bar(col));
      }
      if (i == g0_) {
        k.R_mid = R;
        k.mid_origin = P;
      }
    }
    k.tail = P;
    k.R_tail = R;
  }

  /// Tail pose p_bar_t = (tail end, roll, pitch, yaw of link 2n); angles in atan2's range.
  Vector6<Scalar> tail_pose(const Vector6<Scalar>& head, const JointVector<Scalar>& phi_bar) const {
    ChainKinematics<Scalar> k;
    forward(head, phi_bar, k);
    Vector6<Scalar> out;
    out << k.tail, rotation_to_rpy<Scalar>(k.R_tail);
    return out;
  }

  /// The regulated variable w_bar = (p_bar_h, p_bar_t) of eq. (25).
  Vector12<Scalar> regulated(const Vector6<Scalar>& head, const JointVector<Scalar>& phi_bar) const {
    Vector12<Scalar> w;
    w.template head<6>() = head;
    w.template tail<6>() = tail_pose(head, phi_bar);
    return w;
  }

  /// Axle centres of all n wheels (n x 3).
  WheelPositions<Scalar> wheel_positions(const Vector6<Scalar>& head, const JointVector<Scalar>& phi_bar) const {
    ChainKinematics<Scalar> k;
    forward(head, phi_bar, k);
    WheelPositions<Scalar> out(n_, 3);
    for (int i = 0; i < n_; ++i) out.row(i) = k.wheel_pos[i].transpose();
    return out;
  }

  /// The polyline of the body: head tip, joints 0..2n-2, tail end ((2n + 1) x 3), for drawing.
  Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::ColMajor, 2 * kMaxWheels + 1, 3> body_points(
      const Vector6<Scalar>& head, const JointVector<Scalar>& phi_bar) const {
    ChainKinematics<Scalar> k;
    forward(head, phi_bar, k);
    Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::ColMajor, 2 * kMaxWheels + 1, 3> out(2 * n_ + 1, 3);
    out.row(0) = k.tip.transpose();
    for (int c = 0; c < k.joints; ++c) out.row(c + 1) = k.joint_pos[c].transpose();
    out.row(2 * n_) = k.tail.transpose();
    return out;
  }

  /// Planar pose (x, y, yaw) of the middle: the axle centre of wheel g0 and the yaw of the middle's links.
  Vector3<Scalar> middle_pose(const Vector6<Scalar>& head, const JointVector<Scalar>& phi_bar) const {
    ChainKinematics<Scalar> k;
    forward(head, phi_bar, k);
    using std::atan2;
    return Vector3<Scalar>(k.mid_origin(0), k.mid_origin(1), atan2(k.R_mid(1, 0), k.R_mid(0, 0)));
  }

  /// How far (head, phi_bar) is from the floor: |z of wheel g0| + |roll| + |pitch| of the middle (0 on the floor).
  Scalar floor_violation(const Vector6<Scalar>& head, const JointVector<Scalar>& phi_bar) const {
    ChainKinematics<Scalar> k;
    forward(head, phi_bar, k);
    using std::abs;
    const Vector3<Scalar> rpy = rotation_to_rpy<Scalar>(k.R_mid);
    return abs(k.mid_origin(2)) + abs(rpy(0)) + abs(rpy(1));
  }

  /// The head pose that puts the middle flat on the floor with wheel g0 at (x, y, 0) and the middle's yaw
  /// `middle(2)`, for joints phi_bar. The head's roll and yaw are unwrapped toward `near` when given.
  Vector6<Scalar> place(const Vector3<Scalar>& middle, const JointVector<Scalar>& phi_bar,
                        const Vector6<Scalar>* near = nullptr) const {
    ChainKinematics<Scalar> k;
    forward(Vector6<Scalar>::Zero(), phi_bar, k);  // head at the origin: the middle relative to the head
    const Matrix3<Scalar> R_mid_world = rot_z<Scalar>(middle(2));
    const Matrix3<Scalar> R_head = R_mid_world * k.R_mid.transpose();
    const Vector3<Scalar> o(middle(0), middle(1), Scalar(0));
    Vector6<Scalar> head;
    head.template head<3>() = o - R_head * k.mid_origin;
    Vector3<Scalar> rpy = rotation_to_rpy<Scalar>(R_head);
    if (near) {
      rpy(0) = (*near)(3) + wrap_angle<Scalar>(rpy(0) - (*near)(3));
      rpy(2) = (*near)(5) + wrap_angle<Scalar>(rpy(2) - (*near)(5));
    }
    head.template tail<3>() = rpy;
    return head;
  }

  /// The nearest pose with the middle on the floor: keeps the middle's (x, y, yaw), removes its height, roll and
  /// pitch (the drift of integrating the velocity constraints). Angles stay continuous with `head`.
  Vector6<Scalar> project(const Vector6<Scalar>& head, const JointVector<Scalar>& phi_bar) const {
    const Vector3<Scalar> m = middle_pose(head, phi_bar);
    return place(m, phi_bar, &head);
  }

  /// Number of grounded wheels of a mode; every grounded wheel must lie in the middle g0..g1.
  /// \throws std::invalid_argument otherwise, or if no wheel is grounded.
  int count_grounded(const Grounded& grounded) const {
    for (int i = 0; i < kMaxWheels; ++i)
      if (grounded.test(i) && !in_middle(i))
        throw std::invalid_argument("grounded: wheel " + std::to_string(i) + " is not in the grounded middle " +
                                    std::to_string(g0_) + ".." + std::to_string(g1_));
    const int c = static_cast<int>(grounded.count());
    if (c == 0) throw std::invalid_argument("grounded: a mode must ground at least one wheel");
    return c;
  }

  /// The velocity Jacobian of a point P moved by the joints of chain index <= c_max:
  /// v_P = Jh p_bar_h_dot + Jphi phi_bar_dot, Jh = [I, -[P - tip]_x E(rpy_h)], Jphi(:, col(c)) = a_c x (P - o_c).
  void point_velocity_jacobian(const ChainKinematics<Scalar>& k, const Vector3<Scalar>& P, int c_max,
                               Eigen::Matrix<Scalar, 3, 6>& Jh, Matrix3J<Scalar>& Jphi) const {
    Jh.template leftCols<3>().setIdentity();
    Jh.template rightCols<3>() = -skew<Scalar>(P - k.tip) * rpy_rate_matrix<Scalar>(k.rpy_head);
    Jphi.setZero(3, n_j_);
    for (int c = 0; c <= c_max && c < k.joints; ++c)
      if (k.joint_col[c] >= 0) Jphi.col(k.joint_col[c]) = k.joint_axis[c].cross(P - k.joint_pos[c]);
  }

  /// The angular-velocity Jacobian of the link behind chain joint c_max: omega = Wh rpy_h_dot + Wphi phi_bar_dot.
  void angular_velocity_jacobian(const ChainKinematics<Scalar>& k, int c_max, Matrix3<Scalar>& Wh,
                                 Matrix3J<Scalar>& Wphi) const {
    Wh = rpy_rate_matrix<Scalar>(k.rpy_head);
    Wphi.setZero(3, n_j_);
    for (int c = 0; c <= c_max && c < k.joints; ++c)
      if (k.joint_col[c] >= 0) Wphi.col(k.joint_col[c]) = k.joint_axis[c];
  }

  /// A' and B' of eq. (22) for mode `grounded` (rows: grounded wheels head to tail, then z, omega_x, omega_y of
  /// the middle). \throws std::invalid_argument if a grounded wheel lies outside the middle.
  void head_constraints(const Vector6<Scalar>& head, const JointVector<Scalar>& phi_bar, const Grounded& grounded,
                        MatrixAprime<Scalar>& A, MatrixBprime<Scalar>& B) const {
    const int n_sigma = count_grounded(grounded);
    ChainKinematics<Scalar> k;
    forward(head, phi_bar, k);
    A.setZero(n_sigma + 3, 6);
    B.setZero(n_sigma + 3, n_j_);
    fill_head_rows(k, grounded, A, B, 0);
  }

  /// J1' (6 x 6) and J2' (6 x n_j) of eq. (23): p_bar_t_dot = J1' p_bar_h_dot + J2' phi_bar_dot.
  void tail_jacobians(const Vector6<Scalar>& head, const JointVector<Scalar>& phi_bar, Matrix6<Scalar>& J1,
                      Matrix6J<Scalar>& J2) const {
    ChainKinematics<Scalar> k;
    forward(head, phi_bar, k);
    fill_tail_jacobians(k, J1, J2);
  }

  /// A_bar ((n_sigma + 9) x 12) and B_bar ((n_sigma + 9) x n_j) of eq. (25):
  /// A_bar = [A'_sigma, 0; -J1', I6], B_bar = [B'_sigma; J2'].
  void two_point_matrices(const Vector6<Scalar>& head, const JointVector<Scalar>& phi_bar, const Grounded& grounded,
                          MatrixAbar<Scalar>& Abar, MatrixBbar<Scalar>& Bbar) const {
    const int n_sigma = count_grounded(grounded);
    ChainKinematics<Scalar> k;
    forward(head, phi_bar, k);
    const int rows = n_sigma + 9;
    Abar.setZero(rows, 12);
    Bbar.setZero(rows, n_j_);
    fill_head_rows(k, grounded, Abar, Bbar, 0);
    Matrix6<Scalar> J1;
    Matrix6J<Scalar> J2;
    fill_tail_jacobians(k, J1, J2);
    Abar.block(n_sigma + 3, 0, 6, 6) = -J1;
    Abar.block(n_sigma + 3, 6, 6, 6).setIdentity();
    Bbar.block(n_sigma + 3, 0, 6, n_j_) = J2;
  }

 private:
  void check_phi(const JointVector<Scalar>& phi_bar) const {
    if (phi_bar.size() != n_j_)
      throw std::invalid_argument("phi_bar has " + std::to_string(phi_bar.size()) + " entries, expected n_j = " +
                                  std::to_string(n_j_));
  }

  /// The n_sigma + 3 rows of eq. (22) into rows r0.. of A (first 6 columns) and B.
  template <typename MA, typename MB>
  void fill_head_rows(const ChainKinematics<Scalar>& k, const Grounded& grounded, MA& A, MB& B, int r0) const {
    Eigen::Matrix<Scalar, 3, 6> Jh;
    Matrix3J<Scalar> Jphi;
    int r = r0;
    for (int i = g0_; i <= g1_; ++i) {
      if (!grounded.test(i)) continue;
      // Joints ahead of wheel i: chain index <= 2i (pitch joint i sits on the wheel and does not move it).
      point_velocity_jacobian(k, k.wheel_pos[i], 2 * i, Jh, Jphi);
      const Vector3<Scalar>& nrm = k.wheel_axle[i];
      A.row(r).template head<6>() = -(nrm.transpose() * Jh);
      B.row(r).head(n_j_) = nrm.transpose() * Jphi;
      ++r;
    }
    // The floor: z of wheel g0 and the tilt rate of the middle (the link behind pitch joint g0).
    point_velocity_jacobian(k, k.mid_origin, 2 * g0_, Jh, Jphi);
    A.row(r).template head<6>() = -Jh.row(2);
    B.row(r).head(n_j_) = Jphi.row(2);
    ++r;
    Matrix3<Scalar> Wh;
    angular_velocity_jacobian(k, 2 * g0_ + 1, Wh, Jphi);
    for (int a = 0; a < 2; ++a, ++r) {
      A.row(r).template head<6>().setZero();
      A.row(r).template segment<3>(3) = -Wh.row(a);
      B.row(r).head(n_j_) = Jphi.row(a);
    }
  }

  void fill_tail_jacobians(const ChainKinematics<Scalar>& k, Matrix6<Scalar>& J1, Matrix6J<Scalar>& J2) const {
    Eigen::Matrix<Scalar, 3, 6> Jh;
    Matrix3J<Scalar> Jphi, Wphi;
    Matrix3<Scalar> Wh;
    const int last = k.joints - 1;
    point_velocity_jacobian(k, k.tail, last, Jh, Jphi);
    angular_velocity_jacobian(k, last, Wh, Wphi);
    const Matrix3<Scalar> Ei = rpy_rate_matrix_inverse<Scalar>(rotation_to_rpy<Scalar>(k.R_tail));
    J1.setZero();
    J1.template topRows<3>() = Jh;
    J1.template block<3, 3>(3, 3) = Ei * Wh;
    J2.resize(6, n_j_);
    J2.template topRows<3>() = Jphi;
    J2.template bottomRows<3>() = Ei * Wphi;
  }

  int n_;
  Scalar l_;
  int n_h_, n_t_, n_j_ = 0, g0_ = 0, g1_ = 0;
};

/// The model in double precision.
using SpatialModeld = SpatialModel<double>;

}  // namespace snakecpp::spatial
