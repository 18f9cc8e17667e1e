#pragma once
/// \file firmware/joint_bus.hpp
/// The robot's 2n-1 servos as the loop sees them: the start-up checks, one read and one write per cycle, and
/// the safe stop.
///
/// Tutorial
/// --------
///     dynamixel::Bus bus;  bus.open(port, bus_options(bus_cfg));
///     JointBus joints(bus, JointMap(n, bus_cfg), bus_cfg);
///     joints.start();                             // throws StartError naming the joint and the reason
///     for (;;) {
///       BusStatus st = joints.read();             // one Fast Sync Read of Present Position (falls back)
///       joints.phi();  joints.pitch();            // joint angles [rad]
///       st = joints.write(u, pitch_goal);         // one Sync Write: yaw Goal Velocity + pitch Goal Position
///     }
///     joints.safe_stop();                         // velocities 0, torque off (broadcast, then each servo)
///
/// Start-up (start()), for every servo in joint order: Ping (model number must be 1040, XH430-V350-R), torque
/// off, Hardware Error Status must be 0, Return Delay Time, Operating Mode (velocity for yaw joints, position for
/// pitch joints), Velocity Limit, Profile Velocity of the pitch joints, Indirect Address 1..4 -> the four bytes
/// of the joint's goal (Goal Velocity 104 on yaw servos, Goal Position 116 on pitch servos), Goal Position = the
/// present position, torque on, Bus Watchdog. Any refusal throws StartError; nothing moves before every servo
/// passed.
///
/// One write per cycle: because Indirect Data 1..4 (224) of every servo stands for its own goal, one Sync Write of
/// 4 bytes per servo carries the yaw velocities and the pitch positions together (docs/dynamixel.md).
///
/// \warning Every command is range-checked here, whatever the caller passes: a non-finite velocity becomes 0,
/// velocities are clamped to [bus] velocity_limit (and so to the Velocity Limit written at start), pitch goals to
/// +-[bus] pitch_limit and to the servo's Min/Max Position Limit. A NaN never reaches a servo.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/dynamixel/control_table.hpp"
#include "snakecpp/dynamixel/driver.hpp"
#include "snakecpp/firmware/bus_config.hpp"
#include "snakecpp/firmware/joint_map.hpp"
#include "snakecpp/firmware/stop_cause.hpp"
#include "snakecpp/types.hpp"

namespace snakecpp::firmware {

/// A start-up check failed (the message names the joint, the servo and the reason).
struct StartError : std::runtime_error {
  /// A refusal for `cause` (kStartRefused, or kWrongModel for a model-number mismatch).
  explicit StartError(const std::string& what, StopCause why = StopCause::kStartRefused)
      : std::runtime_error(what), cause(why) {}
  StopCause cause;  ///< the exit cause it maps to
};

/// The driver settings for a [bus] section.
inline dynamixel::BusOptions bus_options(const BusConfig& b) {
  dynamixel::BusOptions o;
  o.serial.baud = b.baud;
  o.serial.latency_allowance_s = b.latency_allowance;
  o.retries = b.retries;
  return o;
}

/// What the safe stop achieved.
struct SafeStopReport {
  bool zero_sent = false;              ///< the zero-velocity Sync Write went out
  bool broadcast_sent = false;         ///< the broadcast Torque Enable = 0 went out
  std::vector<int> confirmed;          ///< servo IDs that acknowledged Torque Enable = 0
  std::vector<int> unconfirmed;        ///< servo IDs that did not answer (lost, or powered off)
};

/// The servos of one robot on one bus.
class JointBus {
 public:
  /// The servos of `map` on `bus` with the [bus] settings `cfg`. The bus must be open.
  JointBus(dynamixel::Bus& bus, JointMap map, const BusConfig& cfg)
      : bus_(bus), map_(std::move(map)), cfg_(cfg),
        read_(dynamixel::xh430::kPresentPosition, 4, map_.ids(), cfg.fast_read),
        write_(dynamixel::xh430::kIndirectData1, 4, map_.ids()),
        raw_pos_(static_cast<std::size_t>(map_.joints()), 0),
        min_pos_(static_cast<std::size_t>(map_.joints()), 0),
        max_pos_(static_cast<std::size_t>(map_.joints()), 4095) {
    phi_ = VectorN<double>::Zero(map_.n());
    pitch_ = VectorN<double>::Zero(map_.n() - 1);
    last_pitch_goal_ = VectorN<double>::Zero(map_.n() - 1);
    vel_units_ = std::min(1023, static_cast<int>(std::floor(cfg.velocity_limit / dynamixel::xh430::velocity_to_rad_s(1) + 1e-9)));
    vel_units_ = std::max(vel_units_, 1);
  }

