#pragma once
// The fast loop: ADC1 injected end-of-sequence interrupt (ADC1_2_IRQHandler), once per
// PWM period (20 kHz), highest interrupt priority.
//
//   1. take JEOS (ADC1; ADC2 must have finished too), clear TIM1's update flag
//   2. read 6 phase currents + bus voltage + encoder, scale (offsets from start-up)
//   3. supervisor: faults, arming, command timeout (stm32g4_supervisor.hpp)
//   4. Drive<float>::step(); the slow (speed/preview) loop runs inside step() every 10th
//      period, at the tail of that period's fast step - the "same ISR tail" choice: no
//      second interrupt, no priority inversion between the loops, but every 10th ISR is
//      longer by the slow step
//   5. duties -> CCR (preloaded: they take effect at the next update event, the valley)
//   6. overrun check (another JEOS already set, or the DWT cycle count since entry past
//      the budget): counted, fault latched, safe state
//   7. IWDG refresh when the pass was on time and the main loop is alive
//
// Not measured: nothing here has run on a G474, so no cycle figure is claimed; the
// DWT counts (last, max) are recorded in FastLoopStats for the first bring-up.
#include <cstdint>

#include "stm32g4_driver_status.hpp"

namespace fuelpump::targets::stm32g4 {

enum class DriveState : std::uint32_t {
  kCalibrating = 0u,  // measuring current offsets with the PWM off
  kSafe = 1u,         // PWM off (MOE = 0), control core stepping with enable = false
  kRunning = 2u,      // PWM on
};

struct FastLoopStats {
  std::uint32_t periods;          // ISR passes with a completed sequence
  std::uint32_t overruns;
  std::uint32_t late_updates;     // duties written after the valley update (applied one period late)
  std::uint32_t adc_pair_errors;
  std::uint32_t spurious;         // interrupt without ADC1 JEOS
  std::uint32_t last_cycles;      // DWT cycles from ISR entry to the end of the pass
  std::uint32_t max_cycles;
  std::uint32_t max_cycles_slow_tick;
  std::uint32_t faults;           // Fault bit mask (stm32g4_supervisor.hpp), latched
  std::uint32_t state;            // DriveState
  std::uint32_t arm_count;
  std::uint32_t watchdog_refreshes;
};

// DWT cycles available from ISR entry: one PWM period (8500 cycles at 170 MHz) minus
// the ADC1 sequence (94 ADC cycles = 376 timer ticks) and the entry latency, rounded down.
inline constexpr std::uint32_t kFastLoopBudgetCycles = 8'000u;

// Before the interrupts are enabled: the control core is configured here.
DriverStatus control_init();
// Main loop: one call per pass (the IWDG is refreshed only while these keep coming).
void control_main_loop_pass();
// Any context: latch a fault and force the outputs off.
void control_latch_fault(std::uint32_t fault);
const volatile FastLoopStats& fast_loop_stats();

}  // namespace fuelpump::targets::stm32g4
