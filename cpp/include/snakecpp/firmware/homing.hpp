#pragma once
/// \file firmware/homing.hpp
/// The homing move of `snake-controller`: before the experiment's clock starts, bring the joints from wherever
/// they are to the start shape — the yaw joints to [initial] phi, the pitch joints to the lift pattern of the
/// first mode — at a bounded joint speed, and check that they arrived.
///
/// Tutorial
/// --------
///     HomingMove home(phi_target, pitch_target, bus_cfg, dt);    // [bus] homing_speed / _tolerance / _timeout
///     home.begin(joints.phi(), joints.pitch());
///     for (int k = 0; ; ++k) {
///       clock.wait(k);  joints.read();
///       const HomingMove::Phase p = home.step(joints.phi(), joints.pitch(), u, pitch_goal);
///       joints.write(u, pitch_goal);
///       if (p == HomingMove::kArrived) break;               // then start the experiment's clock
///       if (p == HomingMove::kTimedOut) ...                // exit 13, home.describe_worst() names the joint
///     }
///
/// Yaw joints run in velocity mode: each cycle u_i = clamp(gain (phi_target_i - phi_i), +-homing_speed), a
/// proportional approach with the time constant 1 / gain, so no joint ever moves faster than homing_speed and
/// the approach ends without overshoot. Pitch joints run in position mode: their goal is ramped from where
/// they were toward the target by at most homing_speed dt per cycle (the servo's Profile Velocity, [bus]
/// pitch_speed, bounds it too). The move has arrived when every joint is within homing_tolerance of its target
/// for `kSettleCycles` consecutive readings, the last of them taken after u = 0 was sent (the joints have stopped
/// there, not passed through). It has timed out after homing_timeout (0: automatic, 2 x the largest distance /
/// homing_speed + 2 s).
///
/// \warning The robot moves on its wheels while it homes (the body slides or rolls; nothing tracks it). Home it
/// somewhere with room, or put it in the shape by hand and set `[bus] homing = false` (then the start-up check
/// is `[bus] start_tolerance`). Velocity quantisation: goal velocities are whole steps of 0.024 rad/s, so the
/// gain must make gain x homing_tolerance well above half a step (the default: 2 x 0.02 = 0.04 rad/s).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "snakecpp/firmware/bus_config.hpp"
#include "snakecpp/math/types.hpp"

namespace snakecpp::firmware {

/// The homing move's per-cycle logic (no bus, no clock: FirmwareLoop runs it).
class HomingMove {
 public:
  /// Where the move stands after a step.
  enum Phase {
    kMoving,    ///< not there yet
    kSettling,  ///< every joint within tolerance, u = 0 sent; waiting for kSettleCycles readings
    kArrived,   ///< done: start the experiment
    kTimedOut,  ///< homing_timeout passed before arrival
  };
  /// Consecutive in-tolerance readings (after u = 0) that count as arrived.
  static constexpr int kSettleCycles = 3;
  /// Proportional gain of the yaw approach [1/s] (time constant 0.5 s).
  static constexpr double kGain = 2.0;

  /// A move to yaw angles `phi_target` (n) and pitch angles `pitch_target` (n-1) with the [bus] homing settings,
  /// stepped every `dt` seconds.
  HomingMove(const VectorN<double>& phi_target, const VectorN<double>& pitch_target, const BusConfig& bus, double dt)
      : phi_target_(phi_target), pitch_target_(pitch_target), speed_(bus.homing_speed),
        tolerance_(bus.homing_tolerance), timeout_cfg_(bus.homing_timeout), dt_(dt) {
    pitch_goal_ = VectorN<double>::Zero(pitch_target.size());
  }

  /// Starts from the measured angles; sets the timeout (automatic when [bus] homing_timeout = 0).
  void begin(const VectorN<double>& phi, const VectorN<double>& pitch) {
    pitch_goal_ = pitch;
    start_error_ = error(phi, pitch);
    timeout_ = timeout_cfg_ > 0 ? timeout_cfg_ : 2.0 * start_error_ / speed_ + 2.0;
    steps_ = 0;
    settled_ = 0;
    stopped_ = false;
  }

