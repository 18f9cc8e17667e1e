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
/// to [initial] phi and the first mode's lift shape at [bus] homing_speed on the same clock and bus; the
/// experiment's clock (t = 0, cycle 0) starts only when every joint has arrived within [bus] homing_tolerance.
///
/// One cycle k (period dt = [control] dt, deadline k dt):
///   1. wait for the deadline (RealTimeClock: clock_nanosleep; VirtualClock: the emulator advances to k dt);
///   2. read every joint (one Fast Sync Read, falling back to Sync Read; the driver retries transient faults
///      [bus] retries times; every fault goes to faults.csv);
///   3. the head pose source observes the joints; a pose older than [mocap] stale_timeout stops the loop;
///   4. ControlLoop::step(head, phi) -> u and the mode (under [control] selection = "thread", snake-controller's
///      default, the selection runs in a thread of its own and this step only applies its results: the cycle never
///      waits for one in real time; control/loop.hpp); the pitch goals that lift the mode's wheels at the measured
///      yaw angles ([bus] lift_shape: "solved", planar/lift_shape.hpp; or "pattern", firmware/lift_pattern.hpp);
///      at a mode switch, for [modes] set_down seconds of the steps' times k dt, the wheels grounded in the old or
///      the new mode stay down and only the wheels that both lift are lifted; the new mode's own lift follows
///      (control/set_down.hpp; 0, the default: at once);
///   5. one Sync Write of the yaw goal velocities and the pitch goal positions (JointBus range-checks both);
///   6. one row of log.csv (the columns of `snakecpp simulate`): with [bus] log_thread (default) a copy into a
///      preallocated ring that a writer thread formats and flushes (firmware/log_ring.hpp); else formatted and
///      flushed here.
///
/// The loop ends at the last step, or on a signal, a bus fault that retries did not clear, a lost servo, a
/// hardware error (named by its Hardware Error Status bits), a Bus Watchdog that expired (exit 15), [bus] max_missed consecutive missed deadlines, a stale pose, a yaw joint past [bus] yaw_limit,
/// a non-finite input, or a log write error. Whatever the cause, the safe stop follows (JointBus::safe_stop:
/// velocities 0, torque off), then the log is flushed and closed. LoopResult::cause gives the exit status.
///
/// The `slip` column: the kinematic experiment logs the slip of the interval after step k; here the interval
/// before it is the one measured (the joints' real motion up to the reading of step k), so `slip` is shifted by
/// one row against `snakecpp simulate`. Every other column has the same meaning.
///
/// No allocation per cycle: the controller, the groups, the log and the timing arrays are sized at start.
///
/// Inside, run() is its parts in order: start_up (the pose source, JointBus::start), reach_start_shape (home(), or
/// the start_tolerance check), begin_experiment (t = 0), cycle(k) for each step, end_experiment. Whichever part
/// ends the run, shut_down follows it: one way out, so that no refusal or fault can skip the safe stop or leave the
/// log open. A part that ends the run sets LoopResult::cause; the state the parts share is sized before anything is
/// written to the servos, so that the cycle never allocates.
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "snakecpp/io/config/config.hpp"
#include "snakecpp/control/set_down.hpp"
#include "snakecpp/control/setup.hpp"
#include "snakecpp/firmware/bus_config.hpp"
#include "snakecpp/firmware/fault_log.hpp"
#include "snakecpp/firmware/homing.hpp"
#include "snakecpp/firmware/joint_bus.hpp"
#include "snakecpp/firmware/lift_pattern.hpp"
#include "snakecpp/planar/lift_shape.hpp"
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
  double p999 = 0;  ///< 99.9th percentile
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
    // The nearest-rank percentile: the smallest value with at least that fraction of the series at or below it.
    auto rank = [&](double q) {
      return c[std::min(count - 1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(count))) - 1)];
    };
    s.p99 = rank(0.99);
    s.p999 = rank(0.999);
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
  int reboots = 0;                          ///< servos rebooted mid-run ([bus] reboot_on_error), each a row in faults.csv
  double recovery_time = 0;                 ///< wall time the recoveries took, the experiment's clock held [s]
  /// Where the mode selection ran ([control] selection) and how it kept its time.
  struct Selection {
    bool in_thread = false;           ///< selection = "thread"
    SelectionThreadStats thread;      ///< the thread's jobs and their wall and CPU times
    SelectionTimingStats timing;      ///< skipped and late results
  } selection;                        ///< the mode selection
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

