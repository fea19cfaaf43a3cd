#pragma once
// Pure configuration of the independent watchdog (host-tested). RM0440 "IWDG":
// the counter runs from LSI (32 kHz nominal) through the prescaler 4 x 2^PR
// (PR = 0..6: /4 .. /256) and counts RL + 1 periods down (RL 0..0xFFF), so
//   timeout = (RL + 1) x 4 x 2^PR / f_LSI
// e.g. /4, RL = 0: 0.125 ms; /256, RL = 0xFFF: 32.768 s at 32 kHz.
// The LSI is an RC oscillator: the real timeout scales with its tolerance (datasheet
// DS12288, LSI characteristics); the values here are nominal.
#include <cstdint>

#include "stm32g4_registers.hpp"

namespace fuelpump::targets::stm32g4 {

struct IwdgConfig {
  bool ok;
  std::uint32_t pr;          // IWDG_PR.PR[2:0]
  std::uint32_t rlr;         // IWDG_RLR.RL[11:0]
  std::uint32_t timeout_us;  // nominal timeout the values give
};

// Finest prescaler whose reload fits 12 bits; reload rounded to the nearest count.
constexpr IwdgConfig iwdg_config(std::uint32_t timeout_us, std::uint32_t lsi_hz) {
  for (std::uint32_t pr = 0; pr <= 6u; ++pr) {
    const std::uint64_t divider = 4ull << pr;
    const std::uint64_t denominator = divider * 1'000'000ull;
    const std::uint64_t counts = (static_cast<std::uint64_t>(timeout_us) * lsi_hz + denominator / 2u) / denominator;
    if (counts == 0u) {
      return {false, 0u, 0u, 0u};  // shorter than one count of the finest prescaler
    }
    if (counts <= iwdg::kRlrMax + 1u) {
      const auto actual = static_cast<std::uint32_t>((counts * divider * 1'000'000ull) / lsi_hz);
      return {true, pr, static_cast<std::uint32_t>(counts - 1u), actual};
    }
  }
  return {false, 0u, 0u, 0u};  // longer than /256 x 4096
}

}  // namespace fuelpump::targets::stm32g4
