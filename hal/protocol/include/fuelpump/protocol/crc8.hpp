#pragma once
// CRC-8 SAE J1850 (AUTOSAR Crc_CalculateCRC8): polynomial 0x1D, initial value 0xFF,
// no reflection, final XOR 0xFF. Check value for "123456789": 0x4B.
// Table driven (256-byte table in flash, built at compile time). No OS, no heap.
#include <cstddef>
#include <cstdint>

namespace fuelpump::protocol {

inline constexpr std::uint8_t kCrc8Poly = 0x1D;
inline constexpr std::uint8_t kCrc8Init = 0xFF;
inline constexpr std::uint8_t kCrc8XorOut = 0xFF;

struct Crc8Table {
  std::uint8_t v[256];
};

constexpr Crc8Table make_crc8_table() {
  Crc8Table t{};
  for (unsigned i = 0; i < 256U; ++i) {
    unsigned r = i;
    for (int b = 0; b < 8; ++b) r = (r & 0x80U) != 0U ? ((r << 1U) ^ kCrc8Poly) & 0xFFU : (r << 1U) & 0xFFU;
    t.v[i] = static_cast<std::uint8_t>(r);
  }
  return t;
}

inline constexpr Crc8Table kCrc8Table = make_crc8_table();

// Continue a running CRC register (no initial value, no final XOR applied here).
constexpr std::uint8_t crc8_update(std::uint8_t reg, const std::uint8_t* data, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) reg = kCrc8Table.v[static_cast<std::uint8_t>(reg ^ data[i])];
  return reg;
}
constexpr std::uint8_t crc8_update(std::uint8_t reg, std::uint8_t byte) {
  return kCrc8Table.v[static_cast<std::uint8_t>(reg ^ byte)];
}

// The complete CRC-8 SAE J1850 of a byte string.
constexpr std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::size_t n) {
  return static_cast<std::uint8_t>(crc8_update(kCrc8Init, data, n) ^ kCrc8XorOut);
}

}  // namespace fuelpump::protocol
