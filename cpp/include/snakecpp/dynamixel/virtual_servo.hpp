#pragma once
/// \file dynamixel/virtual_servo.hpp
/// One emulated XH430-V350-R: its control table (with the servo's write rules), its output dynamics, its
/// hardware-error shutdown and its bus watchdog. ServoChain (emulator.hpp) puts several of them on a bus.
///
/// Tutorial
/// --------
///     using namespace snakecpp::dynamixel;
///     VirtualServo s(/*id=*/1, /*baud_index=*/3);
///     std::uint8_t mode = xh430::kVelocityMode, on = 1, v[4];
///     s.write(xh430::kOperatingMode, &mode, 1);               // ErrorCode::kNone (torque is off)
///     s.write(xh430::kTorqueEnable, &on, 1);
///     put_le(v, 100, 4);
///     s.write(xh430::kGoalVelocity, v, 4);                    // kDataLimit if beyond Velocity Limit (44)
///     s.step(0.01);                                            // 10 ms of motion toward the goal
///
/// What is modelled (and the rules the real servo applies, e-Manual XH430-V350-R):
///  - Writes are all-or-nothing: every byte must belong to a writable item, and items must be written whole
///    (Data Length Error); read-only items and undefined addresses give Access Error, and so do EEPROM items
///    (address < 64) while Torque Enable is 1; values outside an item's range give Data Range Error, Goal
///    Velocity / Goal Position / Goal Current / Goal PWM beyond their limit items give Data Limit Error.
///  - Indirect Address 1..56 / Indirect Data 1..56: a byte of Indirect Data stands for the byte its Indirect
///    Address points at (so one Sync Write can reach Goal Velocity on some servos and Goal Position on others).
///  - Velocity mode (1): the output velocity follows Goal Velocity; position modes (3, 4, 5): the output moves
///    toward Goal Position at up to Profile Velocity (or Velocity Limit when 0), braking in time. Both ramps
///    are limited by Profile Acceleration (when non-zero) and by the emulator's physical acceleration limit.
///  - Hardware errors (inject_hardware_error): bits selected by Shutdown (63) turn the torque off and make
///    every status packet carry the alert bit; only Reboot clears them (Torque Enable = 1 is refused).
///  - Bus Watchdog (98): with torque on and a value 1..127, if no instruction reaches the servo for
///    value x 20 ms it stops, Bus Watchdog reads -1 and goal items answer Data Range Error until 0 is written.
///
/// \warning Not modelled: current/PWM control (the output holds still), Drive Mode reversal, Homing Offset in
/// the position value, temperature and voltage (constant 30 degC, 24.0 V), the position PID (the output follows
/// the trapezoidal profile exactly). Time-based profiles are not modelled.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "snakecpp/dynamixel/control_table.hpp"
#include "snakecpp/dynamixel/packet.hpp"
#include "snakecpp/dynamixel/protocol.hpp"

namespace snakecpp::dynamixel {

/// One emulated XH430-V350-R.
class VirtualServo {
 public:
  /// A servo with factory defaults, ID `id`, Baud Rate index `baud_index`, output at kPositionCenter.
  VirtualServo(std::uint8_t id, int baud_index) {
    factory_defaults(true, true);
    mem_[xh430::kId] = id;
    mem_[xh430::kBaudRate] = static_cast<std::uint8_t>(baud_index);
    ram_defaults();
  }

