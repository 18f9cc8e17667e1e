#pragma once
/// \file bringup/bus_identity.hpp
/// Giving a servo its place on the robot's bus: a new ID (7) or a new Baud Rate (8), each refused when it would put
/// two servos with one ID on the bus, and each verified afterwards by a Ping (`snake-bringup set-id`, `set-baud`).
///
/// Tutorial
/// --------
///     using namespace snakecpp::bringup;
///     dynamixel::Bus bus;  dynamixel::BusOptions bo;  bo.serial.baud = 57600;
///     bus.open("/dev/ttyUSB0", bo);
///     IdentityChange c = set_servo_id(bus, 1, 5);     // servo 1 becomes 5; BringupError if 5 already answers
///     c = set_servo_baud(bus, 5, 4000000);            // servo 5 moves to 4 Mbit/s; the port follows it
///
/// The steps of both: the servo must answer a Ping at the port's rate with a model servo_models.hpp accepts (an
/// unknown model may keep ID and Baud Rate elsewhere in its table); nobody may answer as the new identity (set-id:
/// the new ID at this rate; set-baud: the same ID at the new rate); then Torque Enable = 0 (EEPROM items are locked
/// while the torque is on), the write, and a Ping as the new identity (which must report the same model) while the
/// old identity no longer answers.
///
/// Why the write's own status packet does not count: after a write of ID the servo may answer as its new ID, and
/// after a write of Baud Rate its answer may come at either rate; the driver, listening for the old identity, can
/// miss either. The Ping afterwards is the verification.
///
/// \warning Only the rate of the port is checked for a duplicate ID: a servo with the new ID at another rate is not
/// seen. Scan every rate first (scan_servos).
#include <cstdint>
#include <string>

#include "snakecpp/bringup/bringup_error.hpp"
#include "snakecpp/bringup/servo_scan.hpp"
#include "snakecpp/dynamixel/bus.hpp"
#include "snakecpp/dynamixel/control_table.hpp"
#include "snakecpp/dynamixel/servo_models.hpp"

