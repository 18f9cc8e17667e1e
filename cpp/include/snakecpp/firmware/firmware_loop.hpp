#pragma once
/// \file firmware/firmware_loop.hpp
/// The fixed-rate loop of `snake-controller`: read the joints, take the head pose, run the controller, write the
/// yaw velocities and the lifting pitch angles, log — and stop safely on any trouble.
///
/// Tutorial
/// --------
///     FirmwareLoop fw(cfg, bus_cfg, mocap_cfg, joints, source, clock, out_dir);
///     LoopResult r = fw.run(&g_stop_signal);      // g_stop_signal: set to SIGINT / SIGTERM by a handler
///     return exit_code(r.cause);
///
/// Before the first cycle (unless [bus] homing = false): the homing move (firmware/homing.hpp) brings the joints
/// to [initial] phi and the first mode's lift pattern at [bus] homing_speed on the same clock and bus; the
/// experiment's clock (t = 0, cycle 0) starts only when every joint has arrived within [bus] homing_tolerance.
///
/// One cycle k (period dt = [control] dt, deadline k dt):
///   1. wait for the deadline (RealTimeClock: clock_nanosleep; VirtualClock: the emulator advances to k dt);
///   2. read every joint (one Fast Sync Read, falling back to Sync Read; the driver retries transient faults
///      [bus] retries times; every fault goes to faults.csv);
///   3. the head pose source observes the joints; a pose older than [mocap] stale_timeout stops the loop;
///   4. ControlLoop::step(head, phi) -> u and the mode; lift_pattern -> the pitch goals of the mode;
///   5. one Sync Write of the yaw goal velocities and the pitch goal positions (JointBus range-checks both);
///   6. one row of log.csv (the columns of `snakecpp simulate`): with [bus] log_thread (default) a copy into a
///      preallocated ring that a writer thread formats and flushes (firmware/log_ring.hpp); else formatted and
///      flushed here.
///
/// The loop ends at the last step, or on a signal, a bus fault that retries did not clear, a lost servo, a
/// hardware alert, [bus] max_missed consecutive missed deadlines, a stale pose, a yaw joint past [bus] yaw_limit,
/// a non-finite input, or a log write error. Whatever the cause, the safe stop follows (JointBus::safe_stop:
/// velocities 0, torque off), then the log is flushed and closed. LoopResult::cause gives the exit status.
///
/// The `slip` column: the kinematic experiment logs the slip of the interval after step k; here the interval
/// before it is the one measured (the joints' real motion up to the reading of step k), so `slip` is shifted by
/// one row against `snakecpp simulate`. Every other column has the same meaning.
///
/// No allocation per cycle: the controller, the groups, the log and the timing arrays are sized at start.
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "snakecpp/io/config/config.hpp"
#include "snakecpp/control/setup.hpp"
#include "snakecpp/firmware/bus_config.hpp"
#include "snakecpp/firmware/fault_log.hpp"
#include "snakecpp/firmware/homing.hpp"
#include "snakecpp/firmware/joint_bus.hpp"
#include "snakecpp/firmware/lift_pattern.hpp"
#include "snakecpp/firmware/log_ring.hpp"
#include "snakecpp/firmware/loop_clock.hpp"
#include "snakecpp/mocap/pose_source.hpp"
#include "snakecpp/firmware/stop_cause.hpp"
#include "snakecpp/io/log_writer.hpp"
#include "snakecpp/mocap/mocap_config.hpp"

namespace snakecpp::firmware {

/// Mean, 99th percentile and maximum of a series [s].
struct TimingSummary {
  double mean = 0;  ///< mean
  double p50 = 0;   ///< median
  double p99 = 0;   ///< 99th percentile
  double max = 0;   ///< maximum
  /// Summary of the first `count` values of `v` (sorts a copy; called once at the end).
  static TimingSummary of(const std::vector<double>& v, std::size_t count) {
    TimingSummary s;
    if (count == 0) return s;
    std::vector<double> c(v.begin(), v.begin() + static_cast<long>(count));
    std::sort(c.begin(), c.end());
    double sum = 0;
    for (double x : c) sum += x;
    s.mean = sum / static_cast<double>(count);
    s.p50 = c[count / 2];
    s.p99 = c[std::min(count - 1, static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(count))) - 1)];
    s.max = c.back();
    return s;
  }
};

