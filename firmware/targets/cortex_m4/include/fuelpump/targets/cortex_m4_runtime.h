#pragma once
/* Hooks between the shared Cortex-M4 runtime (cortex_m4_startup.c) and a board. */
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* What happens when main() returns or the runtime gives up: QEMU exits with `status`,
 * the STM32G474 resets. */
__attribute__((noreturn)) void fuelpump_board_exit(int status);

/* Any exception without its own handler lands here, with the exception number (IPSR)
 * and the stacked frame {r0, r1, r2, r3, r12, lr, pc, xpsr}. */
__attribute__((noreturn)) void fuelpump_board_fault(uint32_t exception_number,
                                                    const uint32_t* stacked_frame);

/* Entry point of the vector table; the handler every unused vector points to. */
void Reset_Handler(void);
void Default_Handler(void);

#ifdef __cplusplus
}
#endif
