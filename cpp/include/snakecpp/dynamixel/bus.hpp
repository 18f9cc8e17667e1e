#pragma once
/// \file bus.hpp
/// The master of one Dynamixel Protocol 2.0 bus: `Bus` encodes an instruction, sends it over a SerialPort,
/// waits for the status packet(s) with a timeout computed from the baud rate and the expected reply size,
/// retries transient faults a bounded number of times, and reports every outcome as a BusStatus that names
/// the servo and the fault. The waiting and retrying is ReplyWaiter's (reply_waiter.hpp); what each
/// instruction's reply looks like is in replies.hpp.
///
/// Tutorial (start-up: find the servos, configure them one by one)
/// ----------------------------------------------------------------
///     using namespace snakecpp::dynamixel;
///     Bus bus;
///     BusOptions opt;  opt.serial.baud = 4000000;  opt.serial.latency_allowance_s = 0.002;
///     bus.open("/dev/ttyUSB0", opt);                        // or the pty path of an Emulator
///     PingInfo info;
///     BusStatus st = bus.ping(5, &info);
///     if (!st.ok()) throw std::runtime_error(st.message());   // "servo 5: timeout, no status packet ..."
///     bus.write(5, "Torque Enable", 0);                       // EEPROM is locked while torque is on
///     bus.write(5, "Operating Mode", xh430::kVelocityMode);
///     std::int32_t hw = 0;
///     bus.read(5, "Hardware Error Status", &hw);
/// The per-cycle reads and writes of many servos go through SyncReadGroup and SyncWriteGroup.
///
/// \warning Protocol 2.0 has no sequence numbers: a reply that arrives after its timeout is indistinguishable
/// from the reply to a repeated identical request. The driver flushes input before every attempt and
/// ignores status packets from other IDs or of the wrong size, but a very late reply to the same request
/// type can be taken for the new one (its data are one request old).
/// \warning Replies to broadcast writes, Sync Write, Bulk Write and Action never come; with Status Return
/// Level < 2 on the servos, set BusOptions::status_return_level so the driver does not wait for them.
#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/dynamixel/bus_options.hpp"
#include "snakecpp/dynamixel/bus_status.hpp"
#include "snakecpp/dynamixel/control_table.hpp"
#include "snakecpp/dynamixel/instructions.hpp"
#include "snakecpp/dynamixel/packet.hpp"
#include "snakecpp/dynamixel/protocol.hpp"
#include "snakecpp/dynamixel/replies.hpp"
#include "snakecpp/dynamixel/reply_waiter.hpp"
#include "snakecpp/dynamixel/serial_port.hpp"

namespace snakecpp::dynamixel {

/// The master of one bus. Each call encodes its instruction into one reused buffer and hands it, with the
/// shape of the reply it expects (replies.hpp), to the one wait-and-retry loop (reply_waiter.hpp); so every
/// instruction times out, counts and retries by the same rules.
class Bus {
 public:
  Bus() { tx_.reserve(1024); }  // room for any packet of the control loop: no allocation per cycle
  Bus(const Bus&) = delete;     // one master per port (and the waiter refers to this bus's members)
  Bus& operator=(const Bus&) = delete;

  /// Opens the port. \throws std::system_error / std::invalid_argument naming the port or the setting.
  void open(const std::string& path, const BusOptions& options) {
    if (options.retries < 0 || options.retries > 100)
      throw std::invalid_argument("retries = " + std::to_string(options.retries) + " is out of range: need 0 <= retries <= 100");
    if (options.status_return_level < 0 || options.status_return_level > 2)
      throw std::invalid_argument("status_return_level = " + std::to_string(options.status_return_level) +
                                  " is out of range: need 0 <= status_return_level <= 2");
    options_ = options;
    waiter_.set_max_length(options.max_length);
    port_.open(path, options.serial);
  }
  /// Closes the port.
  void close() { port_.close(); }
  /// The port (baud, timeouts, byte counters).
  SerialPort& port() { return port_; }
  /// The settings.
  const BusOptions& options() const { return options_; }
  /// Changes the retry count.
  void set_retries(int r) { options_.retries = std::max(0, r); }
  /// Tells the driver the servos' Return Delay Time (s) for its timeouts.
  void set_return_delay_s(double s) { options_.return_delay_s = std::max(0.0, s); }
  /// Counters since open.
  const BusStats& stats() const { return stats_; }

  // ---- single-servo instructions ----------------------------------------------------------------------

  /// Ping; fills `info` on success.
  BusStatus ping(std::uint8_t id, PingInfo* info = nullptr) {
    encode_ping(tx_, id);
    BusStatus st = status_transaction(id, 3, true);
    if (st.ok() && info) {
      const Packet& rx = waiter_.last_reply();
      info->id = id;
      info->model_number = static_cast<std::uint16_t>(get_le(rx.data(), 2));
      info->firmware = rx.data()[2];
    }
    return st;
  }

