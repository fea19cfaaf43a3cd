#pragma once
/* Exit statuses of the target runtime, shared by the boards (C and C++).
 * On QEMU they become the process exit status (semihosting SYS_EXIT_EXTENDED);
 * on the STM32G474 they are kept for the reset-cause log (later work).
 * 0..63 belong to the application (the PIL runner's codes: fuelpump/pil/exit_codes.hpp). */
enum {
  FUELPUMP_EXIT_FAULT_BASE = 64,   /* + active exception number: 67 HardFault, 70 UsageFault,
                                      16 + n for an unexpected IRQ n (up to 64 + 117) */
  FUELPUMP_EXIT_PURE_VIRTUAL = 200, /* a pure virtual function was called */
  FUELPUMP_EXIT_DELETE = 201,      /* operator delete was called: there is no heap */
  FUELPUMP_EXIT_MAIN_RETURNED = 202, /* main() returned on a board that must not return */
  FUELPUMP_EXIT_ABORT = 203,       /* abort() was called */
  FUELPUMP_EXIT_ASSERT = 204       /* an assert() failed (builds without NDEBUG) */
};
