#pragma once
/// \file dynamixel/packet.hpp
/// Protocol 2.0 packets on the wire: encoding with byte stuffing, decoding with unstuffing, and an incremental
/// parser that finds packets in a byte stream and resynchronises after garbage.
///
/// Tutorial
/// --------
///     using namespace snakecpp::dynamixel;
///     std::vector<std::uint8_t> wire;
///     PacketWriter w(wire, /*id=*/1, Instruction::kWrite);     // header, ID, placeholder length, instruction
///     w.u16(116).u32(512);                                     // Goal Position = 512 (parameters, stuffed)
///     w.finish();                                              // length and CRC filled in
///
///     Parser parser;                                           // the receiving side
///     parser.push(wire.data(), wire.size());                   // any split of the stream works
///     Packet p;
///     while (parser.next(p)) { /* p.id, p.instruction, p.params (unstuffed) */ }
///
/// Stuffing (e-Manual, Protocol 2.0, "Packet Process"): in the instruction + parameter bytes, every
/// occurrence of `FF FF FD` is followed by an extra `FD`; the length field and the CRC count the stuffed
/// bytes. A receiver checks the CRC over the stuffed bytes, then removes the extra `FD`s.
///
/// \warning Status packets of Fast Sync Read and Fast Bulk Read (ID 0xFE) are sent *without* stuffing
/// (e-Manual, "Fast Sync Read": "does not perform Byte Stuffing"). The parser therefore does not unstuff a
/// status packet whose ID is the broadcast ID, and PacketWriter can be told not to stuff.
///
/// \warning Only the length field delimits a packet. The parser locks onto a header `FF FF FD 00` and takes
/// the next `length` bytes whatever they contain; an unstuffed `FF FF FD` inside the body (as the ROBOTIS
/// Python SDK sends) is harmless *unless* it is followed by `FD`, which the receiver must read as stuffing.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "snakecpp/dynamixel/crc.hpp"
#include "snakecpp/dynamixel/protocol.hpp"

namespace snakecpp::dynamixel {

/// Largest value of the length field the parser accepts by default (instruction + parameters + CRC, stuffed).
inline constexpr std::size_t kDefaultMaxLength = 1024;

/// Builds one packet into a byte vector: the prefix at construction, parameters through the typed
/// appenders (stuffed on the fly), the length and CRC at finish(). The vector is cleared, not reallocated
/// once it has the capacity, so encoding in a control loop does not allocate after the first cycle.
class PacketWriter {
 public:
  /// Starts a packet to `id` with `instruction`; `stuff = false` sends the body as is (fast-read replies).
  PacketWriter(std::vector<std::uint8_t>& out, std::uint8_t id, std::uint8_t instruction, bool stuff = true)
      : out_(out), stuff_(stuff) {
    out_.clear();
    const std::uint8_t prefix[kPrefixBytes] = {kHeader0, kHeader1, kHeader2, kReserved, id, 0, 0};
    for (std::uint8_t b : prefix) out_.push_back(b);  // (insert() after clear() trips a GCC 12 false warning)
    u8(instruction);
  }
  /// Starts a packet with an Instruction enum.
  PacketWriter(std::vector<std::uint8_t>& out, std::uint8_t id, Instruction instruction, bool stuff = true)
      : PacketWriter(out, id, static_cast<std::uint8_t>(instruction), stuff) {}

