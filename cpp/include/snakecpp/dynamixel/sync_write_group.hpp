#pragma once
/// \file sync_write_group.hpp
/// The per-cycle write of one control-table range to many servos with one Sync Write (SyncWriteGroup): the
/// buffer is allocated once at construction, so a control loop sends its goals without allocating.
///
/// Tutorial
/// --------
///     using namespace snakecpp::dynamixel;
///     SyncWriteGroup goal(xh430::kGoalVelocity, 4, {1, 2, 3});
///     const Item& gv = xh430::item("Goal Velocity");             // look up once: item() builds strings
///     // each cycle:
///     for (std::size_t i = 0; i < 3; ++i) goal.set(i, gv, xh430::rad_s_to_velocity(u[i]));
///     BusStatus st = goal.write(bus);                            // one packet, no reply
///
/// Why set() checks the range: a Sync Write gets no status packet, so a servo that refuses a value (Data
/// Range or Data Limit Error) cannot tell the master; the only place to catch an out-of-range goal is here.
/// A value within the item's static range can still exceed a limit item (e.g. Velocity Limit), which the
/// servo then ignores silently.
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

#include "snakecpp/dynamixel/bus.hpp"
#include "snakecpp/dynamixel/bus_status.hpp"
#include "snakecpp/dynamixel/control_table.hpp"
#include "snakecpp/dynamixel/packet.hpp"

namespace snakecpp::dynamixel {

/// The per-cycle write of one control-table range to many servos with one Sync Write.
class SyncWriteGroup {
 public:
  /// Writes `length` bytes at `address` to `ids`.
  SyncWriteGroup(std::uint16_t address, std::uint16_t length, std::vector<std::uint8_t> ids)
      : address_(address), length_(length), ids_(std::move(ids)), data_(ids_.size() * length, 0) {
    if (ids_.empty() || ids_.size() > 253) throw std::invalid_argument("SyncWriteGroup needs 1..253 servo IDs");
  }
  /// Sets the value of servo `index` (raw, `length` must be 1, 2 or 4 bytes).
  void set_raw(std::size_t index, std::int64_t value) { put_le(data_.data() + index * length_, static_cast<std::uint32_t>(value), length_); }
  /// Sets the value of servo `index` after checking it against item `it` (which must be the written item).
  /// \throws std::invalid_argument naming the item and its range.
  void set(std::size_t index, const Item& it, std::int64_t value) {
    xh430::check_range(it, value);
    set_raw(index, value);
  }
  /// Sends the Sync Write.
  BusStatus write(Bus& bus) { return bus.sync_write(address_, length_, ids_.data(), ids_.size(), data_.data()); }
  /// The servo IDs.
  const std::vector<std::uint8_t>& ids() const { return ids_; }
  /// The bytes of servo `index`.
  std::uint8_t* data(std::size_t index) { return data_.data() + index * length_; }

 private:
  std::uint16_t address_;           ///< first address
  std::uint16_t length_;            ///< bytes per servo
  std::vector<std::uint8_t> ids_;   ///< servo IDs
  std::vector<std::uint8_t> data_;  ///< ids * length bytes
};

}  // namespace snakecpp::dynamixel