  /// Pings every ID in [first, last] once each (no retries; for discovery, not for the loop).
  std::vector<PingInfo> scan(std::uint8_t first = 0, std::uint8_t last = kMaxId) {
    std::vector<PingInfo> found;
    const int saved = options_.retries;
    options_.retries = 0;
    for (int id = first; id <= last && id <= kMaxId; ++id) {
      PingInfo info;
      if (ping(static_cast<std::uint8_t>(id), &info).ok()) found.push_back(info);
    }
    options_.retries = saved;
    return found;
  }

  /// Broadcast ping: every servo answers in turn; collects replies for `timeout_s`.
  std::vector<PingInfo> broadcast_ping(double timeout_s = 0.1) {
    encode_ping(tx_, kBroadcastId);
    std::vector<PingInfo> found;
    detail::BroadcastPingReplies replies(timeout_s, found);
    waiter_.transact(tx_, replies);
    std::sort(found.begin(), found.end(), [](const PingInfo& a, const PingInfo& b) { return a.id < b.id; });
    return found;
  }

  /// Read of `length` raw bytes at `address` into `out`.
  BusStatus read(std::uint8_t id, std::uint16_t address, std::uint16_t length, std::uint8_t* out) {
    encode_read(tx_, id, address, length);
    BusStatus st = status_transaction(id, length, options_.status_return_level >= 1);
    if (st.ok() && out && error_code(st.error) == ErrorCode::kNone) {
      const Packet& rx = waiter_.last_reply();
      std::copy(rx.data(), rx.data() + length, out);
    }
    return st;
  }
  /// Read of one item as its (signed) value.
  BusStatus read(std::uint8_t id, const Item& it, std::int32_t* value) {
    std::uint8_t buf[4] = {0, 0, 0, 0};
    BusStatus st = read(id, it.address, it.size, buf);
    if (st.ok() && value) *value = get_value(buf, it.size, it.is_signed);
    return st;
  }
  /// Read of one item by name. \throws std::invalid_argument for an unknown name.
  BusStatus read(std::uint8_t id, const std::string& name, std::int32_t* value) { return read(id, xh430::item(name), value); }

  /// Write of `length` raw bytes at `address` (`id` may be the broadcast ID: no reply).
  BusStatus write(std::uint8_t id, std::uint16_t address, const std::uint8_t* data, std::uint16_t length) {
    encode_write(tx_, id, address, data, length);
    return acknowledged(id);
  }
  /// Write of one item, range-checked first. \throws std::invalid_argument naming the item and its range.
  BusStatus write(std::uint8_t id, const Item& it, std::int64_t value) {
    if (it.access != Access::kReadWrite) throw std::invalid_argument(std::string(it.name) + " is read-only");
    xh430::check_range(it, value);
    std::uint8_t buf[4];
    put_le(buf, static_cast<std::uint32_t>(value), it.size);
    return write(id, it.address, buf, it.size);
  }
  /// Write of one item by name.
  BusStatus write(std::uint8_t id, const std::string& name, std::int64_t value) { return write(id, xh430::item(name), value); }

  /// Maps Indirect Data `first`..`first + length - 1` (1-based, 1..56) of servo `id` onto the `length`
  /// bytes at `target` (e.g. Goal Velocity 104 or Goal Position 116, 4 bytes), in one write. Afterwards a
  /// read or write of Indirect Data (224 + first - 1 for first <= 28) reaches the target, so one Sync Write
  /// at Indirect Data 1 can carry Goal Velocity to some servos and Goal Position to others.
  /// \throws std::invalid_argument for indexes or targets outside the table.
  BusStatus map_indirect(std::uint8_t id, int first, std::uint16_t target, std::uint16_t length) {
    const bool low = first >= 1 && first + length - 1 <= 28, high = first >= 29 && first + length - 1 <= 56;
    if (length == 0 || !(low || high))
      throw std::invalid_argument("indirect index " + std::to_string(first) + " + length " + std::to_string(length) +
                                  " is out of range: need 1..28 or 29..56 without crossing");
    if (target < 64 || target + length > 662)
      throw std::invalid_argument("indirect target " + std::to_string(target) + " is out of range: need 64..661");
    std::uint8_t buf[2 * 28];
    for (std::uint16_t k = 0; k < length; ++k) put_le(buf + 2 * k, static_cast<std::uint32_t>(target + k), 2);
    const auto address = static_cast<std::uint16_t>(low ? 168 + 2 * (first - 1) : 578 + 2 * (first - 29));
    return write(id, address, buf, static_cast<std::uint16_t>(2 * length));
  }