  /// Current ID (Indirect writes of ID (7) take effect at once).
  std::uint8_t id() const { return mem_[xh430::kId]; }
  /// Baud Rate index (8).
  int baud_index() const { return mem_[xh430::kBaudRate]; }
  /// Status Return Level (68).
  int status_return_level() const { return mem_[xh430::kStatusReturnLevel]; }
  /// Return Delay Time (9) in seconds.
  double return_delay_s() const { return mem_[xh430::kReturnDelayTime] * xh430::kReturnDelayUnitS; }
  /// Whether Torque Enable (64) is 1.
  bool torque() const { return mem_[xh430::kTorqueEnable] != 0; }
  /// Hardware Error Status (70).
  std::uint8_t hardware_error() const { return mem_[xh430::kHardwareErrorStatus]; }
  /// Whether the bus watchdog has expired (Bus Watchdog reads -1).
  bool watchdog_error() const { return mem_[xh430::kBusWatchdog] == 0xFF; }
  /// Operating Mode (11).
  int operating_mode() const { return mem_[xh430::kOperatingMode]; }
  /// Output position in pulses (continuous).
  double position() const { return pos_; }
  /// Output velocity in pulses per second.
  double velocity() const { return vel_; }
  /// The status error byte for an instruction result `code` (alert bit added while a hardware error is set).
  std::uint8_t error_byte(ErrorCode code) const {
    return static_cast<std::uint8_t>(static_cast<std::uint8_t>(code) | (hardware_error() ? kErrorAlert : 0));
  }
  /// Value of a named item as stored.
  std::int32_t get(const Item& it) const { return get_value(mem_.data() + it.address, it.size, it.is_signed); }

  /// Makes the servo report `model` as its model number (Ping and Model Number, 0) from now on, also after a
  /// Factory Reset: a servo of another model on the bus, to test the controller's model check. Only the number
  /// changes; the control table and the behaviour stay the XH430-V350-R's.
  void set_model_number(std::uint16_t model) {
    model_number_ = model;
    set_raw(xh430::kModelNumberAddr, 2, model);
  }
  /// The model number reported.
  std::uint16_t model_number() const { return model_number_; }
  /// How many times Torque Enable went from 0 to 1 (by any write, direct or indirect) since construction.
  std::size_t torque_enables() const { return torque_enables_; }

  /// Sets the physical acceleration limit of the output in rad/s^2 (0 = unlimited).
  void set_max_acceleration(double rad_s2) { max_accel_ = rad_s2 > 0 ? rad_s2 * xh430::kPulsesPerRev / (2 * M_PI) : 0; }
  /// Places the output at `pulses` (test and set-up hook; the servo is at rest afterwards).
  void set_position(double pulses) {
    pos_ = pulses;
    vel_ = 0;
    publish();
    if (!torque()) set_raw(xh430::kGoalPosition, 4, static_cast<std::int64_t>(std::lround(pos_)));
  }

  /// Sets the output to `pulses` moving at `pulses_per_s`, as a plant outside the emulator measured it (the
  /// hardware-in-the-loop bench: the joint angle comes from physics, not from this servo's own model). The goals
  /// are left as they are; Present Position and Present Velocity follow at once.
  void set_output(double pulses, double pulses_per_s) {
    pos_ = pulses;
    vel_ = pulses_per_s;
    publish();
  }

  /// Read of `length` bytes at `address` into `out` (Indirect Data resolved). Returns kAccess beyond the table.
  ErrorCode read(std::uint16_t address, std::uint16_t length, std::uint8_t* out) const {
    if (static_cast<std::size_t>(address) + length > xh430::kTableSize) return ErrorCode::kAccess;
    for (std::uint16_t i = 0; i < length; ++i) out[i] = mem_[resolve(static_cast<std::uint16_t>(address + i))];
    return ErrorCode::kNone;
  }

  /// Write of `length` bytes at `address` with the servo's rules; nothing changes unless the result is kNone.
  /// `now` (seconds) restarts the watchdog interval when the watchdog is armed.
  ErrorCode write(std::uint16_t address, const std::uint8_t* data, std::uint16_t length, double now = 0.0) {
    const ErrorCode e = check_write(address, data, length);
    if (e != ErrorCode::kNone) return e;
    apply_write(address, data, length, now);
    return ErrorCode::kNone;
  }

