#pragma once
// CAN link to the engine controller. STUB: the bus is not touched.
//
// Later work, the plan: FDCAN1 in classic CAN or CAN FD mode, kernel clock from PLLQ or
// HSE (an HSE crystal is required for the bit timing accuracy; the clock code then
// moves the PLL source from HSI16 to HSE), message RAM filters for the command and
// heartbeat identifiers, and a frame counter in every frame (lost or repeated frames
// are counted, not absorbed).
#include "stm32g4_driver_status.hpp"

namespace fuelpump::targets::stm32g4 {

DriverStatus fdcan_init();

}  // namespace fuelpump::targets::stm32g4
