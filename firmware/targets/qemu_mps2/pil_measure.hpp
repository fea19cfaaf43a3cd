#pragma once
// One measured kernel step. Kept in its own translation unit, apart from every kernel,
// so the compiler cannot devirtualise the call: the empty kernel used for calibration
// and the real one run exactly the same call sequence.
#include <cstdint>

#include "fuelpump/pil/kernel.hpp"

// Marker functions for the TCG plugin tools/pil/pilcount.c, which counts the
// instructions from the first one of pil_marker_start to the first one of
// pil_marker_stop (run_pil passes their addresses).
extern "C" void pil_marker_start();
extern "C" void pil_marker_stop();

namespace fuelpump::targets::qemu_mps2 {

// SysTick ticks of one kernel.step(in, out), interrupts masked.
std::uint32_t measure_step_ticks(pil::PilKernel& kernel, const void* in, void* out);

// A kernel whose step() is a single `bx lr`; its measured window is the overhead of the
// measurement and the call, which the runner subtracts (then adds this one back).
pil::PilKernel& null_kernel();
inline constexpr std::uint32_t kNullStepInstructions = 1;

}  // namespace fuelpump::targets::qemu_mps2
