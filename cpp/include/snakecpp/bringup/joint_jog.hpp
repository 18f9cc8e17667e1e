#pragma once
/// \file bringup/joint_jog.hpp
/// Moving one joint by hand-given speed, to see that it turns the way the config says: velocity mode, a speed
/// refused above the config's and the model's limits, a stop before the config's joint limit, and on every way out
/// the same stop (Goal Velocity 0, torque off, both read back) (`snake-bringup jog`).
///
/// Tutorial
/// --------
///     using namespace snakecpp;
///     const firmware::JointMap map(cfg.robot.n, cfg.bus);
///     bringup::JointJog jog(bus, map, cfg.bus, cfg.robot.joint_limit, /*slot=*/2);   // joint 3 = phi_1
///     jog.identify();                                 // Ping, model check; jog.limits() now known
///     jog.check_speed(0.3);                           // BringupError naming the limit if 0.3 rad/s is too fast
///     jog.start(0.3);                                 // velocity mode, torque on, Bus Watchdog armed
///     bringup::JogStop why = jog.run(0.3, /*duration_s=*/2.0, [] { return bringup::JogRequest::kNone; });
///     jog.stop();                                     // Goal Velocity 0, torque off, read back
///
/// Limits. Speed: the smaller of [bus] velocity_limit and the model's no-load speed (servo_models.hpp). Angle: a yaw
/// joint stops at |phi| = [bus] yaw_limit (when it is set, else [robot] joint_limit), a pitch joint at
/// [bus] pitch_limit, checked every cycle two cycles ahead; a joint already at its limit may only move back.
///
/// Why the Bus Watchdog is armed even when [bus] watchdog = 0: if this program dies between two cycles (killed, the
/// computer hangs), nobody would send the stop; the servo stops itself 0.1 s after the last packet.
///
/// \warning The joint leaves the Operating Mode it had (pitch joints run in position mode under snake-controller):
/// snake-controller sets every mode again at its start.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>

#include "snakecpp/bringup/bringup_error.hpp"
#include "snakecpp/bringup/servo_scan.hpp"
#include "snakecpp/dynamixel/driver.hpp"
#include "snakecpp/dynamixel/servo_models.hpp"
#include "snakecpp/firmware/bus_config.hpp"
#include "snakecpp/firmware/joint_map.hpp"

namespace snakecpp::bringup {

/// Why a jog ended.
enum class JogStop {
  kDuration,    ///< --duration passed
  kKey,         ///< the e-stop key (space or q)
  kJointLimit,  ///< the joint reached the config's limit
  kSignal,      ///< SIGINT or SIGTERM
  kBusFault,    ///< a read or write failed
};

/// "duration", "e-stop key", "joint limit", "signal", "bus fault".
inline const char* jog_stop_name(JogStop s) {
  switch (s) {
    case JogStop::kDuration: return "duration";
    case JogStop::kKey: return "e-stop key";
    case JogStop::kJointLimit: return "joint limit";
    case JogStop::kSignal: return "signal";
    case JogStop::kBusFault: return "bus fault";
  }
  return "?";
}

/// What the caller asks for between two cycles.
enum class JogRequest { kNone, kKey, kSignal };

/// The limits of one jog, each with the setting it comes from (for messages).
struct JogLimits {
  double speed = 0;         ///< largest |speed| [rad/s]
  std::string speed_from;   ///< e.g. "[bus] velocity_limit" or "the XM430-W350's no-load speed"
  double angle = 0;         ///< largest |joint angle| [rad]
  std::string angle_from;   ///< e.g. "[bus] yaw_limit"
};

/// One joint, jogged.
class JointJog {
 public:
  static constexpr double kPeriodS = 0.02;         ///< one read and one write per 20 ms
  static constexpr double kMinWatchdogS = 0.1;     ///< the Bus Watchdog armed while jogging, at least
  static constexpr int kStopAttempts = 3;          ///< attempts per stop write and read-back

