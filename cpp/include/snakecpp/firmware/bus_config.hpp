#pragma once
/// \file firmware/bus_config.hpp
/// The [bus] section of the snakecpp config: how `snake-controller` reaches the servos and how it stops.
///
/// Tutorial
/// --------
///     auto cfg = snakecpp::config::load_file("examples/robot_bus.toml");
///     auto bus = snakecpp::firmware::read_bus_config(cfg);     // throws ConfigError naming the key
///     bus.ids[0];            // servo ID of joint 1 (the first yaw joint, phi_0)
///
///     [bus]
///     port = "/dev/ttyUSB0"
///     baud = 4000000                      # an XH430 rate
///     ids = [1, 2, ..., 17]               # servo ID of joints 1..2n-1 (paper numbering: odd yaw, even pitch)
///     direction = [1, -1, ...]            # +1 / -1 per joint: the servo's positive sense vs the joint's
///     zero_offset = [0.0, ...]            # servo angle [rad] (0 = raw 2048) at joint angle 0
///     lift_angle = 0.05                   # [rad]: a wheel lifts by 2 l sin(lift_angle)
///     lift_shape = "solved"               # the shape for the measured yaw angles (planar/lift_shape.hpp)
///
/// Every key, its default and its range: docs/firmware.md ("[bus]").
///
/// \warning `zero_offset` and `direction` decide where the controller thinks the joints are. A wrong sign
/// turns the feedback positive. Check them with the robot lifted off the floor (docs/firmware.md).
#include <cmath>
#include <string>
#include <vector>

#include "snakecpp/math/angles.hpp"
#include "snakecpp/io/config/table_reader.hpp"
#include "snakecpp/dynamixel/control_table.hpp"

