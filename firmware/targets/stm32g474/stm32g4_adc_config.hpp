#pragma once
// Pure configuration of the phase-current and bus-voltage sampling (host-tested).
//
// ADC1 and ADC2 run independently (ADC12_CCR.DUAL = 0), both triggered by the same
// TIM1 TRGO2 rising edge, so they sample simultaneously; independent mode avoids the
// dual-mode rules (equal sequence lengths, no shared channel) and lets ADC1 take the
// bus voltage as a 4th rank:
//   ADC1 injected: JSQ1 IN1 (PA0, i_a1), JSQ2 IN2 (PA1, i_b1), JSQ3 IN3 (PA2, i_c1), JSQ4 IN4 (PA3, vbus)
//   ADC2 injected: JSQ1 IN3 (PA6, i_a2), JSQ2 IN4 (PA7, i_b2), JSQ3 IN5 (PC4, i_c2)
// 12 bit, right aligned, single ended; ADC clock HCLK/4 = 42.5 MHz (synchronous, so the
// trigger-to-sample latency has no resynchronisation jitter). Sampling 6.5 cycles for the
// low-impedance current amplifiers, 24.5 cycles for the divider; a 12-bit conversion
// takes sampling + 12.5 cycles (RM0440 "ADC conversion time").
// ADC1 ends last (4 ranks), so its JEOS interrupt runs the control step; ADC2's JEOS is
// checked there.
#include <cstdint>

#include "stm32g4_registers.hpp"

namespace fuelpump::targets::stm32g4 {

// ADC_JSQR for up to 4 ranks (channel numbers 0..18), hardware trigger on the rising edge.
constexpr std::uint32_t injected_sequence(const std::uint32_t* channels, std::uint32_t count,
                                          std::uint32_t jextsel) {
  if (count == 0u || count > 4u) return 0u;
  std::uint32_t jsqr = (count - 1u) | ((jextsel & 0x1Fu) << adc::kJsqrJextselShift) |
                       (adc::kJsqrJextenRising << adc::kJsqrJextenShift);
  for (std::uint32_t rank = 1; rank <= count; ++rank) {
    jsqr |= (channels[rank - 1u] & 0x1Fu) << adc::jsqr_jsq_shift(rank);
  }
  return jsqr;
}

// SMPR1 (channels 0..9) and SMPR2 (10..18) fields for a set of channels.
struct SamplingRegisters {
  std::uint32_t smpr1;
  std::uint32_t smpr2;
};
constexpr SamplingRegisters sampling_times(const std::uint32_t* channels, const std::uint32_t* codes,
                                           std::uint32_t count) {
  SamplingRegisters r{0u, 0u};
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint32_t ch = channels[i];
    if (ch < 10u) {
      r.smpr1 |= (codes[i] & 0x7u) << (3u * ch);
    } else {
      r.smpr2 |= (codes[i] & 0x7u) << (3u * (ch - 10u));
    }
  }
  return r;
}

// Sampling time of an SMP code in half ADC cycles (2.5 -> 5, 6.5 -> 13, ...).
constexpr std::uint32_t sampling_half_cycles(std::uint32_t code) {
  constexpr std::uint32_t kHalf[8] = {5u, 13u, 25u, 49u, 95u, 185u, 495u, 1281u};
  return kHalf[code & 0x7u];
}
inline constexpr std::uint32_t kConversion12BitHalfCycles = 25u;  // 12.5 cycles

// Timer ticks from the start of the sequence to the centre of the sampling windows of
// the first `ranks` conversions (all with sampling code `code`): the ADC trigger is
// advanced by this much before the PWM peak so the samples straddle the peak.
constexpr std::uint32_t sampling_centre_ticks(std::uint32_t code, std::uint32_t ranks,
                                              std::uint32_t timer_ticks_per_adc_cycle) {
  const std::uint32_t smp = sampling_half_cycles(code);
  const std::uint32_t window_end = (ranks - 1u) * (smp + kConversion12BitHalfCycles) + smp;  // half cycles
  return window_end * timer_ticks_per_adc_cycle / 4u;  // centre = end / 2, half cycles / 2
}

// Sequence duration in timer ticks (sampling + conversion of every rank).
constexpr std::uint32_t sequence_ticks(const std::uint32_t* codes, std::uint32_t count,
                                       std::uint32_t timer_ticks_per_adc_cycle) {
  std::uint32_t half = 0u;
  for (std::uint32_t i = 0; i < count; ++i) half += sampling_half_cycles(codes[i]) + kConversion12BitHalfCycles;
  return half * timer_ticks_per_adc_cycle / 2u;
}

struct AdcRegisters {
  std::uint32_t cfgr;
  std::uint32_t smpr1;
  std::uint32_t smpr2;
  std::uint32_t jsqr;
  std::uint32_t ier;
};