  /// Slot `slot` of `map` on the open `bus`, with the [bus] settings `cfg` and the config's yaw joint limit
  /// ([robot] joint_limit). \throws BringupError (kUsage) for a slot outside the chain.
  JointJog(dynamixel::Bus& bus, const firmware::JointMap& map, const firmware::BusConfig& cfg, double yaw_joint_limit,
           int slot)
      : bus_(bus), map_(map), cfg_(cfg), slot_(slot), id_(0) {
    if (slot < 0 || slot >= map.joints())
      throw BringupError(BringupExit::kUsage, "--joint " + std::to_string(slot + 1) + " is out of range: need 1.." +
                                                  std::to_string(map.joints()) + " (joint 1 = phi_0 at the head)");
    id_ = map.id(slot);
    const bool yaw = firmware::JointMap::is_yaw(slot);
    limits_.speed = cfg.velocity_limit;
    limits_.speed_from = "[bus] velocity_limit";
    if (yaw) {
      limits_.angle = cfg.yaw_limit > 0 ? cfg.yaw_limit : yaw_joint_limit;
      limits_.angle_from = cfg.yaw_limit > 0 ? "[bus] yaw_limit" : "[robot] joint_limit ([bus] yaw_limit = 0)";
    } else {
      limits_.angle = cfg.pitch_limit;
      limits_.angle_from = "[bus] pitch_limit";
    }
  }

  /// Pings the servo (it must answer with an accepted model) and lowers the speed limit to the model's no-load speed.
  /// \throws BringupError (kRefused) naming the joint.
  const dynamixel::ServoModel& identify() {
    model_ = dynamixel::find_servo_model(require_servo(bus_, id_, map_.describe(slot_)).model_number);
    if (model_->no_load_speed < limits_.speed) {
      limits_.speed = model_->no_load_speed;
      limits_.speed_from = std::string("the ") + model_->name + "'s no-load speed at " +
                           std::to_string(model_->nominal_voltage).substr(0, 4) + " V";
    }
    return *model_;
  }
  /// The limits (the speed limit includes the model's after identify()).
  const JogLimits& limits() const { return limits_; }

  /// \throws BringupError (kRefused) unless 0 < |speed| <= limits().speed, naming the limit and where it comes from.
  void check_speed(double speed) const {
    if (!std::isfinite(speed) || speed == 0 || std::abs(speed) > limits_.speed + 1e-12)
      throw BringupError(BringupExit::kRefused, "--speed " + num(speed) + " rad/s is out of range: need 0 < |speed| <= " +
                                                    num(limits_.speed) + " rad/s (" + limits_.speed_from + ")");
  }

  /// Velocity mode, Velocity Limit, Goal Velocity 0, torque on, Bus Watchdog armed. Refuses (nothing moved, torque
  /// off) when the joint is already at its limit in the direction of `speed`. \throws BringupError.
  void start(double speed) {
    check_speed(speed);
    using namespace dynamixel;
    set("Torque Enable", 0);
    set("Bus Watchdog", 0);  // clears an expired watchdog (-1) of an earlier run
    set("Operating Mode", xh430::kVelocityMode);
    units_ = std::clamp(static_cast<int>(std::floor(limits_.speed / xh430::velocity_to_rad_s(1) + 1e-9)), 1, 1023);
    set("Velocity Limit", units_);
    set("Goal Velocity", 0);
    if (!read_angle())
      throw BringupError(BringupExit::kBusFault, map_.describe(slot_) + ": reading Present Position failed");
    if (ahead_of_limit(speed))
      throw BringupError(BringupExit::kRefused,
                         map_.describe(slot_) + " is at " + num(angle_) + " rad, at its limit +-" + num(limits_.angle) +
                             " rad (" + limits_.angle_from + "): jog it the other way (--speed " + num(-speed) + ")");
    start_angle_ = angle_;
    set("Torque Enable", 1);
    torque_on_ = true;
    set("Bus Watchdog", firmware::watchdog_units(std::max(cfg_.watchdog, kMinWatchdogS)));
  }