  /// The joint map.
  const JointMap& map() const { return map_; }
  /// The driver.
  dynamixel::Bus& bus() { return bus_; }
  /// The read group (fast/plain statistics).
  const dynamixel::SyncReadGroup& read_group() const { return read_; }
  /// Largest |Goal Velocity| sent, in servo units (the Velocity Limit written at start).
  int velocity_limit_units() const { return vel_units_; }
  /// Whether start() completed (torque is on).
  bool started() const { return started_; }

  /// Runs the start-up checks and settings (see the file comment). \throws StartError naming joint and reason.
  void start() {
    using namespace dynamixel;
    const int m = map_.joints();
    for (int s = 0; s < m; ++s) {
      const std::uint8_t id = map_.id(s);
      PingInfo info;
      BusStatus st = bus_.ping(id, &info);
      if (!st.ok()) refuse(s, "no answer to Ping: " + st.message());
      // Every servo is checked before anything is written: a wrong model never gets its torque switched on.
      if (info.model_number != xh430::kModelNumber)
        throw StartError("start refused: wrong servo model: " + map_.describe(s) + ": servo " + std::to_string(id) +
                             " reports model number " + std::to_string(info.model_number) + ", expected " +
                             std::to_string(xh430::kModelNumber) +
                             " (XH430-V350-R); nothing was written, torque stays off on every servo",
                         StopCause::kWrongModel);
    }
    for (int s = 0; s < m; ++s) {
      const std::uint8_t id = map_.id(s);
      const bool yaw = JointMap::is_yaw(s);
      set(s, "Torque Enable", 0);
      std::int32_t hw = 0;
      check(s, bus_.read(id, "Hardware Error Status", &hw), "read Hardware Error Status");
      if (hw != 0)
        refuse(s, "Hardware Error Status = " + std::to_string(hw) + " (reboot the servo to clear it, then check why)");
      set(s, "Bus Watchdog", 0);  // clears an expired watchdog (-1) left by a previous run
      set(s, "Return Delay Time", cfg_.return_delay);
      set(s, "Operating Mode", yaw ? xh430::kVelocityMode : xh430::kPositionMode);
      set(s, "Velocity Limit", vel_units_);
      if (!yaw) {
        const int pv = cfg_.pitch_speed > 0 ? std::max(1, xh430::rad_s_to_velocity(cfg_.pitch_speed)) : 0;
        set(s, "Profile Velocity", std::min(pv, vel_units_));
        std::int32_t lo = 0, hi = 4095;
        check(s, bus_.read(id, "Min Position Limit", &lo), "read Min Position Limit");
        check(s, bus_.read(id, "Max Position Limit", &hi), "read Max Position Limit");
        min_pos_[static_cast<std::size_t>(s)] = lo;
        max_pos_[static_cast<std::size_t>(s)] = hi;
      }
      // Indirect Address 1..4 -> the goal bytes of this joint (one write of four 2-byte items).
      const std::uint16_t goal = yaw ? xh430::kGoalVelocity : xh430::kGoalPosition;
      std::uint8_t ia[8];
      for (int k = 0; k < 4; ++k) put_le(ia + 2 * k, static_cast<std::uint32_t>(goal + k), 2);
      check(s, bus_.write(id, xh430::kIndirectAddress1, ia, 8), "write Indirect Address 1..4");
    }
    bus_.set_return_delay_s(cfg_.return_delay * xh430::kReturnDelayUnitS);
    // Hold the pitch joints where they are, then torque on, then arm the watchdog.
    const BusStatus rs = read_.read(bus_);
    if (!rs.ok()) throw StartError("start refused: reading the joints failed: " + rs.message());
    for (int s = 0; s < m; ++s) {
      raw_pos_[static_cast<std::size_t>(s)] = read_.value(static_cast<std::size_t>(s), xh430::item("Present Position"));
      if (!JointMap::is_yaw(s)) set(s, "Goal Position", clamp_position(s, raw_pos_[static_cast<std::size_t>(s)]));
      else set(s, "Goal Velocity", 0);
    }
    for (int s = 0; s < m; ++s) set(s, "Torque Enable", 1);
    started_ = true;
    for (int s = 0; s < m; ++s) set(s, "Bus Watchdog", watchdog_units(cfg_.watchdog));
    convert();
    last_pitch_goal_ = pitch_;
  }

