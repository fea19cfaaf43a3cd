// FDCAN1 bit timing, filters and Rx element decoding (stm32g4_fdcan_config.hpp,
// stm32g4_fdcan.hpp). RM0440 "FDCAN": bit time = (1 + TSEG1 + TSEG2) x prescaler /
// f_kernel, sample point (1 + TSEG1) / (1 + TSEG1 + TSEG2); NBTP/DBTP fields hold
// value - 1; standard filter element SFT 31:30, SFEC 29:27, SFID1 26:16, SFID2 10:0.
#include <gtest/gtest.h>

#include "stm32g4_fdcan.hpp"
#include "stm32g4_fdcan_config.hpp"

namespace g4 = fuelpump::targets::stm32g4;

TEST(Stm32g4Fdcan, NominalBitTiming1Mbit) {
  // 170 MHz / 1 Mbit/s = 170 tq with prescaler 1; 80 % -> 136 tq before the sample
  // point: TSEG1 = 135, TSEG2 = 34, SJW = 34.
  const g4::BitTiming& t = g4::kFdcanConfig.nominal;
  ASSERT_TRUE(t.ok);
  EXPECT_EQ(t.prescaler, 1u);
  EXPECT_EQ(t.seg1, 135u);
  EXPECT_EQ(t.seg2, 34u);
  EXPECT_EQ(t.sjw, 34u);
  EXPECT_EQ(t.tq_per_bit(), 170u);
  EXPECT_EQ(t.bitrate(170'000'000u), 1'000'000u);
  EXPECT_EQ(t.sample_point_permille(), 800u);
}

TEST(Stm32g4Fdcan, DataBitTiming5Mbit) {
  // 170 MHz / 5 Mbit/s = 34 tq; round(0.8 x 34) = 27 before the sample point:
  // TSEG1 = 26, TSEG2 = 7, SJW = 7, sample point 27 / 34 = 79.4 %.
  const g4::BitTiming& t = g4::kFdcanConfig.data;
  ASSERT_TRUE(t.ok);
  EXPECT_EQ(t.prescaler, 1u);
  EXPECT_EQ(t.seg1, 26u);
  EXPECT_EQ(t.seg2, 7u);
  EXPECT_EQ(t.sjw, 7u);
  EXPECT_EQ(t.tq_per_bit(), 34u);
  EXPECT_EQ(t.bitrate(170'000'000u), 5'000'000u);
  EXPECT_EQ(t.sample_point_permille(), 794u);
}

TEST(Stm32g4Fdcan, TimingRegisters) {
  // NBTP = NSJW 33 << 25 | NBRP 0 << 16 | NTSEG1 134 << 8 | NTSEG2 33.
  EXPECT_EQ(g4::kFdcanConfig.nbtp, (33u << 25) | (134u << 8) | 33u);
  EXPECT_EQ(g4::kFdcanConfig.nbtp, 0x42008621u);
  // DBTP = TDC (bit 23) | DBRP 0 | DTSEG1 25 << 8 | DTSEG2 6 << 4 | DSJW 6.
  EXPECT_EQ(g4::kFdcanConfig.dbtp, 0x00801966u);
  // TDCO = data sample point in kernel clocks = (1 + 26) x 1 = 27, TDCF = 0.
  EXPECT_EQ(g4::kFdcanConfig.tdcr, 27u << 8);
  // INIT | CCE | FDOE | BRSE.
  EXPECT_EQ(g4::kFdcanConfig.cccr, 0x00000303u);
}

