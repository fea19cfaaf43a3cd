#pragma once
// Instruction counting with SysTick under QEMU -icount.
//
// With -icount shift=N QEMU's virtual clock advances 2^N ns per executed instruction,
// and SysTick (CLKSOURCE = processor clock) counts the mps2-an386 SYSCLK of 25 MHz, one
// tick per 40 ns. So a SysTick delta is an instruction count scaled by 40 / 2^N:
//   shift=0: 1 tick = 40 instructions, per-step counts are quantised to 40;
//   shift=7: 1 instruction = 3.2 ticks, round(ticks * 40 / 128) is exact.
// tools/pil/run_pil uses shift=7 by default for that reason.
//
// SysTick runs free with reload 0xFFFFFF; its handler counts wraps, so
// systick_elapsed_ticks() is a 64-bit timebase. A measured step masks interrupts and
// uses the 24-bit difference (exact below one period, 2^24 ticks), so the wrap handler
// never runs inside a measured step.
#include <cstdint>

#include "fuelpump/targets/cortex_m4.hpp"

namespace fuelpump::targets::qemu_mps2 {

inline constexpr std::uint32_t kSysClock_Hz = 25'000'000u;  // QEMU hw/arm/mps2.c SYSCLK_FRQ
inline constexpr std::uint32_t kNsPerSysTick = 1'000'000'000u / kSysClock_Hz;  // 40
inline constexpr std::uint32_t kSysTickPeriodTicks = cortex_m4::kSysTickMaxReload + 1u;

// Free-running, wrap interrupt on, interrupts enabled.
void systick_start();

// Ticks since systick_start(); safe with interrupts on or off (a pending wrap counts).
std::uint64_t systick_elapsed_ticks();

// Raw down-counter, for the cheapest possible measurement window.
inline std::uint32_t systick_value() { return cortex_m4::reg32(cortex_m4::kSysTickCvr); }

// Ticks from `start_value` to `end_value` of systick_value(), valid below one period.
inline std::uint32_t systick_ticks_between(std::uint32_t start_value, std::uint32_t end_value) {
  return (start_value - end_value) & (kSysTickPeriodTicks - 1u);
}

// QEMU's -icount shift, found by timing a loop of known length; valid = false when the
// virtual clock does not run at 2^shift ns per instruction (no -icount).
struct IcountCalibration {
  bool valid;
  std::uint32_t shift;
  std::uint64_t loop_instructions;
  std::uint64_t loop_ns;
};
IcountCalibration calibrate_icount(std::uint32_t loop_iterations);

// Instructions in `ticks` SysTick ticks at `shift` (rounded to nearest).
inline std::uint32_t ticks_to_instructions(std::uint32_t ticks, std::uint32_t shift) {
  const std::uint64_t ns = static_cast<std::uint64_t>(ticks) * kNsPerSysTick;
  const std::uint64_t half = (std::uint64_t{1} << shift) >> 1;
  return static_cast<std::uint32_t>((ns + half) >> shift);
}

}  // namespace fuelpump::targets::qemu_mps2
