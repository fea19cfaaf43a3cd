#pragma once
// The few STM32G474 registers this skeleton touches, written from RM0440 rev 4 (no
// CMSIS device header: Debian 12 packages none for the STM32G4, `apt-cache search
// cmsis` / `apt-cache search stm32` find only stm32flash). Add a register here when a
// driver needs it, with the RM0440 register it comes from.
#include <cstdint>

#include "fuelpump/targets/cortex_m4.hpp"

namespace fuelpump::targets::stm32g4 {

using cortex_m4::reg32;

// RCC, reset and clock control (RM0440, RCC registers), AHB1 at 0x40021000.
namespace rcc {
inline constexpr std::uintptr_t kBase = 0x40021000u;
inline constexpr std::uintptr_t kCr = kBase + 0x00u;
inline constexpr std::uintptr_t kCfgr = kBase + 0x08u;
inline constexpr std::uintptr_t kPllCfgr = kBase + 0x0Cu;
inline constexpr std::uintptr_t kApb1Enr1 = kBase + 0x58u;

inline constexpr std::uint32_t kCrHsiOn = 1u << 8;
inline constexpr std::uint32_t kCrHsiRdy = 1u << 10;
inline constexpr std::uint32_t kCrPllOn = 1u << 24;
inline constexpr std::uint32_t kCrPllRdy = 1u << 25;

inline constexpr std::uint32_t kCfgrSwMask = 0x3u << 0;      // system clock switch
inline constexpr std::uint32_t kCfgrSwPll = 0x3u << 0;
inline constexpr std::uint32_t kCfgrSwsMask = 0x3u << 2;     // switch status
inline constexpr std::uint32_t kCfgrSwsPll = 0x3u << 2;
inline constexpr std::uint32_t kCfgrHpreMask = 0xFu << 4;    // AHB prescaler
inline constexpr std::uint32_t kCfgrHpreDiv1 = 0x0u << 4;
inline constexpr std::uint32_t kCfgrHpreDiv2 = 0x8u << 4;
inline constexpr std::uint32_t kCfgrPpre1Mask = 0x7u << 8;   // APB1 prescaler, 0xx = /1
inline constexpr std::uint32_t kCfgrPpre2Mask = 0x7u << 11;  // APB2 prescaler, 0xx = /1

inline constexpr std::uint32_t kPllCfgrSrcHsi16 = 0x2u << 0;  // PLLSRC
inline constexpr std::uint32_t kPllCfgrMShift = 4;            // PLLM = M - 1, 4 bits
inline constexpr std::uint32_t kPllCfgrNShift = 8;            // PLLN = N, 7 bits
inline constexpr std::uint32_t kPllCfgrREn = 1u << 24;        // PLLREN
inline constexpr std::uint32_t kPllCfgrRShift = 25;           // PLLR: 0 = /2, 1 = /4, ...

inline constexpr std::uint32_t kApb1Enr1PwrEn = 1u << 28;
}  // namespace rcc

// PWR, power control (RM0440, PWR registers), APB1 at 0x40007000.
namespace pwr {
inline constexpr std::uintptr_t kBase = 0x40007000u;
inline constexpr std::uintptr_t kCr1 = kBase + 0x00u;
inline constexpr std::uintptr_t kSr2 = kBase + 0x14u;
inline constexpr std::uintptr_t kCr5 = kBase + 0x80u;

inline constexpr std::uint32_t kCr1VosMask = 0x3u << 9;
inline constexpr std::uint32_t kCr1VosRange1 = 0x1u << 9;
inline constexpr std::uint32_t kSr2Vosf = 1u << 10;   // regulator still changing range
inline constexpr std::uint32_t kCr5R1Mode = 1u << 8;  // 1: range 1 normal, 0: range 1 boost
}  // namespace pwr

// FLASH interface (RM0440, FLASH registers), AHB1 at 0x40022000.
namespace flash {
inline constexpr std::uintptr_t kBase = 0x40022000u;
inline constexpr std::uintptr_t kAcr = kBase + 0x00u;

inline constexpr std::uint32_t kAcrLatencyMask = 0xFu << 0;
inline constexpr std::uint32_t kAcrPrftEn = 1u << 8;
inline constexpr std::uint32_t kAcrIcEn = 1u << 9;
inline constexpr std::uint32_t kAcrDcEn = 1u << 10;
}  // namespace flash

}  // namespace fuelpump::targets::stm32g4
