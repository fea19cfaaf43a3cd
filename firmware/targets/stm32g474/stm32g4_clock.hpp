#pragma once
// System clock of the STM32G474: 170 MHz from HSI16 through the main PLL.
//
//   HSI16 16 MHz --/M=4--> 4 MHz --xN=85--> VCO 340 MHz --/R=2--> SYSCLK 170 MHz
//   HCLK = SYSCLK (AHB /1), PCLK1 = PCLK2 = 170 MHz (APB /1; 170 MHz is their maximum)
//   Vcore range 1 boost mode (PWR_CR5.R1MODE = 0): required above 150 MHz
//   Flash: 4 wait states (range 1 boost, 136 < HCLK <= 170 MHz), prefetch, I- and D-cache
// RM0440 rev 4, chapters PWR ("Dynamic voltage scaling management": boost mode and the
// AHB /2 step), FLASH ("Read access latency": wait states) and RCC (PLL: VCO input
// 2.66..16 MHz, VCO output 96..344 MHz).
// PLLP and PLLQ stay off: the FDCAN and ADC kernel clocks are chosen by their drivers.
// HSI16 (about +-1 % over temperature) is too coarse for CAN bit timing: before FDCAN is
// used the PLL source moves to HSE, a crystal (stm32g4_fdcan.hpp, later work).
#include <cstdint>

namespace fuelpump::targets::stm32g4 {

inline constexpr std::uint32_t kHsi16_Hz = 16'000'000u;
inline constexpr std::uint32_t kPllM = 4u;
inline constexpr std::uint32_t kPllN = 85u;
inline constexpr std::uint32_t kPllR = 2u;
inline constexpr std::uint32_t kPllVcoInput_Hz = kHsi16_Hz / kPllM;
inline constexpr std::uint32_t kPllVco_Hz = kPllVcoInput_Hz * kPllN;
inline constexpr std::uint32_t kSysClock_Hz = kPllVco_Hz / kPllR;
inline constexpr std::uint32_t kFlashWaitStates = 4u;

static_assert(kPllVcoInput_Hz >= 2'660'000u && kPllVcoInput_Hz <= 16'000'000u, "PLL input range");
static_assert(kPllVco_Hz >= 96'000'000u && kPllVco_Hz <= 344'000'000u, "PLL VCO range");
static_assert(kSysClock_Hz == 170'000'000u, "170 MHz");

// Register-level setup; false (clock left on HSI16) if HSI16 or the PLL never report
// ready. Call once, first thing in main().
bool configure_system_clock_170MHz();

}  // namespace fuelpump::targets::stm32g4
