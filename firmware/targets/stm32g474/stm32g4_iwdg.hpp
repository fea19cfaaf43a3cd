#pragma once
// Independent watchdog (values from stm32g4_iwdg_config.hpp): LSI 32 kHz, 2 ms nominal,
// no window. Refreshed by the fast-loop interrupt when it finished on time and the main
// loop is alive (stm32g4_control.hpp); started last in main(), right before the PWM
// timers, so an init that hangs is not caught by it (the init has bounded polls).
// Once started it cannot be stopped. DBGMCU_APB1FZR1.DBG_IWDG_STOP is set in main() so
// the watchdog stops while a debugger halts the core (it has no effect otherwise).
#include <cstdint>

#include "stm32g4_board_config.hpp"
#include "stm32g4_driver_status.hpp"
#include "stm32g4_iwdg_config.hpp"

namespace fuelpump::targets::stm32g4 {

inline constexpr IwdgConfig kIwdgConfig = iwdg_config(board::kIwdgTimeout_us, board::kLsi_Hz);
static_assert(kIwdgConfig.ok && kIwdgConfig.timeout_us == board::kIwdgTimeout_us, "IWDG timeout");

DriverStatus iwdg_start();
void iwdg_refresh();

}  // namespace fuelpump::targets::stm32g4
