#pragma once
/// \file bus_status.hpp
/// The outcome of a bus transaction as a value: which fault (if any), which servo, its error byte, and how
/// many transmissions it took. Every Bus call returns one instead of throwing, because a control loop has to
/// decide per cycle whether a fault is worth a retry, a safe stop, or only a log line.
///
/// Tutorial
/// --------
///     using namespace snakecpp::dynamixel;
///     BusStatus st = bus.ping(5);
///     if (!st.ok()) {
///       std::fprintf(stderr, "%s\n", st.message().c_str());   // "servo 5: timeout, no status packet (...)"
///       if (st.transient()) ...                                  // the driver already retried; try next cycle
///       else ...                                                 // the servo answered "no": do not insist
///     } else if (st.alert()) {
///       ...  // the instruction was executed, but the servo has a hardware error: read address 70, reboot
///     }
///
/// Faults. Timeout (no status packet in time) and Corrupt (bytes arrived but no valid packet: CRC mismatch,
/// garbage) are transient and retried, and so is a servo's CRC Error (the instruction was damaged on the way
/// in); the other servo errors (Access, Data Range, ...) are answers, and asking again gets the same answer.
/// An alert bit (hardware error) does not fail the call: `st.ok()` stays true and `st.alert()` tells. A port
/// that fails (Fault::kPort: an I/O error, e.g. the adapter unplugged) is not retried, and not thrown either: the
/// caller decides, as for any other fault (a control loop runs its safe stop, which reports what it could reach).
#include <cstdint>
#include <cstring>
#include <string>

#include "snakecpp/dynamixel/protocol.hpp"

namespace snakecpp::dynamixel {

/// What went wrong in a bus transaction.
enum class Fault : std::uint8_t {
  kNone,        ///< a valid status packet (or none was due)
  kTimeout,     ///< no status packet before the deadline
  kCorrupt,     ///< bytes arrived but no valid packet (CRC mismatch, garbage, truncated)
  kServoError,  ///< the servo answered with an error number (see BusStatus::error)
  kBadReply,    ///< a valid packet of the wrong shape (e.g. a fast reply with unexpected IDs)
  kPort,        ///< the serial port itself failed (an I/O error: the adapter unplugged, the device gone)
};

/// Name of a fault.
constexpr const char* fault_name(Fault f) {
  switch (f) {
    case Fault::kNone: return "ok";
    case Fault::kTimeout: return "timeout";
    case Fault::kCorrupt: return "corrupt reply";
    case Fault::kServoError: return "servo error";
    case Fault::kBadReply: return "unexpected reply";
    case Fault::kPort: return "port error";
  }
  return "?";
}

/// The outcome of one driver call.
struct BusStatus {
  Fault fault = Fault::kNone;  ///< what went wrong, if anything
  std::uint8_t id = 0;         ///< the servo concerned (the first failing one for group calls)
  std::uint8_t error = 0;      ///< error byte of its status packet (alert bit 0x80, error number 1..7)
  std::uint8_t instruction = 0;///< the instruction sent
  int attempts = 0;            ///< transmissions made (1 + retries used)
  int os_error = 0;            ///< Fault::kPort: the errno of the failed read or write

  /// True unless the call failed (an alert alone is not a failure).
  bool ok() const { return fault == Fault::kNone; }
  /// Whether the servo reported a hardware error (alert bit).
  bool alert() const { return (error & kErrorAlert) != 0; }
  /// Whether a retry may succeed (timeouts, corrupt replies, the servo's CRC Error).
  bool transient() const {
    return fault == Fault::kTimeout || fault == Fault::kCorrupt || fault == Fault::kBadReply ||
           (fault == Fault::kServoError && error_code(error) == ErrorCode::kCrc);
  }
  /// A sentence naming the servo and the fault, e.g. "servo 5: timeout, no status packet (3 attempts)".
  std::string message() const {
    std::string s = (id == kBroadcastId ? std::string("broadcast") : "servo " + std::to_string(id)) + ": ";
    switch (fault) {
      case Fault::kNone: s += alert() ? "ok, but hardware alert (read Hardware Error Status, address 70; reboot to clear)" : "ok"; break;
      case Fault::kTimeout: s += "timeout, no status packet"; break;
      case Fault::kCorrupt: s += "corrupt reply (CRC mismatch or garbage)"; break;
      case Fault::kServoError: s += error_name(error_code(error)); if (alert()) s += " + hardware alert"; break;
      case Fault::kBadReply: s += "unexpected reply shape"; break;
      case Fault::kPort:
        s += std::string("the serial port failed: ") + std::strerror(os_error) +
             " (the USB adapter unplugged or powered off, or the device gone)";
        break;
    }
    s += " (instruction 0x";
    const char* hex = "0123456789ABCDEF";
    s += hex[instruction >> 4];
    s += hex[instruction & 15];
    s += ", " + std::to_string(attempts) + (attempts == 1 ? " attempt)" : " attempts)");
    return s;
  }
};

/// What a Ping returns.
struct PingInfo {
  std::uint8_t id = 0;            ///< servo ID
  std::uint16_t model_number = 0; ///< 1040 for the XH430-V350-R
  std::uint8_t firmware = 0;      ///< firmware version (Fast Sync Read needs 45 or later on X430)
};

}  // namespace snakecpp::dynamixel
