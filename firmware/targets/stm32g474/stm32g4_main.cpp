// STM32G474 firmware skeleton: clock tree up, drivers reported as not implemented.
// The control loop will run from the ADC injected-conversion interrupt once the
// drivers exist (stm32g4_adc.hpp); until then the core sleeps.
#include "fuelpump/targets/exit_status.h"
#include "stm32g4_adc.hpp"
#include "stm32g4_clock.hpp"
#include "stm32g4_fdcan.hpp"
#include "stm32g4_iwdg.hpp"
#include "stm32g4_pwm.hpp"

namespace {

using fuelpump::targets::stm32g4::DriverStatus;

// For a debugger: what the boot did.
struct BootReport {
  bool clock_170MHz;
  DriverStatus pwm;
  DriverStatus adc;
  DriverStatus fdcan;
  DriverStatus iwdg;
};
volatile BootReport g_boot_report;

}  // namespace

int main() {
  namespace g4 = fuelpump::targets::stm32g4;
  g_boot_report.clock_170MHz = g4::configure_system_clock_170MHz();
  g_boot_report.pwm = g4::pwm_init();
  g_boot_report.adc = g4::adc_injected_init();
  g_boot_report.fdcan = g4::fdcan_init();
  g_boot_report.iwdg = g4::iwdg_start();
  for (;;) {
    __asm__ volatile("wfi");
  }
  return FUELPUMP_EXIT_MAIN_RETURNED;
}
