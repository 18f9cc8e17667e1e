#pragma once
/// \file bringup/joint_watch.hpp
/// The robot's joints read by hand: every servo of the config's chain with its torque off, its Present Position
/// turned into the joint angle that snake-controller would see (firmware/joint_map.hpp: direction and
/// [bus] zero_offset), so that the user can move each joint and check its sense and its zero (`snake-bringup watch`).
///
/// Tutorial
/// --------
///     using namespace snakecpp;
///     const firmware::JointMap map(cfg.robot.n, cfg.bus);
///     dynamixel::Bus bus;  bus.open(cfg.bus.port, firmware::bus_options(cfg.bus));
///     bringup::JointWatch watch(bus, map, cfg.bus.fast_read);
///     watch.start();                                  // Ping + model check of every servo, then torque off
///     watch.read();                                   // one Sync Read of every Present Position
///     watch.angle(0);                                 // phi_0 [rad], as the controller measures it
///     std::cout << watch.line(0.0) << "\n";           // "t=0.000 phi_0=+0.0000 pitch_0=-0.0015 phi_1=..."
///     std::vector<double> z = bringup::straight_zero_offsets(map, watch.raw());  // [bus] zero_offset for "now is 0"
///
/// The zero offsets: a joint's angle is direction * (servo angle - zero_offset), so the offset that makes the present
/// reading the joint's zero is the present servo angle, whatever the direction. With the robot laid straight (every
/// yaw and pitch joint at 0) straight_zero_offsets() is the `[bus] zero_offset` list of the config.
///
/// \warning With the torque off nothing holds the joints: lift the robot or lay it on the floor.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "snakecpp/bringup/bringup_error.hpp"
#include "snakecpp/bringup/servo_scan.hpp"
#include "snakecpp/dynamixel/driver.hpp"
#include "snakecpp/firmware/joint_map.hpp"
#include "snakecpp/math/angles.hpp"

namespace snakecpp::bringup {

/// "phi_i" for yaw slot 2i, "pitch_i" for pitch slot 2i+1: the names of a watch line.
inline std::string joint_name(int slot) {
  return (firmware::JointMap::is_yaw(slot) ? "phi_" : "pitch_") + std::to_string(slot / 2);
}

/// The [bus] zero_offset list (slot order) that makes the present positions `raw` every joint's zero.
/// \throws BringupError (refused) naming the joint if a servo angle lies outside [-pi, pi], the key's range (a
/// multi-turn position of velocity mode: reboot the servo to bring it back into one turn).
inline std::vector<double> straight_zero_offsets(const firmware::JointMap& map, const std::vector<std::int32_t>& raw) {
  std::vector<double> z;
  for (int s = 0; s < map.joints(); ++s) {
    const double a = dynamixel::xh430::position_to_rad(raw.at(static_cast<std::size_t>(s)));
    if (std::abs(a) > kPi<double>)
      throw BringupError(BringupExit::kRefused,
                         map.describe(s) + ": servo angle " + std::to_string(a) +
                             " rad is outside [bus] zero_offset's range -pi..pi (Present Position " +
                             std::to_string(raw[static_cast<std::size_t>(s)]) +
                             " counts turns: reboot the servo to bring it into one turn, 0..4095)");
    z.push_back(a);
  }
  return z;
}

/// The joints of one robot, torque off, read on demand.
class JointWatch {
 public:
  /// The servos of `map` on the open `bus`; `fast_read`: Fast Sync Read first ([bus] fast_read).
  JointWatch(dynamixel::Bus& bus, firmware::JointMap map, bool fast_read = true)
      : bus_(bus), map_(std::move(map)), read_(dynamixel::xh430::kPresentPosition, 4, map_.ids(), fast_read),
        raw_(static_cast<std::size_t>(map_.joints()), dynamixel::xh430::kPositionCenter) {}

  /// The joint map.
  const firmware::JointMap& map() const { return map_; }

  /// Pings every servo of the chain (each must answer with an accepted model; nothing is written before all did),
  /// then writes Torque Enable = 0 to each. \throws BringupError naming the joint: kRefused for a missing servo or
  /// an unknown model, kBusFault for a torque-off write that failed.
  void start() {
    for (int s = 0; s < map_.joints(); ++s) require_servo(bus_, map_.id(s), map_.describe(s));
    for (int s = 0; s < map_.joints(); ++s) {
      const dynamixel::BusStatus st = bus_.write(map_.id(s), "Torque Enable", 0);
      if (!st.ok())
        throw BringupError(BringupExit::kBusFault, map_.describe(s) + ": Torque Enable = 0 failed (" + st.message() + ")");
    }
  }

  /// One read of every Present Position; on success raw() and angle() hold the new values.
  dynamixel::BusStatus read() {
    static const dynamixel::Item& pp = dynamixel::xh430::item("Present Position");
    const dynamixel::BusStatus st = read_.read(bus_);
    if (st.ok())
      for (int s = 0; s < map_.joints(); ++s) raw_[static_cast<std::size_t>(s)] = read_.value(static_cast<std::size_t>(s), pp);
    return st;
  }
  /// Present Position of every slot from the last successful read.
  const std::vector<std::int32_t>& raw() const { return raw_; }
  /// Joint angle of slot `s` [rad] from the last successful read (the robot's convention, as snake-controller).
  double angle(int s) const { return map_.angle(s, raw_.at(static_cast<std::size_t>(s))); }

  /// "t=0.200 phi_0=+0.1234 pitch_0=-0.0015 ...": time [s] and every joint angle [rad] in slot order.
  std::string line(double t) const {
    char buf[48];
    std::snprintf(buf, sizeof buf, "t=%.3f", t);
    std::string out = buf;
    for (int s = 0; s < map_.joints(); ++s) {
      std::snprintf(buf, sizeof buf, " %s=%+.4f", joint_name(s).c_str(), angle(s));
      out += buf;
    }
    return out;
  }

 private:
  dynamixel::Bus& bus_;               ///< the driver
  firmware::JointMap map_;            ///< joints <-> servos
  dynamixel::SyncReadGroup read_;     ///< Present Position of every servo
  std::vector<std::int32_t> raw_;     ///< last Present Position per slot
};

}  // namespace snakecpp::bringup