TEST(Stm32g4Fdcan, BitTimingSearch) {
  // 80 MHz, 1 Mbit/s: 80 tq, 64 before the sample point -> TSEG1 63, TSEG2 16.
  const g4::BitTiming a = g4::compute_bit_timing(80'000'000u, 1'000'000u, 800u, g4::kNominalLimits);
  ASSERT_TRUE(a.ok);
  EXPECT_EQ(a.prescaler, 1u);
  EXPECT_EQ(a.seg1, 63u);
  EXPECT_EQ(a.seg2, 16u);
  // 170 MHz, 500 kbit/s: 340 tq at prescaler 1, but 80 % needs TSEG1 = 271 > 256, so
  // prescaler 2: 170 tq, TSEG1 135, TSEG2 34.
  const g4::BitTiming b = g4::compute_bit_timing(170'000'000u, 500'000u, 800u, g4::kNominalLimits);
  ASSERT_TRUE(b.ok);
  EXPECT_EQ(b.prescaler, 2u);
  EXPECT_EQ(b.tq_per_bit(), 170u);
  EXPECT_EQ(b.seg1, 135u);
  EXPECT_EQ(b.bitrate(170'000'000u), 500'000u);
  // 170 MHz, 2 Mbit/s data: 85 tq > 1 + 32 + 16, so prescaler 5 (17 tq).
  const g4::BitTiming c = g4::compute_bit_timing(170'000'000u, 2'000'000u, 800u, g4::kDataLimits);
  ASSERT_TRUE(c.ok);
  EXPECT_EQ(c.prescaler, 5u);
  EXPECT_EQ(c.tq_per_bit(), 17u);
  EXPECT_EQ(c.seg1, 13u);  // round(0.8 x 17) = 14 before the sample point
  EXPECT_EQ(c.seg2, 3u);
  // 3 Mbit/s does not divide 170 MHz.
  EXPECT_FALSE(g4::compute_bit_timing(170'000'000u, 3'000'000u, 800u, g4::kDataLimits).ok);
  EXPECT_FALSE(g4::compute_bit_timing(170'000'000u, 0u, 800u, g4::kDataLimits).ok);
}

TEST(Stm32g4Fdcan, StandardFilterElements) {
  // 0x200: classic filter (SFT = 10), store in FIFO 0 (SFEC = 001), SFID1 0x200, mask 0x7FF.
  EXPECT_EQ(g4::kStandardFilters[0], 0x8A0007FFu);
  // 0x201: classic filter, store in FIFO 1 (SFEC = 010), SFID1 0x201, mask 0x7FF.
  EXPECT_EQ(g4::kStandardFilters[1], 0x920107FFu);
  EXPECT_EQ(g4::standard_filter_element(g4::FilterType::kDualId, g4::FilterAction::kStoreFifo0, 0x200u, 0x201u),
            0x4A000201u);
  EXPECT_EQ(g4::standard_filter_element(g4::FilterType::kRange, g4::FilterAction::kReject, 0x100u, 0x1FFu),
            0x190001FFu);
}

TEST(Stm32g4Fdcan, GlobalFilterRejectsEverythingElse) {
  // LSS = 2 (0x20000), ANFS = 10 (0x20), ANFE = 10 (0x08), RRFS (0x2), RRFE (0x1),
  // both FIFOs blocking (F0OM = F1OM = 0), LSE = 0.
  EXPECT_EQ(g4::kFdcanConfig.rxgfc, 0x0002002Bu);
}

TEST(Stm32g4Fdcan, AcceptanceOverAllStandardIds) {
  // Only 0x200 (FIFO 0) and 0x201 (FIFO 1) pass the list; the global filter rejects the rest.
  for (std::uint32_t id = 0; id <= 0x7FFu; ++id) {
    g4::FilterAction action = g4::FilterAction::kDisable;
    for (std::uint32_t e : g4::kStandardFilters) {
      action = g4::filter_match(e, id);
      if (action != g4::FilterAction::kDisable) break;
    }
    if (id == 0x200u) {
      EXPECT_EQ(action, g4::FilterAction::kStoreFifo0);
    } else if (id == 0x201u) {
      EXPECT_EQ(action, g4::FilterAction::kStoreFifo1);
    } else {
      EXPECT_EQ(action, g4::FilterAction::kDisable) << id;
    }
  }
}

TEST(Stm32g4Fdcan, InterruptsOnLineZero) {
  // RF0N, RF0L, RF1N, RF1L, BO; every group on line 0, line 0 enabled.
  EXPECT_EQ(g4::kFdcanConfig.ie, 0x0008002Du);
  EXPECT_EQ(g4::kFdcanConfig.ils, 0u);
  EXPECT_EQ(g4::kFdcanConfig.ile, 1u);
}

TEST(Stm32g4Fdcan, DecodeClassicStandardFrame) {
  std::uint32_t w[18] = {};
  w[0] = 0x200u << 18;                    // XTD = 0, ID in 28:18
  w[1] = (8u << 16) | 0x1234u;            // DLC 8, classic, timestamp
  w[2] = 0x44332211u;
  w[3] = 0x88776655u;
  const g4::Frame f = g4::decode_rx_element(w);
  EXPECT_EQ(f.id, 0x200u);
  EXPECT_FALSE(f.fd);
  EXPECT_EQ(f.len, 8u);
  for (std::uint32_t i = 0; i < 8u; ++i) EXPECT_EQ(f.data[i], 0x11u * (i + 1u));
}

TEST(Stm32g4Fdcan, DecodeFdAndExtendedFrames) {
  std::uint32_t w[18] = {};
  w[0] = (1u << 30) | 0x12345678u;        // XTD, 29-bit ID
  w[1] = (1u << 21) | (1u << 20) | (13u << 16);  // FDF, BRS, DLC 13 = 32 bytes
  for (std::uint32_t i = 0; i < 8u; ++i) w[2u + i] = 0x01010101u * (i + 1u);
  const g4::Frame f = g4::decode_rx_element(w);
  EXPECT_EQ(f.id, 0x12345678u | fuelpump::hal::kCanEffFlag);
  EXPECT_TRUE(f.fd);
  EXPECT_EQ(f.len, 32u);
  EXPECT_EQ(f.data[0], 1u);
  EXPECT_EQ(f.data[31], 8u);
  EXPECT_EQ(f.data[32], 0u);
  // A classic frame with DLC > 8 carries 8 bytes.
  std::uint32_t c[18] = {};
  c[0] = 0x201u << 18;
  c[1] = 12u << 16;
  EXPECT_EQ(g4::decode_rx_element(c).len, 8u);
}
