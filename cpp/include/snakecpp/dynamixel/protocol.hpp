#pragma once
/// \file dynamixel/protocol.hpp
/// Constants of Dynamixel Protocol 2.0: header, IDs, instructions, the error byte of status packets, and the
/// bits of Hardware Error Status. Source: ROBOTIS e-Manual, "DYNAMIXEL Protocol 2.0".
///
/// Tutorial
/// --------
///     using namespace snakecpp::dynamixel;
///     std::uint8_t err = 0x84;                   // error byte of a status packet
///     bool alert = err & kErrorAlert;           // true: read Hardware Error Status (70) to see why
///     auto code = error_code(err);              // ErrorCode::kDataRange
///     std::puts(error_name(code));              // "Data Range Error"
///
/// \warning The alert bit is not a failure of the instruction: the instruction was processed, but the servo
/// has a hardware fault (and, for the faults selected in Shutdown (63), has turned its torque off).
#include <cstdint>

namespace snakecpp::dynamixel {

/// First three header bytes; the fourth (reserved) byte is 0x00.
inline constexpr std::uint8_t kHeader0 = 0xFF;
inline constexpr std::uint8_t kHeader1 = 0xFF;
inline constexpr std::uint8_t kHeader2 = 0xFD;
inline constexpr std::uint8_t kReserved = 0x00;
/// The stuffing byte: "FF FF FD" inside a packet body is sent as "FF FF FD FD".
inline constexpr std::uint8_t kStuffing = 0xFD;
/// Header (4) + ID (1) + length (2): bytes before the instruction.
inline constexpr int kPrefixBytes = 7;
/// Bytes of a packet besides its parameters: prefix (7) + instruction (1) + CRC (2).
inline constexpr int kInstructionOverhead = 10;
/// Bytes of a status packet besides its data: prefix (7) + instruction (1) + error (1) + CRC (2).
inline constexpr int kStatusOverhead = 11;

/// Broadcast ID: every servo executes the instruction.
inline constexpr std::uint8_t kBroadcastId = 0xFE;
/// Largest servo ID (0..252 are usable; 253 and 255 would collide with the header).
inline constexpr std::uint8_t kMaxId = 252;

/// Instruction byte (e-Manual, Protocol 2.0, "Instruction").
enum class Instruction : std::uint8_t {
  kPing = 0x01,          ///< existence, model number, firmware
  kRead = 0x02,          ///< read a control-table range
  kWrite = 0x03,         ///< write a control-table range
  kRegWrite = 0x04,      ///< register a write, executed on Action
  kAction = 0x05,        ///< execute registered writes
  kFactoryReset = 0x06,  ///< restore the factory control table
  kReboot = 0x08,        ///< restart (clears hardware errors)
  kClear = 0x10,         ///< reset multi-turn information
  kStatus = 0x55,        ///< the instruction byte of every status packet
  kSyncRead = 0x82,      ///< same range from many servos, one status packet each
  kSyncWrite = 0x83,     ///< same range to many servos
  kFastSyncRead = 0x8A,  ///< same range from many servos, one combined status packet
  kBulkRead = 0x92,      ///< a range per servo, one status packet each
  kBulkWrite = 0x93,     ///< a range per servo
  kFastBulkRead = 0x9A,  ///< a range per servo, one combined status packet
};

/// Bit 7 of the error byte: the servo has a hardware error (see Hardware Error Status, address 70).
inline constexpr std::uint8_t kErrorAlert = 0x80;

/// Bits 0..6 of the error byte: why the instruction was not processed.
enum class ErrorCode : std::uint8_t {
  kNone = 0,         ///< processed
  kResultFail = 1,   ///< failed to process the instruction
  kInstruction = 2,  ///< undefined instruction, or Action without Reg Write
  kCrc = 3,          ///< CRC of the instruction packet did not match
  kDataRange = 4,    ///< value outside the item's minimum/maximum
  kDataLength = 5,   ///< data shorter than the item (e.g. 2 bytes of a 4-byte item)
  kDataLimit = 6,    ///< value outside a limit item (e.g. Goal Velocity beyond Velocity Limit)
  kAccess = 7,       ///< read-only / undefined address, or EEPROM while torque is on
};

/// The error number of an error byte (the alert bit removed).
constexpr ErrorCode error_code(std::uint8_t error_byte) { return static_cast<ErrorCode>(error_byte & 0x7F); }

/// The e-Manual's name of an error number.
constexpr const char* error_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kNone: return "no error";
    case ErrorCode::kResultFail: return "Result Fail";
    case ErrorCode::kInstruction: return "Instruction Error";
    case ErrorCode::kCrc: return "CRC Error";
    case ErrorCode::kDataRange: return "Data Range Error";
    case ErrorCode::kDataLength: return "Data Length Error";
    case ErrorCode::kDataLimit: return "Data Limit Error";
    case ErrorCode::kAccess: return "Access Error";
  }
  return "unknown error number";
}

/// Bits of Hardware Error Status (70) and of Shutdown (63) (e-Manual, XH430-V350, "Shutdown").
enum HardwareError : std::uint8_t {
  kInputVoltageError = 0x01,     ///< bit 0: input voltage outside the voltage limits
  kOverheatingError = 0x04,      ///< bit 2: internal temperature above Temperature Limit
  kMotorEncoderError = 0x08,     ///< bit 3: motor encoder malfunction
  kElectricalShockError = 0x10,  ///< bit 4: electrical shock or insufficient power
  kOverloadError = 0x20,         ///< bit 5: persistent load beyond the maximum output
};

/// A comma-separated description of the bits set in a Hardware Error Status value, into `buf`.
inline const char* hardware_error_text(std::uint8_t bits, char* buf, int size) {
  static constexpr struct { std::uint8_t bit; const char* name; } kNames[] = {
      {kInputVoltageError, "Input Voltage Error"},   {kOverheatingError, "Overheating Error"},
      {kMotorEncoderError, "Motor Encoder Error"},   {kElectricalShockError, "Electrical Shock Error"},
      {kOverloadError, "Overload Error"}};
  int pos = 0;
  if (size <= 0) return buf;
  buf[0] = '\0';
  for (const auto& n : kNames) {
    if (!(bits & n.bit)) continue;
    for (const char* s = (pos ? ", " : ""); *s && pos < size - 1; ++s) buf[pos++] = *s;
    for (const char* s = n.name; *s && pos < size - 1; ++s) buf[pos++] = *s;
  }
  buf[pos] = '\0';
  return buf;
}

}  // namespace snakecpp::dynamixel
