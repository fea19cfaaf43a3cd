#pragma once
// Inverter PWM. STUB: nothing here drives a pin yet.
//
// Later work, the plan: TIM1 (and TIM8 for the second three-phase bridge, or HRTIM
// timers A..C where its 184 ps resolution pays off) in centre-aligned mode with
// complementary outputs CHx/CHxN, dead time in BDTR.DTG, the break inputs BKIN/BKIN2
// wired to the overcurrent comparators so the hardware clears MOE without software,
// and TRGO2 at the counter peak to start the ADC injected conversions
// (stm32g4_adc.hpp). Outputs stay disabled (MOE = 0) until the control loop arms them.
#include "stm32g4_driver_status.hpp"

namespace fuelpump::targets::stm32g4 {

DriverStatus pwm_init();
// Force every output inactive (fault path). Stub: nothing to force while pwm_init
// configures nothing.
void pwm_force_outputs_off();

}  // namespace fuelpump::targets::stm32g4
