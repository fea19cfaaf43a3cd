// STM32G474 pump controller: clock tree, pins, drivers, the one application
// (firmware/app) in the ADC interrupt (stm32g4_control.cpp, stm32g4_app_board.hpp).
// Starts with the PWM off (MOE = 0); the drive starts by the application's start rule
// when valid commands arrive over FDCAN, exactly as on the other boards; the main loop
// carries the frames both ways.
#include "fuelpump/targets/cortex_m4.hpp"
#include "fuelpump/targets/exit_status.h"
#include "stm32g4_adc.hpp"
#include "stm32g4_clock.hpp"
#include "stm32g4_control.hpp"
#include "stm32g4_encoder.hpp"
#include "stm32g4_fdcan.hpp"
#include "stm32g4_gpio.hpp"
#include "stm32g4_iwdg.hpp"
#include "stm32g4_mmio.hpp"
#include "stm32g4_pwm.hpp"

namespace {

namespace g4 = fuelpump::targets::stm32g4;
using g4::DriverStatus;

// For a debugger: what the boot did.
struct BootReport {
  bool clock_170MHz;
  DriverStatus pwm;
  DriverStatus adc;
  DriverStatus encoder;
  DriverStatus fdcan;
  DriverStatus control;
  DriverStatus iwdg;
  DriverStatus pwm_start;
};
volatile BootReport g_boot_report{false, DriverStatus::kNotImplemented, DriverStatus::kNotImplemented,
                                  DriverStatus::kNotImplemented, DriverStatus::kNotImplemented,
                                  DriverStatus::kNotImplemented, DriverStatus::kNotImplemented,
                                  DriverStatus::kNotImplemented};

// Interrupt priorities (0 = highest; 4 bits). The fast loop and the break handlers share
// the top level so they never preempt each other; CAN reception below them.
constexpr std::uint32_t kPriorityFastLoop = 0u;
constexpr std::uint32_t kPriorityBreak = 0u;
constexpr std::uint32_t kPriorityCan = 4u;

void freeze_timers_in_debug() {
  // While a debugger halts the core: TIM1/TIM8 stop and their outputs are disabled as
  // if MOE were cleared (RM0440 "TIM1/TIM8/TIM20", debug mode); the IWDG stops. TIM4
  // keeps counting encoder edges.
  using g4::reg32;
  reg32(g4::dbgmcu::kApb2Fz) = reg32(g4::dbgmcu::kApb2Fz) | g4::dbgmcu::kApb2FzTim1Stop | g4::dbgmcu::kApb2FzTim8Stop;
  reg32(g4::dbgmcu::kApb1Fzr1) = reg32(g4::dbgmcu::kApb1Fzr1) | g4::dbgmcu::kApb1Fzr1IwdgStop;
}

}  // namespace

int main() {
  g_boot_report.clock_170MHz = g4::configure_system_clock_170MHz();
  if (!g_boot_report.clock_170MHz) {
    // No 170 MHz, no 20 kHz timing: touch nothing else (the PWM pins stay analog).
    for (;;) {
      __asm__ volatile("wfi");
    }
  }
  g4::cycle_counter_enable();
  freeze_timers_in_debug();

  g4::gpio_enable_port_clocks();
  g4::gpio_configure(g4::kOtherPins);
  g_boot_report.pwm = g4::pwm_init();
  if (g_boot_report.pwm == DriverStatus::kReady) {
    // Only now, with the timers driving the idle level (MOE = 0, OSSI = 1).
    g4::gpio_configure(g4::kPwmPins);
  }
  g_boot_report.adc = g4::adc_injected_init();
  g_boot_report.encoder = g4::encoder_init();
  g_boot_report.fdcan = g4::fdcan_init();
  g_boot_report.control = g4::control_init();

  g4::nvic_set_priority(g4::irq::kAdc1_2, kPriorityFastLoop);
  g4::nvic_set_priority(g4::irq::kTim1BrkTim15, kPriorityBreak);
  g4::nvic_set_priority(g4::irq::kTim8Brk, kPriorityBreak);
  g4::nvic_set_priority(g4::irq::kFdcan1It0, kPriorityCan);
  g4::nvic_enable(g4::irq::kTim1BrkTim15);
  g4::nvic_enable(g4::irq::kTim8Brk);
  g4::nvic_enable(g4::irq::kFdcan1It0);
  g4::nvic_enable(g4::irq::kAdc1_2);

  bool fast_loop_running = false;
  if (g_boot_report.pwm == DriverStatus::kReady && g_boot_report.adc == DriverStatus::kReady) {
    // The watchdog is configured before the fast loop runs: a refresh key written by the
    // interrupt between the unlock key and the PR/RLR writes would re-lock them.
    g_boot_report.iwdg = g4::iwdg_start();
    g_boot_report.pwm_start = g4::pwm_start();  // from here the ADC interrupt runs at 20 kHz
    fast_loop_running = g_boot_report.pwm_start == DriverStatus::kReady;
    if (!fast_loop_running) {
      // No ADC trigger, no fast step: the outputs stay off (the application never runs).
      g4::pwm_force_outputs_off();
    }
  }

  for (;;) {
    g4::fdcan_poll();
    g4::control_main_loop_pass();
    if (!fast_loop_running && g_boot_report.iwdg == DriverStatus::kReady) {
      // The PWM did not start: the fault is latched, the outputs are off, and the fast
      // loop (which normally refreshes the watchdog) may not run. The board stays in
      // this inspectable safe state instead of reset-looping.
      g4::iwdg_refresh();
    }
    __asm__ volatile("wfi");
  }
  return FUELPUMP_EXIT_MAIN_RETURNED;
}
