#include "stm32g4_iwdg.hpp"

namespace fuelpump::targets::stm32g4 {

DriverStatus iwdg_start() { return DriverStatus::kNotImplemented; }

void iwdg_refresh() {}

}  // namespace fuelpump::targets::stm32g4