  /// One cycle: from the angles just read, the yaw velocities `u` (n) and pitch goals `pitch_goal` (n-1) to send.
  Phase step(const VectorN<double>& phi, const VectorN<double>& pitch, VectorN<double>& u, VectorN<double>& pitch_goal) {
    ++steps_;
    const double err = error(phi, pitch);
    last_error_ = err;
    if (err <= tolerance_ && stopped_) {
      ++settled_;
    } else {
      settled_ = 0;
    }
    const bool within = err <= tolerance_;
    for (Eigen::Index i = 0; i < phi.size(); ++i)
      u(i) = within ? 0.0 : std::clamp(kGain * (phi_target_(i) - phi(i)), -speed_, speed_);
    const double dq = speed_ * dt_;
    for (Eigen::Index i = 0; i < pitch_goal_.size(); ++i)
      pitch_goal_(i) += std::clamp(pitch_target_(i) - pitch_goal_(i), -dq, dq);
    pitch_goal = pitch_goal_;
    stopped_ = within;
    if (settled_ >= kSettleCycles) return kArrived;
    if (elapsed() > timeout_) return kTimedOut;
    return within ? kSettling : kMoving;
  }

  /// Largest |angle - target| over every joint [rad].
  double error(const VectorN<double>& phi, const VectorN<double>& pitch) {
    double e = 0;
    worst_ = -1;
    for (Eigen::Index i = 0; i < phi.size(); ++i) {
      const double d = std::abs(phi(i) - phi_target_(i));
      if (d > e) e = d, worst_ = static_cast<int>(2 * i);
    }
    for (Eigen::Index i = 0; i < pitch.size(); ++i) {
      const double d = std::abs(pitch(i) - pitch_target_(i));
      if (d > e) e = d, worst_ = static_cast<int>(2 * i + 1);
    }
    return e;
  }

  /// Cycles stepped since begin().
  int steps() const { return steps_; }
  /// Time since begin() [s].
  double elapsed() const { return steps_ * dt_; }
  /// The time limit in force [s].
  double timeout() const { return timeout_; }
  /// The yaw targets [rad].
  const VectorN<double>& phi_target() const { return phi_target_; }
  /// The pitch targets [rad].
  const VectorN<double>& pitch_target() const { return pitch_target_; }
  /// Largest joint error at begin() [rad].
  double start_error() const { return start_error_; }
  /// Largest joint error at the last step [rad].
  double last_error() const { return last_error_; }
  /// Slot (0-based joint index, paper joint = slot + 1) of the joint farthest from its target at the last
  /// error(), or -1 when every joint is exactly there.
  int worst_slot() const { return worst_; }
  /// The tolerance [rad].
  double tolerance() const { return tolerance_; }

 private:
  VectorN<double> phi_target_;    ///< [initial] phi
  VectorN<double> pitch_target_;  ///< the first mode's lift pattern
  VectorN<double> pitch_goal_;    ///< ramped pitch goals
  double speed_;                  ///< [bus] homing_speed [rad/s]
  double tolerance_;              ///< [bus] homing_tolerance [rad]
  double timeout_cfg_;            ///< [bus] homing_timeout [s] (0: automatic)
  double dt_;                     ///< cycle period [s]
  double timeout_ = 0;            ///< limit in force [s]
  double start_error_ = 0;        ///< error at begin [rad]
  double last_error_ = 0;         ///< error at the last step [rad]
  int steps_ = 0;                 ///< cycles
  int settled_ = 0;               ///< consecutive in-tolerance readings after u = 0
  int worst_ = -1;                ///< farthest joint's slot
  bool stopped_ = false;          ///< u = 0 was sent in the last step
};

}  // namespace snakecpp::firmware