  /// Reg Write: registered, executed by action().
  BusStatus reg_write(std::uint8_t id, std::uint16_t address, const std::uint8_t* data, std::uint16_t length) {
    encode_reg_write(tx_, id, address, data, length);
    return acknowledged(id);
  }
  /// Action: executes registered writes (broadcast: no reply).
  BusStatus action(std::uint8_t id = kBroadcastId) {
    encode_action(tx_, id);
    return acknowledged(id);
  }
  /// Reboot (clears hardware errors; RAM items return to their defaults, torque off).
  BusStatus reboot(std::uint8_t id) {
    encode_reboot(tx_, id);
    return acknowledged(id);
  }
  /// Factory Reset.
  BusStatus factory_reset(std::uint8_t id, ResetOption option) {
    encode_factory_reset(tx_, id, option);
    return acknowledged(id);
  }

  // ---- group instructions ------------------------------------------------------------------------------

  /// Sync Read of `length` bytes at `address` from `n` servos into `out` (n * length bytes, servo by servo),
  /// error bytes into `errors` (n, optional). Retries ask only the servos that did not answer.
  BusStatus sync_read(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids, std::size_t n,
                      std::uint8_t* out, std::uint8_t* errors = nullptr) {
    return group_read(Instruction::kSyncRead, address, length, ids, n, out, errors);
  }
  /// Fast Sync Read (one combined reply); same outputs as sync_read. Retries repeat the whole request.
  BusStatus fast_sync_read(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids, std::size_t n,
                           std::uint8_t* out, std::uint8_t* errors = nullptr) {
    return group_read(Instruction::kFastSyncRead, address, length, ids, n, out, errors);
  }
  /// Sync Write of `length` bytes at `address` to `n` servos; `data` holds n * length bytes. No reply.
  BusStatus sync_write(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids, std::size_t n,
                       const std::uint8_t* data) {
    encode_sync_write(tx_, address, length, ids, n, data);
    return status_transaction(kBroadcastId, 0, false);
  }
  /// Bulk Read (`fast`: Fast Bulk Read); data of entry i go to out[offset_i...] with offsets the running
  /// sum of lengths.
  BusStatus bulk_read(const BulkEntry* entries, std::size_t n, std::uint8_t* out, std::uint8_t* errors = nullptr,
                      bool fast = false) {
    std::array<std::uint16_t, 256> lengths{};
    std::array<std::uint8_t, 256> ids{};
    for (std::size_t i = 0; i < n && i < 256; ++i) {
      lengths[i] = entries[i].length;
      ids[i] = entries[i].id;
    }
    encode_bulk_read(tx_, entries, n, fast);
    detail::BulkReadReplies replies(fast, ids.data(), lengths.data(), n, out, errors);
    return waiter_.transact(tx_, replies);
  }
  /// Bulk Write. No reply.
  BusStatus bulk_write(const BulkEntry* entries, std::size_t n) {
    encode_bulk_write(tx_, entries, n);
    return status_transaction(kBroadcastId, 0, false);
  }

  /// The last valid status packet received (for tests and diagnostics).
  const Packet& last_reply() const { return waiter_.last_reply(); }
  /// The last instruction packet sent (stuffed bytes as on the wire).
  const std::vector<std::uint8_t>& last_sent() const { return tx_; }

 private:
  /// An instruction to one servo (or broadcast) already in tx_: one status packet from `id` with `data_len`
  /// data bytes if `expect_reply`, else none.
  BusStatus status_transaction(std::uint8_t id, std::size_t data_len, bool expect_reply) {
    detail::StatusReply reply(id, data_len, expect_reply);
    return waiter_.transact(tx_, reply);
  }

  /// An instruction in tx_ that only acknowledges (Write, Reg Write, Action, Reboot, Factory Reset): a status
  /// packet without data comes from a single servo at Status Return Level 2, never for the broadcast ID.
  BusStatus acknowledged(std::uint8_t id) {
    return status_transaction(id, 0, id != kBroadcastId && options_.status_return_level >= 2);
  }

  /// Sync Read / Fast Sync Read.
  BusStatus group_read(Instruction inst, std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                       std::size_t n, std::uint8_t* out, std::uint8_t* errors) {
    if (n == 0 || n > 253) {  // nothing sent, but the call counts like any other
      ++stats_.transactions;
      BusStatus bad;
      bad.fault = Fault::kBadReply;
      bad.instruction = static_cast<std::uint8_t>(inst);
      return bad;
    }
    const bool fast = inst == Instruction::kFastSyncRead;
    encode_sync_read(tx_, address, length, ids, n, fast);
    if (fast) {
      detail::FastSyncReadReply reply(length, ids, n, out, errors);
      return waiter_.transact(tx_, reply);
    }
    detail::SyncReadReplies replies(address, length, ids, n, out, errors);
    return waiter_.transact(tx_, replies);
  }

  SerialPort port_;                 ///< the serial line
  BusOptions options_;              ///< settings
  BusStats stats_;                  ///< counters
  std::vector<std::uint8_t> tx_;    ///< the packet being sent (reused)
  detail::ReplyWaiter waiter_{port_, options_, stats_};  ///< sends tx_, waits, retries (after the three above)
};

}  // namespace snakecpp::dynamixel
