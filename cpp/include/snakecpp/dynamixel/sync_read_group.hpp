#pragma once
/// \file sync_read_group.hpp
/// The per-cycle read of one control-table range from many servos (SyncReadGroup): the buffers are
/// allocated once at construction, so a control loop reads its state without allocating.
///
/// Tutorial
/// --------
///     using namespace snakecpp::dynamixel;
///     SyncReadGroup state(xh430::kPresentVelocity, 8, {1, 2, 3});  // Present Velocity (128) + Position (132)
///     const Item& pp = xh430::item("Present Position");          // look up once: item() builds strings
///     // each cycle:
///     BusStatus st = state.read(bus);                            // Fast Sync Read, falls back to Sync Read
///     if (!st.ok()) ...                                          // st.id names the servo that is missing
///     double q = xh430::position_to_rad(state.value(0, pp));     // servo 1 (index in the ID list)
///
/// Why two instructions: Fast Sync Read gets every servo's data in one packet (one header and one latency
/// for the whole chain), but one missing servo breaks the chain for the servos after it, and firmware
/// before 45 does not know the instruction at all. Plain Sync Read gets one packet per servo, so it always
/// names the missing servo and still delivers the others' data.
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "snakecpp/dynamixel/bus.hpp"
#include "snakecpp/dynamixel/bus_status.hpp"
#include "snakecpp/dynamixel/control_table.hpp"
#include "snakecpp/dynamixel/packet.hpp"

namespace snakecpp::dynamixel {

/// The per-cycle read of one control-table range from many servos: Fast Sync Read, falling back to Sync
/// Read when the fast read fails (which also names the servo that is missing). After `max_fast_failures`
/// consecutive fast failures that the plain read survived, fast reads are given up (firmware without Fast
/// Sync Read answers Instruction Error).
class SyncReadGroup {
 public:
  /// Reads `length` bytes at `address` from `ids`.
  SyncReadGroup(std::uint16_t address, std::uint16_t length, std::vector<std::uint8_t> ids, bool prefer_fast = true)
      : address_(address), length_(length), ids_(std::move(ids)), fast_(prefer_fast),
        data_(ids_.size() * length, 0), errors_(ids_.size(), 0) {
    if (ids_.empty() || ids_.size() > 253) throw std::invalid_argument("SyncReadGroup needs 1..253 servo IDs");
  }
  /// One read. On failure the data of the servos that did answer are still updated.
  BusStatus read(Bus& bus) {
    if (fast_) {
      BusStatus st = bus.fast_sync_read(address_, length_, ids_.data(), ids_.size(), data_.data(), errors_.data());
      last_fast_ = true;
      if (st.ok()) {
        fast_failures_ = 0;
        return st;
      }
      ++fallbacks_;
      BusStatus plain = bus.sync_read(address_, length_, ids_.data(), ids_.size(), data_.data(), errors_.data());
      last_fast_ = false;
      if (plain.ok() && ++fast_failures_ >= max_fast_failures_) fast_ = false;
      return plain;
    }
    last_fast_ = false;
    return bus.sync_read(address_, length_, ids_.data(), ids_.size(), data_.data(), errors_.data());
  }
  /// Raw bytes of servo `index` (position in the ID list).
  const std::uint8_t* data(std::size_t index) const { return data_.data() + index * length_; }
  /// The value of item `it` of servo `index`. \throws std::invalid_argument if the item is outside the range.
  std::int32_t value(std::size_t index, const Item& it) const {
    if (it.address < address_ || it.address + it.size > address_ + length_)
      throw std::invalid_argument(std::string(it.name) + " is not inside the range read by this group");
    return get_value(data(index) + (it.address - address_), it.size, it.is_signed);
  }
  /// Error byte of servo `index` in the last read.
  std::uint8_t error(std::size_t index) const { return errors_[index]; }
  /// The servo IDs.
  const std::vector<std::uint8_t>& ids() const { return ids_; }
  /// Whether the last successful path was Fast Sync Read.
  bool last_was_fast() const { return last_fast_; }
  /// Whether fast reads are still tried.
  bool uses_fast() const { return fast_; }
  /// How many times a fast read failed and the plain read was used.
  std::size_t fallbacks() const { return fallbacks_; }
  /// Consecutive fast failures before fast reads are given up (default 3).
  void set_max_fast_failures(int n) { max_fast_failures_ = std::max(1, n); }

 private:
  std::uint16_t address_;             ///< first address
  std::uint16_t length_;              ///< bytes per servo
  std::vector<std::uint8_t> ids_;     ///< servo IDs
  bool fast_;                         ///< try Fast Sync Read
  bool last_fast_ = false;            ///< see last_was_fast()
  int fast_failures_ = 0;             ///< consecutive fast failures
  int max_fast_failures_ = 3;         ///< see set_max_fast_failures()
  std::size_t fallbacks_ = 0;         ///< see fallbacks()
  std::vector<std::uint8_t> data_;    ///< ids * length bytes
  std::vector<std::uint8_t> errors_;  ///< error byte per servo
};

}  // namespace snakecpp::dynamixel
