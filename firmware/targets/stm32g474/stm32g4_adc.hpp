#pragma once
// Phase current and bus voltage sampling. STUB: no conversion is configured.
//
// Later work, the plan: ADC1 and ADC2 in dual injected simultaneous mode, triggered by
// the PWM timer's TRGO2 at the counter peak (the middle of the low-side on time), the
// injected sequence (JSQR) holding the phase shunts and the bus voltage, and the
// JEOS interrupt (ADC1_2_IRQHandler) running the fast control step. Calibration
// (ADCAL) once at start-up with the ADC disabled.
#include "stm32g4_driver_status.hpp"

namespace fuelpump::targets::stm32g4 {

DriverStatus adc_injected_init();

}  // namespace fuelpump::targets::stm32g4