  /// Jogs at `speed` until `duration_s` has passed, the joint limit is one cycle ahead, `request` asks to stop, or a
  /// transaction fails; `progress(t, angle)` is called after each read. Does not stop the servo: call stop().
  JogStop run(double speed, double duration_s, const std::function<JogRequest()>& request,
              const std::function<void(double, double)>& progress = nullptr) {
    static const dynamixel::Item& gv = dynamixel::xh430::item("Goal Velocity");
    const std::int32_t goal = std::clamp(map_.velocity_raw(slot_, speed), -units_, units_);
    const auto t0 = std::chrono::steady_clock::now();
    for (long k = 0;; ++k) {
      const JogRequest r = request();
      if (r == JogRequest::kKey) return JogStop::kKey;
      if (r == JogRequest::kSignal) return JogStop::kSignal;
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!read_angle()) return JogStop::kBusFault;
      if (progress) progress(t, angle_);
      if (t >= duration_s) return JogStop::kDuration;
      if (ahead_of_limit(speed)) return JogStop::kJointLimit;
      const dynamixel::BusStatus st = bus_.write(id_, gv, goal);
      if (!st.ok() || st.alert()) {
        fault_ = "write Goal Velocity: " + (st.ok() ? std::string("hardware alert") : st.message());
        return JogStop::kBusFault;
      }
      std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                             std::chrono::duration<double>((k + 1) * kPeriodS)));
    }
  }

  /// Goal Velocity 0 and Torque Enable 0 (each acknowledged, kStopAttempts attempts), both read back, then the Bus
  /// Watchdog off. Never throws; true when both read back as written.
  bool stop() {
    static const dynamixel::Item& gv = dynamixel::xh430::item("Goal Velocity");
    static const dynamixel::Item& te = dynamixel::xh430::item("Torque Enable");
    static const dynamixel::Item& wd = dynamixel::xh430::item("Bus Watchdog");
    bool velocity_zero = false, torque_off = false;
    try {
      for (int a = 0; a < kStopAttempts && !velocity_zero; ++a) velocity_zero = bus_.write(id_, gv, 0).ok();
      for (int a = 0; a < kStopAttempts && !torque_off; ++a) torque_off = bus_.write(id_, te, 0).ok();
      std::int32_t v = 1, t = 1;
      bool read_v = false, read_t = false;
      for (int a = 0; a < kStopAttempts && !(read_v && read_t); ++a) {
        read_v = read_v || (bus_.read(id_, gv, &v).ok());
        read_t = read_t || (bus_.read(id_, te, &t).ok());
      }
      velocity_zero = read_v && v == 0;
      torque_off = read_t && t == 0;
      if (torque_off) bus_.write(id_, wd, 0);
      read_angle();
    } catch (const std::exception&) {
      // the port itself failed: the armed Bus Watchdog stops the servo
    }
    torque_on_ = !torque_off;
    return velocity_zero && torque_off;
  }

  /// The joint angle of the last read [rad].
  double angle() const { return angle_; }
  /// The joint angle when the jog started [rad].
  double start_angle() const { return start_angle_; }
  /// What failed, after run() returned kBusFault.
  const std::string& fault() const { return fault_; }
  /// "joint 3 (yaw phi_1, servo 3)".
  std::string describe() const { return map_.describe(slot_); }

 private:
  static std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return b;
  }
  bool read_angle() {
    static const dynamixel::Item& pp = dynamixel::xh430::item("Present Position");
    std::int32_t raw = 0;
    const dynamixel::BusStatus st = bus_.read(id_, pp, &raw);
    if (!st.ok()) {
      fault_ = "read Present Position: " + st.message();
      return false;
    }
    angle_ = map_.angle(slot_, raw);
    return true;
  }
  /// Whether two more cycles at `speed` would take the joint to or past its limit: the angle read is one cycle old
  /// when the next goal goes out, and the stop's own writes take up to another.
  bool ahead_of_limit(double speed) const {
    return (speed > 0 ? angle_ : -angle_) + 2 * std::abs(speed) * kPeriodS >= limits_.angle;
  }
  void set(const char* name, std::int64_t value) {
    const dynamixel::BusStatus st = bus_.write(id_, name, value);
    if (!st.ok())
      throw BringupError(BringupExit::kBusFault, map_.describe(slot_) + ": write " + name + " = " +
                                                     std::to_string(value) + " failed (" + st.message() + ")");
  }

  dynamixel::Bus& bus_;                          ///< the driver
  const firmware::JointMap& map_;                ///< joints <-> servos
  firmware::BusConfig cfg_;                      ///< [bus]
  int slot_;                                     ///< the joint
  std::uint8_t id_;                              ///< its servo
  JogLimits limits_;                             ///< speed and angle limits
  const dynamixel::ServoModel* model_ = nullptr; ///< from identify()
  int units_ = 1;                                ///< Velocity Limit written [0.229 rev/min]
  double angle_ = 0;                             ///< last joint angle read [rad]
  double start_angle_ = 0;                       ///< joint angle at start() [rad]
  bool torque_on_ = false;                       ///< torque switched on by start()
  std::string fault_;                            ///< what failed
};

}  // namespace snakecpp::bringup
