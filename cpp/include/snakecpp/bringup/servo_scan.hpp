#pragma once
/// \file bringup/servo_scan.hpp
/// Finding the servos of a new robot: at each X-series baud rate, one broadcast Ping (or a Ping per ID of a range),
/// and for every servo that answers its rate, ID, model number, model name and firmware (`snake-bringup scan`).
///
/// Tutorial
/// --------
///     using namespace snakecpp::bringup;
///     dynamixel::Bus bus;  dynamixel::BusOptions bo;  bo.serial.baud = 57600;
///     bus.open("/dev/ttyUSB0", bo);
///     ScanRange range;                                      // every rate, every ID, by broadcast Ping
///     std::vector<FoundServo> found = scan_servos(bus, range);
///     for (const FoundServo& s : found) std::cout << describe_found(s) << "\n";
///     // "baud 57600  id   1  model 1040  XH430-V350  firmware 46"
///     std::cout << found_json(found);                       // the same as one JSON document
///
/// Why every rate: a servo from the factory runs at 57600 bit/s with ID 1, one taken from another robot at whatever
/// rate that robot used, and a servo only hears a master at its own rate. The scan leaves the port at the last rate
/// it tried.
///
/// \warning Two servos with one ID at one rate answer a Ping at the same time: their replies collide and neither is
/// seen (or one, garbled, is dropped by its CRC). Connect new servos one by one and give each its ID (set-id) first.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "snakecpp/bringup/bringup_error.hpp"
#include "snakecpp/dynamixel/bus.hpp"
#include "snakecpp/dynamixel/control_table.hpp"
#include "snakecpp/dynamixel/servo_models.hpp"

namespace snakecpp::bringup {

/// Which rates and IDs a scan tries.
struct ScanRange {
  std::vector<int> bauds;  ///< rates to try, each an X-series rate; empty: every one (xh430::kBaudRates)
  int first = 0;           ///< first ID of a Ping per ID (with `per_id`)
  int last = 252;          ///< last ID of a Ping per ID
  bool per_id = false;     ///< Ping each ID in [first, last] instead of one broadcast Ping per rate
};

/// One servo that answered.
struct FoundServo {
  int baud = 0;                    ///< the rate it answered at [bit/s]
  int id = 0;                      ///< its ID
  std::uint16_t model_number = 0;  ///< Model Number (0) as Ping reports it
  int firmware = 0;                ///< Firmware Version (6)
};

/// How long a broadcast Ping at `baud` listens [s]: every ID 0..252 may answer in turn, each after its Return Delay
/// Time (at most 254 x 2 us) with a 14-byte status packet, plus the port's latency allowance.
inline double broadcast_window_s(int baud, double latency_allowance_s) {
  const double per_reply = 14 * 10.0 / baud + 254 * dynamixel::xh430::kReturnDelayUnitS;
  return (dynamixel::kMaxId + 1) * per_reply + latency_allowance_s;
}

/// The model's name, or "unknown model N (not accepted by snake-controller)" for a model servo_models.hpp does not
/// list (its control table may differ from the XH430-V350-R's at the addresses the project uses).
inline std::string model_description(std::uint16_t number) {
  if (const dynamixel::ServoModel* m = dynamixel::find_servo_model(number)) return m->name;
  return "unknown model " + std::to_string(number) + " (not accepted by snake-controller)";
}

/// Pings `id` at the port's rate and returns what it reports, if it answers with a model servo_models.hpp accepts:
/// the check every bring-up command makes before it writes to a servo. `who` names the servo in the messages
/// ("--id 3", "joint 3 (yaw phi_1, servo 3)").
/// \throws BringupError (refused) when nobody answers or the model is not accepted.
inline dynamixel::PingInfo require_servo(dynamixel::Bus& bus, int id, const std::string& who) {
  dynamixel::PingInfo info;
  const dynamixel::BusStatus st = bus.ping(static_cast<std::uint8_t>(id), &info);
  if (!st.ok())
    throw BringupError(BringupExit::kRefused, who + ": no servo answers at " + std::to_string(bus.port().baud()) +
                                                  " bit/s (" + st.message() +
                                                  "); `snake-bringup scan` lists the servos at every rate");
  if (!dynamixel::find_servo_model(info.model_number))
    throw BringupError(BringupExit::kRefused, who + ": servo reports " + model_description(info.model_number) +
                                                  "; accepted: " + dynamixel::accepted_models() +
                                                  "; nothing was written");
  return info;
}

/// Pings at every rate of `range` and returns the servos that answered, by rate (in the order tried), then ID.
/// \throws std::invalid_argument for a rate that is not an X-series rate or an ID range outside 0..252,
/// std::system_error if the port refuses a rate.
inline std::vector<FoundServo> scan_servos(dynamixel::Bus& bus, const ScanRange& range) {
  using dynamixel::xh430::kBaudRates;
  std::vector<int> bauds = range.bauds;
  if (bauds.empty()) bauds.assign(kBaudRates.begin(), kBaudRates.end());
  for (int b : bauds)
    if (dynamixel::xh430::baud_index(b) < 0)
      throw std::invalid_argument("--baud " + std::to_string(b) +
                                  " is not an X-series rate: need 9600, 57600, 115200, 1000000, 2000000, 3000000, "
                                  "4000000 or 4500000");
  if (range.per_id && (range.first < 0 || range.last > dynamixel::kMaxId || range.first > range.last))
    throw std::invalid_argument("--first " + std::to_string(range.first) + " --last " + std::to_string(range.last) +
                                ": need 0 <= first <= last <= 252");
  std::vector<FoundServo> found;
  for (int b : bauds) {
    bus.port().set_baud(b);
    const std::vector<dynamixel::PingInfo> replies =
        range.per_id ? bus.scan(static_cast<std::uint8_t>(range.first), static_cast<std::uint8_t>(range.last))
                     : bus.broadcast_ping(broadcast_window_s(b, bus.port().latency_allowance_s()));
    for (const dynamixel::PingInfo& p : replies) found.push_back(FoundServo{b, p.id, p.model_number, p.firmware});
  }
  return found;
}

/// "baud 57600  id   1  model 1040  XH430-V350  firmware 46": one line of `snake-bringup scan`.
inline std::string describe_found(const FoundServo& s) {
  char head[96];
  std::snprintf(head, sizeof head, "baud %d  id %3d  model %d  ", s.baud, s.id, s.model_number);
  return head + model_description(s.model_number) + "  firmware " + std::to_string(s.firmware);
}

/// The servos found as one JSON document: {"servos": [{"baud": B, "id": I, "model_number": M, "model": "NAME",
/// "accepted": true|false, "firmware": F}, ...]} ("model" is the name, or the unknown-model text).
inline std::string found_json(const std::vector<FoundServo>& found) {
  std::string out = "{\"servos\": [";
  for (std::size_t k = 0; k < found.size(); ++k) {
    const FoundServo& s = found[k];
    out += (k ? ", " : "") + std::string("{\"baud\": ") + std::to_string(s.baud) + ", \"id\": " + std::to_string(s.id) +
           ", \"model_number\": " + std::to_string(s.model_number) + ", \"model\": \"" + model_description(s.model_number) +
           "\", \"accepted\": " + (dynamixel::find_servo_model(s.model_number) ? "true" : "false") +
           ", \"firmware\": " + std::to_string(s.firmware) + "}";
  }
  return out + "]}\n";
}

}  // namespace snakecpp::bringup