  /// One read of every joint (Fast Sync Read of Present Position, falling back to Sync Read). On success phi()
  /// and pitch() hold the new angles. An alert (hardware error) does not fail the status: check st.alert().
  dynamixel::BusStatus read() {
    const dynamixel::BusStatus st = read_.read(bus_);
    if (st.ok()) {
      for (int s = 0; s < map_.joints(); ++s) raw_pos_[static_cast<std::size_t>(s)] = get_raw(s);
      convert();
    }
    return st;
  }
  /// Yaw angles phi_0..phi_{n-1} of the last successful read [rad].
  const VectorN<double>& phi() const { return phi_; }
  /// Pitch angles of wheels 0..n-2 of the last successful read [rad].
  const VectorN<double>& pitch() const { return pitch_; }
  /// The first servo (slot order) whose error byte in the last read carries the alert bit, or -1.
  int alert_slot() const {
    for (int s = 0; s < map_.joints(); ++s)
      if (read_.error(static_cast<std::size_t>(s)) & dynamixel::kErrorAlert) return s;
    return -1;
  }

  /// The Goal Velocity raw value sent for joint velocity `u` of yaw joint `i`: 0 for a non-finite u, clamped
  /// to the velocity limit.
  std::int32_t velocity_command(int i, double u) const {
    if (!std::isfinite(u)) return 0;
    const double lim = vel_units_ * dynamixel::xh430::velocity_to_rad_s(1);
    return std::clamp(map_.velocity_raw(JointMap::yaw_index(i), std::clamp(u, -lim, lim)), -vel_units_, vel_units_);
  }
  /// The Goal Position raw value sent for pitch angle `a` of wheel `i`: 0 rad for a non-finite a, clamped to
  /// +-pitch_limit and to the servo's position limits.
  std::int32_t pitch_command(int i, double a) const {
    if (!std::isfinite(a)) a = 0;
    a = std::clamp(a, -cfg_.pitch_limit, cfg_.pitch_limit);
    const int s = JointMap::pitch_index(i);
    return clamp_position(s, map_.position_raw(s, a));
  }

  /// One Sync Write of the yaw goal velocities `u` (n) and the pitch goal positions `pitch_goal` (n-1) [rad].
  dynamixel::BusStatus write(const VectorN<double>& u, const VectorN<double>& pitch_goal) {
    using namespace dynamixel;
    static const Item& gv = xh430::item("Goal Velocity");
    static const Item& gp = xh430::item("Goal Position");
    for (int i = 0; i < map_.n(); ++i)
      write_.set(static_cast<std::size_t>(JointMap::yaw_index(i)), gv, velocity_command(i, u(i)));
    for (int i = 0; i < map_.n() - 1; ++i) {
      write_.set(static_cast<std::size_t>(JointMap::pitch_index(i)), gp, pitch_command(i, pitch_goal(i)));
      last_pitch_goal_(i) = pitch_goal(i);
    }
    return write_.write(bus_);
  }

