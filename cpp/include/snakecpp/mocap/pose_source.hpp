#pragma once
/// \file mocap/pose_source.hpp
/// Where the loop gets the head pose p_h = (x_h, y_h, theta_h) each cycle: the interface every source implements.
///
/// Tutorial
/// --------
///     SimulatedPoseSource src(cfg, mocap_cfg);      // mocap/simulated_pose.hpp, the embedded default
///     src.start(initial_phi, now);
///     // each cycle, after the joints were read:
///     src.observe_joints(phi_measured, now);
///     const PoseSample& p = src.latest();          // p.head, p.stamp
///     if (now - p.stamp > timeout) ...             // stale: the loop stops (exit 8)
///
/// Sources: `SimulatedPoseSource` (mocap/simulated_pose.hpp, [mocap] source = "simulated", the embedded
/// default) and `UdpPoseSource` (mocap/udp_pose.hpp, source = "udp"): a motion-capture client as in the
/// paper's Section V ("the latest captured values are used in the controller"): a receive thread keeps the
/// newest head pose of a datagram stream; `observe_joints` takes it; `latest` returns it.
///
/// \warning `latest()` must not block or allocate: the loop calls it once per cycle inside its deadline.
#include <csignal>
#include <cstddef>
#include <limits>

#include "snakecpp/math/types.hpp"

namespace snakecpp::mocap {

/// One head pose measurement.
struct PoseSample {
  Vector3<double> head = Vector3<double>::Zero();  ///< p_h = (x_h, y_h, theta_h) [m, m, rad]
  double stamp = -1;                               ///< the loop clock's time of the measurement [s]; < 0: none yet
  bool valid = false;                              ///< false until the first measurement
};

/// The interface of a head pose source.
class HeadPoseSource {
 public:
  virtual ~HeadPoseSource() = default;
  /// Called before anything moves: waits up to `timeout_s` for the first measurement (returns early, false, when
  /// `*stop` is set). False: no pose, the loop refuses to start (exit 14). A simulated source is always ready.
  virtual bool wait_ready(double /*timeout_s*/, const volatile std::sig_atomic_t* /*stop*/) { return true; }
  /// Called once before the first cycle with the measured yaw angles and the loop time.
  virtual void start(const VectorN<double>& phi, double now) = 0;
  /// Called when the loop clock resumes at `now` after a pause (the recovery of a rebooted servo): a mocap client
  /// ties its arrival times to the loop clock again; a simulated source, which lives on the loop clock, ignores it.
  virtual void resume(double /*now*/) {}
  /// Called every cycle with the yaw angles just read and the loop time; a simulated source moves its robot
  /// here, a mocap client ignores it.
  virtual void observe_joints(const VectorN<double>& phi, double now) = 0;
  /// Called every cycle after the command is sent: the grounded wheels in force until the next cycle.
  virtual void commanded(const Grounded& grounded) = 0;
  /// The newest measurement (no blocking).
  virtual const PoseSample& latest() const = 0;
  /// Largest grounded-wheel side slip over the last interval [m/s] (0 if the source cannot tell).
  virtual double slip() const = 0;
  /// A short name for logs ("simulated").
  virtual const char* name() const = 0;
  /// Measurements rejected so far (malformed, out of order); 0 for a source that cannot reject.
  virtual std::size_t rejected() const { return 0; }
  /// A sentence on the last rejection ("" if none); valid until the next observe_joints.
  virtual const char* last_reject() const { return ""; }
  /// Whether `latency()` is measured (the log then has a pose_latency column).
  virtual bool measures_latency() const { return false; }
  /// The measured age of the newest pose when it left the mocap system [s] (NatNet: camera mid-exposure to
  /// transmit); NaN when unknown.
  virtual double latency() const { return std::numeric_limits<double>::quiet_NaN(); }
};

}  // namespace snakecpp::mocap