/// What a run did.
struct LoopResult {
  StopCause cause = StopCause::kFinished;   ///< why it ended
  std::string message = "finished";         ///< a sentence naming the cause (servo, joint, time)
  int steps_planned = 0;                    ///< [control] duration / dt
  int steps_done = 0;                       ///< rows in log.csv
  bool realtime = false;                    ///< real-time clock (else virtual)
  double dt = 0;                            ///< period [s]
  int missed = 0;                           ///< cycles that ended after the next deadline
  int max_consecutive_missed = 0;           ///< longest run of missed cycles
  int faults = 0;                           ///< rows in faults.csv
  TimingSummary lateness;                   ///< wake-up lateness against the deadline (jitter) [s]
  TimingSummary cycle;                      ///< wake-up to command sent [s]
  TimingSummary pose;                       ///< the head pose source (the simulated one integrates RK4) [s]
  TimingSummary compute;                    ///< ControlLoop::step + lift pattern (mode selection included) [s]
  TimingSummary bus;                        ///< read + write on the bus [s]
  TimingSummary log;                        ///< the log step after the write (ring push, or format + flush) [s]
  double bytes_written_per_cycle = 0;       ///< to the servos
  double bytes_read_per_cycle = 0;          ///< from the servos
  dynamixel::BusStats bus_stats;            ///< driver counters
  bool fast_read = false;                   ///< Fast Sync Read still in use at the end
  std::size_t fallbacks = 0;                ///< fast reads that fell back to Sync Read
  SafeStopReport safe_stop;                 ///< what the safe stop achieved
  /// The homing move before the experiment ([bus] homing).
  struct Homing {
    bool enabled = false;     ///< [bus] homing
    bool done = false;        ///< arrived within tolerance
    int steps = 0;            ///< cycles it took
    double duration = 0;      ///< seconds it took (loop clock)
    double start_error = 0;   ///< largest |joint - target| before it [rad]
    double final_error = 0;   ///< largest |joint - target| at its end [rad]
    double timeout = 0;       ///< time limit in force [s]
  } homing;                   ///< the homing move
  double wall_time = 0;                     ///< seconds of the whole run
};

/// The loop.
class FirmwareLoop {
 public:
  /// A loop over `joints` (not started yet) with head poses from `source` on `clock`, writing `out_dir`/log.csv
  /// and `out_dir`/faults.csv. `progress`: print a progress line to stderr (a terminal).
  FirmwareLoop(const config::Config& cfg, const BusConfig& bus, const mocap::MocapConfig& mocap, JointBus& joints,
               mocap::HeadPoseSource& source, LoopClock& clock, const std::string& out_dir, bool progress = false)
      : cfg_(cfg), bus_cfg_(bus), mocap_(mocap), joints_(joints), source_(source), clock_(clock),
        out_dir_(out_dir), progress_(progress) {}

