#include "stm32g4_fdcan.hpp"

namespace fuelpump::targets::stm32g4 {

DriverStatus fdcan_init() { return DriverStatus::kNotImplemented; }

}  // namespace fuelpump::targets::stm32g4
