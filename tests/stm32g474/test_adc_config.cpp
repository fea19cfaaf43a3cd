// ADC1/ADC2 injected sequences and conversion scaling (stm32g4_adc_config.hpp,
// stm32g4_adc.hpp). Expected values by hand from RM0440 "ADC_JSQR", "ADC_SMPRx",
// "ADC12_CCR" and the stated board values (stm32g4_board_config.hpp).
#include <gtest/gtest.h>

#include "stm32g4_adc.hpp"
#include "stm32g4_adc_config.hpp"

namespace g4 = fuelpump::targets::stm32g4;

TEST(Stm32g4Adc, Adc1InjectedSequence) {
  // JL = 3 (4 ranks), JEXTSEL = 01000 TIM1_TRGO2 (0x20), JEXTEN = 01 rising (0x80),
  // JSQ1 = 1 (0x200), JSQ2 = 2 (0x10000), JSQ3 = 3 (0x600000), JSQ4 = 4 (0x20000000).
  EXPECT_EQ(g4::kAdcConfig.adc1.jsqr, 0x206102A3u);
}

TEST(Stm32g4Adc, Adc2InjectedSequence) {
  // JL = 2 (3 ranks), same trigger, JSQ1 = 3 (0x600), JSQ2 = 4 (0x20000), JSQ3 = 5 (0xA00000).
  EXPECT_EQ(g4::kAdcConfig.adc2.jsqr, 0x00A206A2u);
}

TEST(Stm32g4Adc, SamplingTimes) {
  // ADC1: SMP1..SMP3 = 001 (6.5 cycles) at bits 5:3, 8:6, 11:9; SMP4 = 011 (24.5) at 14:12.
  EXPECT_EQ(g4::kAdcConfig.adc1.smpr1, 0x00003248u);
  EXPECT_EQ(g4::kAdcConfig.adc1.smpr2, 0u);
  // ADC2: SMP3..SMP5 = 001 at bits 11:9, 14:12, 17:15.
  EXPECT_EQ(g4::kAdcConfig.adc2.smpr1, 0x00009200u);
  EXPECT_EQ(g4::kAdcConfig.adc2.smpr2, 0u);
  // A channel >= 10 lands in SMPR2: channel 12, 47.5 cycles (100) at bits 8:6.
  constexpr std::uint32_t ch[1] = {12u};
  constexpr std::uint32_t code[1] = {4u};
  EXPECT_EQ(g4::sampling_times(ch, code, 1u).smpr2, 0x00000100u);
  EXPECT_EQ(g4::sampling_times(ch, code, 1u).smpr1, 0u);
}

TEST(Stm32g4Adc, ConfigurationAndCommonRegisters) {
  EXPECT_EQ(g4::kAdcConfig.adc1.cfgr, 0x80000000u);  // 12 bit, right aligned, JQDIS
  EXPECT_EQ(g4::kAdcConfig.adc2.cfgr, 0x80000000u);
  EXPECT_EQ(g4::kAdcConfig.adc1.ier, 0x00000040u);   // JEOSIE on ADC1 only
  EXPECT_EQ(g4::kAdcConfig.adc2.ier, 0u);
  EXPECT_EQ(g4::kAdcConfig.common_ccr, 0x00030000u);  // CKMODE = 11 (HCLK/4), DUAL = 00000
}

TEST(Stm32g4Adc, SequenceTiming) {
  // ADC1: 3 x (6.5 + 12.5) + (24.5 + 12.5) = 94 ADC cycles = 376 timer ticks (2.2 us).
  EXPECT_EQ(g4::sequence_ticks(g4::kAdc1Codes, 4u, 4u), 376u);
  // ADC2: 3 x 19 = 57 cycles = 228 ticks: ends before ADC1.
  EXPECT_EQ(g4::sequence_ticks(g4::kAdc2Codes, 3u, 4u), 228u);
  EXPECT_EQ(g4::sampling_centre_ticks(g4::adc::kSmp6_5, 3u, 4u), 89u);
  EXPECT_EQ(g4::sampling_centre_ticks(g4::adc::kSmp6_5, 1u, 4u), 13u);  // 6.5 / 2 cycles = 13 ticks
}

TEST(Stm32g4Adc, CurrentScaling) {
  // 3.3 V / 4096 / (1 mOhm x 10) = 0.08056640625 A per count, negative (inverting
  // amplifier); full scale +-2048 counts = +-165 A (above the application's 90 A trip).
  EXPECT_FLOAT_EQ(g4::kCurrentScale.amps_per_count, -0.08056640625f);
  EXPECT_FLOAT_EQ(g4::kCurrentScale.nominal_offset_counts, 2048.0f);
  EXPECT_FLOAT_EQ(g4::counts_to_amps(2048u, 2048.0f, g4::kCurrentScale), 0.0f);
  EXPECT_FLOAT_EQ(g4::counts_to_amps(2148u, 2048.0f, g4::kCurrentScale), -8.056640625f);
  EXPECT_FLOAT_EQ(g4::counts_to_amps(1948u, 2048.0f, g4::kCurrentScale), 8.056640625f);
  EXPECT_FLOAT_EQ(g4::counts_to_amps(0u, 2048.0f, g4::kCurrentScale), 165.0f);
  EXPECT_FLOAT_EQ(g4::counts_to_amps(2048u, 2050.5f, g4::kCurrentScale), 0.201416015625f);
  const g4::CurrentScale plain = g4::current_scale(3.3f, 12u, 0.002f, 10.0f, false);
  EXPECT_FLOAT_EQ(plain.amps_per_count, 0.040283203125f);
}

TEST(Stm32g4Adc, BusVoltageScaling) {
  // 3.3 V / 4096 x (1.2 MOhm + 10 kOhm) / 10 kOhm = 0.0974853515625 V per count.
  EXPECT_FLOAT_EQ(g4::kBusVoltsPerCount, 0.0974853515625f);
  EXPECT_FLOAT_EQ(2770.0f * g4::kBusVoltsPerCount, 270.034423828125f);
  EXPECT_FLOAT_EQ(4095.0f * g4::kBusVoltsPerCount, 399.2025146484375f);
}

TEST(Stm32g4Adc, OffsetCalibration) {
  g4::OffsetCalibration<2> cal(4u, 2048.0f, 205.0f);
  EXPECT_FALSE(cal.done());
  EXPECT_FLOAT_EQ(cal.offset(0), 2048.0f);  // nominal until samples arrive
  const std::uint32_t a[2] = {2040u, 2100u};
  const std::uint32_t b[2] = {2044u, 2110u};
  EXPECT_FALSE(cal.add(a));
  EXPECT_FALSE(cal.add(b));
  EXPECT_FALSE(cal.add(a));
  EXPECT_TRUE(cal.add(b));
  EXPECT_TRUE(cal.done());
  EXPECT_FLOAT_EQ(cal.offset(0), 2042.0f);
  EXPECT_FLOAT_EQ(cal.offset(1), 2105.0f);
  EXPECT_TRUE(cal.valid());
  const std::uint32_t c[2] = {0u, 0u};
  EXPECT_TRUE(cal.add(c));  // ignored once complete
  EXPECT_FLOAT_EQ(cal.offset(0), 2042.0f);

  g4::OffsetCalibration<1> off(2u, 2048.0f, 205.0f);
  const std::uint32_t low[1] = {1800u};
  off.add(low);
  off.add(low);
  EXPECT_FALSE(off.valid());  // 248 counts from mid-scale
}
