#pragma once
// Pure configuration of the rotor position input (host-tested): an incremental ABZ
// encoder on TIM4 in encoder mode 3 (x4: both edges of A and B), CH1 = A (PB6),
// CH2 = B (PB7), index Z on ETR (PB3) with the G4 encoder-index logic (TIMx_ECR) that
// resets the counter at each index. RM0440 "TIM2/TIM3/TIM4/TIM5": "Encoder interface
// mode", "Encoder index", registers TIMx_SMCR, TIMx_CCMR1, TIMx_ECR.
// The alternative is a resolver with a resolver-to-digital converter on SPI; the
// control core takes a mechanical angle either way.
#include <cstdint>

#include "stm32g4_registers.hpp"

namespace fuelpump::targets::stm32g4 {

struct EncoderRegisters {
  std::uint32_t smcr;
  std::uint32_t ccmr1;
  std::uint32_t ccer;
  std::uint32_t arr;
  std::uint32_t ecr;
  std::uint32_t cr1;   // with CEN
};

constexpr EncoderRegisters make_encoder_config(std::uint32_t lines, std::uint32_t filter_code) {
  EncoderRegisters r{};
  const std::uint32_t f = filter_code & 0xFu;
  r.smcr = tim::kSmcrSmsEncoder3 | (f << tim::kSmcrEtfShift);  // ETR (index) filtered too, ETP = 0
  r.ccmr1 = tim::kCcmr1Cc1sTi1 | (f << tim::kCcmr1Ic1fShift) | tim::kCcmr1Cc2sTi2 | (f << tim::kCcmr1Ic2fShift);
  r.ccer = 0u;                      // CC1P = CC2P = 0: A and B not inverted
  r.arr = 4u * lines - 1u;          // counts 0 .. 4N - 1 per turn (TIM4 is 16 bit: N <= 16384)
  r.ecr = tim::kEcrIe;              // IDIR = 00: index resets in both directions; FIDX = 0: every index; IPOS = 00
  r.cr1 = tim::kCr1Cen;
  return r;
}

// Mechanical angle in [0, 2 pi) from the counter, with the index offset (the angle of
// the index relative to the rotor d axis, a calibration constant).
constexpr float encoder_angle_rad(std::uint32_t count, std::uint32_t counts_per_turn, float offset_rad) {
  constexpr float kTwoPi = 6.28318530717958647692f;
  if (counts_per_turn == 0u) return 0.0f;
  const std::uint32_t c = count % counts_per_turn;
  float a = static_cast<float>(c) * (kTwoPi / static_cast<float>(counts_per_turn)) + offset_rad;
  while (a >= kTwoPi) a -= kTwoPi;
  while (a < 0.0f) a += kTwoPi;
  return a;
}

}  // namespace fuelpump::targets::stm32g4
