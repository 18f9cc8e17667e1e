#pragma once
/// \file mocap/simulated_pose.hpp
/// The embedded default head pose source: the kinematic simulator driven by the joint motion the servos
/// actually made, so servo lag, velocity limits and encoder quantisation show up in the pose as on a robot.
///
/// Tutorial
/// --------
///     SimulatedPoseSource src(cfg, cfg.mocap);
///     src.start(phi0, 0.0);                  // the head starts at [initial] head
///     for (;;) {
///       read phi;  src.observe_joints(phi, now);      // integrates from the previous reading to this one
///       rec = loop.step(src.latest().head, phi);
///       src.commanded(rec.grounded);                  // the mode in force until the next reading
///     }
///
/// Between two readings phi_{k-1} and phi_k the joints are taken to move at the secant velocity
/// (phi_k - phi_{k-1}) / dt under the mode commanded at k-1, and the head follows from the grounded wheels'
/// no-side-slip constraints (KinematicSimulator, RK4). The result depends only on the joint path, not on dt
/// (kinematics), so a late cycle does not distort it.
///
/// [mocap] noise_position / noise_yaw add seeded Gaussian noise to the reported pose (not to the simulated
/// robot); freeze_at stops updating the pose from that time on, so the loop's stale-pose stop can be tested.
#include <random>

#include "snakecpp/io/config/config.hpp"
#include "snakecpp/mocap/mocap_config.hpp"
#include "snakecpp/mocap/pose_source.hpp"
#include "snakecpp/planar/simulator.hpp"
#include "snakecpp/planar/model.hpp"

namespace snakecpp::mocap {

/// The kinematic simulator as a head pose source.
class SimulatedPoseSource final : public HeadPoseSource {
 public:
  /// A source for the robot of `cfg` with the [mocap] settings `mocap`.
  SimulatedPoseSource(const config::Config& cfg, const MocapConfig& mocap)
      : model_(cfg.robot.n, cfg.robot.link_length),
        sim_(model_, cfg.sim.substeps),
        dt_(cfg.control.dt),
        mocap_(mocap),
        noise_position_(mocap.position_noise("snake-controller")),
        noise_yaw_(mocap.angle_noise("snake-controller")),
        rng_(static_cast<std::uint64_t>(mocap.seed)) {
    state_.head = Eigen::Map<const Vector3<double>>(cfg.initial.head.data());
    state_.phi = VectorN<double>::Zero(cfg.robot.n);
    u_ = VectorN<double>::Zero(cfg.robot.n);
    grounded_.set();
  }

  void start(const VectorN<double>& phi, double now) override {
    state_.phi = phi;
    publish(now);
  }

  void observe_joints(const VectorN<double>& phi, double now) override {
    if (frozen(now)) return;
    u_ = (phi - state_.phi) / dt_;
    slip_ = sim_.step(state_, u_, grounded_, dt_);
    state_.phi = phi;  // exact already (phi is linear under a held u); removes rounding
    publish(now);
  }

  void commanded(const Grounded& grounded) override { grounded_ = grounded; }
  const PoseSample& latest() const override { return sample_; }
  double slip() const override { return slip_; }
  const char* name() const override { return "simulated"; }

  /// The simulated robot (the true pose, without noise).
  const RobotState& state() const { return state_; }

 private:
  bool frozen(double now) const { return mocap_.freeze_at >= 0 && now >= mocap_.freeze_at && sample_.valid; }
  void publish(double now) {
    sample_.head = state_.head;
    if (noise_position_ > 0) {
      sample_.head(0) += noise_position_ * normal_(rng_);
      sample_.head(1) += noise_position_ * normal_(rng_);
    }
    if (noise_yaw_ > 0) sample_.head(2) += noise_yaw_ * normal_(rng_);
    sample_.stamp = now;
    sample_.valid = true;
  }

  PlanarModeld model_;                      ///< the robot
  KinematicSimulator sim_;                  ///< the integrator
  double dt_;                               ///< control period
  MocapConfig mocap_;                       ///< freeze settings
  double noise_position_;                   ///< [mocap] noise_position (0 unless set)
  double noise_yaw_;                        ///< [mocap] noise_yaw (0 unless set)
  RobotState state_;                        ///< the simulated robot
  VectorN<double> u_;                       ///< secant joint velocity of the last interval
  Grounded grounded_;                       ///< mode in force
  double slip_ = 0;                         ///< slip of the last interval
  PoseSample sample_;                       ///< what latest() returns
  std::mt19937_64 rng_;                     ///< noise
  std::normal_distribution<double> normal_; ///< N(0, 1)
};

}  // namespace snakecpp::mocap
