#pragma once
/// \file firmware/stop_cause.hpp
/// Why `snake-controller` stopped, and its exit status for each cause (documented in docs/firmware.md).
///
///     StopCause c = StopCause::kServoLost;
///     return exit_code(c);          // 5
///     stop_cause_name(c);           // "servo_lost"
///
/// Every cause except kFinished and kUsage/kStartRefused/kWrongModel (nothing was moving yet) ends with the safe stop:
/// goal velocities 0, torque off, log flushed.
namespace snakecpp::firmware {

/// Why the loop ended.
enum class StopCause : int {
  kFinished = 0,         ///< the experiment ran to its last step
  kInternal = 1,         ///< an unexpected exception (a bug); the safe stop still ran
  kUsage = 2,            ///< bad command-line arguments or config (nothing was sent to the servos)
  kStartRefused = 3,     ///< start-up check failed: missing servo, wrong model, setup write refused, bad shape
  kBusFault = 4,         ///< a bus error that retries did not clear (corrupt replies, a servo error answer)
  kServoLost = 5,        ///< a servo stopped answering (timeouts after every retry)
  kHardwareError = 6,    ///< a servo raised a hardware error (alert bit: overload, overheating, ...)
  kMissedDeadlines = 7,  ///< [bus] max_missed consecutive cycles overran their period
  kStalePose = 8,        ///< the head pose was older than [mocap] stale_timeout
  kJointLimit = 9,       ///< a measured |phi_i| exceeded [bus] yaw_limit
  kBadCommand = 10,      ///< the controller produced a non-finite input (never sent)
  kLogError = 11,        ///< log.csv could not be written
  kWrongModel = 12,      ///< a servo reported another model number than 1040 (XH430-V350-R); torque never enabled
  kHomingFailed = 13,    ///< the homing move did not bring the joints to the start shape within its tolerance and time
  kPoseSource = 14,      ///< the head pose source could not start (socket) or gave no pose before its start timeout
  kWatchdogExpired = 15, ///< a servo's Bus Watchdog expired mid-run: it stopped and ignores its goals
  kSigint = 130,         ///< SIGINT (128 + 2, the shell's convention)
  kSigterm = 143,        ///< SIGTERM (128 + 15)
};

/// The process exit status of a cause.
constexpr int exit_code(StopCause c) { return static_cast<int>(c); }

/// A short machine-readable name ("servo_lost").
constexpr const char* stop_cause_name(StopCause c) {
  switch (c) {
    case StopCause::kFinished: return "finished";
    case StopCause::kInternal: return "internal_error";
    case StopCause::kUsage: return "usage";
    case StopCause::kStartRefused: return "start_refused";
    case StopCause::kBusFault: return "bus_fault";
    case StopCause::kServoLost: return "servo_lost";
    case StopCause::kHardwareError: return "hardware_error";
    case StopCause::kMissedDeadlines: return "missed_deadlines";
    case StopCause::kStalePose: return "stale_pose";
    case StopCause::kJointLimit: return "joint_limit";
    case StopCause::kBadCommand: return "bad_command";
    case StopCause::kLogError: return "log_error";
    case StopCause::kWrongModel: return "wrong_model";
    case StopCause::kHomingFailed: return "homing_failed";
    case StopCause::kPoseSource: return "pose_source";
    case StopCause::kWatchdogExpired: return "watchdog_expired";
    case StopCause::kSigint: return "sigint";
    case StopCause::kSigterm: return "sigterm";
  }
  return "?";
}

}  // namespace snakecpp::firmware
