#include "stm32g4_adc.hpp"

namespace fuelpump::targets::stm32g4 {

DriverStatus adc_injected_init() { return DriverStatus::kNotImplemented; }

}  // namespace fuelpump::targets::stm32g4
