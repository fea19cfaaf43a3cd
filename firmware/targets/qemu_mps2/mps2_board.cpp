// Board hooks of the shared Cortex-M4 runtime for QEMU's mps2-an386: every end of the
// program becomes QEMU's exit status, so a test sees it.
#include <cstdint>

#include "fuelpump/targets/cortex_m4.hpp"
#include "fuelpump/targets/cortex_m4_runtime.h"
#include "fuelpump/targets/exit_status.h"
#include "mps2_console.hpp"
#include "mps2_semihosting.hpp"

namespace {

const char* exception_name(std::uint32_t number) {
  switch (number) {
    case 2:
      return "NMI";
    case 3:
      return "HardFault";
    case 4:
      return "MemManage";
    case 5:
      return "BusFault";
    case 6:
      return "UsageFault";
    case 11:
      return "SVCall";
    case 14:
      return "PendSV";
    default:
      return number >= 16u ? "IRQ" : "exception";
  }
}

}  // namespace

extern "C" void fuelpump_board_exit(int status) {
  fuelpump::targets::qemu_mps2::semihosting::exit(status);
}

extern "C" void fuelpump_board_fault(std::uint32_t exception_number,
                                     const std::uint32_t* stacked_frame) {
  namespace cm4 = fuelpump::targets::cortex_m4;
  constexpr std::uint32_t kFramePc = 6;  // r0 r1 r2 r3 r12 lr pc xpsr
  fuelpump::targets::qemu_mps2::ConsoleLine()
      .text("fatal: ")
      .text(exception_name(exception_number))
      .text(" (exception ")
      .decimal(exception_number)
      .text(") pc=")
      .hex(stacked_frame[kFramePc])
      .text(" CFSR=")
      .hex(cm4::reg32(cm4::kScbCfsr))
      .text(" HFSR=")
      .hex(cm4::reg32(cm4::kScbHfsr))
      .print();
  fuelpump_board_exit(FUELPUMP_EXIT_FAULT_BASE + static_cast<int>(exception_number));
}

extern "C" [[noreturn]] void __assert_func(const char* file, int line, const char* function,
                                           const char* expression) {
  fuelpump::targets::qemu_mps2::ConsoleLine()
      .text("assert failed: ")
      .text(expression)
      .text(" in ")
      .text(function)
      .text(" at ")
      .text(file)
      .text(":")
      .decimal(static_cast<std::uint64_t>(line))
      .print();
  fuelpump_board_exit(FUELPUMP_EXIT_ASSERT);
}
