// Board hooks of the shared Cortex-M4 runtime for the STM32G474: a fatal end is kept in
// a record that survives the reset, the power stage is switched off, the MCU resets.
#include <cstdint>

#include "fuelpump/targets/cortex_m4.hpp"
#include "fuelpump/targets/cortex_m4_runtime.h"
#include "fuelpump/targets/exit_status.h"
#include "stm32g4_pwm.hpp"

namespace {

struct FaultRecord {
  std::uint32_t magic;  // kFaultRecordMagic when the rest is valid
  std::uint32_t status;
  std::uint32_t pc;
  std::uint32_t cfsr;
  std::uint32_t hfsr;
};
constexpr std::uint32_t kFaultRecordMagic = 0xFA17C0DEu;

// Read after reset by the (future) reset-cause log; not zeroed by the startup code.
__attribute__((section(".noinit"))) volatile FaultRecord g_fault_record;

[[noreturn]] void reset_after(std::uint32_t status, std::uint32_t pc) {
  namespace cm4 = fuelpump::targets::cortex_m4;
  fuelpump::targets::stm32g4::pwm_force_outputs_off();
  g_fault_record.status = status;
  g_fault_record.pc = pc;
  g_fault_record.cfsr = cm4::reg32(cm4::kScbCfsr);
  g_fault_record.hfsr = cm4::reg32(cm4::kScbHfsr);
  g_fault_record.magic = kFaultRecordMagic;
  __asm__ volatile("dsb" : : : "memory");
  cm4::reg32(cm4::kScbAircr) = cm4::kAircrVectKey | cm4::kAircrSysResetReq;
  __asm__ volatile("dsb" : : : "memory");
  for (;;) {
  }
}

}  // namespace

extern "C" void fuelpump_board_exit(int status) {
  reset_after(static_cast<std::uint32_t>(status), 0u);
}

extern "C" void fuelpump_board_fault(std::uint32_t exception_number,
                                     const std::uint32_t* stacked_frame) {
  constexpr std::uint32_t kFramePc = 6;  // r0 r1 r2 r3 r12 lr pc xpsr
  reset_after(FUELPUMP_EXIT_FAULT_BASE + exception_number, stacked_frame[kFramePc]);
}