  /// Checks a write without applying it.
  ErrorCode check_write(std::uint16_t address, const std::uint8_t* data, std::uint16_t length) const {
    if (length == 0) return ErrorCode::kDataLength;
    if (static_cast<std::size_t>(address) + length > xh430::kTableSize) return ErrorCode::kAccess;
    // Stage the resolved bytes.
    std::array<std::int16_t, xh430::kTableSize> staged;
    staged.fill(-1);
    for (std::uint16_t i = 0; i < length; ++i) staged[resolve(static_cast<std::uint16_t>(address + i))] = data[i];
    // Every staged byte must belong to an item written whole.
    for (std::uint16_t a = 0; a < xh430::kTableSize; ++a) {
      if (staged[a] < 0) continue;
      ItemView it;
      if (!view_of(a, it)) return ErrorCode::kAccess;
      if (a != it.address) continue;  // checked from the item's first byte
      std::array<std::uint8_t, 4> bytes{};
      for (int k = 0; k < it.size; ++k) {
        if (staged[static_cast<std::size_t>(a + k)] < 0) return ErrorCode::kDataLength;
        bytes[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(staged[static_cast<std::size_t>(a + k)]);
      }
      const ErrorCode e = check_value(it, get_value(bytes.data(), it.size, it.is_signed));
      if (e != ErrorCode::kNone) return e;
    }
    // An item whose first byte was not staged but a later byte was: partial write.
    for (std::uint16_t a = 0; a < xh430::kTableSize; ++a) {
      if (staged[a] < 0) continue;
      ItemView it;
      view_of(a, it);
      if (staged[it.address] < 0) return ErrorCode::kDataLength;
    }
    return ErrorCode::kNone;
  }

  /// Reg Write: checks now, stores, applied by action(). Registered Instruction (69) becomes 1.
  ErrorCode reg_write(std::uint16_t address, const std::uint8_t* data, std::uint16_t length) {
    const ErrorCode e = check_write(address, data, length);
    if (e != ErrorCode::kNone) return e;
    reg_address_ = address;
    reg_data_.assign(data, data + length);
    mem_[xh430::kRegisteredInstruction] = 1;
    return ErrorCode::kNone;
  }
  /// Action: applies the registered write (kInstruction if none is registered).
  ErrorCode action(double now) {
    if (!mem_[xh430::kRegisteredInstruction]) return ErrorCode::kInstruction;
    mem_[xh430::kRegisteredInstruction] = 0;
    return write(reg_address_, reg_data_.data(), static_cast<std::uint16_t>(reg_data_.size()), now);
  }

  /// Reboot: RAM items back to defaults (torque off, hardware error and watchdog cleared), EEPROM kept; the
  /// output keeps its angle within one turn (the multi-turn count is lost, as on the real servo).
  void reboot() {
    pos_ = std::fmod(pos_, xh430::kPulsesPerRev);
    if (pos_ < 0) pos_ += xh430::kPulsesPerRev;
    ram_defaults();
  }
  /// Factory Reset with option 0xFF (all), 0x01 (keep ID) or 0x02 (keep ID and baud). kAccess while torque
  /// is on (the EEPROM is locked), kDataRange for another option.
  ErrorCode factory_reset(std::uint8_t option) {
    if (option != 0xFF && option != 0x01 && option != 0x02) return ErrorCode::kDataRange;
    if (torque()) return ErrorCode::kAccess;
    factory_defaults(option == 0xFF, option != 0x02);
    ram_defaults();
    return ErrorCode::kNone;
  }
  /// Clear (0x10) with the multi-turn option: Present Position back into one turn (kResultFail while moving).
  ErrorCode clear_multi_turn() {
    if (std::fabs(vel_) > 0) return ErrorCode::kResultFail;
    pos_ = std::fmod(pos_, xh430::kPulsesPerRev);
    if (pos_ < 0) pos_ += xh430::kPulsesPerRev;
    publish();
    return ErrorCode::kNone;
  }

  /// Raises hardware-error bits (e.g. kOverloadError). Bits selected by Shutdown (63) turn the torque off.
  void inject_hardware_error(std::uint8_t bits) {
    mem_[xh430::kHardwareErrorStatus] |= bits;
    if (bits & mem_[xh430::kShutdown]) mem_[xh430::kTorqueEnable] = 0;
  }

  /// An instruction reached this servo at time `now` (feeds the watchdog).
  void feed_watchdog(double now) { last_instruction_ = now; }
  /// Expires an armed Bus Watchdog now (with the torque on), as a bus silent for this servo past its interval
  /// would: the servo stops and refuses goals until Bus Watchdog is written 0 (fault injection).
  void expire_watchdog() {
    if (torque() && static_cast<std::int8_t>(mem_[xh430::kBusWatchdog]) > 0) mem_[xh430::kBusWatchdog] = 0xFF;
  }

  /// Advances the output by `dt` seconds ending at time `now` (watchdog checked first).
  void step(double dt, double now) {
    const auto wd = static_cast<std::int8_t>(mem_[xh430::kBusWatchdog]);
    if (torque() && wd > 0 && now - last_instruction_ > wd * xh430::kWatchdogUnitS) mem_[xh430::kBusWatchdog] = 0xFF;
    tick_ms_ += dt * 1000.0;
    const double unit_v = xh430::kVelocityUnitRpm * xh430::kPulsesPerRev / 60.0;         // pulses/s per unit
    const double unit_a = xh430::kAccelerationUnitRpm2 * xh430::kPulsesPerRev / 3600.0;  // pulses/s^2 per unit
    const double vlimit = get_u(xh430::kVelocityLimit, 4) * unit_v;
    double accel = std::numeric_limits<double>::infinity();
    if (get_u(xh430::kProfileAcceleration, 4) > 0) accel = get_u(xh430::kProfileAcceleration, 4) * unit_a;
    if (max_accel_ > 0) accel = std::min(accel, max_accel_);
    double v_target = 0;
    const int mode = operating_mode();
    if (!torque()) {
      vel_ = 0;  // torque off: the output is left where it is
    } else {
      if (watchdog_error()) {
        v_target = 0;
      } else if (mode == xh430::kVelocityMode) {
        v_target = std::clamp(get(goal_velocity_item()) * unit_v, -vlimit, vlimit);
      } else if (mode == xh430::kPositionMode || mode == xh430::kExtendedPositionMode ||
                 mode == xh430::kCurrentPositionMode) {
        const double err = get(goal_position_item()) - pos_;
        const double pv = get_u(xh430::kProfileVelocity, 4) * unit_v;
        const double vmax = (pv > 0 && pv < vlimit) ? pv : vlimit;
        const double brake = std::isfinite(accel) ? std::sqrt(2.0 * accel * std::fabs(err)) : std::fabs(err) / dt;
        v_target = std::copysign(std::min({vmax, brake, std::fabs(err) / dt}), err);
      }
      const double dv = v_target - vel_;
      const double max_dv = std::isfinite(accel) ? accel * dt : std::fabs(dv);
      vel_ += std::clamp(dv, -max_dv, max_dv);
      const double before = pos_;
      pos_ += vel_ * dt;
      if (mode == xh430::kPositionMode || mode == xh430::kExtendedPositionMode || mode == xh430::kCurrentPositionMode) {
        const double goal = get(goal_position_item());
        if ((before - goal) * (pos_ - goal) < 0 || pos_ == goal) {  // would pass the goal in this step: arrive
          pos_ = goal;
          vel_ = 0;
        }
      }
      if (mode == xh430::kPositionMode)
        pos_ = std::clamp(pos_, static_cast<double>(get_u(xh430::kMinPositionLimit, 4)),
                          static_cast<double>(get_u(xh430::kMaxPositionLimit, 4)));
    }
    publish();
  }

 private:
  /// A writable or readable region: a named item, an Indirect Address (2 bytes) or an Indirect Data byte.
  struct ItemView {
    std::uint16_t address = 0;  ///< first byte
    int size = 1;               ///< bytes
    bool writable = false;      ///< RW
    bool eeprom = false;        ///< address < 64
    bool is_signed = false;     ///< two's complement
    std::int64_t min = 0;       ///< range
    std::int64_t max = 0;       ///< range
    Limit limit = Limit::kNone; ///< dynamic check
  };

  /// The region containing byte `a`; false for an undefined address.
  static bool view_of(std::uint16_t a, ItemView& v) {
    if (xh430::is_indirect_address(a)) {
      const std::uint16_t base = a < 224 ? 168 : 578;
      v = ItemView{static_cast<std::uint16_t>(base + ((a - base) & ~1)), 2, true, false, false, 64, 661, Limit::kNone};
      return true;
    }
    if (xh430::is_indirect_data(a)) {
      v = ItemView{a, 1, true, false, false, 0, 255, Limit::kNone};
      return true;
    }
    const Item* it = xh430::item_containing(a);
    if (!it) return false;
    v = ItemView{it->address, it->size, it->access == Access::kReadWrite, it->area() == Area::kEeprom,
                 it->is_signed, it->min, it->max, it->limit};
    return true;
  }

  /// The byte that address `a` stands for (Indirect Data -> its Indirect Address target).
  std::uint16_t resolve(std::uint16_t a) const {
    if (!xh430::is_indirect_data(a)) return a;
    const std::uint16_t ia = xh430::indirect_address_of(a);
    const std::uint16_t target = static_cast<std::uint16_t>(mem_[ia] | (mem_[ia + 1] << 8));
    if (target >= 64 && target < xh430::kTableSize && !xh430::is_indirect_data(target) &&
        !xh430::is_indirect_address(target))
      return target;
    return a;  // pointing at Indirect Data itself (the default): plain storage
  }

  /// Checks one item's new value against access, EEPROM lock, range, limits, watchdog and shutdown.
  ErrorCode check_value(const ItemView& it, std::int64_t v) const {
    if (!it.writable) return ErrorCode::kAccess;
    if (it.eeprom && torque()) return ErrorCode::kAccess;
    if (it.address == xh430::kBusWatchdog) {
      if (watchdog_error() && v != 0) return ErrorCode::kDataRange;
    }
    if (v < it.min || v > it.max) return ErrorCode::kDataRange;
    if (it.address == xh430::kOperatingMode && v != 0 && v != 1 && v != 3 && v != 4 && v != 5 && v != 16)
      return ErrorCode::kDataRange;
    if (it.limit != Limit::kNone && watchdog_error()) return ErrorCode::kDataRange;  // goals read-only
    if (it.address == xh430::kTorqueEnable && v == 1 && hardware_error()) return ErrorCode::kResultFail;
    switch (it.limit) {
      case Limit::kVelocity:
        if (std::llabs(v) > get_u(xh430::kVelocityLimit, 4)) return ErrorCode::kDataLimit;
        break;
      case Limit::kPosition:
        if (operating_mode() == xh430::kPositionMode &&
            (v < get_u(xh430::kMinPositionLimit, 4) || v > get_u(xh430::kMaxPositionLimit, 4)))
          return ErrorCode::kDataLimit;
        break;
      case Limit::kCurrent:
        if (std::llabs(v) > get_u(xh430::kCurrentLimit, 2)) return ErrorCode::kDataLimit;
        break;
      case Limit::kPwm:
        if (std::llabs(v) > get_u(xh430::kPwmLimit, 2)) return ErrorCode::kDataLimit;
        break;
      case Limit::kNone: break;
    }
    return ErrorCode::kNone;
  }

  /// Applies a checked write and its side effects.
  void apply_write(std::uint16_t address, const std::uint8_t* data, std::uint16_t length, double now) {
    const bool torque_before = torque();
    const std::uint8_t wd_before = mem_[xh430::kBusWatchdog];
    for (std::uint16_t i = 0; i < length; ++i) mem_[resolve(static_cast<std::uint16_t>(address + i))] = data[i];
    if (mem_[xh430::kBusWatchdog] != wd_before) last_instruction_ = now;
    if (!torque_before && torque()) {
      ++torque_enables_;
      vel_ = 0;
      last_instruction_ = now;
    }
  }

  /// Unsigned value of `size` bytes at `a`.
  std::int64_t get_u(std::uint16_t a, int size) const { return get_le(mem_.data() + a, size); }
  /// Stores a value without checks.
  void set_raw(std::uint16_t a, int size, std::int64_t v) { put_le(mem_.data() + a, static_cast<std::uint32_t>(v), size); }
  /// The Goal Velocity item.
  static const Item& goal_velocity_item() { return *xh430::item_at(xh430::kGoalVelocity); }
  /// The Goal Position item.
  static const Item& goal_position_item() { return *xh430::item_at(xh430::kGoalPosition); }

  /// Factory values of the EEPROM area (`reset_id`: ID back to 1; `reset_baud`: Baud Rate back to 57600).
  void factory_defaults(bool reset_id, bool reset_baud) {
    const std::uint8_t id = mem_[xh430::kId], baud = mem_[xh430::kBaudRate];
    for (const Item& it : xh430::kItems)
      if (it.area() == Area::kEeprom) set_raw(it.address, it.size, it.initial);
    set_raw(xh430::kModelNumberAddr, 2, model_number_);  // a reset does not turn it into another model
    if (!reset_id) mem_[xh430::kId] = id;
    if (!reset_baud) mem_[xh430::kBaudRate] = baud;
  }
  /// Power-on values of the RAM area.
  void ram_defaults() {
    for (const Item& it : xh430::kItems)
      if (it.area() == Area::kRam) set_raw(it.address, it.size, it.initial);
    for (int k = 0; k < 28; ++k) {  // Indirect Address n -> Indirect Data n (e-Manual defaults 224.., 634..)
      set_raw(static_cast<std::uint16_t>(168 + 2 * k), 2, 224 + k);
      set_raw(static_cast<std::uint16_t>(578 + 2 * k), 2, 634 + k);
      mem_[static_cast<std::size_t>(224 + k)] = 0;
      mem_[static_cast<std::size_t>(634 + k)] = 0;
    }
    vel_ = 0;
    reg_data_.clear();
    set_raw(xh430::kGoalPosition, 4, static_cast<std::int64_t>(std::lround(pos_)));
    publish();
  }
  /// Writes the present values into the table.
  void publish() {
    const double unit_v = xh430::kVelocityUnitRpm * xh430::kPulsesPerRev / 60.0;
    const auto p = static_cast<std::int64_t>(std::lround(pos_));
    const auto v = static_cast<std::int64_t>(std::lround(vel_ / unit_v));
    set_raw(xh430::kPresentPosition, 4, p);
    set_raw(xh430::kPresentVelocity, 4, v);
    set_raw(xh430::kPositionTrajectory, 4, p);
    set_raw(xh430::kVelocityTrajectory, 4, v);
    set_raw(xh430::kRealtimeTick, 2, static_cast<std::int64_t>(tick_ms_) % 32768);
    mem_[xh430::kMoving] = std::llabs(v) > get_u(xh430::kMovingThreshold, 4) ? 1 : 0;
    set_raw(xh430::kPresentInputVoltage, 2, 240);
    mem_[xh430::kPresentTemperature] = 30;
  }

  std::array<std::uint8_t, xh430::kTableSize> mem_{};  ///< the control table
  double pos_ = xh430::kPositionCenter;               ///< output position, pulses
  double vel_ = 0;                                    ///< output velocity, pulses/s
  double max_accel_ = 0;                              ///< physical acceleration limit, pulses/s^2 (0 = none)
  double last_instruction_ = 0;                       ///< time of the last instruction (watchdog)
  double tick_ms_ = 0;                                ///< Realtime Tick source
  std::uint16_t reg_address_ = 0;                     ///< registered write: address
  std::vector<std::uint8_t> reg_data_;                ///< registered write: bytes
  std::uint16_t model_number_ = xh430::kModelNumber;  ///< what Ping and Model Number (0) report
  std::size_t torque_enables_ = 0;                    ///< Torque Enable 0 -> 1 transitions
};

}  // namespace snakecpp::dynamixel
