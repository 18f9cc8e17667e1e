#pragma once
/// \file dynamixel/control_table.hpp
/// The control table of the ROBOTIS XH430-V350-R (model number 1040), typed: address, size, access, area,
/// value range, unit, default; and conversions between raw values and SI units.
///
/// Source: ROBOTIS e-Manual, "XH430-V350-R/T" -> "Control Table of EEPROM Area" and "Control Table of RAM
/// Area" (columns Address, Size, Data Name, Access, Default Value, Range, Unit), and the item descriptions
/// (Bus Watchdog 98: 0 off / 1..127 x 20 ms / -1 error; Shutdown 63 and Hardware Error Status 70 bits).
///
/// Tutorial
/// --------
///     using namespace snakecpp::dynamixel;
///     const Item& gp = xh430::item("Goal Position");      // also "goal_position", "GOAL-POSITION"
///     // gp.address == 116, gp.size == 4, gp.access == Access::kReadWrite
///     std::int32_t raw = xh430::rad_to_position(0.5);     // 2048 + 0.5 rad in pulses = 2374
///     double w = xh430::velocity_to_rad_s(100);           // 100 * 0.229 rev/min = 2.398 rad/s
///
/// \warning EEPROM items (address < 64) can only be written while Torque Enable (64) is 0; otherwise the
/// servo answers Access Error. Operating Mode, limits and Return Delay Time are EEPROM items.
/// \warning Ranges of Goal Velocity, Goal Position, Goal Current and Goal PWM depend on other items (the
/// limits); `min`/`max` here are the widest static bounds, `limit` names the dynamic check.
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace snakecpp::dynamixel {

/// Who may write an item.
enum class Access : std::uint8_t {
  kRead,       ///< read only (R)
  kReadWrite,  ///< read and write (RW)
};

/// Where an item lives: EEPROM items keep their value over reboot and are locked while torque is on.
enum class Area : std::uint8_t {
  kEeprom,  ///< addresses 0..63
  kRam,     ///< addresses 64 and up
};

/// A value check that depends on other items (answered with Data Limit Error when violated).
enum class Limit : std::uint8_t {
  kNone,          ///< only the static range
  kVelocity,      ///< |value| <= Velocity Limit (44)
  kPosition,      ///< Min Position Limit (52) <= value <= Max Position Limit (48) in position mode
  kCurrent,       ///< |value| <= Current Limit (38)
  kPwm,           ///< |value| <= PWM Limit (36)
};

/// One control-table item.
struct Item {
  const char* name;        ///< e-Manual data name ("Goal Position")
  std::uint16_t address;   ///< first byte
  std::uint8_t size;       ///< bytes: 1, 2 or 4
  Access access;           ///< R or RW
  std::int64_t min;        ///< smallest valid value (Data Range Error below)
  std::int64_t max;        ///< largest valid value (Data Range Error above)
  std::int64_t initial;    ///< factory default (the value after Factory Reset / at power-on for RAM)
  bool is_signed;          ///< whether the raw bytes are two's complement
  Limit limit;             ///< dynamic check (Data Limit Error)
  const char* unit;        ///< e-Manual unit ("0.229 rev/min"), "" if none
  /// The area of this item.
  constexpr Area area() const { return address < 64 ? Area::kEeprom : Area::kRam; }
};

namespace xh430 {

/// Model number of the XH430-V350-R, as Ping and Model Number (0) report it.
inline constexpr std::uint16_t kModelNumber = 1040;
/// Highest control-table address (Indirect Data 56).
inline constexpr std::uint16_t kTableSize = 662;
/// Encoder pulses per revolution (12-bit absolute encoder).
inline constexpr double kPulsesPerRev = 4096.0;
/// Raw position of the output's centre (180 degrees); the zero of rad_to_position / position_to_rad.
inline constexpr std::int32_t kPositionCenter = 2048;
/// One unit of velocity items: 0.229 rev/min.
inline constexpr double kVelocityUnitRpm = 0.229;
/// One unit of Profile Acceleration: 214.577 rev/min^2.
inline constexpr double kAccelerationUnitRpm2 = 214.577;
/// One unit of current items: 1.34 mA.
inline constexpr double kCurrentUnitA = 1.34e-3;
/// One unit of Return Delay Time: 2 microseconds.
inline constexpr double kReturnDelayUnitS = 2e-6;
/// One unit of Bus Watchdog: 20 milliseconds.
inline constexpr double kWatchdogUnitS = 20e-3;
/// Extended Position mode range of Goal Position (+-256 revolutions).
inline constexpr std::int64_t kExtendedPositionMax = 1048575;

/// Operating Mode (11) values.
enum OperatingMode : std::uint8_t {
  kCurrentMode = 0,           ///< current (torque) control
  kVelocityMode = 1,          ///< velocity control (the snake's yaw joints)
  kPositionMode = 3,          ///< position control within one turn (the snake's pitch joints)
  kExtendedPositionMode = 4,  ///< multi-turn position control
  kCurrentPositionMode = 5,   ///< current-based position control
  kPwmMode = 16,              ///< PWM (voltage) control
};

/// Item addresses, for code that needs compile-time constants.
enum Address : std::uint16_t {
  kModelNumberAddr = 0, kModelInformation = 2, kFirmwareVersion = 6, kId = 7, kBaudRate = 8,
  kReturnDelayTime = 9, kDriveMode = 10, kOperatingMode = 11, kSecondaryId = 12, kProtocolType = 13,
  kHomingOffset = 20, kMovingThreshold = 24, kTemperatureLimit = 31, kMaxVoltageLimit = 32,
  kMinVoltageLimit = 34, kPwmLimit = 36, kCurrentLimit = 38, kVelocityLimit = 44, kMaxPositionLimit = 48,
  kMinPositionLimit = 52, kShutdown = 63, kTorqueEnable = 64, kLed = 65, kStatusReturnLevel = 68,
  kRegisteredInstruction = 69, kHardwareErrorStatus = 70, kVelocityIGain = 76, kVelocityPGain = 78,
  kPositionDGain = 80, kPositionIGain = 82, kPositionPGain = 84, kFeedforward2ndGain = 88,
  kFeedforward1stGain = 90, kBusWatchdog = 98, kGoalPwm = 100, kGoalCurrent = 102, kGoalVelocity = 104,
  kProfileAcceleration = 108, kProfileVelocity = 112, kGoalPosition = 116, kRealtimeTick = 120, kMoving = 122,
  kMovingStatus = 123, kPresentPwm = 124, kPresentCurrent = 126, kPresentVelocity = 128,
  kPresentPosition = 132, kVelocityTrajectory = 136, kPositionTrajectory = 140, kPresentInputVoltage = 144,
  kPresentTemperature = 146, kIndirectAddress1 = 168, kIndirectData1 = 224, kIndirectAddress29 = 578,
  kIndirectData29 = 634,
};

/// Baud Rate (8) index -> bits per second (e-Manual, "Baud Rate(8)").
inline constexpr std::array<int, 8> kBaudRates = {9600, 57600, 115200, 1000000, 2000000, 3000000, 4000000, 4500000};

/// The Baud Rate (8) index of `baud`, or -1 if the servo cannot run at that rate.
constexpr int baud_index(int baud) {
  for (int i = 0; i < static_cast<int>(kBaudRates.size()); ++i)
    if (kBaudRates[static_cast<std::size_t>(i)] == baud) return i;
  return -1;
}

/// The named items (indirect addresses/data are handled by address, see is_indirect_*).
inline constexpr Item kItems[] = {
    // EEPROM area (e-Manual "Control Table of EEPROM Area")
    {"Model Number", 0, 2, Access::kRead, 0, 65535, 1040, false, Limit::kNone, ""},
    {"Model Information", 2, 4, Access::kRead, 0, 4294967295LL, 0, false, Limit::kNone, ""},
    {"Firmware Version", 6, 1, Access::kRead, 0, 255, 46, false, Limit::kNone, ""},
    {"ID", 7, 1, Access::kReadWrite, 0, 252, 1, false, Limit::kNone, ""},
    {"Baud Rate", 8, 1, Access::kReadWrite, 0, 7, 1, false, Limit::kNone, ""},
    {"Return Delay Time", 9, 1, Access::kReadWrite, 0, 254, 250, false, Limit::kNone, "2 usec"},
    {"Drive Mode", 10, 1, Access::kReadWrite, 0, 1, 0, false, Limit::kNone, ""},
    {"Operating Mode", 11, 1, Access::kReadWrite, 0, 16, 3, false, Limit::kNone, ""},
    {"Secondary ID", 12, 1, Access::kReadWrite, 0, 255, 255, false, Limit::kNone, ""},
    {"Protocol Type", 13, 1, Access::kReadWrite, 1, 2, 2, false, Limit::kNone, ""},
    {"Homing Offset", 20, 4, Access::kReadWrite, -1044479, 1044479, 0, true, Limit::kNone, "1 pulse"},
    {"Moving Threshold", 24, 4, Access::kReadWrite, 0, 1023, 10, false, Limit::kNone, "0.229 rev/min"},
    {"Temperature Limit", 31, 1, Access::kReadWrite, 0, 100, 80, false, Limit::kNone, "1 degC"},
    {"Max Voltage Limit", 32, 2, Access::kReadWrite, 110, 300, 300, false, Limit::kNone, "0.1 V"},
    {"Min Voltage Limit", 34, 2, Access::kReadWrite, 110, 300, 110, false, Limit::kNone, "0.1 V"},
    {"PWM Limit", 36, 2, Access::kReadWrite, 0, 885, 885, false, Limit::kNone, "0.113 %"},
    {"Current Limit", 38, 2, Access::kReadWrite, 0, 689, 689, false, Limit::kNone, "1.34 mA"},
    {"Velocity Limit", 44, 4, Access::kReadWrite, 0, 1023, 135, false, Limit::kNone, "0.229 rev/min"},
    {"Max Position Limit", 48, 4, Access::kReadWrite, 0, 4095, 4095, false, Limit::kNone, "1 pulse"},
    {"Min Position Limit", 52, 4, Access::kReadWrite, 0, 4095, 0, false, Limit::kNone, "1 pulse"},
    {"Shutdown", 63, 1, Access::kReadWrite, 0, 255, 52, false, Limit::kNone, ""},
    // RAM area (e-Manual "Control Table of RAM Area")
    {"Torque Enable", 64, 1, Access::kReadWrite, 0, 1, 0, false, Limit::kNone, ""},
    {"LED", 65, 1, Access::kReadWrite, 0, 1, 0, false, Limit::kNone, ""},
    {"Status Return Level", 68, 1, Access::kReadWrite, 0, 2, 2, false, Limit::kNone, ""},
    {"Registered Instruction", 69, 1, Access::kRead, 0, 1, 0, false, Limit::kNone, ""},
    {"Hardware Error Status", 70, 1, Access::kRead, 0, 255, 0, false, Limit::kNone, ""},
    {"Velocity I Gain", 76, 2, Access::kReadWrite, 0, 16383, 1920, false, Limit::kNone, ""},
    {"Velocity P Gain", 78, 2, Access::kReadWrite, 0, 16383, 100, false, Limit::kNone, ""},
    {"Position D Gain", 80, 2, Access::kReadWrite, 0, 16383, 0, false, Limit::kNone, ""},
    {"Position I Gain", 82, 2, Access::kReadWrite, 0, 16383, 0, false, Limit::kNone, ""},
    {"Position P Gain", 84, 2, Access::kReadWrite, 0, 16383, 800, false, Limit::kNone, ""},
    {"Feedforward 2nd Gain", 88, 2, Access::kReadWrite, 0, 16383, 0, false, Limit::kNone, ""},
    {"Feedforward 1st Gain", 90, 2, Access::kReadWrite, 0, 16383, 0, false, Limit::kNone, ""},
    // Bus Watchdog: 0 off (and clears the error), 1..127 x 20 ms, the servo itself writes -1 on expiry.
    {"Bus Watchdog", 98, 1, Access::kReadWrite, 0, 127, 0, true, Limit::kNone, "20 msec"},
    {"Goal PWM", 100, 2, Access::kReadWrite, -885, 885, 0, true, Limit::kPwm, "0.113 %"},
    {"Goal Current", 102, 2, Access::kReadWrite, -689, 689, 0, true, Limit::kCurrent, "1.34 mA"},
    {"Goal Velocity", 104, 4, Access::kReadWrite, -1023, 1023, 0, true, Limit::kVelocity, "0.229 rev/min"},
    {"Profile Acceleration", 108, 4, Access::kReadWrite, 0, 32767, 0, false, Limit::kNone, "214.577 rev/min^2"},
    {"Profile Velocity", 112, 4, Access::kReadWrite, 0, 32767, 0, false, Limit::kNone, "0.229 rev/min"},
    {"Goal Position", 116, 4, Access::kReadWrite, -kExtendedPositionMax, kExtendedPositionMax, 2048, true,
     Limit::kPosition, "1 pulse"},
    {"Realtime Tick", 120, 2, Access::kRead, 0, 32767, 0, false, Limit::kNone, "1 msec"},
    {"Moving", 122, 1, Access::kRead, 0, 1, 0, false, Limit::kNone, ""},
    {"Moving Status", 123, 1, Access::kRead, 0, 255, 0, false, Limit::kNone, ""},
    {"Present PWM", 124, 2, Access::kRead, -885, 885, 0, true, Limit::kNone, "0.113 %"},
    {"Present Current", 126, 2, Access::kRead, -32768, 32767, 0, true, Limit::kNone, "1.34 mA"},
    {"Present Velocity", 128, 4, Access::kRead, -2147483648LL, 2147483647LL, 0, true, Limit::kNone, "0.229 rev/min"},
    {"Present Position", 132, 4, Access::kRead, -2147483648LL, 2147483647LL, 2048, true, Limit::kNone, "1 pulse"},
    {"Velocity Trajectory", 136, 4, Access::kRead, -2147483648LL, 2147483647LL, 0, true, Limit::kNone, "0.229 rev/min"},
    {"Position Trajectory", 140, 4, Access::kRead, -2147483648LL, 2147483647LL, 2048, true, Limit::kNone, "1 pulse"},
    {"Present Input Voltage", 144, 2, Access::kRead, 0, 65535, 240, false, Limit::kNone, "0.1 V"},
    {"Present Temperature", 146, 1, Access::kRead, 0, 255, 30, false, Limit::kNone, "1 degC"},
};

/// Number of named items.
inline constexpr int kItemCount = static_cast<int>(sizeof(kItems) / sizeof(kItems[0]));

/// Whether `address` is one byte of Indirect Address 1..56 (each a 2-byte item, range 64..661).
constexpr bool is_indirect_address(std::uint16_t address) {
  return (address >= 168 && address < 224) || (address >= 578 && address < 634);
}
/// Whether `address` is Indirect Data 1..56 (1 byte each, standing for the byte the matching Indirect
/// Address points at).
constexpr bool is_indirect_data(std::uint16_t address) {
  return (address >= 224 && address < 252) || (address >= 634 && address < 662);
}
/// The Indirect Address item (first byte) that maps Indirect Data at `data_address`.
constexpr std::uint16_t indirect_address_of(std::uint16_t data_address) {
  return data_address < 252 ? static_cast<std::uint16_t>(168 + 2 * (data_address - 224))
                            : static_cast<std::uint16_t>(578 + 2 * (data_address - 634));
}

/// Canonical form of a name: lower case, spaces and dashes as underscores ("Goal Position" -> "goal_position").
inline std::string normalize_name(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) out.push_back((c == ' ' || c == '-') ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  return out;
}

/// The item named `name` (any case; spaces, dashes or underscores), or nullptr.
inline const Item* find_item(const std::string& name) {
  const std::string key = normalize_name(name);
  for (const Item& it : kItems)
    if (normalize_name(it.name) == key) return &it;
  return nullptr;
}

/// The item named `name`. \throws std::invalid_argument naming the unknown item.
inline const Item& item(const std::string& name) {
  if (const Item* it = find_item(name)) return *it;
  throw std::invalid_argument("unknown XH430-V350-R control-table item '" + name +
                              "' (use an e-Manual data name such as 'Goal Position' or 'present_velocity')");
}

/// The named item that starts at `address`, or nullptr.
inline const Item* item_at(std::uint16_t address) {
  for (const Item& it : kItems)
    if (it.address == address) return &it;
  return nullptr;
}

/// The named item that contains byte `address`, or nullptr.
inline const Item* item_containing(std::uint16_t address) {
  for (const Item& it : kItems)
    if (address >= it.address && address < it.address + it.size) return &it;
  return nullptr;
}

/// Checks `value` against the static range of `it`. \throws std::invalid_argument naming item and range.
inline void check_range(const Item& it, std::int64_t value) {
  if (value < it.min || value > it.max)
    throw std::invalid_argument(std::string(it.name) + " = " + std::to_string(value) + " is out of range: need " +
                                std::to_string(it.min) + " <= value <= " + std::to_string(it.max) +
                                (it.unit[0] ? std::string(" (unit ") + it.unit + ")" : std::string()));
}

/// Raw position (pulses) -> joint angle in rad, 0 at kPositionCenter (no homing offset, no direction).
constexpr double position_to_rad(std::int32_t pulses) {
  return (pulses - kPositionCenter) * (2.0 * 3.14159265358979323846 / kPulsesPerRev);
}
/// Joint angle in rad -> nearest raw position (pulses).
inline std::int32_t rad_to_position(double rad) {
  return static_cast<std::int32_t>(std::lround(rad * kPulsesPerRev / (2.0 * 3.14159265358979323846))) + kPositionCenter;
}
/// Raw velocity (0.229 rev/min units) -> rad/s.
constexpr double velocity_to_rad_s(std::int32_t raw) { return raw * kVelocityUnitRpm * 2.0 * 3.14159265358979323846 / 60.0; }
/// rad/s -> nearest raw velocity (0.229 rev/min units).
inline std::int32_t rad_s_to_velocity(double rad_s) {
  return static_cast<std::int32_t>(std::lround(rad_s * 60.0 / (2.0 * 3.14159265358979323846 * kVelocityUnitRpm)));
}
/// Raw Profile Acceleration (214.577 rev/min^2 units) -> rad/s^2.
constexpr double acceleration_to_rad_s2(std::int64_t raw) {
  return raw * kAccelerationUnitRpm2 * 2.0 * 3.14159265358979323846 / 3600.0;
}

}  // namespace xh430
}  // namespace snakecpp::dynamixel
