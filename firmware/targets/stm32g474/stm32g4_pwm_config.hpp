#pragma once
// Pure configuration of the inverter PWM (TIM1 = set 1, TIM8 = set 2): register values
// computed from physical parameters, no register access (host-tested in tests/stm32g474).
//
// Why TIM1 + TIM8 and not HRTIM: two advanced timers give exactly two three-phase
// bridges with complementary outputs, hardware dead time, a break input each that clears
// MOE without software, and TRGO2 for the ADC trigger; it is the layout ST's motor-control
// SDK uses for two bridges. HRTIM's 184 ps resolution buys nothing at 20 kHz from
// 170 MHz (4250 counts per half period, 0.024 % duty resolution) and its fault/output
// logic is far larger to get right without hardware.
//
// Timing (RM0440 "TIM1/TIM8/TIM20", "Center-aligned mode", "Repetition counter",
// "Complementary outputs and dead-time insertion", "Using the break function"):
//   counter 0 -> ARR -> 0, centre-aligned mode 1, PWM period = 2 * ARR / f_timer
//   PWM mode 1, active high: high side on while CNT < CCRx, so duty = CCRx / ARR and
//   the low-side on time is centred on the counter peak (CNT = ARR), where the shunts
//   are sampled; OC4REF (PWM mode 2) rises at CNT = CCR4 counting up, i.e. shortly
//   before the peak, and is TRGO2, the ADC injected trigger.
//   RCR = 1, loaded by UG before the start: one update event per period, at the
//   underflow (CNT = 0) - the duties written after the peak-time sample apply from the
//   next valley for one full period. stm32g4_pwm.cpp checks the parity at start-up.
//   TIM8: same time base, slave in trigger mode on ITR0 = TIM1 TRGO (MMS = enable), so
//   both bridges share one carrier; the 30 degrees between the sets are in the phase
//   voltage references (the control core), not in the carriers.
#include <cstdint>

#include "stm32g4_registers.hpp"

