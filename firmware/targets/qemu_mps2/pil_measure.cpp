#include "pil_measure.hpp"

#include "fuelpump/targets/cortex_m4.hpp"
#include "mps2_systick_counter.hpp"

// noipa: neither inlined nor merged with each other (both are an empty body), so each
// keeps its own address for the plugin.
extern "C" __attribute__((noipa, used)) void pil_marker_start() {
  __asm__ volatile("" : : : "memory");
}

extern "C" __attribute__((noipa, used)) void pil_marker_stop() {
  __asm__ volatile("" : : : "memory");
}

namespace fuelpump::targets::qemu_mps2 {

__attribute__((noinline)) std::uint32_t measure_step_ticks(pil::PilKernel& kernel, const void* in,
                                                           void* out) {
  const std::uint32_t primask = cortex_m4::irq_save_and_disable();
  const std::uint32_t start = systick_value();
  pil_marker_start();
  kernel.step(in, out);
  pil_marker_stop();
  const std::uint32_t end = systick_value();
  cortex_m4::irq_restore(primask);
  return systick_ticks_between(start, end);
}

}  // namespace fuelpump::targets::qemu_mps2
