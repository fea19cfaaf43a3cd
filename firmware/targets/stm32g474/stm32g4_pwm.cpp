#include "stm32g4_pwm.hpp"

namespace fuelpump::targets::stm32g4 {

DriverStatus pwm_init() { return DriverStatus::kNotImplemented; }

void pwm_force_outputs_off() {}

}  // namespace fuelpump::targets::stm32g4
