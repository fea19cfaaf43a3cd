#pragma once
// Rotor position from an ABZ incremental encoder on TIM4 (register values from
// stm32g4_encoder_config.hpp). The angle is absolute only once the index has been seen:
// until then the drive is not allowed to run (stm32g4_supervisor.hpp).
#include <cstdint>

#include "stm32g4_board_config.hpp"
#include "stm32g4_driver_status.hpp"
#include "stm32g4_encoder_config.hpp"

namespace fuelpump::targets::stm32g4 {

inline constexpr EncoderRegisters kEncoderConfig = make_encoder_config(board::kEncoderLines, board::kEncoderFilterCode);
inline constexpr std::uint32_t kEncoderCountsPerTurn = 4u * board::kEncoderLines;
static_assert(kEncoderConfig.arr == kEncoderCountsPerTurn - 1u && kEncoderConfig.arr <= 0xFFFFu, "TIM4 is 16 bit");

DriverStatus encoder_init();

struct EncoderReading {
  std::uint32_t count;
  bool index_seen;   // latched: some index pulse since start-up
};
EncoderReading encoder_read();

}  // namespace fuelpump::targets::stm32g4
