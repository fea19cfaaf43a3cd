// CRC-8 SAE J1850 and the E2E header.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "fuelpump/protocol/crc8.hpp"
#include "fuelpump/protocol/e2e.hpp"

namespace fp = fuelpump::protocol;

namespace {

std::uint8_t crc_of(const std::vector<std::uint8_t>& v) { return fp::crc8_sae_j1850(v.data(), v.size()); }

// Bit-by-bit reference, independent of the table.
std::uint8_t crc_bitwise(const std::vector<std::uint8_t>& v) {
  unsigned reg = 0xFF;
  for (std::uint8_t b : v) {
    reg ^= b;
    for (int i = 0; i < 8; ++i) reg = (reg & 0x80U) != 0U ? ((reg << 1U) ^ 0x1DU) & 0xFFU : (reg << 1U) & 0xFFU;
  }
  return static_cast<std::uint8_t>(reg ^ 0xFFU);
}

}  // namespace

TEST(Crc8, CheckValue123456789) {
  const char* s = "123456789";
  EXPECT_EQ(fp::crc8_sae_j1850(reinterpret_cast<const std::uint8_t*>(s), std::strlen(s)), 0x4B);
}

// AUTOSAR "Specification of CRC Routines", 8-bit SAE J1850 CRC calculation examples.
TEST(Crc8, AutosarExampleVectors) {
  EXPECT_EQ(crc_of({0x00, 0x00, 0x00, 0x00}), 0x59);
  EXPECT_EQ(crc_of({0xF2, 0x01, 0x83}), 0x37);
  EXPECT_EQ(crc_of({0x0F, 0xAA, 0x00, 0x55}), 0x79);
  EXPECT_EQ(crc_of({0x00, 0xFF, 0x55, 0x11}), 0xB8);
  EXPECT_EQ(crc_of({0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}), 0xCB);
  EXPECT_EQ(crc_of({0x92, 0x6B, 0x55}), 0x8C);
  EXPECT_EQ(crc_of({0xFF, 0xFF, 0xFF, 0xFF}), 0x74);
}

TEST(Crc8, TableMatchesBitwiseDefinition) {
  for (unsigned b = 0; b < 256; ++b) {
    EXPECT_EQ(crc_of({static_cast<std::uint8_t>(b)}), crc_bitwise({static_cast<std::uint8_t>(b)})) << b;
  }
  std::vector<std::uint8_t> v;
  for (unsigned i = 0; i < 300; ++i) v.push_back(static_cast<std::uint8_t>(i * 37U + 11U));
  EXPECT_EQ(crc_of(v), crc_bitwise(v));
}

TEST(Crc8, IsConstexpr) {
  constexpr std::uint8_t kData[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  static_assert(fp::crc8_sae_j1850(kData, sizeof kData) == 0x4B, "compile-time CRC");
  SUCCEED();
}

TEST(E2e, CrcCoversDataIdLowThenHighThenBytes1To7) {
  std::uint8_t f[8] = {0, 0x03, 0xC0, 0xDA, 0x00, 0x64, 0x00, 0x00};
  const std::vector<std::uint8_t> stream = {0x20, 0x0F, 0x03, 0xC0, 0xDA, 0x00, 0x64, 0x00, 0x00};
  EXPECT_EQ(fp::e2e_crc(0x0F20, f), crc_bitwise(stream));
  // byte 0 is not covered
  f[0] = 0xAA;
  EXPECT_EQ(fp::e2e_crc(0x0F20, f), crc_bitwise(stream));
  // the Data ID is: another id gives another CRC for the same bytes
  EXPECT_NE(fp::e2e_crc(0x0F20, f), fp::e2e_crc(0x0F21, f));
  EXPECT_NE(fp::e2e_crc(0x0F20, f), fp::e2e_crc(0x200F, f));  // byte order of the id matters
}

TEST(E2e, ProtectWritesCounterNibbleAndCrc) {
  std::uint8_t f[8] = {0, 0xA0, 1, 2, 3, 4, 5, 6};
  fp::e2e_protect(0x1234, 9, f);
  EXPECT_EQ(f[1], 0xA9);  // high nibble kept
  EXPECT_EQ(f[0], fp::e2e_crc(0x1234, f));
  EXPECT_EQ(fp::e2e_counter(f), 9);
}

TEST(E2e, AliveCounterRunsZeroToFourteen) {
  fp::AliveCounter c;
  for (int round = 0; round < 3; ++round) {
    for (std::uint8_t want = 0; want <= 14; ++want) EXPECT_EQ(c.take(), want);
  }
  EXPECT_EQ(fp::next_alive_counter(14), 0);
  EXPECT_EQ(fp::next_alive_counter(15), 0);
  c.reset(15);
  EXPECT_EQ(c.peek(), 0);
}
