#pragma once
/// \file dynamixel/crc.hpp
/// CRC-16 of Dynamixel Protocol 2.0.
///
/// Tutorial
/// --------
///     const std::uint8_t ping[] = {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x01};
///     std::uint16_t c = snakecpp::dynamixel::crc16(ping, sizeof ping);   // 0x4E19: bytes 19 4E on the wire
///
/// The CRC is CRC-16/BUYPASS: polynomial 0x8005 (x^16 + x^15 + x^2 + 1), initial value 0, no reflection,
/// no final xor. It covers every byte of the packet from the first header byte up to the last parameter,
/// *after* byte stuffing (ROBOTIS e-Manual, "CRC Calculation" and Protocol 2.0 "Packet Process"). It goes on
/// the wire low byte first. Test vector (e-Manual, Protocol 2.0, Ping example 1): Ping to ID 1,
/// `FF FF FD 00 01 03 00 01` -> CRC bytes `19 4E`.
///
/// The 256-entry table is computed at compile time from the polynomial.
#include <array>
#include <cstddef>
#include <cstdint>

namespace snakecpp::dynamixel {

namespace detail {
/// The byte-wise lookup table of the MSB-first CRC with polynomial 0x8005.
constexpr std::array<std::uint16_t, 256> make_crc_table() {
  std::array<std::uint16_t, 256> table{};
  for (int i = 0; i < 256; ++i) {
    std::uint16_t c = static_cast<std::uint16_t>(i << 8);
    for (int bit = 0; bit < 8; ++bit)
      c = static_cast<std::uint16_t>((c & 0x8000u) ? ((c << 1) ^ 0x8005u) : (c << 1));
    table[static_cast<std::size_t>(i)] = c;
  }
  return table;
}
/// The table, built once at compile time.
inline constexpr std::array<std::uint16_t, 256> kCrcTable = make_crc_table();
}  // namespace detail

/// Continues a CRC over `n` more bytes. Start with `crc = 0`; feeding a packet in pieces gives the same
/// result as feeding it whole (the emulator uses this for the cumulative CRCs of a fast sync read reply).
constexpr std::uint16_t crc16_update(std::uint16_t crc, const std::uint8_t* data, std::size_t n) {
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = static_cast<std::size_t>(((crc >> 8) ^ data[j]) & 0xFFu);
    crc = static_cast<std::uint16_t>((crc << 8) ^ detail::kCrcTable[i]);
  }
  return crc;
}

/// CRC-16 of `n` bytes from initial value 0.
constexpr std::uint16_t crc16(const std::uint8_t* data, std::size_t n) { return crc16_update(0, data, n); }

}  // namespace snakecpp::dynamixel
