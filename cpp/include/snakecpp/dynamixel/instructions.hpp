#pragma once
/// \file dynamixel/instructions.hpp
/// Encoders for every Protocol 2.0 instruction the project uses, and the decoder of the combined reply of
/// Fast Sync Read / Fast Bulk Read. Parameter layouts follow the ROBOTIS e-Manual ("Instruction Details").
///
/// Tutorial
/// --------
///     using namespace snakecpp::dynamixel;
///     std::vector<std::uint8_t> wire;
///     encode_ping(wire, 1);                          // FF FF FD 00 01 03 00 01 19 4E
///     const std::uint8_t ids[] = {1, 2};
///     encode_sync_read(wire, 132, 4, ids, 2);        // Present Position of IDs 1 and 2
///     const std::uint8_t data[] = {0x96, 0, 0, 0, 0xAA, 0, 0, 0};
///     encode_sync_write(wire, 116, 4, ids, 2, data); // Goal Position 150 and 170
///
/// Every encoder clears `out` and leaves exactly one packet in it (stuffed), and returns its size.
///
/// Replies: Ping, Read, Write, Reg Write, Reboot, Factory Reset and each servo of Sync Read / Bulk Read answer
/// with one status packet each (subject to Status Return Level); broadcast Write, Sync Write, Bulk Write and
/// Action get no reply. Fast Sync Read and Fast Bulk Read get one status packet with ID 0xFE whose parameters
/// are, per servo, `error, id, data..., crc_l, crc_h` (the last servo's CRC is the packet CRC); see
/// FastReplyEntry and split_fast_reply().
#include <cstddef>
#include <cstdint>
#include <vector>

#include "snakecpp/dynamixel/packet.hpp"

