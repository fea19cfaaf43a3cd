#pragma once
// Independent watchdog. STUB: the watchdog is NOT started (once started it cannot be
// stopped, so it is left off until something refreshes it).
//
// Later work, the plan: IWDG on the 32 kHz LSI, window mode, timeout of a few control
// periods, refreshed only by the slow task after the fast task proved it ran (an
// overrun of the fast task is itself a fault); the freeze-in-debug bit
// (DBGMCU_APB1FZR1.DBG_IWDG_STOP) set in debug builds.
#include "stm32g4_driver_status.hpp"

namespace fuelpump::targets::stm32g4 {

DriverStatus iwdg_start();
void iwdg_refresh();

}  // namespace fuelpump::targets::stm32g4