/// The planar loop of `cfg` as snake-controller runs it: the mode filter's rest clearance ([modes]
/// min_lift_clearance) designs each candidate's lift shape as the bus commands it, with [bus] lift_angle and
/// pitch_limit. \throws config::ConfigError when the condition is set with [bus] lift_shape = "pattern": the
/// clearance is that of the solved shape.
inline LoopSpec<PlanarModeld> firmware_loop_spec(const config::Config& cfg, const BusConfig& bus) {
  LoopSpec<PlanarModeld> spec = planar_loop_spec(cfg);
  if (spec.support.lift_enabled() && bus.lift_shape == LiftShapeKind::kPattern)
    config::TableReader::fail("[modes] min_lift_clearance needs [bus] lift_shape = \"solved\": it is the rest "
                              "clearance of the solved lift shape");
  if (spec.support.lift_enabled() && !(bus.lift_angle > 0))
    config::TableReader::fail("[modes] min_lift_clearance needs [bus] lift_angle > 0: it is a fraction of the lift");
  spec.support.lift.lift_height = 2 * cfg.robot.link_length * std::sin(bus.lift_angle);
  spec.support.lift.limit = bus.pitch_limit;
  return spec;
}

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
    Run r(cfg_, bus_cfg_, clock_.realtime(), out_dir_, source_.measures_latency());
    // selection = "thread": a real-time cycle never waits for a selection, a virtual-time one waits for each at the
    // step it is due (reproducible runs). The first mode is selected here, from the start shape that homing brings
    // the robot to, before anything is written to the servos: a predictive selection takes longer than the Bus
    // Watchdog allows the bus to be silent once the servos are armed.
    r.loop.set_selection_waits(!clock_.realtime());
    r.loop.select_first(r.loop.initial_state().head, r.loop.initial_state().phi);
    if (start_up(r, stop) && reach_start_shape(r, stop)) {
      begin_experiment(r);
      for (int k = 0; k < r.res.steps_planned; ++k)
        if (!cycle(r, k, stop)) break;
      end_experiment(r, stop);
    }
    shut_down(r);
    return std::move(r.res);
  }

 private:
  /// One run's state, shared by its parts. Everything a cycle touches is sized here, before anything is sent to
  /// the servos, so that the cycle itself never allocates.
  struct Run {
    Run(const config::Config& cfg, const BusConfig& bus, bool realtime, const std::string& out_dir, bool pose_latency)
        : loop(firmware_loop_spec(cfg, bus)),
          latency_column(pose_latency),
          // The columns of `snakecpp simulate` (its kinematic engine adds the centre of mass of the links).
          // [bus] log_thread: rows go through a preallocated ring to a writer thread (firmware/log_ring.hpp), so
          // the cycle neither formats nor calls write(); otherwise they are formatted and flushed in the cycle,
          // after the command.
          ring(bus.log_thread ? std::make_unique<LogRing>(out_dir + "/log.csv", layout(loop, pose_latency)) : nullptr),
          inline_log(bus.log_thread ? nullptr
                                    : std::make_unique<LogWriter>(out_dir + "/log.csv", layout(loop, pose_latency))),
          faults(out_dir + "/faults.csv"),
          lateness(steps(cfg), 0.0), cycle_time(steps(cfg), 0.0), pose_time(steps(cfg), 0.0),
          compute_time(steps(cfg), 0.0), bus_time(steps(cfg), 0.0), log_time(steps(cfg), 0.0),
          pitch_goal(VectorN<double>::Zero(cfg.robot.n - 1)),
          zero_u(VectorN<double>::Zero(cfg.robot.n)),
          lift_model(cfg.robot.n, cfg.robot.link_length),
          lift(std::make_unique<LiftShape>()),
          set_down(cfg.modes.set_down),
          row(loop.record()) {
      res.steps_planned = cfg.steps();
      res.dt = cfg.control.dt;
      res.realtime = realtime;
      res.homing.enabled = bus.homing;
    }
    static std::size_t steps(const config::Config& cfg) { return static_cast<std::size_t>(cfg.steps()); }
    /// The extra columns: the centre of mass, then t_ref under constraint = "scale" (as `snakecpp simulate` logs
    /// it), then pose_latency when the pose source measures its latency (NatNet: camera mid-exposure to
    /// transmit). The header and the row buffer both come from here.
    static std::vector<std::string> extra_columns(const ControlLoop<PlanarModeld>& l, bool pose_latency) {
      std::vector<std::string> extra{"x_com", "y_com"};
      if (l.scales_reference()) extra.push_back("t_ref");
      if (pose_latency) extra.push_back("pose_latency");
      return extra;
    }
    static LogLayout layout(const ControlLoop<PlanarModeld>& l, bool pose_latency) {
      return log_layout(l.model(), extra_columns(l, pose_latency));
    }

    LoopResult res;                          ///< what the run did so far
    const double wall0 = monotonic_now();    ///< start of run() [s]
    ControlLoop<PlanarModeld> loop;          ///< the controller
    bool latency_column;                     ///< log.csv ends with pose_latency
    std::unique_ptr<LogRing> ring;           ///< log.csv through the writer thread ([bus] log_thread)
    std::unique_ptr<LogWriter> inline_log;   ///< log.csv formatted in the cycle (otherwise)
    std::vector<double> extra = std::vector<double>(extra_columns(loop, latency_column).size(), 0.0);  ///< extra columns
    FaultLog faults;                         ///< faults.csv
    std::vector<double> lateness, cycle_time, pose_time, compute_time, bus_time, log_time;  ///< per cycle [s]
    VectorN<double> pitch_goal;              ///< the pitch goals of the current mode (the last sent)
    VectorN<double> zero_u;                  ///< every yaw velocity 0 (the recovery's hold)
    PlanarModeld lift_model;                 ///< the geometry the lift shape is designed on
    std::unique_ptr<LiftShape> lift;         ///< its workspace (tens of kB: on the heap, sized at start)
    SetDown set_down;                        ///< the wheels commanded down ([modes] set_down at a switch)
    StepRecord row;                          ///< the row being logged (a fixed-capacity copy)
    bool safe_stop_due = false;              ///< start-up may have written to the servos
    // From begin_experiment() on:
    std::size_t bytes_written0 = 0, bytes_read0 = 0;  ///< port counters at cycle 0
    dynamixel::BusStats prev;                ///< driver counters after the last read (recovered faults)
    std::size_t prev_fallbacks = 0;          ///< fast-read fallbacks after the last read
    int consecutive_missed = 0;              ///< missed deadlines in a row
    int reboot_slot = -1;                    ///< the servo that read_joints() found worth a reboot
    std::size_t prev_rejected = 0;           ///< so that rejections before the first cycle get their row too
    double next_progress = 0;                ///< when the progress line is due [s, monotonic]
    char msg[512];                           ///< the stop message being formatted
  };

  /// Start-up, before anything moves. The head pose comes first: with no pose stream nothing at all is written
  /// to the servos. Then JointBus::start. False (r.res.cause and message set) when the run must not go on.
  bool start_up(Run& r, const volatile std::sig_atomic_t* stop) {
    if (!source_.wait_ready(mocap_.startup_timeout, stop)) {
      char buf[512];
      if (stop && *stop) {
        const bool term = *stop == SIGTERM;
        std::snprintf(buf, sizeof buf, "%s while waiting for the first head pose", term ? "SIGTERM" : "SIGINT");
        r.res.cause = term ? StopCause::kSigterm : StopCause::kSigint;
      } else {
        std::snprintf(buf, sizeof buf,
                      "start refused: the %s head pose source gave no valid pose within [mocap] startup_timeout = "
                      "%.3f s (%zu datagrams rejected%s%s)",
                      source_.name(), mocap_.startup_timeout, source_.rejected(), *source_.last_reject() ? "; " : "",
                      source_.last_reject());
        r.res.cause = StopCause::kPoseSource;
      }
      r.res.message = buf;
      r.faults.note(0, 0, "start", "pose_source", buf);
      return false;
    }
    try {
      joints_.start();
    } catch (const StartError& e) {
      r.res.cause = e.cause;
      r.res.message = e.what();
      r.faults.note(0, 0, "start", e.cause == StopCause::kWrongModel ? "wrong_model" : "refused", e.what());
      // A servo of another model gets nothing written (its control table may differ): no safe stop needed,
      // nothing was switched on.
      r.safe_stop_due = e.cause != StopCause::kWrongModel;
      return false;
    }
    r.safe_stop_due = true;
    for (const std::string& w : joints_.warnings()) {
      r.faults.note(0, 0, "start", "warning", w);
      std::fprintf(stderr, "snake-controller: warning: %s\n", w.c_str());
    }
    return true;
  }

  /// The experiment's t = 0 must be at its start shape: the homing move brings the robot there ([bus] homing),
  /// or, without it, the robot must already stand within [bus] start_tolerance. False (r.res set) if it is not.
  bool reach_start_shape(Run& r, const volatile std::sig_atomic_t* stop) {
    const RobotState init = r.loop.initial_state();
    if (bus_cfg_.homing) return home(r, init, stop);
    for (int i = 0; i < cfg_.robot.n; ++i) {
      const double d = joints_.phi()(i) - init.phi(i);
      if (std::abs(d) > bus_cfg_.start_tolerance) {
        r.res.cause = StopCause::kStartRefused;
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "start refused: %s is at %.3f rad, [initial] phi[%d] = %.3f rad: more than [bus] "
                      "start_tolerance = %.3f rad apart (put the robot in its initial shape, or set [bus] homing)",
                      joints_.map().describe(JointMap::yaw_index(i)).c_str(), joints_.phi()(i), i, init.phi(i),
                      bus_cfg_.start_tolerance);
        r.res.message = buf;
        r.faults.note(0, 0, "start", "refused", buf);
        return false;
      }
    }
    return true;
  }

  /// Starts the experiment's clock (t = 0, cycle 0) at the start shape, and takes the counters the cycles are
  /// measured against: only the cycles' bytes and faults count, not the start-up's or the homing move's.
  void begin_experiment(Run& r) {
    auto& port = joints_.bus().port();
    r.bytes_written0 = port.bytes_written();
    r.bytes_read0 = port.bytes_read();
    clock_.start();
    source_.start(joints_.phi(), clock_.now());
    r.prev = joints_.bus().stats();
    r.prev_fallbacks = joints_.read_group().fallbacks();
  }

  /// One cycle k, the numbered steps of the file comment, in that order: the write follows the read as closely
  /// as the controller allows, the log comes after the write so that it never delays a command. False when the
  /// run must end (r.res.cause set, except on the stop flag: end_experiment() names the signal).
  bool cycle(Run& r, int k, const volatile std::sig_atomic_t* stop) {
    const auto kk = static_cast<std::size_t>(k);
    if (stop && *stop) return false;
    // 1. wait
    r.lateness[kk] = clock_.wait(k, stop);
    if (stop && *stop) return false;
    double t_wake = monotonic_now();
    const double t = clock_.now();
    // 2. read (and, with [bus] reboot_on_error, the recovery of a servo whose error a reboot clears: the cycle's
    // clock is held meanwhile, and its timing starts again after it)
    Read got;
    while ((got = read_joints(r, k, t)) == Read::kReboot) {
      if (!recover(r, k, stop)) return false;
      t_wake = monotonic_now();
    }
    if (got == Read::kStop) return false;
    const VectorN<double>& phi = joints_.phi();
    const double t_read = monotonic_now();
    // 3. pose
    source_.observe_joints(phi, t);
    const mocap::PoseSample& pose = source_.latest();
    const double t_pose = monotonic_now();
    if (!check_pose(r, k, t, pose)) return false;
    // 4. control
    const StepRecord& rec = r.loop.step(pose.head, phi);
    if (!rec.u.allFinite()) {
      std::snprintf(r.msg, sizeof r.msg, "step %d (t = %.3f s): the controller produced a non-finite input (not sent)",
                    k, k * r.res.dt);
      r.faults.note(t, k, "control", "bad_command", r.msg);
      set_cause(r, StopCause::kBadCommand, r.msg);
      return false;
    }
    // The wheels down: the mode's, or at a switch for [modes] set_down both modes' (on the steps' times k dt, so
    // that a set-down lasts a whole number of cycles whatever the clock's jitter).
    pitch_goals(r.lift_model, *r.lift, r.set_down.command(rec.t, rec.grounded), phi, r.pitch_goal);
    const double t_ctl = monotonic_now();
    // 5. write
    const dynamixel::BusStatus st = joints_.write(rec.u, r.pitch_goal);
    if (!st.ok()) {
      r.faults.write(t, k, "write", "failed", st);
      std::snprintf(r.msg, sizeof r.msg, "step %d (t = %.3f s): the command write failed: %s", k, k * r.res.dt,
                    st.message().c_str());
      set_cause(r, StopCause::kBusFault, r.msg);
      return false;
    }
    source_.commanded(rec.grounded);
    const double t_sent = monotonic_now();
    // 6. log
    if (!log_row(r, rec, pose.head, phi)) return false;
    const double t_logged = monotonic_now();
    r.res.steps_done = k + 1;
    r.cycle_time[kk] = t_sent - t_wake;
    r.pose_time[kk] = t_pose - t_read;
    r.compute_time[kk] = t_ctl - t_pose;
    r.bus_time[kk] = (t_read - t_wake) + (t_sent - t_ctl);
    r.log_time[kk] = t_logged - t_sent;
    if (!meet_deadline(r, k, t)) return false;
    if (progress_ && t_sent >= r.next_progress) {
      r.next_progress = t_sent + 0.25;
      const double e = std::hypot(rec.error(0), rec.error(1)), ek = std::hypot(rec.error(3), rec.error(4));
      std::fprintf(stderr, "\rsnake-controller: step %d/%d  t = %7.2f s  |e_h| = %6.1f mm  |e_k| = %6.1f mm  missed %d  faults %d ",
                   k + 1, r.res.steps_planned, rec.t, 1e3 * e, 1e3 * ek, r.res.missed, r.faults.rows());
    }
    return true;
  }

  /// What step 2 found.
  enum class Read { kOk, kStop, kReboot };

  /// Step 2: one read of every joint, then what must stop the run before its angles reach the controller: a
  /// read the retries did not clear, a hardware alert, a yaw joint past [bus] yaw_limit. Faults that the retries
  /// did clear are only logged. kStop when the run must end (r.res set); kReboot when [bus] reboot_on_error
  /// takes a servo's error as recoverable (r.reboot_slot names it; its row is in faults.csv).
  Read read_joints(Run& r, int k, double t) {
    const dynamixel::BusStatus st = joints_.read();
    if (!st.ok()) {
      r.faults.write(t, k, "read", "failed", st);
      std::snprintf(r.msg, sizeof r.msg, "step %d (t = %.3f s): reading the joints failed after %d attempts: %s: %s", k,
                    k * r.res.dt, st.attempts, describe_id(st.id).c_str(), st.message().c_str());
      set_cause(r, classify(st), r.msg);
      return Read::kStop;
    }
    note_recovered(r, t, k, "read", st);
    // The servos' health came with the angles (JointBus::kReadAddress).
    char when[48];
    std::snprintf(when, sizeof when, "step %d (t = %.3f s)", k, k * r.res.dt);
    const StopCause health = servo_health(st, when, r.msg, sizeof r.msg);
    if (health != StopCause::kFinished) {
      const int slot = faulted_slot(health);
      const bool recoverable = slot >= 0 && recoverable_error(health, slot);
      if (bus_cfg_.reboot_on_error && recoverable && r.res.reboots < bus_cfg_.max_reboots) {
        r.reboot_slot = slot;
        const std::size_t len = std::strlen(r.msg);
        std::snprintf(r.msg + len, sizeof r.msg - len, "; [bus] reboot_on_error: rebooting it (%d of at most %d)",
                      r.res.reboots + 1, bus_cfg_.max_reboots);
        if (health == StopCause::kHardwareError) r.faults.write(t, k, "read", "alert", st);
        r.faults.note(t, k, "read", "reboot", r.msg);
        return Read::kReboot;
      }
      if (bus_cfg_.reboot_on_error) {
        // Say why the reboot was not tried.
        const std::size_t len = std::strlen(r.msg);
        if (!recoverable)
          std::snprintf(r.msg + len, sizeof r.msg - len,
                        "; not rebooted: [bus] reboot_on_error takes only Overload and Input Voltage Errors and an "
                        "expired Bus Watchdog (an overheated servo must cool, an encoder or electrical fault needs "
                        "a look)");
        else
          std::snprintf(r.msg + len, sizeof r.msg - len, "; not rebooted again: %d reboots, [bus] max_reboots = %d",
                        r.res.reboots, bus_cfg_.max_reboots);
      }
      if (health == StopCause::kHardwareError) r.faults.write(t, k, "read", "alert", st);
      else r.faults.note(t, k, "read", "watchdog_expired", r.msg);
      set_cause(r, health, r.msg);
      return Read::kStop;
    }
    const VectorN<double>& phi = joints_.phi();
    if (bus_cfg_.yaw_limit > 0) {
      int bad = -1;
      for (int i = 0; i < cfg_.robot.n; ++i)
        if (std::abs(phi(i)) > bus_cfg_.yaw_limit) bad = i;
      if (bad >= 0) {
        std::snprintf(r.msg, sizeof r.msg, "step %d (t = %.3f s): phi_%d = %.3f rad is beyond [bus] yaw_limit = %.3f",
                      k, k * r.res.dt, bad, phi(bad), bus_cfg_.yaw_limit);
        r.faults.note(t, k, "read", "joint_limit", r.msg);
        set_cause(r, StopCause::kJointLimit, r.msg);
        return Read::kStop;
      }
    }
    return Read::kOk;
  }

  /// The servo a health cause (servo_health) is about: the hardware error's or the expired watchdog's; -1 when
  /// no servo can be named (an alert bit in a status packet that no slot matches).
  int faulted_slot(StopCause health) const {
    if (health == StopCause::kWatchdogExpired) return joints_.watchdog_expired_slot();
    const int hw = joints_.hardware_error_slot();
    return hw >= 0 ? hw : joints_.alert_slot();
  }

  /// Whether a reboot is a remedy: an expired Bus Watchdog (the servo is well; the bus was silent for it), and the
  /// hardware errors a reboot clears for good when their cause has passed: Overload (a wheel stuck for a moment,
  /// a push) and Input Voltage (a sag of the supply). Not Overheating (rebooted, the hot motor would be driven
  /// again at once), nor Motor Encoder or Electrical Shock (a fault of the servo or its wiring), nor an alert bit
  /// whose Hardware Error Status was not read.
  bool recoverable_error(StopCause health, int slot) const {
    if (health == StopCause::kWatchdogExpired) return true;
    if (joints_.hardware_error_slot() != slot) return false;
    const int bits = joints_.hardware_error(slot);
    constexpr int kRecoverable = dynamixel::kOverloadError | dynamixel::kInputVoltageError;
    return bits != 0 && (bits & ~kRecoverable) == 0;
  }

  /// [bus] reboot_on_error, in cycle k, for the servo r.reboot_slot: every yaw velocity 0 (the robot stands, its
  /// wheels where they are), the Reboot instruction, the zero command repeated every period while the servo boots
  /// (the other servos' watchdogs stay fed) until it answers a Ping again within [bus] reboot_timeout, its start-up
  /// settings again (JointBus::restart), then a homing move back to the shape before the error (the yaw angles as
  /// they are now, the pitch joints at the last goals sent). The experiment's clock is held meanwhile: the loop
  /// goes on at cycle k with the target where it was, and the log has no gap in its rows. False with r.res set when
  /// the recovery failed; the safe stop follows.
  bool recover(Run& r, int k, const volatile std::sig_atomic_t* stop) {
    const int slot = r.reboot_slot;
    const std::string who = joints_.map().describe(slot);
    const double t_pause = clock_.now(), wall0 = monotonic_now();
    ++r.res.reboots;
    auto fail = [&](StopCause c, const char* outcome) {
      r.faults.note(t_pause, k, "recovery", outcome, r.msg);
      set_cause(r, c, r.msg);
      return false;
    };
    dynamixel::BusStatus st = joints_.write(r.zero_u, r.pitch_goal);
    if (st.ok()) st = joints_.reboot(slot);
    if (!st.ok()) {
      std::snprintf(r.msg, sizeof r.msg, "step %d (t = %.3f s): recovery of %s: the Reboot instruction failed: %s", k,
                    t_pause, who.c_str(), st.message().c_str());
      return fail(classify(st), "failed");
    }
    clock_.start();
    for (int h = 1;; ++h) {
      clock_.wait(h, stop);
      if (stop && *stop) {
        std::snprintf(r.msg, sizeof r.msg, "%s during the recovery of %s", *stop == SIGTERM ? "SIGTERM" : "SIGINT", who.c_str());
        return fail(*stop == SIGTERM ? StopCause::kSigterm : StopCause::kSigint, *stop == SIGTERM ? "sigterm" : "sigint");
      }
      if (joints_.booted(slot)) break;
      if (clock_.now() > bus_cfg_.reboot_timeout) {
        std::snprintf(r.msg, sizeof r.msg,
                      "step %d (t = %.3f s): recovery of %s: no answer to Ping within [bus] reboot_timeout = %.2f s "
                      "after the Reboot instruction", k, t_pause, who.c_str(), bus_cfg_.reboot_timeout);
        return fail(StopCause::kServoLost, "failed");
      }
      st = joints_.write(r.zero_u, r.pitch_goal);
      if (!st.ok()) {
        std::snprintf(r.msg, sizeof r.msg, "step %d (t = %.3f s): recovery of %s: the command write failed: %s", k,
                      t_pause, who.c_str(), st.message().c_str());
        return fail(StopCause::kBusFault, "failed");
      }
    }
    const double boot_time = clock_.now();
    try {
      joints_.restart(slot);
    } catch (const StartError& e) {
      std::snprintf(r.msg, sizeof r.msg, "step %d (t = %.3f s): recovery: %s", k, t_pause, e.what());
      return fail(e.cause == StopCause::kStartRefused ? StopCause::kHardwareError : e.cause, "failed");
    }
    // Back to the shape before the error: the yaw joints where they stand, the pitch joints (a rebooted one hung
    // limp) at their last goals.
    HomingMove move(joints_.phi(), r.pitch_goal, bus_cfg_, r.res.dt);
    if (!settle(move, "recovery", stop, r.faults, r.res)) return false;
    clock_.resume(t_pause);
    source_.resume(t_pause);
    r.consecutive_missed = 0;
    // The Pings the booting servo left unanswered are the boot's, not faults of the next read (note_recovered).
    r.prev = joints_.bus().stats();
    r.prev_fallbacks = joints_.read_group().fallbacks();
    const double took = monotonic_now() - wall0;
    r.res.recovery_time += took;
    std::snprintf(r.msg, sizeof r.msg,
                  "step %d (t = %.3f s): %s rebooted: it answered after %.3f s, and the shape was restored %.3f s "
                  "later (%.3f s wall time; the experiment's clock was held)",
                  k, t_pause, who.c_str(), boot_time, move.elapsed(), took);
    r.faults.note(t_pause, k, "recovery", "recovered", r.msg);
    return true;
  }

  /// Step 3's checks: the controller must not steer on a head pose older than [mocap] stale_timeout, nor go on
  /// when the pose stream keeps sending datagrams that are rejected ([mocap] max_rejected). False when the run
  /// must end (r.res set).
  bool check_pose(Run& r, int k, double t, const mocap::PoseSample& pose) {
    if (!pose.valid || t - pose.stamp > mocap_.stale_timeout) {
      std::snprintf(r.msg, sizeof r.msg,
                    "step %d (t = %.3f s): the head pose from the %s source is %.3f s old, more than [mocap] "
                    "stale_timeout = %.3f s",
                    k, k * r.res.dt, source_.name(), pose.valid ? t - pose.stamp : t, mocap_.stale_timeout);
      r.faults.note(t, k, "pose", "stale", r.msg);
      set_cause(r, StopCause::kStalePose, r.msg);
      return false;
    }
    const std::size_t rejected = source_.rejected();
    if (rejected != r.prev_rejected) {  // rare: a row per cycle that saw rejections, the count in the result
      r.prev_rejected = rejected;
      r.faults.note(t, k, "pose", "rejected", source_.last_reject());
      if (mocap_.max_rejected > 0 && rejected >= static_cast<std::size_t>(mocap_.max_rejected)) {
        std::snprintf(r.msg, sizeof r.msg,
                      "step %d (t = %.3f s): %zu head pose datagrams rejected, [mocap] max_rejected = %d (last: %s)",
                      k, k * r.res.dt, rejected, mocap_.max_rejected, source_.last_reject());
        r.faults.note(t, k, "pose", "max_rejected", r.msg);
        set_cause(r, StopCause::kPoseSource, r.msg);
        return false;
      }
    }
    return true;
  }

  /// Step 6: the row of log.csv (the centre of mass as its extra columns). With the ring, a copy without
  /// formatting or syscall; a writer that cannot keep up ends the run rather than losing rows. False on a log
  /// error (r.res set).
  bool log_row(Run& r, const StepRecord& rec, const Vector3<double>& head, const VectorN<double>& phi) {
    try {
      r.row = rec;  // fixed-capacity copy, no allocation
      r.row.slip = source_.slip();
      const Vector2<double> com = r.loop.model().centre_of_mass(head, phi);
      r.extra[0] = com(0);
      r.extra[1] = com(1);
      if (r.loop.scales_reference()) r.extra[2] = rec.t_ref;
      if (r.latency_column) r.extra.back() = source_.latency();
      if (r.ring) {
        if (!r.ring->push(r.row, r.extra.data(), r.extra.size())) {
          set_cause(r, StopCause::kLogError, "log.csv: " + r.ring->error());
          return false;
        }
      } else {
        r.inline_log->write(r.row, r.extra);
      }
    } catch (const std::exception& e) {
      set_cause(r, StopCause::kLogError, std::string("log.csv: ") + e.what());
      return false;
    }
    return true;
  }

  /// Real time only: a cycle that ends after the next deadline is missed, and [bus] max_missed in a row end the
  /// run (the servos would move on ever older commands). Virtual time has no deadlines to miss.
  bool meet_deadline(Run& r, int k, double t) {
    if (!clock_.realtime()) return true;
    if (clock_.now() > clock_.deadline(k + 1)) {
      ++r.res.missed;
      ++r.consecutive_missed;
      r.res.max_consecutive_missed = std::max(r.res.max_consecutive_missed, r.consecutive_missed);
      if (r.consecutive_missed >= bus_cfg_.max_missed) {
        std::snprintf(r.msg, sizeof r.msg,
                      "step %d (t = %.3f s): %d consecutive cycles missed their %.1f ms deadline ([bus] "
                      "max_missed = %d)",
                      k, k * r.res.dt, r.consecutive_missed, 1e3 * r.res.dt, bus_cfg_.max_missed);
        r.faults.note(t, k, "timing", "missed_deadlines", r.msg);
        set_cause(r, StopCause::kMissedDeadlines, r.msg);
        return false;
      }
    } else {
      r.consecutive_missed = 0;
    }
    return true;
  }

  /// After the last cycle: a stop flag that ended the cycles becomes the run's cause (with its row in
  /// faults.csv); a cause a cycle already set stands.
  void end_experiment(Run& r, const volatile std::sig_atomic_t* stop) {
    if (stop && *stop && r.res.cause == StopCause::kFinished) {
      const bool term = *stop == SIGTERM;
      std::snprintf(r.msg, sizeof r.msg, "%s at step %d (t = %.3f s)", term ? "SIGTERM" : "SIGINT", r.res.steps_done,
                    r.res.steps_done * r.res.dt);
      r.faults.note(clock_.now(), r.res.steps_done, "stop", term ? "sigterm" : "sigint", r.msg);
      set_cause(r, term ? StopCause::kSigterm : StopCause::kSigint, r.msg);
    }
    if (progress_) std::fputc('\n', stderr);
  }

  /// The end of every run, whatever the cause: the safe stop first (whenever start-up may have written to the
  /// servos), then the log drained and closed — the servos must not wait for the disk — then the summary.
  void shut_down(Run& r) {
    // Bytes of the cycles only (the safe stop's packets are not a cycle's).
    auto& port = joints_.bus().port();
    const std::size_t bw1 = port.bytes_written(), br1 = port.bytes_read();
    if (r.safe_stop_due) r.res.safe_stop = joints_.safe_stop();
    if (r.ring) {
      r.ring->close();  // drains every row pushed
      if (r.res.cause == StopCause::kFinished && !r.ring->error().empty()) {
        r.res.cause = StopCause::kLogError;
        r.res.message = "log.csv: " + r.ring->error();
      }
    } else {
      try {
        r.inline_log->close();
      } catch (const std::exception& e) {
        if (r.res.cause == StopCause::kFinished) {
          r.res.cause = StopCause::kLogError;
          r.res.message = std::string("log.csv: ") + e.what();
        }
      }
    }
    const std::size_t done = static_cast<std::size_t>(r.res.steps_done);
    r.res.lateness = TimingSummary::of(r.lateness, done);
    r.res.cycle = TimingSummary::of(r.cycle_time, done);
    r.res.pose = TimingSummary::of(r.pose_time, done);
    r.res.compute = TimingSummary::of(r.compute_time, done);
    r.res.bus = TimingSummary::of(r.bus_time, done);
    r.res.log = TimingSummary::of(r.log_time, done);
    if (done) {
      r.res.bytes_written_per_cycle = static_cast<double>(bw1 - r.bytes_written0) / static_cast<double>(done);
      r.res.bytes_read_per_cycle = static_cast<double>(br1 - r.bytes_read0) / static_cast<double>(done);
    }
    r.res.faults = r.faults.rows();
    r.res.selection.in_thread = r.loop.selects_in_thread();
    if (const SelectionThreadStats* st = r.loop.selection_thread_stats()) r.res.selection.thread = *st;
    r.res.selection.timing = r.loop.selection_timing();
    finish(r.res, r.wall0);
  }

  /// Logs every transient fault the driver met during a successful call (retries, fallbacks): the run goes on,
  /// but a bus that needs retries is worth knowing about.
  void note_recovered(Run& r, double t, int k, const char* phase, const dynamixel::BusStatus& st) {
    const dynamixel::BusStats& now = joints_.bus().stats();
    const bool faulted = now.retries != r.prev.retries || now.timeouts != r.prev.timeouts || now.corrupt != r.prev.corrupt;
    const std::size_t fb = joints_.read_group().fallbacks();
    if (fb != r.prev_fallbacks) {
      dynamixel::BusStatus s = st;
      s.fault = now.timeouts != r.prev.timeouts ? dynamixel::Fault::kTimeout : dynamixel::Fault::kCorrupt;
      r.faults.write(t, k, phase, "fallback_to_sync_read", s);
    } else if (faulted || st.attempts > 1) {
      dynamixel::BusStatus s = st;
      s.fault = now.timeouts != r.prev.timeouts ? dynamixel::Fault::kTimeout : dynamixel::Fault::kCorrupt;
      r.faults.write(t, k, phase, "retried", s);
    }
    r.prev = now;
    r.prev_fallbacks = fb;
  }

  /// A servo that times out after every retry is lost (exit 5); any other failure is a bus fault (exit 4).
  static StopCause classify(const dynamixel::BusStatus& st) {
    if (st.fault == dynamixel::Fault::kTimeout) return StopCause::kServoLost;
    return StopCause::kBusFault;
  }

  /// The joint of a servo ID for the messages ("the bus" for the broadcast ID, a bare ID for a stranger).
  std::string describe_id(int id) const {
    const int s = joints_.map().slot_of(id);
    return s >= 0 ? joints_.map().describe(s) : (id == dynamixel::kBroadcastId ? std::string("the bus") : "servo " + std::to_string(id));
  }

  static void set_cause(Run& r, StopCause c, const std::string& m) {
    r.res.cause = c;
    r.res.message = m;
  }

  /// The servos' health in the last read (JointBus::kReadAddress, and the status packets' alert bit): kHardwareError
  /// naming the servo and the Hardware Error Status bits, kWatchdogExpired naming the servo, or kFinished when every
  /// servo is well. `when` begins the message written to `msg`.
  StopCause servo_health(const dynamixel::BusStatus& st, const char* when, char* msg, std::size_t size) const {
    const int hw = joints_.hardware_error_slot();
    const int alert = hw >= 0 ? hw : joints_.alert_slot();
    if (st.alert() || alert >= 0) {
      char bits[128] = "alert bit";
      if (hw >= 0) dynamixel::hardware_error_text(joints_.hardware_error(hw), bits, sizeof bits);
      std::snprintf(msg, size,
                    "%s: %s reports a hardware error (%s; Hardware Error Status = %d): it shut down; find the cause, "
                    "then reboot it (Reboot instruction or power)",
                    when, alert >= 0 ? joints_.map().describe(alert).c_str() : describe_id(st.id).c_str(), bits,
                    hw >= 0 ? joints_.hardware_error(hw) : -1);
      return StopCause::kHardwareError;
    }
    const int lapsed = joints_.watchdog_expired_slot();
    if (lapsed >= 0) {
      std::snprintf(msg, size,
                    "%s: %s: its Bus Watchdog expired, so it stopped and ignores its goals: no instruction reached "
                    "it for more than [bus] watchdog = %.3f s (a stalled loop, or the bus lost for that servo)",
                    when, joints_.map().describe(lapsed).c_str(), bus_cfg_.watchdog);
      return StopCause::kWatchdogExpired;
    }
    return StopCause::kFinished;
  }

  /// The pitch goals that lift the wheels of mode `grounded` at yaw angles `phi` ([bus] lift_shape): the solved shape
  /// of planar/lift_shape.hpp (lift height 2 l sin(lift_angle), both tyres of every pair, within pitch_limit), or
  /// the fixed pattern of firmware/lift_pattern.hpp. Allocation-free: `ws` is sized at start.
  void pitch_goals(const PlanarModeld& model, LiftShape& ws, const Grounded& grounded, const VectorN<double>& phi,
                   VectorN<double>& out) const {
    if (bus_cfg_.lift_shape == LiftShapeKind::kPattern) {
      lift_pattern(model.n(), grounded, bus_cfg_.lift_angle, out);
      return;
    }
    LiftShapeSettings s;
    s.lift_height = 2 * model.link_length() * std::sin(bus_cfg_.lift_angle);
    s.track = cfg_.robot.mass.wheel_track;
    s.limit = bus_cfg_.pitch_limit;
    out = solve_lift_shape(model, phi, grounded, s, ws);
  }

  /// The homing move (firmware/homing.hpp) on the loop's clock and bus, to the start shape: [initial] phi and the
  /// first mode's lift shape. Returns false with r.res.cause / message set when it failed (bus trouble, a hardware
  /// alert, a signal, or the time limit); the caller runs the safe stop.
  bool home(Run& r, const RobotState& init, const volatile std::sig_atomic_t* stop) {
    // The first mode is the one the experiment's first step selects from the start shape: under selection =
    // "thread" the loop has it already (select_first), else a probe's first step selects it (the same computation).
    const Grounded* first = r.loop.first_mode();
    std::unique_ptr<ControlLoop<PlanarModeld>> probe;
    if (!first) {
      probe = std::make_unique<ControlLoop<PlanarModeld>>(firmware_loop_spec(cfg_, bus_cfg_));
      first = &probe->step(init.head, init.phi).grounded;
    }
    VectorN<double> pitch_target = VectorN<double>::Zero(cfg_.robot.n - 1);
    pitch_goals(r.lift_model, *r.lift, *first, init.phi, pitch_target);
    r.set_down.reset(*first);  // the wheels stand as the first mode: its first step is no switch
    HomingMove move(init.phi, pitch_target, bus_cfg_, r.res.dt);
    r.res.homing.done = false;
    const bool done = settle(move, "homing", stop, r.faults, r.res);
    r.res.homing.done = done;
    r.res.homing.steps = move.steps();
    r.res.homing.duration = clock_.now();
    r.res.homing.start_error = move.start_error();
    r.res.homing.final_error = move.last_error();
    r.res.homing.timeout = move.timeout();
    if (done) r.pitch_goal = pitch_target;  // what the servos hold until cycle 0's command
    return done;
  }

  /// Runs `move` (begun here, from the angles now) on the loop's clock, restarted at 0, until it arrives: each
  /// period a read (with the servos' health), a step of the move, a write. `phase` names it in faults.csv and in
  /// the messages ("homing", or a recovery). False with res.cause / message set when it failed.
  bool settle(HomingMove& move, const char* phase, const volatile std::sig_atomic_t* stop, FaultLog& faults,
              LoopResult& res) {
    const int n = cfg_.robot.n;
    move.begin(joints_.phi(), joints_.pitch());
    VectorN<double> u = VectorN<double>::Zero(n), pitch_goal = move.pitch_target();
    char msg[512];
    auto fail = [&](StopCause c, const char* outcome) {
      res.cause = c;
      res.message = msg;
      faults.note(clock_.now(), move.steps(), phase, outcome, msg);
      return false;
    };
    clock_.start();
    for (int h = 0;; ++h) {
      if (!(stop && *stop)) clock_.wait(h, stop);
      if (stop && *stop) {
        const bool term = *stop == SIGTERM;
        std::snprintf(msg, sizeof msg, "%s during the %s move (%.3f s)", term ? "SIGTERM" : "SIGINT", phase, clock_.now());
        return fail(term ? StopCause::kSigterm : StopCause::kSigint, term ? "sigterm" : "sigint");
      }
      dynamixel::BusStatus st = joints_.read();
      if (!st.ok()) {
        faults.write(clock_.now(), h, phase, "failed", st);
        std::snprintf(msg, sizeof msg, "%s (t = %.3f s): reading the joints failed after %d attempts: %s", phase,
                      clock_.now(), st.attempts, st.message().c_str());
        return fail(st.fault == dynamixel::Fault::kTimeout ? StopCause::kServoLost : StopCause::kBusFault, "failed");
      }
      char when[96];
      std::snprintf(when, sizeof when, "%s (t = %.3f s)", phase, clock_.now());
      const StopCause health = servo_health(st, when, msg, sizeof msg);
      if (health != StopCause::kFinished)
        return fail(health, health == StopCause::kHardwareError ? "alert" : "watchdog_expired");
      const HomingMove::Phase at = move.step(joints_.phi(), joints_.pitch(), u, pitch_goal);
      if (at == HomingMove::kTimedOut) {
        const int w = move.worst_slot();
        const double target = JointMap::is_yaw(w) ? move.phi_target()(w / 2) : move.pitch_target()(w / 2);
        const double angle = JointMap::is_yaw(w) ? joints_.phi()(w / 2) : joints_.pitch()(w / 2);
        std::snprintf(msg, sizeof msg,
                      "%s failed: after %.2f s ([bus] homing_timeout%s = %.2f s) %s is at %.4f rad, %.4f rad "
                      "from its target %.4f rad, more than [bus] homing_tolerance = %.4f rad",
                      phase, move.elapsed(), bus_cfg_.homing_timeout > 0 ? "" : ", automatic", move.timeout(),
                      joints_.map().describe(w).c_str(), angle, std::abs(angle - target), target, move.tolerance());
        return fail(StopCause::kHomingFailed, "homing_failed");
      }
      st = joints_.write(u, pitch_goal);
      if (!st.ok()) {
        faults.write(clock_.now(), h, phase, "failed", st);
        std::snprintf(msg, sizeof msg, "%s (t = %.3f s): the command write failed: %s", phase, clock_.now(),
                      st.message().c_str());
        return fail(StopCause::kBusFault, "failed");
      }
      if (at == HomingMove::kArrived) return true;
    }
  }

  /// The driver's counters as the safe stop left them (its own retries count), and the run's wall time.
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