namespace snakecpp::bringup {

/// What a change did.
struct IdentityChange {
  int id = 0;                      ///< the servo's ID afterwards
  int baud = 0;                    ///< its rate afterwards [bit/s]
  std::uint16_t model_number = 0;  ///< its model, reported by the verifying Ping
  int firmware = 0;                ///< its firmware
};

namespace detail {

/// Whether `id` answers a Ping at the port's rate (one attempt with the bus's retries).
inline bool answers(dynamixel::Bus& bus, int id, dynamixel::PingInfo* info = nullptr) {
  return bus.ping(static_cast<std::uint8_t>(id), info).ok();
}

/// Torque off, then one write of `value` at `address` without retries (a retry would go to the old identity, see
/// the file comment). A servo error in the answer (e.g. Access Error) throws; silence does not.
inline void write_identity_item(dynamixel::Bus& bus, int id, std::uint16_t address, std::uint8_t value,
                                const std::string& what) {
  const dynamixel::BusStatus off = bus.write(static_cast<std::uint8_t>(id), "Torque Enable", 0);
  if (!off.ok())
    throw BringupError(BringupExit::kBusFault, "servo " + std::to_string(id) + ": Torque Enable = 0 failed (" +
                                                   off.message() + "); " + what + " not written");
  const int saved = bus.options().retries;
  bus.set_retries(0);
  const dynamixel::BusStatus st = bus.write(static_cast<std::uint8_t>(id), address, &value, 1);
  bus.set_retries(saved);
  if (!st.ok() && st.fault != dynamixel::Fault::kTimeout && st.fault != dynamixel::Fault::kCorrupt)
    throw BringupError(BringupExit::kBusFault, "servo " + std::to_string(id) + ": writing " + what + " failed (" +
                                                   st.message() + ")");
}

}  // namespace detail

/// Gives servo `old_id` (at the port's rate) the ID `new_id`. \throws BringupError: kUsage for an ID outside 0..252
/// or new = old; kRefused if `old_id` does not answer (or is of an unknown model) or `new_id` already answers;
/// kBusFault if the write fails or afterwards `new_id` does not answer as the same model, or `old_id` still does.
inline IdentityChange set_servo_id(dynamixel::Bus& bus, int old_id, int new_id) {
  for (const auto& [arg, v] : {std::pair<const char*, int>{"--id", old_id}, {"--new-id", new_id}})
    if (v < 0 || v > dynamixel::kMaxId)
      throw BringupError(BringupExit::kUsage, std::string(arg) + " " + std::to_string(v) + " is out of range: need 0..252");
  if (old_id == new_id)
    throw BringupError(BringupExit::kUsage, "--new-id " + std::to_string(new_id) + " is the servo's ID already");
  const dynamixel::PingInfo old_info = require_servo(bus, old_id, "--id " + std::to_string(old_id));
  dynamixel::PingInfo other;
  if (detail::answers(bus, new_id, &other))
    throw BringupError(BringupExit::kRefused,
                       "--new-id " + std::to_string(new_id) + ": servo " + std::to_string(new_id) + " (" +
                           model_description(other.model_number) + ") already answers at " +
                           std::to_string(bus.port().baud()) +
                           " bit/s: two servos with one ID cannot be told apart; choose a free ID (0..252, see scan)");
  detail::write_identity_item(bus, old_id, dynamixel::xh430::kId, static_cast<std::uint8_t>(new_id),
                              "ID = " + std::to_string(new_id));
  dynamixel::PingInfo now;
  if (!detail::answers(bus, new_id, &now) || now.model_number != old_info.model_number)
    throw BringupError(BringupExit::kBusFault, "set-id: after writing ID = " + std::to_string(new_id) + " to servo " +
                                                   std::to_string(old_id) + ", no servo " + std::to_string(new_id) +
                                                   " of model " + std::to_string(old_info.model_number) + " answers");
  if (detail::answers(bus, old_id))
    throw BringupError(BringupExit::kBusFault, "set-id: servo " + std::to_string(old_id) +
                                                   " still answers after its ID was written " + std::to_string(new_id) +
                                                   ": there may have been two servos with ID " + std::to_string(old_id));
  return IdentityChange{new_id, bus.port().baud(), now.model_number, now.firmware};
}

/// Moves servo `id` from the port's rate to `new_baud` and leaves the port at `new_baud`. \throws BringupError:
/// kUsage for a rate that is not an X-series rate or is the current one; kRefused if `id` does not answer (or is
/// of an unknown model) or a servo `id` already answers at `new_baud`; kBusFault if afterwards it does not answer
/// at `new_baud`, or still answers at the old rate.
inline IdentityChange set_servo_baud(dynamixel::Bus& bus, int id, int new_baud) {
  const int index = dynamixel::xh430::baud_index(new_baud);
  if (index < 0)
    throw BringupError(BringupExit::kUsage, "--new-baud " + std::to_string(new_baud) +
                                                " is not an X-series rate: need 9600, 57600, 115200, 1000000, "
                                                "2000000, 3000000, 4000000 or 4500000");
  const int old_baud = bus.port().baud();
  if (new_baud == old_baud)
    throw BringupError(BringupExit::kUsage, "--new-baud " + std::to_string(new_baud) + " is the rate of --baud already");
  if (id < 0 || id > dynamixel::kMaxId)
    throw BringupError(BringupExit::kUsage, "--id " + std::to_string(id) + " is out of range: need 0..252");
  const dynamixel::PingInfo info = require_servo(bus, id, "--id " + std::to_string(id));
  bus.port().set_baud(new_baud);
  dynamixel::PingInfo other;
  const bool taken = detail::answers(bus, id, &other);
  bus.port().set_baud(old_baud);
  if (taken)
    throw BringupError(BringupExit::kRefused,
                       "--new-baud " + std::to_string(new_baud) + ": a servo with ID " + std::to_string(id) + " (" +
                           model_description(other.model_number) + ") already answers at " + std::to_string(new_baud) +
                           " bit/s: moving servo " + std::to_string(id) +
                           " there would put two servos with one ID on that bus; give one of them another ID first");
  detail::write_identity_item(bus, id, dynamixel::xh430::kBaudRate, static_cast<std::uint8_t>(index),
                              "Baud Rate = " + std::to_string(index) + " (" + std::to_string(new_baud) + " bit/s)");
  const bool still_old = detail::answers(bus, id);
  bus.port().set_baud(new_baud);
  dynamixel::PingInfo now;
  if (!detail::answers(bus, id, &now) || now.model_number != info.model_number)
    throw BringupError(BringupExit::kBusFault, "set-baud: after writing Baud Rate = " + std::to_string(index) +
                                                   " to servo " + std::to_string(id) + ", it does not answer at " +
                                                   std::to_string(new_baud) + " bit/s");
  if (still_old)
    throw BringupError(BringupExit::kBusFault, "set-baud: servo " + std::to_string(id) + " answers at " +
                                                   std::to_string(new_baud) + " bit/s but still at " +
                                                   std::to_string(old_baud) + " bit/s too: two servos with ID " +
                                                   std::to_string(id) + "?");
  return IdentityChange{id, new_baud, now.model_number, now.firmware};
}

}  // namespace snakecpp::bringup