  /// Appends one body byte, followed by a stuffing byte if it completes `FF FF FD`.
  PacketWriter& u8(std::uint8_t b) {
    out_.push_back(b);
    if (stuff_ && b == kHeader2 && ff_run_ >= 2) {
      out_.push_back(kStuffing);
      ff_run_ = 0;
    } else {
      ff_run_ = (b == 0xFF) ? ff_run_ + 1 : 0;
    }
    return *this;
  }
  /// Appends a 16-bit value, low byte first.
  PacketWriter& u16(std::uint16_t v) { return u8(static_cast<std::uint8_t>(v & 0xFF)).u8(static_cast<std::uint8_t>(v >> 8)); }
  /// Appends a 32-bit value, low byte first (negative values in two's complement, as the servos use).
  PacketWriter& u32(std::uint32_t v) { return u16(static_cast<std::uint16_t>(v & 0xFFFF)).u16(static_cast<std::uint16_t>(v >> 16)); }
  /// Appends a value of `size` = 1, 2 or 4 bytes.
  PacketWriter& value(std::int64_t v, int size) {
    const auto u = static_cast<std::uint32_t>(v);
    if (size == 1) return u8(static_cast<std::uint8_t>(u));
    if (size == 2) return u16(static_cast<std::uint16_t>(u));
    return u32(u);
  }
  /// Appends `n` raw body bytes (stuffed).
  PacketWriter& bytes(const std::uint8_t* data, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) u8(data[i]);
    return *this;
  }
  /// Writes the length field and appends the CRC. Returns the packet size in bytes.
  std::size_t finish() {
    const std::size_t length = out_.size() - kPrefixBytes + 2;  // instruction + body + CRC
    out_[5] = static_cast<std::uint8_t>(length & 0xFF);
    out_[6] = static_cast<std::uint8_t>((length >> 8) & 0xFF);
    const std::uint16_t crc = crc16(out_.data(), out_.size());
    out_.push_back(static_cast<std::uint8_t>(crc & 0xFF));
    out_.push_back(static_cast<std::uint8_t>(crc >> 8));
    return out_.size();
  }
  /// Body bytes so far past the prefix (instruction included, stuffing included).
  std::size_t body_size() const { return out_.size() - kPrefixBytes; }

 private:
  std::vector<std::uint8_t>& out_;  ///< the packet under construction
  bool stuff_;                      ///< whether to insert stuffing bytes
  int ff_run_ = 0;                  ///< how many 0xFF body bytes end the output so far (0, 1, 2+)
};

/// Removes stuffing from `n` body bytes (the bytes after the length field, CRC excluded) into `out`
/// (appended). Every `FF FF FD FD` becomes `FF FF FD`.
inline void unstuff(const std::uint8_t* body, std::size_t n, std::vector<std::uint8_t>& out) {
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(body[i]);
    if (body[i] == kHeader2 && i >= 2 && body[i - 1] == 0xFF && body[i - 2] == 0xFF && i + 1 < n &&
        body[i + 1] == kStuffing)
      ++i;  // skip the stuffing byte
  }
}

/// A decoded packet (instruction or status).
struct Packet {
  std::uint8_t id = 0;                 ///< packet ID (0xFE for broadcast instructions and fast-read replies)
  std::uint8_t instruction = 0;        ///< instruction byte (0x55 for status packets)
  std::vector<std::uint8_t> params;    ///< parameters, unstuffed; for a status packet params[0] is the error byte
  std::size_t wire_size = 0;           ///< bytes the packet took on the wire (with stuffing)

  /// Whether this is a status packet.
  bool is_status() const { return instruction == static_cast<std::uint8_t>(Instruction::kStatus); }
  /// The error byte of a status packet (0 if there is none).
  std::uint8_t error() const { return (is_status() && !params.empty()) ? params[0] : 0; }
  /// The data bytes of a status packet (after the error byte).
  const std::uint8_t* data() const { return params.data() + (is_status() && !params.empty() ? 1 : 0); }
  /// The number of data bytes of a status packet.
  std::size_t data_size() const { return is_status() && !params.empty() ? params.size() - 1 : params.size(); }
};