  /// Runs the start-up checks and the experiment, then the safe stop. `stop` (may be null) is polled every cycle
  /// and during the sleep: a signal handler stores the signal number there.
  LoopResult run(const volatile std::sig_atomic_t* stop = nullptr) {
    LoopResult res;
    const double wall0 = monotonic_now();
    const int n = cfg_.robot.n;
    res.steps_planned = cfg_.steps();
    res.dt = cfg_.control.dt;
    res.realtime = clock_.realtime();
    res.homing.enabled = bus_cfg_.homing;
    ControlLoop<PlanarModeld> loop(planar_loop_spec(cfg_));
    // The columns of `snakecpp simulate` (its kinematic engine adds the centre of mass of the links).
    // [bus] log_thread: rows go through a preallocated ring to a writer thread (firmware/log_ring.hpp), so the
    // loop neither formats nor calls write(); otherwise they are formatted and flushed here, after the command.
    std::unique_ptr<LogRing> ring;
    std::unique_ptr<LogWriter> inline_log;
    const LogLayout layout = log_layout(loop.model(), {"x_com", "y_com"});
    if (bus_cfg_.log_thread) ring = std::make_unique<LogRing>(out_dir_ + "/log.csv", layout);
    else inline_log = std::make_unique<LogWriter>(out_dir_ + "/log.csv", layout);
    std::vector<double> extra(2, 0.0);
    FaultLog faults(out_dir_ + "/faults.csv");
    const auto steps = static_cast<std::size_t>(res.steps_planned);
    std::vector<double> lateness(steps, 0.0), cycle(steps, 0.0), pose_t(steps, 0.0), compute(steps, 0.0),
        bus(steps, 0.0), log_t(steps, 0.0);
    VectorN<double> pitch_goal = VectorN<double>::Zero(n - 1);
    auto& port = joints_.bus().port();

    // ---- start-up: nothing moves before every check passed ----
    // The head pose first: no pose stream, nothing is written to the servos.
    if (!source_.wait_ready(mocap_.startup_timeout, stop)) {
      char buf[512];
      if (stop && *stop) {
        const bool term = *stop == SIGTERM;
        std::snprintf(buf, sizeof buf, "%s while waiting for the first head pose", term ? "SIGTERM" : "SIGINT");
        res.cause = term ? StopCause::kSigterm : StopCause::kSigint;
      } else {
        std::snprintf(buf, sizeof buf,
                      "start refused: the %s head pose source gave no valid pose within [mocap] startup_timeout = "
                      "%.3f s (%zu datagrams rejected%s%s)",
                      source_.name(), mocap_.startup_timeout, source_.rejected(), *source_.last_reject() ? "; " : "",
                      source_.last_reject());
        res.cause = StopCause::kPoseSource;
      }
      res.message = buf;
      faults.note(0, 0, "start", "pose_source", buf);
      res.faults = faults.rows();
      finish(res, wall0);
      return res;
    }
    try {
      joints_.start();
    } catch (const StartError& e) {
      res.cause = e.cause;
      res.message = e.what();
      faults.note(0, 0, "start", e.cause == StopCause::kWrongModel ? "wrong_model" : "refused", e.what());
      res.faults = faults.rows();
      // A servo of another model gets nothing written (its control table may differ): no safe stop needed,
      // nothing was switched on.
      if (e.cause != StopCause::kWrongModel) res.safe_stop = joints_.safe_stop();
      finish(res, wall0);
      return res;
    }
    const RobotState init = loop.initial_state();
    if (bus_cfg_.homing) {
      // ---- the homing move: to [initial] phi and the first mode's lift pattern, before the experiment's clock ----
      if (!home(init, stop, faults, res)) {
        res.faults = faults.rows();
        res.safe_stop = joints_.safe_stop();
        finish(res, wall0);
        return res;
      }
    } else {
      for (int i = 0; i < n; ++i) {
        const double d = joints_.phi()(i) - init.phi(i);
        if (std::abs(d) > bus_cfg_.start_tolerance) {
          res.cause = StopCause::kStartRefused;
          char buf[256];
          std::snprintf(buf, sizeof buf,
                        "start refused: %s is at %.3f rad, [initial] phi[%d] = %.3f rad: more than [bus] "
                        "start_tolerance = %.3f rad apart (put the robot in its initial shape, or set [bus] homing)",
                        joints_.map().describe(JointMap::yaw_index(i)).c_str(), joints_.phi()(i), i, init.phi(i),
                        bus_cfg_.start_tolerance);
          res.message = buf;
          faults.note(0, 0, "start", "refused", buf);
          res.faults = faults.rows();
          res.safe_stop = joints_.safe_stop();
          finish(res, wall0);
          return res;
        }
      }
    }
    const std::size_t bw0 = port.bytes_written(), br0 = port.bytes_read();
    clock_.start();
    source_.start(joints_.phi(), clock_.now());
    dynamixel::BusStats prev = joints_.bus().stats();
    std::size_t prev_fallbacks = joints_.read_group().fallbacks();
    int consecutive_missed = 0;
    std::size_t prev_rejected = 0;  // so that rejections before the first cycle get their row too
    double next_progress = 0;
    char msg[512];
    StepRecord row = loop.record();

    auto stop_reason = [&](StopCause c, const std::string& m) {
      res.cause = c;
      res.message = m;
    };
    // Log every transient fault the driver met during a successful call (retries, fallbacks).
    auto note_recovered = [&](double t, int k, const char* phase, const dynamixel::BusStatus& st) {
      const dynamixel::BusStats& now = joints_.bus().stats();
      const bool faulted = now.retries != prev.retries || now.timeouts != prev.timeouts || now.corrupt != prev.corrupt;
      const std::size_t fb = joints_.read_group().fallbacks();
      if (fb != prev_fallbacks) {
        dynamixel::BusStatus s = st;
        s.fault = now.timeouts != prev.timeouts ? dynamixel::Fault::kTimeout : dynamixel::Fault::kCorrupt;
        faults.write(t, k, phase, "fallback_to_sync_read", s);
      } else if (faulted || st.attempts > 1) {
        dynamixel::BusStatus s = st;
        s.fault = now.timeouts != prev.timeouts ? dynamixel::Fault::kTimeout : dynamixel::Fault::kCorrupt;
        faults.write(t, k, phase, "retried", s);
      }
      prev = now;
      prev_fallbacks = fb;
    };
    auto classify = [&](const dynamixel::BusStatus& st) {
      if (st.fault == dynamixel::Fault::kTimeout) return StopCause::kServoLost;
      return StopCause::kBusFault;
    };
    auto describe_id = [&](int id) {
      const int s = joints_.map().slot_of(id);
      return s >= 0 ? joints_.map().describe(s) : (id == dynamixel::kBroadcastId ? std::string("the bus") : "servo " + std::to_string(id));
    };

    int k = 0;
    for (; k < res.steps_planned; ++k) {
      if (stop && *stop) break;
      lateness[static_cast<std::size_t>(k)] = clock_.wait(k, stop);
      if (stop && *stop) break;
      const double t_wake = monotonic_now();
      const double t = clock_.now();
      // 2. read
      dynamixel::BusStatus st = joints_.read();
      if (!st.ok()) {
        faults.write(t, k, "read", "failed", st);
        std::snprintf(msg, sizeof msg, "step %d (t = %.3f s): reading the joints failed after %d attempts: %s: %s", k,
                      k * res.dt, st.attempts, describe_id(st.id).c_str(), st.message().c_str());
        stop_reason(classify(st), msg);
        break;
      }
      note_recovered(t, k, "read", st);
      const int alert = joints_.alert_slot();
      if (st.alert() || alert >= 0) {
        faults.write(t, k, "read", "alert", st);
        std::snprintf(msg, sizeof msg,
                      "step %d (t = %.3f s): %s reports a hardware error (alert bit; read Hardware Error Status, "
                      "address 70, and reboot it)",
                      k, k * res.dt, alert >= 0 ? joints_.map().describe(alert).c_str() : describe_id(st.id).c_str());
        stop_reason(StopCause::kHardwareError, msg);
        break;
      }
      const VectorN<double>& phi = joints_.phi();
      if (bus_cfg_.yaw_limit > 0) {
        int bad = -1;
        for (int i = 0; i < n; ++i)
          if (std::abs(phi(i)) > bus_cfg_.yaw_limit) bad = i;
        if (bad >= 0) {
          std::snprintf(msg, sizeof msg, "step %d (t = %.3f s): phi_%d = %.3f rad is beyond [bus] yaw_limit = %.3f", k,
                        k * res.dt, bad, phi(bad), bus_cfg_.yaw_limit);
          faults.note(t, k, "read", "joint_limit", msg);
          stop_reason(StopCause::kJointLimit, msg);
          break;
        }
      }
      const double t_read = monotonic_now();
      // 3. pose
      source_.observe_joints(phi, t);
      const mocap::PoseSample& pose = source_.latest();
      const double t_pose = monotonic_now();
      if (!pose.valid || t - pose.stamp > mocap_.stale_timeout) {
        std::snprintf(msg, sizeof msg,
                      "step %d (t = %.3f s): the head pose from the %s source is %.3f s old, more than [mocap] "
                      "stale_timeout = %.3f s",
                      k, k * res.dt, source_.name(), pose.valid ? t - pose.stamp : t, mocap_.stale_timeout);
        faults.note(t, k, "pose", "stale", msg);
        stop_reason(StopCause::kStalePose, msg);
        break;
      }
      const std::size_t rejected = source_.rejected();
      if (rejected != prev_rejected) {  // rare: a row per cycle that saw rejections, the count in the result
        prev_rejected = rejected;
        faults.note(t, k, "pose", "rejected", source_.last_reject());
        if (mocap_.max_rejected > 0 && rejected >= static_cast<std::size_t>(mocap_.max_rejected)) {
          std::snprintf(msg, sizeof msg,
                        "step %d (t = %.3f s): %zu head pose datagrams rejected, [mocap] max_rejected = %d (last: %s)",
                        k, k * res.dt, rejected, mocap_.max_rejected, source_.last_reject());
          faults.note(t, k, "pose", "max_rejected", msg);
          stop_reason(StopCause::kPoseSource, msg);
          break;
        }
      }
      // 4. control
      const StepRecord& rec = loop.step(pose.head, phi);
      if (!rec.u.allFinite()) {
        std::snprintf(msg, sizeof msg, "step %d (t = %.3f s): the controller produced a non-finite input (not sent)", k,
                      k * res.dt);
        faults.note(t, k, "control", "bad_command", msg);
        stop_reason(StopCause::kBadCommand, msg);
        break;
      }
      lift_pattern(n, rec.grounded, bus_cfg_.lift_angle, pitch_goal);
      const double t_ctl = monotonic_now();
      // 5. write
      st = joints_.write(rec.u, pitch_goal);
      if (!st.ok()) {
        faults.write(t, k, "write", "failed", st);
        std::snprintf(msg, sizeof msg, "step %d (t = %.3f s): the command write failed: %s", k, k * res.dt,
                      st.message().c_str());
        stop_reason(StopCause::kBusFault, msg);
        break;
      }
      source_.commanded(rec.grounded);
      const double t_sent = monotonic_now();
      // 6. log
      try {
        row = rec;  // fixed-capacity copy, no allocation
        row.slip = source_.slip();
        const Vector2<double> com = loop.model().centre_of_mass(pose.head, phi);
        extra[0] = com(0);
        extra[1] = com(1);
        if (ring) {
          if (!ring->push(row, {extra[0], extra[1]})) {
            stop_reason(StopCause::kLogError, "log.csv: " + ring->error());
            break;
          }
        } else {
          inline_log->write(row, extra);
        }
      } catch (const std::exception& e) {
        stop_reason(StopCause::kLogError, std::string("log.csv: ") + e.what());
        break;
      }
      const double t_logged = monotonic_now();
      res.steps_done = k + 1;
      const auto kk = static_cast<std::size_t>(k);
      cycle[kk] = t_sent - t_wake;
      pose_t[kk] = t_pose - t_read;
      compute[kk] = t_ctl - t_pose;
      bus[kk] = (t_read - t_wake) + (t_sent - t_ctl);
      log_t[kk] = t_logged - t_sent;
      if (clock_.realtime()) {
        if (clock_.now() > clock_.deadline(k + 1)) {
          ++res.missed;
          ++consecutive_missed;
          res.max_consecutive_missed = std::max(res.max_consecutive_missed, consecutive_missed);
          if (consecutive_missed >= bus_cfg_.max_missed) {
            std::snprintf(msg, sizeof msg,
                          "step %d (t = %.3f s): %d consecutive cycles missed their %.1f ms deadline ([bus] "
                          "max_missed = %d)",
                          k, k * res.dt, consecutive_missed, 1e3 * res.dt, bus_cfg_.max_missed);
            faults.note(t, k, "timing", "missed_deadlines", msg);
            stop_reason(StopCause::kMissedDeadlines, msg);
            break;
          }
        } else {
          consecutive_missed = 0;
        }
      }
      if (progress_ && t_sent >= next_progress) {
        next_progress = t_sent + 0.25;
        const double e = std::hypot(rec.error(0), rec.error(1)), ek = std::hypot(rec.error(3), rec.error(4));
        std::fprintf(stderr, "\rsnake-controller: step %d/%d  t = %7.2f s  |e_h| = %6.1f mm  |e_k| = %6.1f mm  missed %d  faults %d ",
                     k + 1, res.steps_planned, rec.t, 1e3 * e, 1e3 * ek, res.missed, faults.rows());
      }
    }
    if (stop && *stop && res.cause == StopCause::kFinished) {
      const bool term = *stop == SIGTERM;
      std::snprintf(msg, sizeof msg, "%s at step %d (t = %.3f s)", term ? "SIGTERM" : "SIGINT", res.steps_done,
                    res.steps_done * res.dt);
      faults.note(clock_.now(), res.steps_done, "stop", term ? "sigterm" : "sigint", msg);
      stop_reason(term ? StopCause::kSigterm : StopCause::kSigint, msg);
    }
    if (progress_) std::fputc('\n', stderr);
    // Bytes of the cycles only (the safe stop's packets are not a cycle's).
    const std::size_t bw1 = port.bytes_written(), br1 = port.bytes_read();
    // ---- the safe stop, whatever the cause ----
    res.safe_stop = joints_.safe_stop();
    if (ring) {
      ring->close();  // drains every row pushed
      if (res.cause == StopCause::kFinished && !ring->error().empty()) {
        res.cause = StopCause::kLogError;
        res.message = "log.csv: " + ring->error();
      }
    } else {
      try {
        inline_log->close();
      } catch (const std::exception& e) {
        if (res.cause == StopCause::kFinished) {
          res.cause = StopCause::kLogError;
          res.message = std::string("log.csv: ") + e.what();
        }
      }
    }
    const std::size_t done = static_cast<std::size_t>(res.steps_done);
    res.lateness = TimingSummary::of(lateness, done);
    res.cycle = TimingSummary::of(cycle, done);
    res.pose = TimingSummary::of(pose_t, done);
    res.compute = TimingSummary::of(compute, done);
    res.bus = TimingSummary::of(bus, done);
    res.log = TimingSummary::of(log_t, done);
    if (done) {
      res.bytes_written_per_cycle = static_cast<double>(bw1 - bw0) / static_cast<double>(done);
      res.bytes_read_per_cycle = static_cast<double>(br1 - br0) / static_cast<double>(done);
    }
    res.faults = faults.rows();
    finish(res, wall0);
    return res;
  }