namespace snakecpp::firmware {

using config::Range;
using config::TableReader;

/// [bus]: the servo bus of `snake-controller`.
/// How the pitch goals of a mode are made: solved for the measured yaw angles (planar/lift_shape.hpp), or the
/// paper's fixed pattern around each lifted wheel (firmware/lift_pattern.hpp, exact for a straight body only).
enum class LiftShapeKind { kSolved, kPattern };

struct BusConfig {
  std::string port = "/dev/ttyUSB0";   ///< serial device (overridden by --port)
  int baud = 4000000;                  ///< bus rate, one of the XH430 rates (overridden by --baud)
  std::vector<int> ids;                ///< servo ID of joint j at ids[j-1], j = 1..2n-1; default 1..2n-1
  std::vector<double> direction;       ///< +1 or -1 per joint; default all +1
  std::vector<double> zero_offset;     ///< servo angle at joint angle 0, per joint [rad]; default 0
  double lift_angle = 0.05;            ///< pitch bend that lifts a wheel [rad]
  LiftShapeKind lift_shape = LiftShapeKind::kSolved;  ///< how the pitch goals of a mode are made
  double pitch_limit = 0.5;            ///< largest |pitch goal| ever sent [rad]; 2 lift_angle must fit
  double velocity_limit = 3.2;         ///< yaw |goal velocity| limit, written to Velocity Limit (44) [rad/s]: under the
                                       ///< XH430-V350-R's no-load speed, 31 rev/min = 3.25 rad/s at 24 V (e-Manual)
  double pitch_speed = 1.0;            ///< Profile Velocity of the pitch joints [rad/s] (0: Velocity Limit)
  int retries = 2;                     ///< extra attempts of a bus transaction after a transient fault
  double watchdog = 0.1;               ///< Bus Watchdog: servos stop this long after the last packet [s]; 0 off
  double latency_allowance = 0.004;    ///< added to every reply timeout [s] (USB latency timer: see docs)
  int return_delay = 0;                ///< Return Delay Time (9) written at start, in 2 us units (0..254)
  bool fast_read = true;               ///< try Fast Sync Read (falls back to Sync Read)
  int max_missed = 5;                  ///< consecutive missed deadlines that stop the loop (exit 7)
  double start_tolerance = 0.2;        ///< homing = false: |measured - [initial] phi| allowed at start [rad]
  bool homing = true;                  ///< move to the start shape before the experiment (firmware/homing.hpp)
  double homing_speed = 0.3;           ///< homing: largest joint speed [rad/s], <= velocity_limit
  double homing_tolerance = 0.02;      ///< homing: arrived when every |joint - target| <= this [rad]
  double homing_timeout = 0.0;         ///< homing: time limit [s]; 0 = 2 x largest distance / homing_speed + 2 s
  double spin = 0.0002;                ///< real time: sleep to this long before a deadline, then spin to it [s]
  int realtime_priority = 0;           ///< real time: SCHED_FIFO priority 1..99 asked for at start; 0 = none
  bool lock_memory = true;             ///< real time: mlockall + pre-fault the stack at start (warn if refused)
  bool log_thread = true;              ///< log.csv through a ring and a writer thread (firmware/log_ring.hpp)
  double yaw_limit = 0.0;              ///< stop when a measured |phi_i| exceeds this [rad] (exit 9); 0 = off
  /// Mid-run, a recoverable servo error (Overload or Input Voltage Error, an expired Bus Watchdog) is met with
  /// the Reboot instruction, the servo set up again, the robot's shape restored and the run continued, instead of
  /// a stop (`snake-controller --reboot-on-error`; firmware/firmware_loop.hpp).
  bool reboot_on_error = false;
  int max_reboots = 3;                 ///< reboot_on_error: reboots in one run before an error stops it anyway
  double reboot_timeout = 2.0;         ///< reboot_on_error: how long a rebooted servo may stay silent [s]
  double emulator_acceleration = 0.0;  ///< --emulate: physical acceleration limit of the outputs [rad/s^2]; 0 none
  /// --emulate: the latency allowance used instead of `latency_allowance` [s]. The emulated servos are a thread on
  /// the same computer: on a loaded machine its replies can take several ms to be scheduled (measured: p99 4.2 ms
  /// at load 6.5 on 2 cores, and three 4 ms timeouts in a row at load 8), which a real bus with a
  /// 1 ms latency timer does not show.
  double emulator_latency_allowance = 0.05;
};

/// Number of joints 2n - 1 of a robot with n wheels.
constexpr int joint_count(int n) { return 2 * n - 1; }

/// The largest |goal velocity| the XH430 control table can hold (Velocity Limit max 1023 units) [rad/s].
inline double max_velocity_limit() { return dynamixel::xh430::velocity_to_rad_s(1023); }

/// The [bus] keys that depend on the control period: the watchdog must outlast two cycles, the spin must fit in one.
/// \throws config::ConfigError naming the key.
inline void check_bus_timing(const BusConfig& b, double dt) {
  if (b.watchdog > 0 && b.watchdog < 2 * dt)
    TableReader::fail("[bus] watchdog = " + TableReader::fmt(b.watchdog) + " must be 0 (off) or >= 2 dt = " +
                      TableReader::fmt(2 * dt) + " s, or the servos stop between two cycles");
  if (b.spin >= dt)
    TableReader::fail("[bus] spin = " + TableReader::fmt(b.spin) + " must be below [control] dt = " +
                      TableReader::fmt(dt) + " s");
}

/// Reads [bus] of `doc` for the robot of `ctx` (absent: defaults). Unknown keys and values out of range are errors.
/// \throws config::ConfigError naming the key and the allowed range.
inline BusConfig read_bus_config(const toml::table& doc, const config::Context& ctx, config::Schema* schema = nullptr) {
  const int n = ctx.n;
  const int m = joint_count(n);
  const double dt = ctx.dt;
  BusConfig b;
  TableReader r(doc, "bus", schema);
  b.port = r.string("port", b.port, {}, "serial device of the servo bus (--port overrides it)");
  if (b.port.empty()) r.fail("[bus] port must not be empty");
  b.baud = r.integer("baud", b.baud, 9600, 4500000, "bus rate [baud], an XH430 rate (--baud overrides it)", "",
                     "9600, 57600, 115200, 1000000, 2000000, 3000000, 4000000, 4500000");
  if (dynamixel::xh430::baud_index(b.baud) < 0)
    r.fail("[bus] baud = " + std::to_string(b.baud) +
           " is not an XH430 rate: need one of 9600, 57600, 115200, 1000000, 2000000, 3000000, 4000000, 4500000");
  std::vector<double> ids_default;
  for (int j = 1; j <= m; ++j) ids_default.push_back(j);
  const std::vector<double> ids = r.numbers("ids", ids_default, m, Range::closed(0, 252), false,
                                            "servo ID of joint j at ids[j-1], j = 1..2n-1 (distinct)", "1..2n-1", "2n-1");
  for (int j = 0; j < m; ++j) {
    if (ids[j] != std::floor(ids[j])) r.fail("[bus] ids[" + std::to_string(j) + "] must be an integer 0..252");
    b.ids.push_back(static_cast<int>(ids[j]));
    for (int k = 0; k < j; ++k)
      if (b.ids[k] == b.ids[j])
        r.fail("[bus] ids[" + std::to_string(j) + "] = " + std::to_string(b.ids[j]) + " repeats ids[" +
               std::to_string(k) + "]: every joint needs its own servo ID");
  }
  b.direction = r.numbers("direction", std::vector<double>(m, 1.0), m, Range::closed(-1, 1), false,
                          "+1 or -1 per joint: the servo's positive sense against the joint's", "2n-1 ones", "2n-1");
  for (int j = 0; j < m; ++j)
    if (b.direction[j] != 1.0 && b.direction[j] != -1.0)
      r.fail("[bus] direction[" + std::to_string(j) + "] must be 1 or -1");
  b.zero_offset = r.numbers("zero_offset", std::vector<double>(m, 0.0), m, Range::closed(-kPi<double>, kPi<double>),
                            false, "servo angle at joint angle 0, per joint [rad]", "2n-1 zeros", "2n-1");
  b.lift_angle = r.number("lift_angle", b.lift_angle, Range::closed(0, 0.35),
                          "pitch bend that lifts a wheel by 2 l sin(lift_angle) [rad]");
  b.lift_shape = r.string("lift_shape", "solved", {"solved", "pattern"},
                          "pitch goals of a mode: solved for the measured yaw angles (both tyres of every pair at "
                          "2 l sin(lift_angle)), or the fixed +a, -2a, +a pattern (straight body only)") == "pattern"
                     ? LiftShapeKind::kPattern
                     : LiftShapeKind::kSolved;
  b.pitch_limit = r.number("pitch_limit", b.pitch_limit, Range::open_closed(0, kPi<double> / 2),
                           "largest |pitch goal| ever sent [rad], >= 2 lift_angle");
  if (2 * b.lift_angle > b.pitch_limit)
    r.fail("[bus] lift_angle = " + std::to_string(b.lift_angle) + " needs pitch_limit >= 2 lift_angle = " +
           std::to_string(2 * b.lift_angle) + " (a lifted wheel bends its own pitch joint by -2 lift_angle)");
  b.velocity_limit = r.number("velocity_limit", b.velocity_limit, Range::open_closed(0, max_velocity_limit()),
                              "yaw |goal velocity| limit, written to Velocity Limit (44) [rad/s]");
  b.pitch_speed = r.number("pitch_speed", b.pitch_speed, Range::closed(0, max_velocity_limit()),
                           "Profile Velocity of the pitch joints [rad/s] (0: Velocity Limit)");
  b.retries = r.integer("retries", b.retries, 0, 10, "extra attempts of a bus transaction after a transient fault");
  b.watchdog = r.number("watchdog", b.watchdog, Range::closed(0, 127 * dynamixel::xh430::kWatchdogUnitS),
                        "Bus Watchdog: the servos stop this long after the last packet [s]; 0 off, else >= 2 dt");

  b.latency_allowance = r.number("latency_allowance", b.latency_allowance, Range::closed(0, 1),
                                 "added to every reply timeout [s] (the USB adapter's latency timer)");
  b.return_delay = r.integer("return_delay", b.return_delay, 0, 254, "Return Delay Time (9) written at start [2 us]");
  b.fast_read = r.boolean("fast_read", b.fast_read, "try Fast Sync Read (falls back to Sync Read)");
  b.max_missed = r.integer("max_missed", b.max_missed, 1, 1000000, "consecutive missed deadlines that stop the loop, exit 7");
  b.start_tolerance = r.number("start_tolerance", b.start_tolerance, Range::open_closed(0, kPi<double>),
                               "homing = false: |measured - [initial] phi| allowed at start [rad]");
  b.homing = r.boolean("homing", b.homing, "move to the start shape before the experiment");
  b.homing_speed = r.number("homing_speed", b.homing_speed, Range::open_closed(0, max_velocity_limit()),
                            "homing: largest joint speed [rad/s], <= velocity_limit");
  if (b.homing_speed > b.velocity_limit)
    r.fail("[bus] homing_speed = " + std::to_string(b.homing_speed) + " must be <= velocity_limit = " +
           std::to_string(b.velocity_limit) + " rad/s");
  b.homing_tolerance = r.number("homing_tolerance", b.homing_tolerance, Range::closed(0.01, 0.5),
                                "homing: arrived when every |joint - target| <= this [rad]");  // >= 0.01: gain x tol above half a velocity step
  b.homing_timeout = r.number("homing_timeout", b.homing_timeout, Range::closed(0, 600),
                              "homing: time limit [s]; 0 = 2 x largest distance / homing_speed + 2 s");
  b.spin = r.number("spin", b.spin, Range::closed(0, 0.002),
                    "real time: sleep to this long before a deadline, then spin to it [s], < dt");
  b.realtime_priority = r.integer("realtime_priority", b.realtime_priority, 0, 99,
                                 "real time: SCHED_FIFO priority asked for at start; 0 = none");
  b.lock_memory = r.boolean("lock_memory", b.lock_memory, "real time: mlockall and a pre-faulted stack at start");
  b.log_thread = r.boolean("log_thread", b.log_thread, "log.csv through a ring and a writer thread");
  b.yaw_limit = r.number("yaw_limit", b.yaw_limit, Range::closed(0, 100),
                         "stop when a measured |phi_i| exceeds this, exit 9 [rad]; 0 = off");
  b.reboot_on_error = r.boolean("reboot_on_error", b.reboot_on_error,
                                "reboot a servo on a recoverable error (overload, input voltage, expired watchdog) "
                                "and continue, instead of stopping");
  b.max_reboots = r.integer("max_reboots", b.max_reboots, 1, 100, "reboot_on_error: reboots in one run before an error stops it");
  b.reboot_timeout = r.number("reboot_timeout", b.reboot_timeout, Range::closed(0.1, 10),
                              "reboot_on_error: how long a rebooted servo may stay silent [s]");
  b.emulator_acceleration = r.number("emulator_acceleration", b.emulator_acceleration, Range::closed(0, 1e6),
                                     "--emulate: acceleration limit of the emulated outputs [rad/s^2]; 0 none");
  b.emulator_latency_allowance = r.number("emulator_latency_allowance", b.emulator_latency_allowance, Range::closed(0, 1),
                                          "--emulate: the latency allowance used instead [s]");
  r.finish();
  // The checks against the control period apply to a config that has a bus: every config of snake-controller
  // (check_bus_timing again at its start), and any config with a [bus] table. A simulation with a fine dt and no
  // bus is not refused for the bus's defaults.
  if (r.present()) check_bus_timing(b, dt);
  return b;
}

/// The Bus Watchdog (98) value for `seconds` (20 ms units, rounded up so the servos never stop sooner).
inline int watchdog_units(double seconds) {
  if (seconds <= 0) return 0;
  return std::min(127, static_cast<int>(std::ceil(seconds / dynamixel::xh430::kWatchdogUnitS - 1e-9)));
}

}  // namespace snakecpp::firmware
