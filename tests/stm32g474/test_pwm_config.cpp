// TIM1/TIM8 PWM configuration (stm32g4_pwm_config.hpp, stm32g4_pwm.hpp). Expected values
// worked out by hand from RM0440 "TIM1/TIM8/TIM20": centre-aligned period = 2 ARR / f,
// the BDTR.DTG encoding, PWM mode 1 duty = CCR / ARR.
#include <gtest/gtest.h>

#include <limits>

#include "stm32g4_pwm.hpp"
#include "stm32g4_pwm_config.hpp"

namespace g4 = fuelpump::targets::stm32g4;

TEST(Stm32g4Pwm, ArrFor20kHzCentreAlignedAt170MHz) {
  // 170 MHz / (2 x 20 kHz) = 4250; period 2 x 4250 / 170 MHz = 50 us.
  EXPECT_EQ(g4::center_aligned_arr(170'000'000u, 20'000u), 4250u);
  EXPECT_EQ(g4::kPwmConfig.tim1.arr, 4250u);
  EXPECT_EQ(g4::kPwmConfig.tim8.arr, 4250u);
}

TEST(Stm32g4Pwm, ArrRejectsInexactOrTooLargePeriods) {
  EXPECT_EQ(g4::center_aligned_arr(170'000'000u, 0u), 0u);
  EXPECT_EQ(g4::center_aligned_arr(170'000'000u, 30'000u), 0u);  // 2833.33
  EXPECT_EQ(g4::center_aligned_arr(170'000'000u, 1'000u), 0u);   // 85000 > 0xFFFF
  EXPECT_EQ(g4::center_aligned_arr(170'000'000u, 10'000u), 8500u);
}

TEST(Stm32g4Pwm, DeadTime100ns) {
  // 100 ns x 170 MHz = 17 ticks: first range, DTG = 17.
  const g4::DeadTime d = g4::encode_dead_time(100u, 170'000'000u);
  ASSERT_TRUE(d.ok);
  EXPECT_EQ(d.dtg, 0x11u);
  EXPECT_EQ(d.ticks, 17u);
}

TEST(Stm32g4Pwm, DeadTime500ns) {
  // 85 ticks <= 127: DTG = 85 = 0x55.
  const g4::DeadTime d = g4::encode_dead_time(500u, 170'000'000u);
  ASSERT_TRUE(d.ok);
  EXPECT_EQ(d.dtg, 0x55u);
  EXPECT_EQ(d.ticks, 85u);
  EXPECT_EQ(g4::kPwmConfig.dead_time.dtg, 0x55u);
}

TEST(Stm32g4Pwm, DeadTime1us) {
  // 170 ticks: second range, (64 + x) x 2 = 170 -> x = 21, DTG = 0b10_010101 = 0x95.
  const g4::DeadTime d = g4::encode_dead_time(1000u, 170'000'000u);
  ASSERT_TRUE(d.ok);
  EXPECT_EQ(d.dtg, 0x95u);
  EXPECT_EQ(d.ticks, 170u);
}

TEST(Stm32g4Pwm, DeadTimeRoundsUp) {
  // 101 ns = 17.17 ticks -> 18; 760 ns = 129.2 -> 130 = (64 + 1) x 2 -> 0x81;
  // 2 us = 340 ticks -> third range (32 + x) x 8 >= 340 -> x = 11 (344), 0xCB;
  // 4 us = 680 ticks -> fourth range (32 + x) x 16 >= 680 -> x = 11 (688), 0xEB.
  EXPECT_EQ(g4::encode_dead_time(101u, 170'000'000u).ticks, 18u);
  EXPECT_EQ(g4::encode_dead_time(760u, 170'000'000u).dtg, 0x81u);
  EXPECT_EQ(g4::encode_dead_time(2000u, 170'000'000u).dtg, 0xCBu);
  EXPECT_EQ(g4::encode_dead_time(2000u, 170'000'000u).ticks, 344u);
  EXPECT_EQ(g4::encode_dead_time(4000u, 170'000'000u).dtg, 0xEBu);
  EXPECT_EQ(g4::encode_dead_time(4000u, 170'000'000u).ticks, 688u);
}

TEST(Stm32g4Pwm, DeadTimeOutOfRange) {
  // The longest dead time is (32 + 31) x 16 = 1008 ticks = 5.929 us at 170 MHz.
  const g4::DeadTime longest = g4::encode_dead_time(5929u, 170'000'000u);
  ASSERT_TRUE(longest.ok);
  EXPECT_EQ(longest.dtg, 0xFFu);
  EXPECT_EQ(longest.ticks, 1008u);
  EXPECT_FALSE(g4::encode_dead_time(5930u, 170'000'000u).ok);  // 1008.1 -> 1009 ticks
  EXPECT_FALSE(g4::encode_dead_time(6000u, 170'000'000u).ok);
  EXPECT_FALSE(g4::encode_dead_time(10'000u, 170'000'000u).ok);
}

TEST(Stm32g4Pwm, DeadTimeEncodingNeverShorterAndSmallest) {
  // Every request from 0 to 5929 ns: the code decodes to at least the requested ticks
  // (ceil(ns x 170 MHz)), and no code gives a shorter dead time that is still enough.
  for (std::uint32_t ns = 0; ns <= 5929u; ++ns) {
    const std::uint32_t needed = static_cast<std::uint32_t>((static_cast<std::uint64_t>(ns) * 170u + 999u) / 1000u);
    const g4::DeadTime d = g4::encode_dead_time(ns, 170'000'000u);
    ASSERT_TRUE(d.ok) << ns;
    EXPECT_EQ(d.ticks, g4::dead_time_ticks(d.dtg));
    EXPECT_GE(d.ticks, needed) << ns;
    for (std::uint32_t code = 0; code < 256u; ++code) {
      const std::uint32_t t = g4::dead_time_ticks(static_cast<std::uint8_t>(code));
      if (t >= needed) {
        EXPECT_LE(d.ticks, t) << ns << " ns, code " << code;
      }
    }
  }
}

TEST(Stm32g4Pwm, AdcTriggerPosition) {
  // Centre of the three current samples (6.5-cycle sampling, 19-cycle conversions at
  // 42.5 MHz): end of the third sampling window 2 x 19 + 6.5 = 44.5 ADC cycles = 178
  // timer ticks after the trigger; centre 89 ticks -> CCR4 = 4250 - 89 = 4161.
  EXPECT_EQ(g4::kAdcTriggerAdvanceTicks, 89u);
  EXPECT_EQ(g4::kPwmConfig.tim1.ccr4, 4161u);
  EXPECT_EQ(g4::adc_trigger_ccr4(4250u, 89u), 4161u);
  EXPECT_EQ(g4::adc_trigger_ccr4(4250u, 0u), 4249u);
  EXPECT_EQ(g4::adc_trigger_ccr4(4250u, 5000u), 1u);
}

TEST(Stm32g4Pwm, MaximumCcrLeavesTheLowSideOnDuringSampling) {
  // 4250 - 89 (half window) - 85 (500 ns dead time) - 85 (500 ns settling) = 3991.
  EXPECT_EQ(g4::max_ccr_for_sampling(4250u, 89u, 85u, 85u), 3991u);
  EXPECT_EQ(g4::kCcrMax, 3991u);
  EXPECT_EQ(g4::kCcrMin, 0u);
  EXPECT_EQ(g4::max_ccr_for_sampling(100u, 60u, 30u, 20u), 0u);
}

TEST(Stm32g4Pwm, DutyToCcr) {
  const auto c = [](float d) { return g4::duty_to_ccr(d, 4250u, 0u, 3991u); };
  EXPECT_EQ(c(0.5f).value, 2125u);
  EXPECT_FALSE(c(0.5f).clamped);
  EXPECT_EQ(c(0.25f).value, 1063u);     // 1062.5 rounds up
  EXPECT_EQ(c(0.1f).value, 425u);
  EXPECT_EQ(c(0.0f).value, 0u);
  EXPECT_FALSE(c(0.0f).clamped);
  EXPECT_EQ(c(-0.2f).value, 0u);
  EXPECT_TRUE(c(-0.2f).clamped);
  EXPECT_EQ(c(0.939f).value, 3991u);    // 3990.75
  EXPECT_EQ(c(1.0f).value, 3991u);
  EXPECT_TRUE(c(1.0f).clamped);
  EXPECT_EQ(c(std::numeric_limits<float>::quiet_NaN()).value, 2125u);
  EXPECT_TRUE(c(std::numeric_limits<float>::quiet_NaN()).clamped);
  EXPECT_EQ(c(std::numeric_limits<float>::infinity()).value, 3991u);
  EXPECT_EQ(g4::duty_to_ccr(0.5f, 4250u, 500u, 3000u).value, 2125u);
  EXPECT_EQ(g4::duty_to_ccr(0.05f, 4250u, 500u, 3000u).value, 500u);
}

TEST(Stm32g4Pwm, Tim1RegisterValues) {
  const g4::AdvancedTimerRegisters& t = g4::kPwmConfig.tim1;
  EXPECT_EQ(t.cr1, 0x000000A4u);    // CMS = 01 (0x20), ARPE (0x80), URS (0x04), CKD = 00
  EXPECT_EQ(t.cr2, 0x00700010u);    // MMS2 = 0111 OC4REF (0x700000), MMS = 001 enable (0x10)
  EXPECT_EQ(t.smcr, 0u);
  EXPECT_EQ(t.dier, 0x00000080u);   // BIE
  EXPECT_EQ(t.ccmr1, 0x00006868u);  // OC1M = OC2M = 0110 PWM1, OC1PE, OC2PE
  EXPECT_EQ(t.ccmr2, 0x00007868u);  // OC3M = 0110 PWM1 + OC3PE, OC4M = 0111 PWM2 + OC4PE
  EXPECT_EQ(t.ccer, 0x00000555u);   // CC1E CC1NE CC2E CC2NE CC3E CC3NE, all active high
  EXPECT_EQ(t.psc, 0u);
  EXPECT_EQ(t.rcr, 1u);
  EXPECT_EQ(t.ccr_initial, 2125u);
  // DTG 0x55 | LOCK 01 (0x100) | OSSI (0x400) | OSSR (0x800) | BKE (0x1000), BKP = 0
  // (active low), AOE = 0, MOE = 0, BKF = 0011 (0x30000).
  EXPECT_EQ(t.bdtr, 0x00031D55u);
  EXPECT_EQ(t.bdtr & 0x8000u, 0u);  // MOE off: the safe state at start
  EXPECT_EQ(t.af1, 0x00000001u);    // BKINE, BKINP = 0
}

TEST(Stm32g4Pwm, Tim8IsTheSlave) {
  const g4::AdvancedTimerRegisters& t = g4::kPwmConfig.tim8;
  EXPECT_EQ(t.smcr, 0x00000006u);   // SMS = 0110 trigger mode, TS = 00000 (ITR0 = TIM1)
  EXPECT_EQ(t.cr2, 0u);
  EXPECT_EQ(t.ccmr2, 0x00000068u);  // channel 3 only
  EXPECT_EQ(t.cr1, g4::kPwmConfig.tim1.cr1);
  EXPECT_EQ(t.bdtr, g4::kPwmConfig.tim1.bdtr);
  EXPECT_EQ(t.ccer, g4::kPwmConfig.tim1.ccer);
}

TEST(Stm32g4Pwm, TriggerSelectionEncoding) {
  // TS[4:0]: ITR0..3 = 00000..00011, ITR4 = 01000 ... ITR10 = 01110; TS[2:0] at bits
  // 6:4, TS[4:3] at bits 21:20.
  EXPECT_EQ(g4::tim::smcr_ts_itr(0u), 0x00000000u);
  EXPECT_EQ(g4::tim::smcr_ts_itr(3u), 0x00000030u);
  EXPECT_EQ(g4::tim::smcr_ts_itr(4u), 0x00100000u);
  EXPECT_EQ(g4::tim::smcr_ts_itr(5u), 0x00100010u);
  EXPECT_EQ(g4::tim::smcr_ts_itr(8u), 0x00100040u);
}

TEST(Stm32g4Pwm, RejectsUnencodableParameters) {
  EXPECT_FALSE(g4::make_pwm_config({170'000'000u, 20'000u, 7'000u, 89u, 3u}).ok);  // dead time
  EXPECT_FALSE(g4::make_pwm_config({170'000'000u, 30'000u, 500u, 89u, 3u}).ok);   // period
  EXPECT_FALSE(g4::make_pwm_config({170'000'000u, 20'000u, 500u, 89u, 16u}).ok);  // BKF
}