 private:
  /// The homing move (firmware/homing.hpp) on the loop's clock and bus. Returns false with res.cause / message
  /// set when it failed (bus trouble, a hardware alert, a signal, or the time limit); the caller runs the safe stop.
  bool home(const RobotState& init, const volatile std::sig_atomic_t* stop, FaultLog& faults, LoopResult& res) {
    const int n = cfg_.robot.n;
    // The first mode is the one the experiment's first step selects from the start shape.
    ControlLoop<PlanarModeld> probe(planar_loop_spec(cfg_));
    VectorN<double> pitch_target = VectorN<double>::Zero(n - 1);
    lift_pattern(n, probe.step(init.head, init.phi).grounded, bus_cfg_.lift_angle, pitch_target);
    HomingMove move(init.phi, pitch_target, bus_cfg_, res.dt);
    move.begin(joints_.phi(), joints_.pitch());
    VectorN<double> u = VectorN<double>::Zero(n), pitch_goal = pitch_target;
    res.homing.done = false;
    res.homing.start_error = move.start_error();
    res.homing.timeout = move.timeout();
    char msg[512];
    auto fail = [&](StopCause c, const char* outcome) {
      res.cause = c;
      res.message = msg;
      faults.note(clock_.now(), move.steps(), "homing", outcome, msg);
      res.homing.steps = move.steps();
      res.homing.duration = clock_.now();
      res.homing.final_error = move.last_error();
      return false;
    };
    clock_.start();
    for (int h = 0;; ++h) {
      if (!(stop && *stop)) clock_.wait(h, stop);
      if (stop && *stop) {
        const bool term = *stop == SIGTERM;
        std::snprintf(msg, sizeof msg, "%s during the homing move (%.3f s)", term ? "SIGTERM" : "SIGINT", clock_.now());
        return fail(term ? StopCause::kSigterm : StopCause::kSigint, term ? "sigterm" : "sigint");
      }
      dynamixel::BusStatus st = joints_.read();
      if (!st.ok()) {
        faults.write(clock_.now(), h, "homing", "failed", st);
        std::snprintf(msg, sizeof msg, "homing (t = %.3f s): reading the joints failed after %d attempts: %s", clock_.now(),
                      st.attempts, st.message().c_str());
        return fail(st.fault == dynamixel::Fault::kTimeout ? StopCause::kServoLost : StopCause::kBusFault, "failed");
      }
      const int alert = joints_.alert_slot();
      if (st.alert() || alert >= 0) {
        std::snprintf(msg, sizeof msg, "homing (t = %.3f s): %s reports a hardware error (alert bit)", clock_.now(),
                      alert >= 0 ? joints_.map().describe(alert).c_str() : "a servo");
        return fail(StopCause::kHardwareError, "alert");
      }
      const HomingMove::Phase phase = move.step(joints_.phi(), joints_.pitch(), u, pitch_goal);
      if (phase == HomingMove::kTimedOut) {
        const int w = move.worst_slot();
        const double target = JointMap::is_yaw(w) ? init.phi(w / 2) : pitch_target(w / 2);
        const double at = JointMap::is_yaw(w) ? joints_.phi()(w / 2) : joints_.pitch()(w / 2);
        std::snprintf(msg, sizeof msg,
                      "homing failed: after %.2f s ([bus] homing_timeout%s = %.2f s) %s is at %.4f rad, %.4f rad "
                      "from its target %.4f rad, more than [bus] homing_tolerance = %.4f rad",
                      move.elapsed(), bus_cfg_.homing_timeout > 0 ? "" : ", automatic", move.timeout(),
                      joints_.map().describe(w).c_str(), at, std::abs(at - target), target, move.tolerance());
        return fail(StopCause::kHomingFailed, "homing_failed");
      }
      st = joints_.write(u, pitch_goal);
      if (!st.ok()) {
        faults.write(clock_.now(), h, "homing", "failed", st);
        std::snprintf(msg, sizeof msg, "homing (t = %.3f s): the command write failed: %s", clock_.now(), st.message().c_str());
        return fail(StopCause::kBusFault, "failed");
      }
      if (phase == HomingMove::kArrived) break;
    }
    res.homing.done = true;
    res.homing.steps = move.steps();
    res.homing.duration = clock_.now();
    res.homing.final_error = move.last_error();
    return true;
  }

  void finish(LoopResult& res, double wall0) {
    res.bus_stats = joints_.bus().stats();
    res.fast_read = joints_.read_group().uses_fast();
    res.fallbacks = joints_.read_group().fallbacks();
    res.wall_time = monotonic_now() - wall0;
  }

  const config::Config& cfg_;        ///< the experiment
  BusConfig bus_cfg_;                ///< [bus]
  mocap::MocapConfig mocap_;         ///< [mocap]
  JointBus& joints_;                 ///< the servos
  mocap::HeadPoseSource& source_;           ///< the head pose
  LoopClock& clock_;                 ///< the rate
  std::string out_dir_;              ///< where log.csv and faults.csv go
  bool progress_;                    ///< progress line on stderr
};

}  // namespace snakecpp::firmware
