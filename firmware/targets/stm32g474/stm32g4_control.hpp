#pragma once
// The fast loop on the MCU: ADC1_2_IRQHandler, once per PWM period (20 kHz), highest
// interrupt priority, runs AppBoard::adc_isr() (stm32g4_app_board.hpp: commands ->
// FirmwareApp::on_command, sample -> FirmwareApp::fast_step -> CCR / MOE). Around it,
// what only the target has:
//   overrun check  another JEOS already set, or the DWT cycle count since entry past the
//                  budget: counted, MOE = 0 at once, kFaultLoopOverrun for the next step
//   IWDG refresh   when the pass was on time and the main loop is alive
//   break inputs   TIM1/TIM8 BRK (the hardware has cleared MOE): kFaultOverCurrent,
//                  latched by the application until DriveControl.fault_reset
// The slow (speed/preview) loop runs inside Drive::step every 10th period, at the tail
// of that period's fast step: no second interrupt, but every 10th pass is longer.
//
// Not measured: nothing here has run on a G474, so no cycle figure is claimed; the DWT
// counts (last, max) are recorded in FastLoopStats for the first bring-up.
#include <cstdint>

#include "stm32g4_driver_status.hpp"

namespace fuelpump::targets::stm32g4 {

class AppBoard;

struct FastLoopStats {
  std::uint32_t overruns;
  std::uint32_t last_cycles;  // DWT cycles from ISR entry to the end of the pass
  std::uint32_t max_cycles;
  std::uint32_t watchdog_refreshes;
};

// DWT cycles available from ISR entry: one PWM period (8500 cycles at 170 MHz) minus
// the ADC1 sequence (94 ADC cycles = 376 timer ticks) and the entry latency, rounded down.
inline constexpr std::uint32_t kFastLoopBudgetCycles = 8'000u;

// The watchdog is refreshed by a fast-loop pass that finished on time while the main
// loop is alive (it bumps a counter every pass).
constexpr bool watchdog_refresh_allowed(bool overrun_this_period, std::uint32_t periods_since_main_loop_pass,
                                        std::uint32_t main_loop_stall_periods) {
  return !overrun_this_period && periods_since_main_loop_pass <= main_loop_stall_periods;
}

// Before the interrupts are enabled: the one application is configured here.
DriverStatus control_init();
// Main loop: one call per pass (frames both ways; the IWDG is refreshed only while these
// keep coming).
void control_main_loop_pass();
// Any context: a board fault for the application, and the outputs off now.
void control_report_fault(std::uint32_t fault_bits);
AppBoard& app_board();
const volatile FastLoopStats& fast_loop_stats();

}  // namespace fuelpump::targets::stm32g4