namespace fuelpump::targets::stm32g4 {

// ARR of a centre-aligned timer for f_pwm: f_timer / (2 f_pwm). 0 if the division is
// not exact or the result does not fit 16 bits (TIM1/TIM8 ARR is 16 bit with no
// dithering).
constexpr std::uint32_t center_aligned_arr(std::uint32_t timer_clock_hz, std::uint32_t pwm_hz) {
  if (pwm_hz == 0u || timer_clock_hz % (2u * pwm_hz) != 0u) {
    return 0u;
  }
  const std::uint32_t arr = timer_clock_hz / (2u * pwm_hz);
  return arr <= 0xFFFFu ? arr : 0u;
}

// Dead-time generator (TIMx_BDTR.DTG[7:0], RM0440 "TIMx_BDTR"), tDTS = tCK_INT (CKD = 00):
//   DTG[7:5] = 0xx: DT = DTG[7:0]         x tDTS           0 .. 127 ticks, step 1
//   DTG[7:5] = 10x: DT = (64 + DTG[5:0]) x 2 tDTS        128 .. 254, step 2
//   DTG[7:5] = 110: DT = (32 + DTG[4:0]) x 8 tDTS        256 .. 504, step 8
//   DTG[7:5] = 111: DT = (32 + DTG[4:0]) x 16 tDTS       512 .. 1008, step 16
// The request is rounded up (never less dead time than asked for).
struct DeadTime {
  bool ok;
  std::uint8_t dtg;
  std::uint32_t ticks;  // inserted dead time in tDTS
};

constexpr std::uint32_t dead_time_ticks(std::uint8_t dtg) {
  const std::uint32_t d = dtg;
  if ((d & 0x80u) == 0u) return d;
  if ((d & 0xC0u) == 0x80u) return (64u + (d & 0x3Fu)) * 2u;
  if ((d & 0xE0u) == 0xC0u) return (32u + (d & 0x1Fu)) * 8u;
  return (32u + (d & 0x1Fu)) * 16u;
}

constexpr std::uint32_t ceil_div(std::uint32_t a, std::uint32_t b) { return (a + b - 1u) / b; }

constexpr DeadTime encode_dead_time(std::uint32_t dead_time_ns, std::uint32_t dts_clock_hz) {
  const std::uint64_t product = static_cast<std::uint64_t>(dead_time_ns) * dts_clock_hz;
  const std::uint64_t ticks64 = (product + 999'999'999u) / 1'000'000'000u;
  if (ticks64 > 1008u) {
    return {false, 0u, 0u};
  }
  const auto ticks = static_cast<std::uint32_t>(ticks64);
  std::uint32_t dtg = 0u;
  if (ticks <= 127u) {
    dtg = ticks;
  } else if (ticks <= 254u) {
    dtg = 0x80u | (ceil_div(ticks, 2u) - 64u);
  } else if (ticks <= 504u) {
    dtg = 0xC0u | (ceil_div(ticks, 8u) - 32u);
  } else {
    dtg = 0xE0u | (ceil_div(ticks, 16u) - 32u);
  }
  const auto code = static_cast<std::uint8_t>(dtg);
  return {true, code, dead_time_ticks(code)};
}

// Position of the ADC trigger: OC4REF rises at CNT = CCR4 counting up, `advance_ticks`
// before the counter peak; kept inside 1 .. ARR - 1.
constexpr std::uint32_t adc_trigger_ccr4(std::uint32_t arr, std::uint32_t advance_ticks) {
  if (arr < 2u) return 1u;
  if (advance_ticks >= arr - 1u) return 1u;
  return advance_ticks == 0u ? arr - 1u : arr - advance_ticks;
}

// Largest CCRx that still leaves the low side on (after dead time and settling) during
// the whole current sampling window, which spans +-half_window_ticks around the peak.
constexpr std::uint32_t max_ccr_for_sampling(std::uint32_t arr, std::uint32_t half_window_ticks,
                                             std::uint32_t dead_time_ticks_, std::uint32_t settle_ticks) {
  const std::uint32_t reserve = half_window_ticks + dead_time_ticks_ + settle_ticks;
  return reserve < arr ? arr - reserve : 0u;
}

// Duty (0..1, fraction of the period the high side is on) -> CCRx, rounded to nearest,
// clamped to [ccr_min, ccr_max]. A NaN duty gives the midpoint ARR/2 (zero average
// phase voltage) and counts as clamped; the caller treats it as a fault.
struct Ccr {
  std::uint32_t value;
  bool clamped;
};

constexpr Ccr duty_to_ccr(float duty, std::uint32_t arr, std::uint32_t ccr_min, std::uint32_t ccr_max) {
  if (!(duty == duty)) {  // NaN
    return {arr / 2u, true};
  }
  const float x = duty * static_cast<float>(arr);
  const float lo = static_cast<float>(ccr_min);
  const float hi = static_cast<float>(ccr_max);
  if (x <= lo) return {ccr_min, x < lo};
  if (x >= hi) return {ccr_max, x > hi};
  return {static_cast<std::uint32_t>(x + 0.5f), false};
}

// Everything the apply function writes to one advanced timer.
struct AdvancedTimerRegisters {
  std::uint32_t cr1;    // without CEN
  std::uint32_t cr2;
  std::uint32_t smcr;
  std::uint32_t dier;
  std::uint32_t ccmr1;
  std::uint32_t ccmr2;
  std::uint32_t ccer;
  std::uint32_t psc;
  std::uint32_t arr;
  std::uint32_t rcr;
  std::uint32_t ccr_initial;  // CCR1..3 before the first control step: 50 %
  std::uint32_t ccr4;
  std::uint32_t bdtr;   // one write: DTG, LOCK, OSSI/OSSR, BKE/BKP, BKF, MOE = 0
  std::uint32_t af1;
};

struct PwmParameters {
  std::uint32_t timer_clock_hz;
  std::uint32_t pwm_hz;
  std::uint32_t dead_time_ns;
  std::uint32_t adc_trigger_advance_ticks;  // centre of the current sampling window before the peak
  std::uint32_t break_filter_code;          // BKF[3:0]
};

struct PwmConfig {
  bool ok;
  DeadTime dead_time;
  AdvancedTimerRegisters tim1;  // master: TRGO = enable (starts TIM8), TRGO2 = OC4REF (ADC)
  AdvancedTimerRegisters tim8;  // slave: trigger mode on ITR0 = TIM1
};

constexpr PwmConfig make_pwm_config(const PwmParameters& p) {
  PwmConfig c{};
  const std::uint32_t arr = center_aligned_arr(p.timer_clock_hz, p.pwm_hz);
  c.dead_time = encode_dead_time(p.dead_time_ns, p.timer_clock_hz);
  c.ok = arr != 0u && c.dead_time.ok && p.break_filter_code <= 0xFu;
  if (!c.ok) {
    return c;
  }
  AdvancedTimerRegisters t{};
  t.cr1 = tim::kCr1CmsCenter1 | tim::kCr1Arpe | tim::kCr1Urs;  // CKD = 00: tDTS = tCK_INT
  t.dier = tim::kDierBie;
  t.ccmr1 = tim::ccmr_oc_low(tim::kOcModePwm1, true) | tim::ccmr_oc_high(tim::kOcModePwm1, true);
  t.ccer = tim::ccer_ccne(1) | tim::ccer_ccnne(1) | tim::ccer_ccne(2) | tim::ccer_ccnne(2) |
           tim::ccer_ccne(3) | tim::ccer_ccnne(3);  // CCxP = CCxNP = 0: active high
  t.psc = 0u;
  t.arr = arr;
  t.rcr = 1u;
  t.ccr_initial = arr / 2u;
  // LOCK level 1 freezes DTG, BKE, BKP, AOE, OISx; MOE stays writable. OSSI = 1: with
  // MOE = 0 the enabled outputs are driven to their idle level OISx = 0 (both switches
  // off) instead of floating; OSSR = 1 likewise in run mode. AOE = 0: after a break MOE
  // stays cleared until software sets it again. BKP = 0: BRK active low (the
  // overcurrent comparator pulls the line low).
  t.bdtr = c.dead_time.dtg | (0x1u << tim::kBdtrLockShift) | tim::kBdtrOssi | tim::kBdtrOssr |
           tim::kBdtrBke | (p.break_filter_code << tim::kBdtrBkfShift);
  t.af1 = tim::kAf1Bkine;  // BKIN pin into BRK, not inverted (BKINP = 0)

  c.tim1 = t;
  c.tim1.cr2 = tim::kCr2MmsEnable | tim::kCr2Mms2Oc4Ref;
  c.tim1.smcr = 0u;
  c.tim1.ccmr2 = tim::ccmr_oc_low(tim::kOcModePwm1, true) | tim::ccmr_oc_high(tim::kOcModePwm2, true);
  c.tim1.ccr4 = adc_trigger_ccr4(arr, p.adc_trigger_advance_ticks);

  c.tim8 = t;
  c.tim8.cr2 = 0u;
  c.tim8.smcr = tim::kSmcrSmsTrigger | tim::smcr_ts_itr(tim::kTim8ItrTim1);
  c.tim8.ccmr2 = tim::ccmr_oc_low(tim::kOcModePwm1, true);
  c.tim8.ccr4 = 0u;
  return c;
}

}  // namespace fuelpump::targets::stm32g4
