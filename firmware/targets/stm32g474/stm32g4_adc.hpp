#pragma once
// Phase current and bus voltage sampling on ADC1 and ADC2, register level; the register
// values come from stm32g4_adc_config.hpp (pure, host-tested). Start-up follows RM0440
// "ADC deep-power-down mode and ADC voltage regulator", "Calibration", "ADC on-off
// control": leave deep power-down, regulator on and wait tADCVREG_STUP, single-ended
// calibration, enable, wait ADRDY; then JSQR and JADSTART (the ADCs wait for TIM1 TRGO2).
#include <cstdint>

#include "stm32g4_adc_config.hpp"
#include "stm32g4_board_config.hpp"
#include "stm32g4_driver_status.hpp"

namespace fuelpump::targets::stm32g4 {

inline constexpr AdcConfig kAdcConfig = make_adc_config();
inline constexpr CurrentScale kCurrentScale = current_scale(
    board::kAdcVref_V, board::kAdcBits, board::kShunt_Ohm, board::kCurrentAmpGain, board::kCurrentAmpInverting);
inline constexpr float kBusVoltsPerCount = bus_volts_per_count(
    board::kAdcVref_V, board::kAdcBits, board::kVbusDividerTop_Ohm, board::kVbusDividerBottom_Ohm);

// Configures, calibrates and arms both ADCs (injected group on the TIM1 TRGO2 trigger,
// JEOS interrupt of ADC1 enabled in the ADC; the NVIC line is enabled by the caller).
DriverStatus adc_injected_init();

// At run time the JEOS interrupt reads the data registers (AppBoard::adc_isr,
// stm32g4_app_board.hpp).

}  // namespace fuelpump::targets::stm32g4