  /// The safe stop: one Sync Write with every yaw velocity 0 (pitch goals held), a broadcast Torque Enable = 0,
  /// then Torque Enable = 0 to each servo with its acknowledgement (one attempt each, so a lost servo costs one
  /// timeout). Never throws.
  SafeStopReport safe_stop() {
    using namespace dynamixel;
    SafeStopReport rep;
    try {
      VectorN<double> zero = VectorN<double>::Zero(map_.n());
      rep.zero_sent = write(zero, last_pitch_goal_).ok();
      const std::uint8_t off = 0;
      rep.broadcast_sent = bus_.write(kBroadcastId, xh430::kTorqueEnable, &off, 1).ok();
      const int saved = bus_.options().retries;
      bus_.set_retries(0);
      for (int s = 0; s < map_.joints(); ++s) {
        const BusStatus st = bus_.write(map_.id(s), xh430::kTorqueEnable, &off, 1);
        // An error answer (e.g. the alert of an overloaded servo) still proves the servo heard it.
        (st.ok() || st.fault == Fault::kServoError ? rep.confirmed : rep.unconfirmed).push_back(map_.id(s));
      }
      bus_.set_retries(saved);
    } catch (const std::exception&) {
      // The port itself failed (e.g. the adapter was unplugged): the servos' watchdog stops them.
    }
    started_ = false;
    return rep;
  }

 private:
  [[noreturn]] void refuse(int s, const std::string& why) const {
    throw StartError("start refused: " + map_.describe(s) + ": " + why);
  }
  void check(int s, const dynamixel::BusStatus& st, const std::string& what) const {
    if (!st.ok()) refuse(s, what + " failed: " + st.message());
    if (st.alert()) refuse(s, what + ": hardware alert (read Hardware Error Status, reboot the servo)");
  }
  void set(int s, const char* name, std::int64_t value) {
    check(s, bus_.write(map_.id(s), name, value), std::string("write ") + name + " = " + std::to_string(value));
  }
  std::int32_t get_raw(int s) const {
    return dynamixel::get_value(read_.data(static_cast<std::size_t>(s)), 4, true);
  }
  std::int32_t clamp_position(int s, std::int32_t raw) const {
    return std::clamp(raw, min_pos_[static_cast<std::size_t>(s)], max_pos_[static_cast<std::size_t>(s)]);
  }
  void convert() {
    for (int i = 0; i < map_.n(); ++i) phi_(i) = map_.angle(JointMap::yaw_index(i), raw_pos_[static_cast<std::size_t>(JointMap::yaw_index(i))]);
    for (int i = 0; i < map_.n() - 1; ++i)
      pitch_(i) = map_.angle(JointMap::pitch_index(i), raw_pos_[static_cast<std::size_t>(JointMap::pitch_index(i))]);
  }

  dynamixel::Bus& bus_;                 ///< the driver
  JointMap map_;                        ///< joints <-> servos
  BusConfig cfg_;                       ///< [bus]
  dynamixel::SyncReadGroup read_;       ///< Present Position of every servo
  dynamixel::SyncWriteGroup write_;     ///< Indirect Data 1..4 = each servo's goal
  std::vector<std::int32_t> raw_pos_;   ///< last Present Position per slot
  std::vector<std::int32_t> min_pos_;   ///< Min Position Limit per slot (pitch)
  std::vector<std::int32_t> max_pos_;   ///< Max Position Limit per slot (pitch)
  VectorN<double> phi_;                 ///< yaw angles
  VectorN<double> pitch_;               ///< pitch angles
  VectorN<double> last_pitch_goal_;     ///< pitch goals of the last write (held by the safe stop)
  int vel_units_ = 1;                   ///< Velocity Limit in servo units
  bool started_ = false;                ///< torque is on
};

}  // namespace snakecpp::firmware