namespace snakecpp::dynamixel {

/// Ping (0x01). With `id = kBroadcastId` every servo answers in ID order.
inline std::size_t encode_ping(std::vector<std::uint8_t>& out, std::uint8_t id) {
  return PacketWriter(out, id, Instruction::kPing).finish();
}

/// Read (0x02) of `length` bytes from `address`.
inline std::size_t encode_read(std::vector<std::uint8_t>& out, std::uint8_t id, std::uint16_t address,
                               std::uint16_t length) {
  return PacketWriter(out, id, Instruction::kRead).u16(address).u16(length).finish();
}

/// Write (0x03) of `n` bytes at `address`.
inline std::size_t encode_write(std::vector<std::uint8_t>& out, std::uint8_t id, std::uint16_t address,
                                const std::uint8_t* data, std::size_t n) {
  return PacketWriter(out, id, Instruction::kWrite).u16(address).bytes(data, n).finish();
}

/// Reg Write (0x04): like Write, executed on the next Action.
inline std::size_t encode_reg_write(std::vector<std::uint8_t>& out, std::uint8_t id, std::uint16_t address,
                                    const std::uint8_t* data, std::size_t n) {
  return PacketWriter(out, id, Instruction::kRegWrite).u16(address).bytes(data, n).finish();
}

/// Action (0x05): execute registered writes.
inline std::size_t encode_action(std::vector<std::uint8_t>& out, std::uint8_t id) {
  return PacketWriter(out, id, Instruction::kAction).finish();
}

/// Reboot (0x08).
inline std::size_t encode_reboot(std::vector<std::uint8_t>& out, std::uint8_t id) {
  return PacketWriter(out, id, Instruction::kReboot).finish();
}

/// Factory Reset options (parameter 1).
enum class ResetOption : std::uint8_t {
  kAll = 0xFF,              ///< everything, ID becomes 1 (ignored for the broadcast ID)
  kExceptId = 0x01,         ///< everything but the ID
  kExceptIdAndBaud = 0x02,  ///< everything but the ID and the baud rate
};

/// Factory Reset (0x06).
inline std::size_t encode_factory_reset(std::vector<std::uint8_t>& out, std::uint8_t id, ResetOption option) {
  return PacketWriter(out, id, Instruction::kFactoryReset).u8(static_cast<std::uint8_t>(option)).finish();
}

/// Sync Read (0x82, `fast = false`) or Fast Sync Read (0x8A, `fast = true`) of `length` bytes at `address`
/// from `n` servos.
inline std::size_t encode_sync_read(std::vector<std::uint8_t>& out, std::uint16_t address, std::uint16_t length,
                                    const std::uint8_t* ids, std::size_t n, bool fast = false) {
  PacketWriter w(out, kBroadcastId, fast ? Instruction::kFastSyncRead : Instruction::kSyncRead);
  w.u16(address).u16(length).bytes(ids, n);
  return w.finish();
}

/// Fast Sync Read (0x8A).
inline std::size_t encode_fast_sync_read(std::vector<std::uint8_t>& out, std::uint16_t address,
                                         std::uint16_t length, const std::uint8_t* ids, std::size_t n) {
  return encode_sync_read(out, address, length, ids, n, true);
}

/// Sync Write (0x83) of `length` bytes at `address` to `n` servos; `data` holds n * length bytes, servo by
/// servo in the order of `ids`.
inline std::size_t encode_sync_write(std::vector<std::uint8_t>& out, std::uint16_t address, std::uint16_t length,
                                     const std::uint8_t* ids, std::size_t n, const std::uint8_t* data) {
  PacketWriter w(out, kBroadcastId, Instruction::kSyncWrite);
  w.u16(address).u16(length);
  for (std::size_t i = 0; i < n; ++i) w.u8(ids[i]).bytes(data + i * length, length);
  return w.finish();
}

/// One servo's part of a Bulk Read / Bulk Write / Fast Bulk Read.
struct BulkEntry {
  std::uint8_t id = 0;                 ///< servo ID
  std::uint16_t address = 0;           ///< first control-table address
  std::uint16_t length = 0;            ///< bytes
  const std::uint8_t* data = nullptr;  ///< `length` bytes to write (Bulk Write only)
};

/// Bulk Read (0x92, `fast = false`) or Fast Bulk Read (0x9A, `fast = true`).
inline std::size_t encode_bulk_read(std::vector<std::uint8_t>& out, const BulkEntry* entries, std::size_t n,
                                    bool fast = false) {
  PacketWriter w(out, kBroadcastId, fast ? Instruction::kFastBulkRead : Instruction::kBulkRead);
  for (std::size_t i = 0; i < n; ++i) w.u8(entries[i].id).u16(entries[i].address).u16(entries[i].length);
  return w.finish();
}

/// Fast Bulk Read (0x9A).
inline std::size_t encode_fast_bulk_read(std::vector<std::uint8_t>& out, const BulkEntry* entries, std::size_t n) {
  return encode_bulk_read(out, entries, n, true);
}

/// Bulk Write (0x93).
inline std::size_t encode_bulk_write(std::vector<std::uint8_t>& out, const BulkEntry* entries, std::size_t n) {
  PacketWriter w(out, kBroadcastId, Instruction::kBulkWrite);
  for (std::size_t i = 0; i < n; ++i)
    w.u8(entries[i].id).u16(entries[i].address).u16(entries[i].length).bytes(entries[i].data, entries[i].length);
  return w.finish();
}

/// A status packet from servo `id` with `error` and `n` data bytes (what a servo sends).
inline std::size_t encode_status(std::vector<std::uint8_t>& out, std::uint8_t id, std::uint8_t error,
                                 const std::uint8_t* data, std::size_t n) {
  return PacketWriter(out, id, Instruction::kStatus).u8(error).bytes(data, n).finish();
}

/// One servo's part of a Fast Sync Read / Fast Bulk Read reply.
struct FastReplyEntry {
  std::uint8_t error = 0;              ///< that servo's error byte
  std::uint8_t id = 0;                 ///< that servo's ID
  const std::uint8_t* data = nullptr;  ///< its data bytes (points into the packet)
  std::size_t size = 0;                ///< number of data bytes
};

/// Splits a Fast Sync Read / Fast Bulk Read reply into per-servo entries, given the data length of each
/// servo in request order (`lengths[i]`; for Fast Sync Read all equal). Returns the number of complete
/// entries found (== n when the reply is whole), or -1 when the packet is not a fast reply of that shape.
inline int split_fast_reply(const Packet& p, const std::uint16_t* lengths, std::size_t n, FastReplyEntry* out) {
  if (!p.is_status() || p.id != kBroadcastId) return -1;
  std::size_t expect = 0;
  for (std::size_t i = 0; i < n; ++i) expect += lengths[i] + 4u;
  if (n == 0 || p.params.size() + 2 != expect) return -1;
  std::size_t off = 0;
  for (std::size_t i = 0; i < n; ++i) {
    out[i].error = p.params[off];
    out[i].id = p.params[off + 1];
    out[i].data = p.params.data() + off + 2;
    out[i].size = lengths[i];
    off += lengths[i] + 4u;  // error, id, data, crc (the last crc is the packet's, outside params)
  }
  return static_cast<int>(n);
}

/// How many servos' parts of a (possibly incomplete) Fast Sync Read reply in `bytes` are whole and valid:
/// each servo's part ends with the CRC of every byte before it (e-Manual, "Fast Sync Read"), so a reply cut
/// short by a missing servo still proves which servos answered. `n` parts of `length` data bytes expected.
inline std::size_t fast_reply_valid_prefix(const std::uint8_t* bytes, std::size_t size, std::size_t n,
                                           std::size_t length) {
  if (size < 8 || bytes[0] != kHeader0 || bytes[1] != kHeader1 || bytes[2] != kHeader2 || bytes[3] != kReserved ||
      bytes[4] != kBroadcastId || bytes[7] != static_cast<std::uint8_t>(Instruction::kStatus))
    return 0;
  std::size_t k = 0;
  for (; k < n; ++k) {
    const std::size_t end = 8 + (k + 1) * (length + 4);  // one past this part's CRC
    if (end > size) break;
    const std::uint16_t crc = crc16(bytes, end - 2);
    if ((bytes[end - 2] | (bytes[end - 1] << 8)) != crc) break;
  }
  return k;
}

/// Bytes on the wire of an unstuffed instruction with `params` parameter bytes.
constexpr std::size_t instruction_bytes(std::size_t params) { return kInstructionOverhead + params; }
/// Bytes on the wire of an unstuffed status packet with `data` data bytes.
constexpr std::size_t status_bytes(std::size_t data) { return kStatusOverhead + data; }
/// Bytes on the wire of a Fast Sync Read reply from `n` servos with `length` bytes each.
constexpr std::size_t fast_sync_reply_bytes(std::size_t n, std::size_t length) {
  return kPrefixBytes + 1 + n * (length + 4);
}

}  // namespace snakecpp::dynamixel
