#pragma once
/// \file bus.hpp
/// The master of one Dynamixel Protocol 2.0 bus: `Bus` encodes an instruction, sends it over a SerialPort,
/// waits for the status packet(s) with a timeout computed from the baud rate and the expected reply size,
/// retries transient faults a bounded number of times, and reports every outcome as a BusStatus that names
/// the servo and the fault.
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
#include "snakecpp/dynamixel/serial_port.hpp"

namespace snakecpp::dynamixel {

/// The master of one bus.
class Bus {
 public:
  Bus() {
    tx_.reserve(1024);
    rx_.params.reserve(1024);
  }

  /// Opens the port. \throws std::system_error / std::invalid_argument naming the port or the setting.
  void open(const std::string& path, const BusOptions& options) {
    if (options.retries < 0 || options.retries > 100)
      throw std::invalid_argument("retries = " + std::to_string(options.retries) + " is out of range: need 0 <= retries <= 100");
    if (options.status_return_level < 0 || options.status_return_level > 2)
      throw std::invalid_argument("status_return_level = " + std::to_string(options.status_return_level) +
                                  " is out of range: need 0 <= status_return_level <= 2");
    options_ = options;
    parser_ = Parser(options.max_length);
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
    BusStatus st = transact(id, 3, true);
    if (st.ok() && info) {
      info->id = id;
      info->model_number = static_cast<std::uint16_t>(get_le(rx_.data(), 2));
      info->firmware = rx_.data()[2];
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
    send();
    std::vector<PingInfo> found;
    const double deadline = detail::monotonic_s() + timeout_s;
    for (;;) {
      while (parser_.next(rx_)) {
        if (rx_.is_status() && rx_.data_size() == 3) {
          PingInfo info{rx_.id, static_cast<std::uint16_t>(get_le(rx_.data(), 2)), rx_.data()[2]};
          found.push_back(info);
        }
      }
      const double left = deadline - detail::monotonic_s();
      if (left <= 0) break;
      receive(left);
    }
    std::sort(found.begin(), found.end(), [](const PingInfo& a, const PingInfo& b) { return a.id < b.id; });
    return found;
  }

  /// Read of `length` raw bytes at `address` into `out`.
  BusStatus read(std::uint8_t id, std::uint16_t address, std::uint16_t length, std::uint8_t* out) {
    encode_read(tx_, id, address, length);
    BusStatus st = transact(id, length, options_.status_return_level >= 1);
    if (st.ok() && out && error_code(st.error) == ErrorCode::kNone) std::copy(rx_.data(), rx_.data() + length, out);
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
    return transact(id, 0, id != kBroadcastId && options_.status_return_level >= 2);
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
    return transact(id, 0, id != kBroadcastId && options_.status_return_level >= 2);
  }
  /// Action: executes registered writes (broadcast: no reply).
  BusStatus action(std::uint8_t id = kBroadcastId) {
    encode_action(tx_, id);
    return transact(id, 0, id != kBroadcastId && options_.status_return_level >= 2);
  }
  /// Reboot (clears hardware errors; RAM items return to their defaults, torque off).
  BusStatus reboot(std::uint8_t id) {
    encode_reboot(tx_, id);
    return transact(id, 0, id != kBroadcastId && options_.status_return_level >= 2);
  }
  /// Factory Reset.
  BusStatus factory_reset(std::uint8_t id, ResetOption option) {
    encode_factory_reset(tx_, id, option);
    return transact(id, 0, id != kBroadcastId && options_.status_return_level >= 2);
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
    return transact(kBroadcastId, 0, false);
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
    BusStatus last;
    last.instruction = static_cast<std::uint8_t>(fast ? Instruction::kFastBulkRead : Instruction::kBulkRead);
    for (int attempt = 0; attempt <= options_.retries; ++attempt) {
      encode_bulk_read(tx_, entries, n, fast);
      last = collect(fast, ids.data(), lengths.data(), n, out, errors);
      last.attempts = attempt + 1;
      if (!last.transient()) break;
      if (attempt < options_.retries) ++stats_.retries;
    }
    return last;
  }
  /// Bulk Write. No reply.
  BusStatus bulk_write(const BulkEntry* entries, std::size_t n) {
    encode_bulk_write(tx_, entries, n);
    return transact(kBroadcastId, 0, false);
  }

  /// The last valid status packet received (for tests and diagnostics).
  const Packet& last_reply() const { return rx_; }
  /// The last instruction packet sent (stuffed bytes as on the wire).
  const std::vector<std::uint8_t>& last_sent() const { return tx_; }

 private:
  /// Flushes the input and sends tx_.
  void send() {
    port_.flush_input();
    parser_.reset();
    port_.write_all(tx_.data(), tx_.size());
  }
  /// Reads what arrives within `timeout_s` into the parser.
  void receive(double timeout_s) {
    std::uint8_t buf[512];
    const std::size_t got = port_.read_some(buf, sizeof buf, timeout_s);
    if (got) parser_.push(buf, got);
  }

  /// Sends tx_ (retrying) and, if `expect_reply`, waits for a status packet from `id` with `data_len` bytes.
  BusStatus transact(std::uint8_t id, std::size_t data_len, bool expect_reply) {
    ++stats_.transactions;
    BusStatus st;
    st.id = id;
    st.instruction = tx_[kPrefixBytes];
    for (int attempt = 0; attempt <= options_.retries; ++attempt) {
      send();
      st.attempts = attempt + 1;
      if (!expect_reply) return st;
      const double timeout = port_.timeout_for(status_bytes(data_len) + 2, options_.return_delay_s);
      wait_status(id, data_len, timeout, st);
      if (!st.transient()) return st;
      if (attempt < options_.retries) ++stats_.retries;
    }
    return st;
  }

  /// Waits up to `timeout_s` for a status packet from `id` carrying `data_len` data bytes (any size when the
  /// error number is set). Sets st.fault / st.error.
  void wait_status(std::uint8_t id, std::size_t data_len, double timeout_s, BusStatus& st) {
    const double deadline = detail::monotonic_s() + timeout_s;
    const std::size_t crc0 = parser_.crc_errors() + parser_.false_headers();
    const std::size_t disc0 = parser_.discarded_bytes();
    for (;;) {
      while (parser_.next(rx_)) {
        if (!rx_.is_status() || rx_.id != id || rx_.params.empty()) {
          ++stats_.stale;
          continue;
        }
        st.error = rx_.error();
        if (error_code(st.error) != ErrorCode::kNone) {
          st.fault = Fault::kServoError;
          ++stats_.servo_errors;
          return;
        }
        if (rx_.data_size() != data_len) {
          ++stats_.stale;
          continue;
        }
        st.fault = Fault::kNone;
        return;
      }
      const double left = deadline - detail::monotonic_s();
      if (left <= 0) break;
      receive(left);
    }
    const bool garbled = parser_.crc_errors() + parser_.false_headers() > crc0 ||
                         parser_.discarded_bytes() > disc0 || parser_.pending() > 0;
    st.fault = garbled ? Fault::kCorrupt : Fault::kTimeout;
    st.error = 0;
    ++(garbled ? stats_.corrupt : stats_.timeouts);
  }

  /// Sync Read / Fast Sync Read with retries.
  BusStatus group_read(Instruction inst, std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                       std::size_t n, std::uint8_t* out, std::uint8_t* errors) {
    ++stats_.transactions;
    std::array<std::uint16_t, 256> lengths{};
    for (std::size_t i = 0; i < n && i < 256; ++i) lengths[i] = length;
    const bool fast = inst == Instruction::kFastSyncRead;
    BusStatus last;
    last.instruction = static_cast<std::uint8_t>(inst);
    if (n == 0 || n > 253) {
      last.fault = Fault::kBadReply;
      return last;
    }
    // Plain Sync Read retries only the servos still missing; `todo` maps positions of the request.
    std::array<std::uint8_t, 256> todo_ids{};
    std::array<std::size_t, 256> todo_pos{};
    std::size_t todo = n;
    for (std::size_t i = 0; i < n; ++i) {
      todo_ids[i] = ids[i];
      todo_pos[i] = i;
    }
    for (int attempt = 0; attempt <= options_.retries; ++attempt) {
      encode_sync_read(tx_, address, length, todo_ids.data(), fast ? n : todo, fast);
      std::array<std::uint8_t, 256> errs{};
      std::array<std::uint8_t, 256> got{};
      BusStatus st = collect_sync(fast, todo_ids.data(), todo, length, out, todo_pos.data(), errs.data(), got.data());
      st.attempts = attempt + 1;
      last = st;
      if (errors)
        for (std::size_t k = 0; k < todo; ++k)
          if (got[k]) errors[todo_pos[k]] = errs[k];
      if (!st.transient()) return st;
      if (!fast) {  // keep only the servos that did not answer
        std::size_t m = 0;
        for (std::size_t k = 0; k < todo; ++k)
          if (!got[k]) {
            todo_ids[m] = todo_ids[k];
            todo_pos[m] = todo_pos[k];
            ++m;
          }
        todo = m;
      }
      if (attempt < options_.retries) ++stats_.retries;
    }
    return last;
  }

  /// One attempt of a (Fast) Sync Read of the `n` servos `ids`; data of servo k goes to out[pos[k] * length].
  BusStatus collect_sync(bool fast, const std::uint8_t* ids, std::size_t n, std::uint16_t length, std::uint8_t* out,
                         const std::size_t* pos, std::uint8_t* errs, std::uint8_t* got) {
    BusStatus st;
    st.instruction = tx_[kPrefixBytes];
    send();
    const double per_reply = options_.return_delay_s;
    if (fast) {
      const double timeout = port_.timeout_for(fast_sync_reply_bytes(n, length) + 2, per_reply * static_cast<double>(n));
      st.id = ids[0];
      wait_fast(ids, n, length, timeout, st);
      if (st.fault != Fault::kNone) return st;
      std::array<std::uint16_t, 256> lengths{};
      for (std::size_t k = 0; k < n; ++k) lengths[k] = length;
      std::array<FastReplyEntry, 256> entries{};
      split_fast_reply(rx_, lengths.data(), n, entries.data());
      st = BusStatus{Fault::kNone, 0, 0, st.instruction, 0};
      for (std::size_t k = 0; k < n; ++k) {
        got[k] = 1;
        errs[k] = entries[k].error;
        if (error_code(entries[k].error) == ErrorCode::kNone) {
          if (out) std::copy(entries[k].data, entries[k].data + length, out + pos[k] * length);
        } else if (st.ok()) {
          st.fault = Fault::kServoError;
          st.id = ids[k];
          st.error = entries[k].error;
          ++stats_.servo_errors;
        }
        if (st.ok() && (entries[k].error & kErrorAlert) && !st.alert()) {
          st.id = ids[k];
          st.error = entries[k].error;
        }
      }
      if (st.ok() && !st.alert()) st.id = kBroadcastId;
      return st;
    }
    // Plain Sync Read: one status packet per servo, in request order.
    const double deadline = detail::monotonic_s() +
                            port_.timeout_for((status_bytes(length) + 2) * n, per_reply * static_cast<double>(n));
    const std::size_t crc0 = parser_.crc_errors() + parser_.false_headers();
    const std::size_t disc0 = parser_.discarded_bytes();
    std::size_t received = 0;
    st.id = kBroadcastId;
    for (;;) {
      while (received < n && parser_.next(rx_)) {
        std::size_t k = n;
        if (rx_.is_status() && !rx_.params.empty())
          for (std::size_t j = 0; j < n; ++j)
            if (ids[j] == rx_.id && !got[j]) k = j;
        if (k == n) {
          ++stats_.stale;
          continue;
        }
        const std::uint8_t e = rx_.error();
        if (error_code(e) == ErrorCode::kNone && rx_.data_size() != length) {
          ++stats_.stale;
          continue;
        }
        got[k] = 1;
        errs[k] = e;
        ++received;
        if (error_code(e) == ErrorCode::kNone) {
          if (out) std::copy(rx_.data(), rx_.data() + length, out + pos[k] * length);
          if ((e & kErrorAlert) && st.ok() && !st.alert()) {
            st.id = rx_.id;
            st.error = e;
          }
        } else if (st.fault != Fault::kServoError) {
          st.fault = Fault::kServoError;
          st.id = rx_.id;
          st.error = e;
          ++stats_.servo_errors;
        }
      }
      if (received == n) return st;
      const double left = deadline - detail::monotonic_s();
      if (left <= 0) break;
      receive(left);
    }
    if (st.fault == Fault::kServoError) return st;  // an answer beats a missing reply
    for (std::size_t k = 0; k < n; ++k)
      if (!got[k]) {
        st.id = ids[k];
        break;
      }
    const bool garbled = parser_.crc_errors() + parser_.false_headers() > crc0 || parser_.discarded_bytes() > disc0 ||
                         parser_.pending() > 0;
    st.fault = garbled ? Fault::kCorrupt : Fault::kTimeout;
    st.error = 0;
    ++(garbled ? stats_.corrupt : stats_.timeouts);
    return st;
  }

  /// Waits for a fast reply (ID 0xFE) that splits into `n` entries with the IDs `ids` in order.
  void wait_fast(const std::uint8_t* ids, std::size_t n, std::uint16_t length, double timeout_s, BusStatus& st) {
    const double deadline = detail::monotonic_s() + timeout_s;
    const std::size_t crc0 = parser_.crc_errors() + parser_.false_headers();
    const std::size_t disc0 = parser_.discarded_bytes();
    std::array<std::uint16_t, 256> lengths{};
    for (std::size_t k = 0; k < n; ++k) lengths[k] = length;
    std::array<FastReplyEntry, 256> entries{};
    bool bad_shape = false;
    for (;;) {
      while (parser_.next(rx_)) {
        if (!rx_.is_status() || rx_.id != kBroadcastId) {
          ++stats_.stale;
          continue;
        }
        // A first servo with an error answers with a short packet (error byte, its ID) or the full shape.
        if (split_fast_reply(rx_, lengths.data(), n, entries.data()) != static_cast<int>(n)) {
          if (rx_.params.size() >= 2 && error_code(rx_.params[0]) != ErrorCode::kNone) {
            st.fault = Fault::kServoError;
            st.id = rx_.params[1];
            st.error = rx_.params[0];
            ++stats_.servo_errors;
            return;
          }
          bad_shape = true;
          ++stats_.stale;
          continue;
        }
        bool ids_match = true;
        for (std::size_t k = 0; k < n; ++k) ids_match = ids_match && entries[k].id == ids[k];
        if (!ids_match) {
          bad_shape = true;
          ++stats_.stale;
          continue;
        }
        st.fault = Fault::kNone;
        return;
      }
      const double left = deadline - detail::monotonic_s();
      if (left <= 0) break;
      receive(left);
    }
    // An incomplete fast reply whose first k parts are valid: servo k broke the chain (it did not answer).
    const std::size_t valid = fast_reply_valid_prefix(parser_.pending_data(), parser_.pending(), n, length);
    if (valid > 0 && valid < n) {
      st.id = ids[valid];
      st.fault = Fault::kTimeout;
      ++stats_.timeouts;
      return;
    }
    const bool garbled = parser_.crc_errors() + parser_.false_headers() > crc0 || parser_.discarded_bytes() > disc0 ||
                         parser_.pending() > 0;
    st.fault = bad_shape ? Fault::kBadReply : garbled ? Fault::kCorrupt : Fault::kTimeout;
    ++(garbled || bad_shape ? stats_.corrupt : stats_.timeouts);
  }

  /// One attempt of a (Fast) Bulk Read.
  BusStatus collect(bool fast, const std::uint8_t* ids, const std::uint16_t* lengths, std::size_t n,
                    std::uint8_t* out, std::uint8_t* errors) {
    ++stats_.transactions;
    BusStatus st;
    st.instruction = tx_[kPrefixBytes];
    st.id = kBroadcastId;
    send();
    std::size_t total = 0, bytes = 0;
    std::array<std::size_t, 256> offset{};
    for (std::size_t k = 0; k < n; ++k) {
      offset[k] = total;
      total += lengths[k];
      bytes += fast ? lengths[k] + 4 : status_bytes(lengths[k]);
    }
    const double deadline = detail::monotonic_s() + port_.timeout_for(bytes + 10, options_.return_delay_s * static_cast<double>(n));
    std::array<std::uint8_t, 256> got{};
    std::size_t received = 0;
    for (;;) {
      while (received < n && parser_.next(rx_)) {
        if (!rx_.is_status()) continue;
        if (fast) {
          std::array<FastReplyEntry, 256> entries{};
          if (rx_.id != kBroadcastId || split_fast_reply(rx_, lengths, n, entries.data()) != static_cast<int>(n)) {
            ++stats_.stale;
            continue;
          }
          for (std::size_t k = 0; k < n; ++k) {
            if (entries[k].id != ids[k]) return BusStatus{Fault::kBadReply, ids[k], 0, st.instruction, 0};
            if (errors) errors[k] = entries[k].error;
            if (error_code(entries[k].error) != ErrorCode::kNone) {
              if (st.ok()) st = BusStatus{Fault::kServoError, ids[k], entries[k].error, st.instruction, 0};
            } else if (out) {
              std::copy(entries[k].data, entries[k].data + lengths[k], out + offset[k]);
            }
          }
          return st;
        }
        for (std::size_t k = 0; k < n; ++k) {
          if (got[k] || ids[k] != rx_.id) continue;
          const std::uint8_t e = rx_.error();
          if (error_code(e) == ErrorCode::kNone && rx_.data_size() != lengths[k]) break;
          got[k] = 1;
          ++received;
          if (errors) errors[k] = e;
          if (error_code(e) != ErrorCode::kNone) {
            if (st.ok()) st = BusStatus{Fault::kServoError, ids[k], e, st.instruction, 0};
          } else if (out) {
            std::copy(rx_.data(), rx_.data() + lengths[k], out + offset[k]);
          }
          break;
        }
      }
      if (received == n) return st;
      const double left = deadline - detail::monotonic_s();
      if (left <= 0) break;
      receive(left);
    }
    if (!st.ok()) return st;
    for (std::size_t k = 0; k < n; ++k)
      if (!got[k]) {
        st.id = ids[k];
        break;
      }
    st.fault = parser_.pending() > 0 ? Fault::kCorrupt : Fault::kTimeout;
    ++(st.fault == Fault::kCorrupt ? stats_.corrupt : stats_.timeouts);
    return st;
  }

  SerialPort port_;                 ///< the serial line
  BusOptions options_;              ///< settings
  Parser parser_;                   ///< receiver
  std::vector<std::uint8_t> tx_;    ///< the packet being sent (reused)
  Packet rx_;                       ///< the last packet received (reused)
  BusStats stats_;                  ///< counters
};

}  // namespace snakecpp::dynamixel