struct AdcConfig {
  AdcRegisters adc1;
  AdcRegisters adc2;
  std::uint32_t common_ccr;
};

inline constexpr std::uint32_t kAdc1Channels[4] = {1u, 2u, 3u, 4u};  // i_a1, i_b1, i_c1, vbus
inline constexpr std::uint32_t kAdc1Codes[4] = {adc::kSmp6_5, adc::kSmp6_5, adc::kSmp6_5, adc::kSmp24_5};
inline constexpr std::uint32_t kAdc2Channels[3] = {3u, 4u, 5u};      // i_a2, i_b2, i_c2
inline constexpr std::uint32_t kAdc2Codes[3] = {adc::kSmp6_5, adc::kSmp6_5, adc::kSmp6_5};

constexpr AdcConfig make_adc_config() {
  AdcConfig c{};
  // RES = 00 (12 bit), ALIGN = 0 (right), no regular trigger, JQDIS = 1 (reset value:
  // JSQR is a plain register written once, not a queue).
  const std::uint32_t cfgr = adc::kCfgrJqdis;
  const SamplingRegisters s1 = sampling_times(kAdc1Channels, kAdc1Codes, 4u);
  const SamplingRegisters s2 = sampling_times(kAdc2Channels, kAdc2Codes, 3u);
  c.adc1 = {cfgr, s1.smpr1, s1.smpr2, injected_sequence(kAdc1Channels, 4u, adc::kJextselTim1Trgo2),
            adc::kIerJeosie};
  c.adc2 = {cfgr, s2.smpr1, s2.smpr2, injected_sequence(kAdc2Channels, 3u, adc::kJextselTim1Trgo2), 0u};
  c.common_ccr = adc::kCcrCkmodeHclkDiv4 << adc::kCcrCkmodeShift;  // DUAL = 00000: independent
  return c;
}

// Conversion scaling. Currents: i = (raw - offset) * amps_per_count with
//   amps_per_count = +-Vref / 2^bits / (R_shunt * gain)   (negative for an inverting amplifier)
// Bus voltage: v = raw * Vref / 2^bits * (R_top + R_bottom) / R_bottom.
struct CurrentScale {
  float amps_per_count;
  float nominal_offset_counts;  // amplifier biased at Vref / 2
};

constexpr CurrentScale current_scale(float vref_V, std::uint32_t bits, float shunt_ohm, float gain,
                                     bool inverting) {
  const float full_scale = static_cast<float>(1u << bits);
  const float a = vref_V / full_scale / (shunt_ohm * gain);
  return {inverting ? -a : a, full_scale * 0.5f};
}

constexpr float counts_to_amps(std::uint32_t raw, float offset_counts, const CurrentScale& s) {
  return (static_cast<float>(raw) - offset_counts) * s.amps_per_count;
}

constexpr float bus_volts_per_count(float vref_V, std::uint32_t bits, float r_top_ohm, float r_bottom_ohm) {
  return vref_V / static_cast<float>(1u << bits) * ((r_top_ohm + r_bottom_ohm) / r_bottom_ohm);
}

// Offset calibration with the PWM off (no phase current): the mean of `samples_needed`
// readings per channel, accepted when every mean is within `tolerance_counts` of the
// nominal mid-scale. 32-bit sums (no 64-bit to float conversion, which the M4F does in
// software): at most kMaxSamples 12-bit readings.
template <std::uint32_t Channels>
class OffsetCalibration {
 public:
  static constexpr std::uint32_t kMaxSamples = 0xFFFF'FFFFu / 0xFFFu;

  constexpr OffsetCalibration(std::uint32_t samples_needed, float nominal_counts, float tolerance_counts)
      : needed_(samples_needed < kMaxSamples ? samples_needed : kMaxSamples),
        nominal_(nominal_counts),
        tolerance_(tolerance_counts) {}

  // Returns true once complete (further samples are ignored).
  constexpr bool add(const std::uint32_t (&raw)[Channels]) {
    if (done()) return true;
    for (std::uint32_t k = 0; k < Channels; ++k) sum_[k] += raw[k] & 0xFFFu;
    ++count_;
    return done();
  }
  constexpr bool done() const { return count_ >= needed_; }
  constexpr float offset(std::uint32_t k) const {
    return count_ == 0u ? nominal_ : static_cast<float>(sum_[k]) / static_cast<float>(count_);
  }
  constexpr bool valid() const {
    if (!done()) return false;
    for (std::uint32_t k = 0; k < Channels; ++k) {
      const float d = offset(k) - nominal_;
      if (d > tolerance_ || d < -tolerance_) return false;
    }
    return true;
  }

 private:
  std::uint32_t needed_;
  float nominal_;
  float tolerance_;
  std::uint32_t count_ = 0u;
  std::uint32_t sum_[Channels] = {};
};

}  // namespace fuelpump::targets::stm32g4