/// Reads a little-endian unsigned value of `size` bytes.
inline std::uint32_t get_le(const std::uint8_t* p, int size) {
  std::uint32_t v = 0;
  for (int i = size - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
/// Reads a little-endian value of `size` bytes as the signed number the control table stores
/// (two's complement for 2- and 4-byte items that can be negative, `is_signed`).
inline std::int32_t get_value(const std::uint8_t* p, int size, bool is_signed) {
  const std::uint32_t u = get_le(p, size);
  if (!is_signed) return static_cast<std::int32_t>(u);
  if (size == 1) return static_cast<std::int8_t>(u);
  if (size == 2) return static_cast<std::int16_t>(u);
  return static_cast<std::int32_t>(u);
}
/// Writes `v` little-endian in `size` bytes.
inline void put_le(std::uint8_t* p, std::uint32_t v, int size) {
  for (int i = 0; i < size; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}

/// Incremental packet parser. Push bytes as they arrive (any split); next() yields each complete packet
/// whose CRC matches. Bytes that do not start a valid packet are skipped: a false header (bad ID, bad
/// length, CRC mismatch) costs one byte and the search resumes after it, so the parser resynchronises on
/// the next real header. Memory is bounded: the buffer never holds more than one maximum-size packet plus
/// the last pushed chunk.
class Parser {
 public:
  /// A parser accepting length fields up to `max_length`.
  explicit Parser(std::size_t max_length = kDefaultMaxLength) : max_length_(max_length) {
    buf_.reserve(max_length_ + 64);
  }
  /// Appends received bytes.
  void push(const std::uint8_t* data, std::size_t n) {
    // Keep memory bounded when a long stream contains no header at all: the bytes before the last three
    // cannot start a packet once scanning has passed them.
    compact();
    buf_.insert(buf_.end(), data, data + n);
  }
  /// Extracts the next complete, CRC-valid packet into `out`. Returns false when more bytes are needed.
  bool next(Packet& out) {
    for (;;) {
      // Find a header at or after pos_.
      std::size_t i = pos_;
      const std::size_t n = buf_.size();
      while (i + 4 <= n && !(buf_[i] == kHeader0 && buf_[i + 1] == kHeader1 && buf_[i + 2] == kHeader2 &&
                             buf_[i + 3] == kReserved))
        ++i;
      if (i + 4 > n) {  // no full header: keep a possible partial header at the end
        const std::size_t keep = std::min<std::size_t>(3, n - pos_);
        discarded_ += (n - keep) - pos_;
        pos_ = n - keep;
        return false;
      }
      discarded_ += i - pos_;
      pos_ = i;
      if (n - pos_ < static_cast<std::size_t>(kPrefixBytes)) return false;
      const std::uint8_t id = buf_[pos_ + 4];
      const std::size_t length = buf_[pos_ + 5] | (static_cast<std::size_t>(buf_[pos_ + 6]) << 8);
      if (id == 0xFD || id == 0xFF || length < 3 || length > max_length_) {  // not a real header
        ++false_headers_;
        skip_one();
        continue;
      }
      const std::size_t total = kPrefixBytes + length;
      if (n - pos_ < total) return false;  // wait for the rest
      const std::uint8_t* p = buf_.data() + pos_;
      const std::uint16_t crc = crc16(p, total - 2);
      if ((p[total - 2] | (p[total - 1] << 8)) != crc) {
        ++crc_errors_;
        skip_one();
        continue;
      }
      out.id = id;
      out.instruction = p[kPrefixBytes];
      out.params.clear();
      const std::uint8_t* body = p + kPrefixBytes + 1;
      const std::size_t body_n = length - 3;
      const bool fast_reply = out.instruction == static_cast<std::uint8_t>(Instruction::kStatus) && id == kBroadcastId;
      if (fast_reply)
        out.params.insert(out.params.end(), body, body + body_n);
      else
        unstuff(body, body_n, out.params);
      out.wire_size = total;
      pos_ += total;
      ++packets_;
      return true;
    }
  }
  /// Drops every buffered byte (call before sending a new instruction, like flushing the port).
  void reset() {
    discarded_ += buf_.size() - pos_;
    buf_.clear();
    pos_ = 0;
  }
  /// Bytes buffered and not yet consumed.
  std::size_t pending() const { return buf_.size() - pos_; }
  /// The buffered, unconsumed bytes (pending() of them): after a timeout, the incomplete packet if any.
  const std::uint8_t* pending_data() const { return buf_.data() + pos_; }
  /// Packets with a header and plausible length whose CRC did not match.
  std::size_t crc_errors() const { return crc_errors_; }
  /// Headers rejected for an impossible ID or length.
  std::size_t false_headers() const { return false_headers_; }
  /// Bytes skipped while searching for a header.
  std::size_t discarded_bytes() const { return discarded_; }
  /// Valid packets extracted so far.
  std::size_t packets() const { return packets_; }

 private:
  /// Gives up the header at pos_ and resumes the search one byte later.
  void skip_one() {
    ++pos_;
    ++discarded_;
  }
  /// Moves unconsumed bytes to the front of the buffer.
  void compact() {
    if (pos_ == 0) return;
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos_));
    pos_ = 0;
  }

  std::size_t max_length_;            ///< largest accepted length field
  std::vector<std::uint8_t> buf_;     ///< received bytes
  std::size_t pos_ = 0;               ///< first unconsumed byte in buf_
  std::size_t crc_errors_ = 0;        ///< see crc_errors()
  std::size_t false_headers_ = 0;     ///< see false_headers()
  std::size_t discarded_ = 0;         ///< see discarded_bytes()
  std::size_t packets_ = 0;           ///< see packets()
};

}  // namespace snakecpp::dynamixel
