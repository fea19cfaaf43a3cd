#pragma once
// FDCAN1 on PA11 (RX) / PA12 (TX): nominal 1 Mbit/s, data 5 Mbit/s, kernel clock PCLK1
// 170 MHz, register values from stm32g4_fdcan_config.hpp (pure, host-tested).
// Reception: 0x200 into Rx FIFO 0, 0x201 into Rx FIFO 1, everything else rejected in
// hardware; the FDCAN1_IT0 interrupt and the main loop take the frames to the
// application (stm32g4_app_board.hpp). Transmission: the Tx FIFO (3 buffers, FIFO mode),
// written by the main loop from the application's queue (telemetry 0x300..0x302).
//
// Clock accuracy: the PLL runs from HSI16 (about +-1 %), which is outside what CAN
// needs; before a real bus is used the PLL source moves to an HSE crystal (later work,
// stm32g4_clock.hpp). The bit timing does not change: it depends only on the 170 MHz.
#include <cstdint>

#include "stm32g4_board_config.hpp"
#include "stm32g4_driver_status.hpp"
#include "stm32g4_fdcan_config.hpp"

namespace fuelpump::targets::stm32g4 {

inline constexpr FdcanConfig kFdcanConfig = make_fdcan_config(board::kFdcanKernelClock_Hz, 1'000'000u, 5'000'000u, 800u);
static_assert(kFdcanConfig.ok, "FDCAN bit timing");
static_assert(kFdcanConfig.nominal.bitrate(board::kFdcanKernelClock_Hz) == 1'000'000u, "nominal bit rate");
static_assert(kFdcanConfig.data.bitrate(board::kFdcanKernelClock_Hz) == 5'000'000u, "data bit rate");

struct FdcanCounters {
  std::uint32_t recoveries;  // bus-off recoveries started (bus-off and FIFO losses: BoardStats)
};

DriverStatus fdcan_init();
// Main loop: counts a bus-off and restarts the controller (clearing INIT starts the
// bus-off recovery sequence of 128 x 11 recessive bits).
void fdcan_poll();

const volatile FdcanCounters& fdcan_counters();

}  // namespace fuelpump::targets::stm32g4
