#include "mps2_systick_counter.hpp"

namespace fuelpump::targets::qemu_mps2 {
namespace {

namespace cm4 = cortex_m4;

// Incremented when the counter goes from 1 to 0 (the SysTick exception); the reload to
// 0xFFFFFF follows one tick later, which is why systick_elapsed_ticks() counts the
// value 0 as the start of the next period.
volatile std::uint32_t g_systick_wraps = 0;

}  // namespace

void systick_start() {
  cm4::reg32(cm4::kSysTickCsr) = 0u;
  cm4::reg32(cm4::kSysTickRvr) = cm4::kSysTickMaxReload;
  cm4::reg32(cm4::kSysTickCvr) = 0u;  // any write clears the counter
  g_systick_wraps = 0u;
  cm4::reg32(cm4::kSysTickCsr) =
      cm4::kSysTickCsrEnable | cm4::kSysTickCsrTickInt | cm4::kSysTickCsrClkSourceCpu;
  cm4::irq_enable();
}

std::uint64_t systick_elapsed_ticks() {
  const std::uint32_t primask = cm4::irq_save_and_disable();
  std::uint32_t wraps = g_systick_wraps;
  std::uint32_t value = systick_value();
  if ((cm4::reg32(cm4::kScbIcsr) & cm4::kIcsrPendStSet) != 0u) {
    // Wrapped, handler not run yet (interrupts are masked here): count it, and read
    // the value again in case the wrap came after the first read.
    value = systick_value();
    ++wraps;
  }
  cm4::irq_restore(primask);
  const std::uint32_t in_period = (kSysTickPeriodTicks - value) & (kSysTickPeriodTicks - 1u);
  return (static_cast<std::uint64_t>(wraps) << 24) + in_period;
}

IcountCalibration calibrate_icount(std::uint32_t loop_iterations) {
  IcountCalibration result{false, 0u, 2ull * loop_iterations, 0u};
  std::uint32_t remaining = loop_iterations;
  const std::uint64_t start_ticks = systick_elapsed_ticks();
  // Exactly two instructions per iteration (the last bne falls through, still one).
  __asm__ volatile(
      "1:\n\t"
      "subs %0, %0, #1\n\t"
      "bne 1b"
      : "+r"(remaining)
      :
      : "cc");
  const std::uint64_t end_ticks = systick_elapsed_ticks();
  result.loop_ns = (end_ticks - start_ticks) * kNsPerSysTick;
  // The few instructions around the loop and a wrap handler are far below 1 %.
  for (std::uint32_t shift = 0; shift <= 12u; ++shift) {
    const std::uint64_t expected_ns = result.loop_instructions << shift;
    if (result.loop_ns * 100u >= expected_ns * 99u && result.loop_ns * 100u <= expected_ns * 101u) {
      result.valid = true;
      result.shift = shift;
      break;
    }
  }
  return result;
}

extern "C" void SysTick_Handler() { g_systick_wraps = g_systick_wraps + 1u; }

}  // namespace fuelpump::targets::qemu_mps2
